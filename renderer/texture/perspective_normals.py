"""Span kernel for perspective-corrected normals along a span (thesis ``P2``, ``P3``).

Per span, the exact perspective-correct normal, position and inverse depth ``W = 1/z`` at its
first and last pixel centres ``A`` and ``B`` (``mu = z_B / z_A = W_A / W_B``); at pixel ``i``
of ``m`` (``u = i/m``) the position is ``P_A + s(u) (P_B - P_A)`` (exact: only the normal
carries the method's error) and the normal, by ``mode``
(formulas in :mod:`renderer.texture.perspective_math`):

- 0 ``P2`` with the corrected rational factor: ``N_A + s(u) (N_B - N_A)``, normalised
  (identical to per-pixel perspective-correct interpolation along the span);
- 1, 2: the same with the quadratic / cubic approximation of ``s(u)``;
- 3 ``P3``: ``(N_A sigma + N_k) / sqrt(1 + sigma^2)``, the printed ``sigma`` (unit by
  construction, no normalisation);
- 4: the exact perspective-correct slerp (``sigma = ctg(s(u) psi)``).
"""
from __future__ import annotations

import math

import numba
import numpy as np

from shadebench.renderer.texture.perspective_math import p3_normal, s_cubic, s_exact, s_quadratic
from shadebench.renderer.shading.classic_kernels import shade_point


@numba.njit(cache=True, inline="always")
def _at(planes, inv_w, a, t, xc, yc, out):
    """Perspective-correct attribute ``a`` (T, 3, 3) of triangle ``t`` at ``(xc, yc)`` into
    ``out``; returns ``W = 1/z`` there."""
    l0 = planes[t, 0, 0] * xc + planes[t, 0, 1] * yc + planes[t, 0, 2]
    l1 = planes[t, 1, 0] * xc + planes[t, 1, 1] * yc + planes[t, 1, 2]
    l2 = planes[t, 2, 0] * xc + planes[t, 2, 1] * yc + planes[t, 2, 2]
    b0, b1, b2 = l0 * inv_w[t, 0], l1 * inv_w[t, 1], l2 * inv_w[t, 2]
    w = b0 + b1 + b2
    for c in range(3):
        out[c] = (b0 * a[t, 0, c] + b1 * a[t, 1, c] + b2 * a[t, 2, c]) / w
    return w


@numba.njit(cache=True, error_model="numpy")
def corrected_normals_kernel(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y,
                             span_x0, span_x1, mode, mat_model, mat_ka, mat_kd, mat_ks,
                             mat_coef, light_kind, light_vec, light_rgb, ambient, eye, out):
    """P2 / P3 span kernel: per span the perspective-correct position, normal and ``W`` at
    its end pixels, then per visible pixel the exact position and the normal by ``mode`` (0
    P2 with ``s(u)``, 1 quadratic, 2 cubic, 3 P3 with the printed ``sigma``, 4 the exact slerp;
    see the module docstring), shaded by the full model."""
    pa, pb, na, nb = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    for t in range(planes.shape[0]):
        m = tri_mat[t]
        for k in range(span_start[t], span_start[t + 1]):
            y, x0, x1 = span_y[k], span_x0[k], span_x1[k]
            uy = np.uint64(y)
            if x1 < x0:
                continue
            yc = y + 0.5
            wa = _at(planes, inv_w, pos, t, x0 + 0.5, yc, pa)
            _at(planes, inv_w, nrm, t, x0 + 0.5, yc, na)
            wb = _at(planes, inv_w, pos, t, x1 + 0.5, yc, pb)
            _at(planes, inv_w, nrm, t, x1 + 0.5, yc, nb)
            mu = wa / wb
            if mode >= 3:
                for v in (na, nb):
                    inv = 1.0 / math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
                    v[0] *= inv
                    v[1] *= inv
                    v[2] *= inv
            span = max(x1 - x0, 1)
            for x in range(x0, x1 + 1):
                ux = np.uint64(x)  # unsigned: no wraparound test per access
                if ids[uy, ux] != t:
                    continue
                u = (x - x0) / span
                s = s_exact(u, mu)
                px = pa[0] + s * (pb[0] - pa[0])
                py = pa[1] + s * (pb[1] - pa[1])
                pz = pa[2] + s * (pb[2] - pa[2])
                if mode >= 3:
                    nx, ny, nz = p3_normal(na, nb, u, mu, mode == 4)
                else:
                    f = s if mode == 0 else (s_quadratic(u, mu) if mode == 1 else s_cubic(u, mu))
                    nx = na[0] + f * (nb[0] - na[0])
                    ny = na[1] + f * (nb[1] - na[1])
                    nz = na[2] + f * (nb[2] - na[2])
                    inv = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
                    nx, ny, nz = nx * inv, ny * inv, nz * inv
                r, g, b = shade_point(px, py, pz, nx, ny, nz, m, mat_model, mat_ka, mat_kd,
                                      mat_ks, mat_coef, light_kind, light_vec, light_rgb,
                                      ambient, eye)
                out[uy, ux, 0] = r
                out[uy, ux, 1] = g
                out[uy, ux, 2] = b
