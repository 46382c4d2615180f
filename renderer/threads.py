"""How many threads rendering uses (``--threads N``): 1 by default, and always 1 for the
timings behind thesis claims (single-threaded kernels, see :mod:`evaluation.runner`).

With ``N > 1`` the raster pass (:func:`renderer.raster_pass.raster_core_parallel`) and the
``phong`` / ``phong-b*`` shading pass (:func:`renderer.shading.phong_kernel_parallel`) run
on ``N`` of Numba's threads; both produce exactly the single-threaded buffers and image.
"""
from __future__ import annotations

_THREADS = 1


def set_render_threads(n: int) -> int:
    """Use ``n`` threads (clamped to Numba's pool); returns the number set. Numba's
    ``workqueue`` threading layer unless ``$NUMBA_THREADING_LAYER`` names one: on a machine
    shared with other work, OpenMP's spinning barriers measured 5-40x slower frames at 2
    threads than at 1, ``workqueue`` faster ones."""
    import os
    import numba
    global _THREADS
    if "NUMBA_THREADING_LAYER" not in os.environ:
        numba.config.THREADING_LAYER = "workqueue"
    n = max(1, min(int(n), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(n)
    _THREADS = n
    return n


def render_threads() -> int:
    return _THREADS


def phong_call(module):
    """``module.phong_kernel`` (one thread) or its parallel form on the current threads."""
    if _THREADS == 1:
        return module.phong_kernel
    parallel = module.phong_kernel_parallel
    parts = 8 * _THREADS
    return lambda *args: parallel(parts, *args)
