"""Whether the numba kernels still have to be compiled, so the command line can say so.

The first run after an install (or after the kernels' source changed) spends 8-15 s
compiling them into numba's on-disk cache, with nothing else on screen; later runs load them
in well under a second. `KernelsToCompile` reads numba's cache index, without compiling.
"""

from __future__ import annotations

import sys

# The compiled functions a run calls first (the others are compiled with them), by module:
# the feedback linearization's torque; with a switching selector, its near-facet choice and
# the nearest-facet locator's query. Names not found (renamed kernels) are skipped.
_FEEDBACK_KERNELS = ("FeedbackTorque",)
_SWITCHING_KERNELS = ("NearFacetChoiceOnIndex", "NearFacetChoice")
_LOCATOR_KERNELS = ("query_point",)


def _EntryKernels(switching: bool) -> list:
    """The entry kernels of a run (`switching`: with the switching selector)."""
    from polystab_drake.geometry import _locator_kernels
    from polystab_drake.systems import _kernels

    wanted = [(_kernels, _FEEDBACK_KERNELS)]
    if switching:
        wanted += [(_kernels, _SWITCHING_KERNELS), (_locator_kernels, _LOCATOR_KERNELS)]
    return [
        getattr(module, name)
        for module, names in wanted
        for name in names
        if hasattr(getattr(module, name, None), "_cache")
    ]


def KernelsToCompile(switching: bool = True) -> list[str]:
    """Names of the entry kernels of a run (`switching`: with the switching selector) with
    nothing usable in numba's cache; empty if numba is missing or its cache cannot be read
    (then nothing is announced)."""
    try:
        kernels = _EntryKernels(switching)
    except (ImportError, AttributeError):
        return []
    missing = []
    for kernel in kernels:
        try:
            cached = kernel._cache._cache_file._load_index()  # {} if stale or absent
        except Exception:  # numba's private cache API moved: say nothing rather than fail
            return []
        if not cached:
            missing.append(kernel.__name__)
    return missing


def AnnounceCompilation(scenario=None, stream=None) -> bool:
    """Prints one line to `stream` (stderr) if the kernels a run of `scenario` (default:
    any run) calls are about to be compiled; returns whether it did."""
    switching = scenario is None or (
        scenario.selection.fixed_facet is None and scenario.selection.fixed_facet_normal is None
    )
    if not KernelsToCompile(switching):
        return False
    print(
        "polystab: compiling the numba kernels (first run after an install: about 10-15 s; "
        "cached for later runs) ...",
        file=sys.stderr if stream is None else stream,
        flush=True,
    )
    return True
