"""A Phong frame in one fused pass: the z-buffer and the shading band by band.

The two-pass frame (:func:`renderer.scene_arrays.prepare_raster`, then the method's
``shade``) writes the whole visibility buffer (ids and ``1/w``: 3 MB at 512²) and reads it
back in a second walk over the spans, after the first has left the cache; the frame
buffer's clearing is a third pass. The fused frame does the work that follows the spans in
bands of :data:`ROWS` rows (:func:`renderer.shading.classic_kernels.phong_frame_kernel`):
per band its part of the visibility buffers cleared, its triangles depth-tested, the
image's uncovered pixels cleared, its pixels shaded, while the band's ids are in the
cache. The z-buffer is the compiled raster pass's (the same ids for any order of bands) and
every pixel gets the arithmetic of ``phong_kernel``: the image, and the ids, are bit for bit
those of the two-pass frame (tests/renderer/test_fused_frame.py).

Timed against the two-pass frame it has shown no clear gain on a quiet host; a gain an
earlier prototype showed while the host was loaded was not reproduced (the timings and
their context: docs/measurements.md, "The fused frame"). :data:`ROWS` is the band height
that cost ``sphere-high`` least among the heights tried on the prototype. The fused frame
runs on one thread; on several, the frame is the two-pass one on Numba's threads.
"""
from __future__ import annotations

import time

import numpy as np

from shadebench.renderer.raster.compiled import (bin_by_band, row_extents, visible_triangles,
                                                 spans_and_planes)
from shadebench.renderer.raster.spans import Raster
from shadebench.renderer.shading.kernels import kernels, raster_args, shading_args

ROWS = 64  # rows per band of the fused frame


def phong_frame(scene, buffer, perspective: bool = True, dtype: str = "float64"):
    """One ``phong`` frame (the method's parameters) into ``buffer``
    (:class:`renderer.raster.frame_buffer.FrameBuffer`), one thread. Returns ``(image,
    raster, seconds before the fused pass)``: the raster's ids are the frame's visibility
    (valid until the next frame into ``buffer``), its depth and coverage None (not computed);
    the seconds cover projection, clipping, culling, spans and binning."""
    view = scene.view
    width, height = int(view.width), int(view.height)
    t0 = time.perf_counter()
    pos, nrm, mat, src, sx, sy, inv_w = visible_triangles(scene)
    sx = np.ascontiguousarray(sx, dtype=np.float64)
    sy = np.ascontiguousarray(sy, dtype=np.float64)
    inv_w = np.ascontiguousarray(inv_w, dtype=np.float64)
    span_start, span_y, span_x0, span_x1, planes, zplane = spans_and_planes(sx, sy, inv_w,
                                                                             width, height)
    band_start, band_tris = bin_by_band(span_start, span_y, -(-height // ROWS), ROWS)
    (ids, inv_depth, _), written = buffer.target.take(width, height)
    out, (out_lo, out_hi) = buffer.take(height, width)
    prepared = time.perf_counter() - t0
    fresh = written is None
    clear_lo, clear_hi = (out_lo[:0], out_hi[:0]) if fresh else written
    raster = Raster(width, height, pos, nrm, mat, src, sx, sy, inv_w, planes, span_start, span_y,
                    span_x0, span_x1, ids, None, None)
    kernels("b0", dtype).phong_frame_kernel(
        ROWS, band_start, band_tris, clear_lo, clear_hi, fresh, out_lo, out_hi, zplane, ids,
        inv_depth, *raster_args(raster, dtype)[1:], bool(perspective),
        *shading_args(scene, "b0", dtype), out)
    buffer.done(raster, row_extents(span_y, span_x0, span_x1, height))
    return out, raster, prepared

