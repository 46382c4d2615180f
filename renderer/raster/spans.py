"""Scanline rasterisation: edge walking into spans, a z-buffer, coverage and triangle ids.

Sampling points are pixel centres ``(i + 0.5, j + 0.5)``, ``y`` pointing down. Fill rule
(half-open, "top-left"): a triangle covers row ``j`` when ``y0 <= j + 0.5 < y2`` and, on that
row, pixel ``i`` when ``xl <= i + 0.5 < xr``, where ``xl, xr`` are where the row's centre
line crosses the triangle's edges. Each edge's crossing is computed from its two end points
ordered by ``(y, x)``, so two triangles sharing an edge compute bit-identical crossings and
the triangles of a closed mesh cover every interior pixel exactly once: no cracks, no double
hits.

Screen-space interpolation uses barycentric planes ``lambda_i(x, y) = A_i x + B_i y + C_i``.
Perspective-correct weights are ``b_i = lambda_i w_i^-1 / sum_j lambda_j w_j^-1`` (``w``: the
camera-space depth); ``1/w`` is screen-linear and is what the z-buffer compares.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def edge_x(xa, ya, xb, yb, yc):
    """Where the edge (a, b), with ``ya < yb``, crosses the line ``y = yc``."""
    return xa + (yc - ya) * (xb - xa) / (yb - ya)


@numba.njit(cache=True)
def _sorted_by_y(sx, sy, t):
    i0, i1, i2 = 0, 1, 2
    if (sy[t, i1], sx[t, i1]) < (sy[t, i0], sx[t, i0]):
        i0, i1 = i1, i0
    if (sy[t, i2], sx[t, i2]) < (sy[t, i1], sx[t, i1]):
        i1, i2 = i2, i1
    if (sy[t, i1], sx[t, i1]) < (sy[t, i0], sx[t, i0]):
        i0, i1 = i1, i0
    return i0, i1, i2


@numba.njit(cache=True)
def _row_range(y0, y2, height):
    j0 = max(int(np.ceil(y0 - 0.5)), 0)
    j1 = min(int(np.ceil(y2 - 0.5)) - 1, height - 1)
    return j0, j1


@numba.njit(cache=True)
def count_rows(sx, sy, height):
    """Rows covered by each triangle: the span count, for allocation."""
    n = sx.shape[0]
    counts = np.zeros(n, dtype=np.int64)
    for t in range(n):
        i0, i1, i2 = _sorted_by_y(sx, sy, t)
        j0, j1 = _row_range(sy[t, i0], sy[t, i2], height)
        counts[t] = max(j1 - j0 + 1, 0)
    return counts


@numba.njit(cache=True)
def walk_spans(sx, sy, width, height, span_start, span_y, span_x0, span_x1):
    """Edge walking: for each triangle and covered row, the span ``[x0, x1]`` of pixels
    (inclusive, possibly empty with ``x1 < x0``), clipped to the frame."""
    for t in range(sx.shape[0]):
        i0, i1, i2 = _sorted_by_y(sx, sy, t)
        x0, y0 = sx[t, i0], sy[t, i0]
        x1, y1 = sx[t, i1], sy[t, i1]
        x2, y2 = sx[t, i2], sy[t, i2]
        j0, j1 = _row_range(y0, y2, height)
        k = span_start[t]
        for j in range(j0, j1 + 1):
            yc = j + 0.5
            xa = edge_x(x0, y0, x2, y2, yc)
            if yc < y1:
                xb = edge_x(x0, y0, x1, y1, yc)
            else:
                xb = edge_x(x1, y1, x2, y2, yc)
            xl = min(xa, xb)
            xr = max(xa, xb)
            span_y[k] = j
            span_x0[k] = max(int(np.ceil(xl - 0.5)), 0)
            span_x1[k] = min(int(np.ceil(xr - 0.5)) - 1, width - 1)
            k += 1


@numba.njit(cache=True)
def resolve_visibility(span_start, span_y, span_x0, span_x1, invw_plane, ids, inv_depth,
                       coverage):
    """Z-buffer on ``1/w`` (larger is nearer); counts every covering triangle per pixel."""
    for t in range(invw_plane.shape[0]):
        a, b, c = invw_plane[t, 0], invw_plane[t, 1], invw_plane[t, 2]
        for k in range(span_start[t], span_start[t + 1]):
            y = span_y[k]
            yc = y + 0.5
            for x in range(span_x0[k], span_x1[k] + 1):
                iw = a * (x + 0.5) + b * yc + c
                coverage[y, x] += 1
                if iw > inv_depth[y, x]:
                    inv_depth[y, x] = iw
                    ids[y, x] = t


def barycentric_planes(sx: np.ndarray, sy: np.ndarray) -> np.ndarray:
    """``(T, 3, 3)``: for vertex ``i``, ``(A_i, B_i, C_i)`` with ``lambda_i = A_i x + B_i y + C_i``."""
    x0, x1, x2 = sx[:, 0], sx[:, 1], sx[:, 2]
    y0, y1, y2 = sy[:, 0], sy[:, 1], sy[:, 2]
    area2 = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    planes = np.empty((len(sx), 3, 3))
    for i, (xa, ya, xb, yb) in enumerate(((x1, y1, x2, y2), (x2, y2, x0, y0), (x0, y0, x1, y1))):
        planes[:, i, 0] = (ya - yb) / area2
        planes[:, i, 1] = (xb - xa) / area2
        planes[:, i, 2] = (xa * yb - xb * ya) / area2
    return planes


@dataclass
class Raster:
    """Triangles after clipping and culling, their spans, and the visibility buffers."""
    width: int
    height: int
    positions: np.ndarray   # (T, 3, 3) world positions
    normals: np.ndarray     # (T, 3, 3) world vertex normals (unit)
    material: np.ndarray    # (T,) material index
    source: np.ndarray      # (T,) index of the input triangle it came from
    sx: np.ndarray          # (T, 3) screen x
    sy: np.ndarray          # (T, 3) screen y
    inv_w: np.ndarray       # (T, 3) 1 / camera depth
    planes: np.ndarray      # (T, 3, 3) barycentric planes
    span_start: np.ndarray  # (T + 1,)
    span_y: np.ndarray
    span_x0: np.ndarray
    span_x1: np.ndarray
    ids: np.ndarray         # (H, W) int32 visible triangle (index into T), -1 background
    depth: np.ndarray       # (H, W) camera depth, inf background (None: not computed)
    coverage: np.ndarray    # (H, W) number of (front-facing) triangles covering the pixel (None: not computed)


def rasterise(positions, normals, material, source, sx, sy, inv_w, width, height) -> Raster:
    """Walk every triangle into spans and resolve visibility with the z-buffer."""
    sx = np.ascontiguousarray(sx, dtype=np.float64)
    sy = np.ascontiguousarray(sy, dtype=np.float64)
    counts = count_rows(sx, sy, height)
    span_start = np.zeros(len(sx) + 1, dtype=np.int64)
    np.cumsum(counts, out=span_start[1:])
    n_spans = int(span_start[-1])
    span_y = np.empty(n_spans, dtype=np.int64)
    span_x0 = np.empty(n_spans, dtype=np.int64)
    span_x1 = np.empty(n_spans, dtype=np.int64)
    walk_spans(sx, sy, width, height, span_start, span_y, span_x0, span_x1)
    planes = barycentric_planes(sx, sy)
    invw_plane = np.ascontiguousarray(np.einsum("tik,ti->tk", planes, inv_w))
    ids = np.full((height, width), -1, dtype=np.int32)
    inv_depth = np.zeros((height, width))
    coverage = np.zeros((height, width), dtype=np.int32)
    resolve_visibility(span_start, span_y, span_x0, span_x1, invw_plane, ids, inv_depth,
                       coverage)
    with np.errstate(divide="ignore"):
        depth = np.where(ids >= 0, 1.0 / inv_depth, np.inf)
    return Raster(width, height, positions, normals, material, source, sx, sy, inv_w, planes,
                  span_start, span_y, span_x0, span_x1, ids, depth, coverage)
