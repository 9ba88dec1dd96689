"""The command line says when the numba kernels are about to be compiled."""

import os
import subprocess
import sys


def test_an_empty_kernel_cache_is_announced(tmp_path):
    code = (
        "import io\n"
        "from polystab_drake.kernel_cache import AnnounceCompilation, KernelsToCompile\n"
        "stream = io.StringIO()\n"
        "assert KernelsToCompile(switching=False)\n"
        "assert len(KernelsToCompile(switching=True)) > len(KernelsToCompile(switching=False))\n"
        "assert AnnounceCompilation(stream=stream)\n"
        "print(stream.getvalue(), end='')\n"
    )
    environment = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))  # nothing cached there
    result = subprocess.run(
        [sys.executable, "-c", code], env=environment, capture_output=True, text=True, check=True
    )
    assert result.stdout.startswith("polystab: compiling the numba kernels")
    assert len(result.stdout.splitlines()) == 1


def test_the_notice_names_kernels_that_exist():
    # A renamed kernel is skipped silently at run time (the notice must not fail a run);
    # here it fails, so the lists follow the kernels.
    from polystab_drake import kernel_cache

    names = (
        kernel_cache._FEEDBACK_KERNELS
        + kernel_cache._SWITCHING_KERNELS
        + kernel_cache._LOCATOR_KERNELS
    )
    found = [kernel.__name__ for kernel in kernel_cache._EntryKernels(switching=True)]
    assert found == list(names)
