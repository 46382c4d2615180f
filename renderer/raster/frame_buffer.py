"""A frame buffer kept from frame to frame, as a GPU keeps its render target: instead of a
new zeroed 512 x 512 x 3 float64 image per frame (6 MB written every frame), only the
pixels the previous frame covered and this one does not are set back to zero (within each
row's extent of its spans); and the raster pass's visibility buffers (ids, depth, coverage:
4 MB at 512², as a GPU keeps its depth buffer) are kept in :attr:`FrameBuffer.target`
(:class:`renderer.raster.compiled.RasterTarget`: new buffers cost most of a raster pass in
page faults, docs/measurements.md; it clears only what the last frame wrote).

Every covered pixel is written by the shading pass (the conformance check ``all-covered``),
and the background of a fresh buffer is zero, so the image a method writes into
:meth:`FrameBuffer.frame` is bit for bit the one it writes into ``np.zeros``
(tests/renderer/test_fast_frame.py).
"""
from __future__ import annotations

import numba
import numpy as np

from shadebench.renderer.raster.compiled import RasterTarget, row_extents


@numba.njit(cache=True)
def clear_uncovered(out, lo, hi, ids):
    """Zero every pixel of each row's ``lo .. hi`` (where the previous frame's spans were:
    :func:`renderer.raster.compiled.row_extents`) that ``ids`` no longer covers (``ids < 0``)."""
    for y in range(lo.shape[0]):
        uy = np.uint64(y)
        for x in range(lo[y], hi[y] + 1):
            ux = np.uint64(x)  # unsigned: no wraparound test per access
            if ids[uy, ux] < 0:
                out[uy, ux, 0] = 0.0
                out[uy, ux, 1] = 0.0
                out[uy, ux, 2] = 0.0


class FrameBuffer:
    """One ``(H, W, 3)`` float64 image reused by every frame of one resolution, and the
    visibility buffers the raster pass writes (``prepare_raster(scene, target=fb.target)``)."""

    def __init__(self):
        self.out = None
        self.target = RasterTarget()
        self._last = None  # the raster of the previous frame
        self._last_rows = None  # per row the extent of its spans

    def frame(self, raster) -> np.ndarray:
        """The buffer ready for ``raster``'s shading pass: background zero, every pixel the
        previous frame covered and ``raster`` does not reset to zero (the previous frame's
        spans' extent per row, compared with ``raster``'s ids)."""
        shape = (raster.height, raster.width, 3)
        if self.out is None or self.out.shape != shape:
            self.out = np.zeros(shape)
        elif self._last is not None and self._last is not raster:
            clear_uncovered(self.out, *self._last_rows, raster.ids)
        if self._last is not raster:
            own = self.target.buffers is not None and raster.ids is self.target.buffers[0]
            self._last_rows = (self.target.written if own and self.target.written is not None
                               else row_extents(raster.span_y, raster.span_x0, raster.span_x1,
                                                raster.height))
        self._last = raster
        return self.out

    def take(self, height: int, width: int):
        """For a fused frame that clears the image itself: the image (new and zero if the shape
        changed) and per row the extent ``(lo, hi)`` of the last frame's spans in it (empty
        arrays: nothing to clear). Follow the frame with :meth:`done`."""
        shape = (height, width, 3)
        if self.out is None or self.out.shape != shape:
            self.out, self._last, self._last_rows = np.zeros(shape), None, None
        if self._last is None:
            return self.out, (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))
        return self.out, self._last_rows

    def done(self, raster, rows):
        """A fused frame has written ``raster`` (its ids in :attr:`target`'s buffers) into the
        image; ``rows``: per row the extent of its spans (what the next frame clears)."""
        self.target.written = rows
        self._last, self._last_rows = raster, rows
