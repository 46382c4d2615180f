"""A frame buffer kept from frame to frame, as a GPU keeps its render target: instead of a
new zeroed 512 x 512 x 3 float64 image per frame (6 MB written, about 0.5 ms here), only the
pixels the previous frame covered and this one does not are set back to zero; and the
raster pass's visibility buffers (ids, depth, coverage: 4 MB at 512², as a GPU keeps its
depth buffer) are kept in :attr:`FrameBuffer.target` (:class:`renderer.raster.compiled.RasterTarget`:
new buffers cost 1.0 ms of the 1.7 ms raster pass of sphere-med here, in page faults).

Every covered pixel is written by the shading pass (the conformance check ``all-covered``),
and the background of a fresh buffer is zero, so the image a method writes into
:meth:`FrameBuffer.frame` is bit for bit the one it writes into ``np.zeros``
(tests/renderer/test_fast_frame.py).
"""
from __future__ import annotations

import numba
import numpy as np

from shadebench.renderer.raster.compiled import RasterTarget


@numba.njit(cache=True)
def clear_uncovered(out, span_y, span_x0, span_x1, ids):
    """Zero every pixel of the spans ``(span_y, span_x0..span_x1)`` that ``ids`` no longer
    covers (``ids < 0``): the previous frame's pixels that this frame leaves as background."""
    for k in range(span_y.shape[0]):
        y = span_y[k]
        uy = np.uint64(y)
        for x in range(span_x0[k], span_x1[k] + 1):
            ux = np.uint64(x)  # unsigned: no wraparound test per access
            if ids[uy, ux] < 0:
                out[uy, ux, 0] = 0.0
                out[uy, ux, 1] = 0.0
                out[uy, ux, 2] = 0.0


@numba.njit(cache=True)
def clear_no_longer_covered(out, last_ids, ids):
    """Zero every pixel the last frame covered (``last_ids >= 0``) and this one does not: one
    pass over the image (vectorised), cheaper than walking the last frame's spans when its
    triangles are small (0.3 ms for sphere-high's 46 000 spans)."""
    flat_out = out.reshape(-1, 3)
    a = last_ids.reshape(-1)
    b = ids.reshape(-1)
    for i in range(a.shape[0]):
        if a[i] >= 0 and b[i] < 0:
            flat_out[i, 0] = 0.0
            flat_out[i, 1] = 0.0
            flat_out[i, 2] = 0.0


class FrameBuffer:
    """One ``(H, W, 3)`` float64 image reused by every frame of one resolution, and the
    visibility buffers the raster pass writes (``prepare_raster(scene, target=fb.target)``)."""

    def __init__(self):
        self.out = None
        self.target = RasterTarget()
        self._last = None  # the raster of the previous frame
        self._last_generation = None  # its frame number in self.target (None: not from it)

    def frame(self, raster) -> np.ndarray:
        """The buffer ready for ``raster``'s shading pass: background zero, every pixel the
        previous frame covered and ``raster`` does not reset to zero (compared with the
        previous frame's ids when both frames are this buffer's target's last two, whose ids
        are intact; otherwise by walking the previous frame's spans)."""
        shape = (raster.height, raster.width, 3)
        ours = raster.ids is self.target.buffers[0] if self.target.buffers else False
        if self.out is None or self.out.shape != shape:
            self.out = np.zeros(shape)
        elif self._last is not None and self._last is not raster:
            r = self._last
            if ours and self._last_generation == self.target.generation - 1:
                clear_no_longer_covered(self.out, r.ids, raster.ids)
            else:
                clear_uncovered(self.out, r.span_y, r.span_x0, r.span_x1, raster.ids)
        self._last = raster
        self._last_generation = self.target.generation if ours else None
        return self.out
