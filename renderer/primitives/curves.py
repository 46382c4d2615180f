"""L8: second-order curves by the signs of the decision function at sub-pixel points.

For a curve ``f(x, y) = a11 x^2 + a22 y^2 + 2 a12 xy + 2 a13 x + 2 a23 y + a33 = 0`` the
decision function is evaluated at the ``k x k`` sub-pixel points of every pixel near the
curve; the count of points on one side gives the fragment areas. The reference primitive is
a band of width ``w`` around the curve, so a sub-pixel point counts as inside when
``f^2 <= (w/2)^2 |grad f|^2`` (``|f| / |grad f|``: the first-order distance; a choice: two
sign tests against the offset curves ``f = +-(w/2)|grad f|``). The points are independent
(the thesis stresses the parallelism). Pixels near the curve come from a coarse walk along
the parametric arc (the set-up); arcs therefore end within about a pixel of their end points
(no exact caps).
"""
from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def l8_subpixel(coeffs, pix_pid, pix_x, pix_y, k, width, P, X, Y, V):
    """L8: per candidate pixel, the count of its ``k x k`` sub-pixel points with
    ``f^2 <= (w/2)^2 |grad f|^2`` for its curve's coefficients; a fragment of value
    ``count / k^2`` where the count is non-zero. Returns the number of fragments written."""
    n = 0
    h2 = (0.5 * width) ** 2
    inv = 1.0 / k
    for j in range(pix_pid.shape[0]):
        c = coeffs[pix_pid[j]]
        a11, a22, a12, a13, a23, a33 = c[0], c[1], c[2], c[3], c[4], c[5]
        cnt = 0
        for sy in range(k):
            y = pix_y[j] - 0.5 + (sy + 0.5) * inv
            for sx in range(k):
                x = pix_x[j] - 0.5 + (sx + 0.5) * inv
                f = a11 * x * x + a22 * y * y + 2 * a12 * x * y + 2 * a13 * x + 2 * a23 * y + a33
                gx = 2 * (a11 * x + a12 * y + a13)
                gy = 2 * (a12 * x + a22 * y + a23)
                if f * f <= h2 * (gx * gx + gy * gy):
                    cnt += 1
        if cnt:
            P[n] = pix_pid[j]; X[n] = pix_x[j]; Y[n] = pix_y[j]; V[n] = cnt / (k * k); n += 1
    return n


def candidate_pixels(polylines, resolution, reach: int = 1):
    """(pid, x, y) of pixels within ``reach`` px (Chebyshev) of each polyline's points."""
    W, H = resolution
    out = []
    off = np.arange(-reach, reach + 1)
    for i, pts in enumerate(polylines):
        c = np.floor(pts + 0.5).astype(np.int64)
        key = np.unique(c[:, 1] * (1 << 20) + c[:, 0] + (1 << 19))
        cy, cx = np.divmod(key, 1 << 20)
        cx = cx - (1 << 19)
        xs = (cx[:, None, None] + off[None, :, None] + 0 * off[None, None, :]).ravel()
        ys = (cy[:, None, None] + 0 * off[None, :, None] + off[None, None, :]).ravel()
        k2 = np.unique(ys * (1 << 20) + xs + (1 << 19))
        yy, xx = np.divmod(k2, 1 << 20)
        xx = xx - (1 << 19)
        ok = (xx >= 0) & (xx < W) & (yy >= 0) & (yy < H)
        out.append(np.stack([np.full(ok.sum(), i), xx[ok], yy[ok]], 1))
    a = np.concatenate(out) if out else np.zeros((0, 3), np.int64)
    return a[:, 0].copy(), a[:, 1].copy(), a[:, 2].copy()
