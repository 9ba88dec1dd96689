"""Whether the numba kernels still have to be compiled, so the command line can say so.

The first run after an install (or after the kernels' source changed) spends 8-15 s
compiling them into numba's on-disk cache, with nothing else on screen; later runs load them
in well under a second. `KernelsToCompile` reads numba's cache index, without compiling.
"""

from __future__ import annotations

import sys


def _EntryKernels() -> list:
    """The compiled functions a run calls first (the others are compiled with them)."""
    import numba

    from polystab_drake.geometry import _locator_kernels
    from polystab_drake.systems import _kernels

    kernels = [
        value
        for value in vars(_kernels).values()
        if isinstance(value, numba.core.registry.CPUDispatcher)
    ]
    if isinstance(
        getattr(_locator_kernels, "query_point", None), numba.core.registry.CPUDispatcher
    ):
        kernels.append(_locator_kernels.query_point)
    return kernels


def KernelsToCompile() -> list[str]:
    """Names of the entry kernels with nothing usable in numba's cache (empty if numba is
    missing or the cache cannot be read: then nothing is announced)."""
    try:
        kernels = _EntryKernels()
    except ImportError:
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


def AnnounceCompilation(stream=None) -> bool:
    """Prints one line to `stream` (stderr) if the kernels are about to be compiled;
    returns whether it did."""
    if not KernelsToCompile():
        return False
    print(
        "polystab: compiling the numba kernels (first run after an install: about 10-15 s; "
        "cached for later runs) ...",
        file=sys.stderr if stream is None else stream,
        flush=True,
    )
    return True
