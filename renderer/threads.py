"""How many threads rendering uses (``--threads N``): 1 by default, and always 1 for the
timings behind thesis claims (single-threaded kernels, see :mod:`evaluation.runner.frames`).

With ``N > 1`` the raster pass (:func:`renderer.raster.compiled.raster_core_parallel`) and the
``phong`` / ``phong-b*`` shading pass (:func:`renderer.shading.classic_kernels.phong_kernel_parallel`) run
on ``N`` of Numba's threads; both produce exactly the single-threaded buffers and image.
"""
from __future__ import annotations

_THREADS = 1


def set_render_threads(n: int) -> int:
    """Use ``n`` threads (clamped to Numba's pool); returns the number set. The threading
    layer is Numba's default (OpenMP here) unless ``$NUMBA_THREADING_LAYER`` names one.
    Measured on this 2-vCPU machine: quiet, OpenMP at 2 threads halves the sphere-high
    shading and raster passes while ``workqueue`` gains nothing; under a load of 6-8
    runnable processes OpenMP's spinning barriers made the raster pass 5x slower than one
    thread (``workqueue`` did not)."""
    import numba
    global _THREADS
    n = max(1, min(int(n), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)
    _THREADS = n
    return n


def render_threads() -> int:
    """The number of threads rendering uses now (:func:`set_render_threads`; 1 by default)."""
    return _THREADS


def phong_call(module):
    """``module.phong_kernel`` (one thread) or its parallel form on the current threads."""
    if _THREADS == 1:
        return module.phong_kernel
    parallel = module.phong_kernel_parallel
    parts = 8 * _THREADS
    return lambda *args: parallel(parts, *args)
