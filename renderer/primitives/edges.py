"""Edges of 3-D objects in screen space: L9 (Gouraud intensity and edge antialiasing in one
pass, logical-operation A-buffer) and L10 (pixels missed between adjacent polygons).

L9. Every triangle's pixels get a ``4 x 4`` sub-pixel coverage mask from its three edge
functions (evaluated incrementally, the same increments that interpolate the Gouraud
intensity: one pass computes both). The A-buffer keeps one 16-bit mask per pixel; a
triangle's visible samples are ``mask & ~abuf`` and ``abuf |= mask`` (logical operations
only), and the pixel's intensity accumulates ``I_gouraud * popcount(visible) / 16``.
Triangles are taken in the given order (front faces of a convex object do not overlap; an
occluding order is the caller's). Output: the coverage ``popcount(abuf) / 16`` and the
intensity image.

L10 (my model of the thesis's setting; the abstract gives the conditions, not the
rasteriser). Vertices are rounded to pixel centres; each triangle walks its edges from
vertex to vertex in its own winding order with Bresenham's stepping, so an edge shared by
two triangles is stepped in opposite directions; on each row the triangle fills the span
between the first trajectory points its edges generate on that row. Where a shared edge is
flat, the row's run of trajectory points is entered from opposite ends by the two
triangles: when the two first points are two or more steps apart, the pixels between them
belong to neither triangle (missed pixels, C-L10); ties (slopes like 1/2) make the two walks
differ, so their first points on a row can be two or more steps apart even for runs of two.
``fix=True`` is L10: while walking an edge the triangle also derives the opposite walk (the
neighbour's) from the same increments, checks on each row whether the two first points are
two or more steps apart, and if so the triangle that walks the edge in the canonical
direction fills the pixels between them, so the missed pixels are filled during
rasterisation, each once (a silhouette edge, which has no neighbour, may gain a pixel).
"""
from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def l9_abuffer(tri, inten, W, H, abuf, ibuf):
    """Rasterise all triangles into the 16-bit A-buffer ``abuf`` and intensity ``ibuf``."""
    for t in range(tri.shape[0]):
        x0, y0 = tri[t, 0, 0], tri[t, 0, 1]
        x1, y1 = tri[t, 1, 0], tri[t, 1, 1]
        x2, y2 = tri[t, 2, 0], tri[t, 2, 1]
        area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
        if area == 0.0:
            continue
        s = 1.0 if area > 0 else -1.0
        ia = 1.0 / abs(area)
        # edge functions e_k(x, y) = A_k x + B_k y + C_k, positive inside
        A0, B0 = s * (y1 - y2), s * (x2 - x1)
        A1, B1 = s * (y2 - y0), s * (x0 - x2)
        A2, B2 = s * (y0 - y1), s * (x1 - x0)
        C0 = s * (x1 * y2 - x2 * y1)
        C1 = s * (x2 * y0 - x0 * y2)
        C2 = s * (x0 * y1 - x1 * y0)
        xmin = max(int(math.floor(min(x0, x1, x2) + 0.5)), 0)
        xmax = min(int(math.floor(max(x0, x1, x2) + 0.5)), W - 1)
        ymin = max(int(math.floor(min(y0, y1, y2) + 0.5)), 0)
        ymax = min(int(math.floor(max(y0, y1, y2) + 0.5)), H - 1)
        for py in range(ymin, ymax + 1):
            for px in range(xmin, xmax + 1):
                mask = 0
                bit = 0
                for sy in range(4):
                    yy = py - 0.375 + 0.25 * sy
                    for sx in range(4):
                        xx = px - 0.375 + 0.25 * sx
                        e0 = A0 * xx + B0 * yy + C0
                        e1 = A1 * xx + B1 * yy + C1
                        e2 = A2 * xx + B2 * yy + C2
                        # top-left-like tie rule: a sample on an edge belongs to one side
                        if (e0 > 0 or (e0 == 0 and (A0 > 0 or (A0 == 0 and B0 > 0)))) and \
                           (e1 > 0 or (e1 == 0 and (A1 > 0 or (A1 == 0 and B1 > 0)))) and \
                           (e2 > 0 or (e2 == 0 and (A2 > 0 or (A2 == 0 and B2 > 0)))):
                            mask |= 1 << bit
                        bit += 1
                if mask == 0:
                    continue
                vis = mask & ~abuf[py, px]
                abuf[py, px] |= mask
                cnt = 0
                m = vis
                while m:
                    m &= m - 1
                    cnt += 1
                if cnt:
                    # Gouraud intensity at the pixel centre: barycentric weights
                    l0 = (A0 * px + B0 * py + C0) * ia
                    l1 = (A1 * px + B1 * py + C1) * ia
                    I = l0 * inten[t, 0] + l1 * inten[t, 1] + (1.0 - l0 - l1) * inten[t, 2]
                    ibuf[py, px] += I * cnt / 16.0


@numba.njit(cache=True)
def trace_edge(ax, ay, bx, by, rows_first, rows_min, rows_max, y0):
    """Bresenham from (ax, ay) to (bx, by) in that direction; per row (index y - y0): the
    first point's x, and the run's min and max x."""
    dx = abs(bx - ax)
    dy = -abs(by - ay)
    sx = 1 if ax < bx else -1
    sy = 1 if ay < by else -1
    err = dx + dy
    x, y = ax, ay
    while True:
        r = y - y0
        if rows_first[r] == -(1 << 30):
            rows_first[r] = x
        rows_min[r] = min(rows_min[r], x)
        rows_max[r] = max(rows_max[r], x)
        if x == bx and y == by:
            break
        e2 = 2 * err
        if e2 >= dy:
            err += dy
            x += sx
        if e2 <= dx:
            err += dx
            y += sy


@numba.njit(cache=True)
def l10_trajectory(tri, W, H, fix, P, X, Y, V):
    """Fragments (pid = triangle) of the trajectory rasteriser (see the module docstring)."""
    n = 0
    NONE = -(1 << 30)
    for t in range(tri.shape[0]):
        vx = np.empty(3, np.int64)
        vy = np.empty(3, np.int64)
        for k in range(3):
            vx[k] = int(math.floor(tri[t, k, 0] + 0.5))
            vy[k] = int(math.floor(tri[t, k, 1] + 0.5))
        y0 = min(vy[0], vy[1], vy[2])
        y1 = max(vy[0], vy[1], vy[2])
        rows = y1 - y0 + 1
        lo = np.full(rows, 1 << 30, np.int64)
        hi = np.full(rows, -(1 << 30), np.int64)
        for k in range(3):
            ax, ay = vx[k], vy[k]
            bx, by = vx[(k + 1) % 3], vy[(k + 1) % 3]
            first = np.full(rows, NONE, np.int64)
            rmin = np.full(rows, 1 << 30, np.int64)
            rmax = np.full(rows, -(1 << 30), np.int64)
            trace_edge(ax, ay, bx, by, first, rmin, rmax, y0)
            if fix:
                # L10: the neighbour walks this edge the other way; where the two walks'
                # first points on a row are >= 2 apart, the pixels between belong to neither.
                # The triangle walking the edge in the canonical direction (from the
                # lexicographically smaller vertex) fills them: once, during rasterisation.
                rev = np.full(rows, NONE, np.int64)
                rmin2 = np.full(rows, 1 << 30, np.int64)
                rmax2 = np.full(rows, -(1 << 30), np.int64)
                trace_edge(bx, by, ax, ay, rev, rmin2, rmax2, y0)
                canonical = (ay < by) or (ay == by and ax < bx)
            for r in range(rows):
                if first[r] != NONE:
                    lo[r] = min(lo[r], first[r])
                    hi[r] = max(hi[r], first[r])
                    if fix and canonical and rev[r] != NONE and abs(rev[r] - first[r]) >= 2:
                        g = rev[r] - 1 if rev[r] > first[r] else rev[r] + 1
                        lo[r] = min(lo[r], g)
                        hi[r] = max(hi[r], g)
        for r in range(rows):
            y = y0 + r
            if y < 0 or y >= H or hi[r] < lo[r]:
                continue
            for x in range(max(lo[r], 0), min(hi[r], W - 1) + 1):
                P[n] = t; X[n] = x; Y[n] = y; V[n] = 1.0; n += 1
    return n
