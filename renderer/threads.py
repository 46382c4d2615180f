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
    layer is Numba's default (OpenMP here) unless ``$NUMBA_THREADING_LAYER`` names one:
    on a quiet machine OpenMP scales where ``workqueue`` gains little, but on a loaded one
    OpenMP's spinning barriers can make several threads much slower than one, which
    ``workqueue`` does not (measured figures: docs/measurements.md, "Threading layers")."""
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
