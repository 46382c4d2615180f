"""The classic shading methods the thesis compares against.

- ``flat``: one colour per triangle, the model evaluated at the centroid with the face
  normal.
- ``gouraud``: the model at the vertices, intensities interpolated. Along a span the
  increment is the per-triangle constant ``dI/dx = sum_i A_i I_i`` (screen-linear) or, for
  perspective-correct interpolation, the constant increments of ``I/w`` and ``1/w``
  (thesis ``C-G1``: computed once per triangle in set-up, not per span).
- ``phong``: per pixel, the linearly interpolated normal normalised (square root and
  division) and the model with exact ``pow`` (thesis "classic" / ``V0`` + ``B0``).

Each takes ``perspective`` (default True): perspective-correct or screen-linear attributes.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from evaluation.registry import register_method
from renderer.lighting import shade_point


@numba.njit(cache=True)
def phong_kernel(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0, span_x1,
                 perspective, mat_model, mat_ka, mat_kd, mat_ks, mat_n, light_kind, light_vec,
                 light_rgb, ambient, eye, out):
    for t in range(planes.shape[0]):
        m = tri_mat[t]
        a0, a1, a2 = planes[t, 0, 0], planes[t, 1, 0], planes[t, 2, 0]
        w0, w1, w2 = (inv_w[t, 0], inv_w[t, 1], inv_w[t, 2]) if perspective else (1.0, 1.0, 1.0)
        for k in range(span_start[t], span_start[t + 1]):
            y = span_y[k]
            yc = y + 0.5
            xc = span_x0[k] + 0.5
            l0 = a0 * xc + planes[t, 0, 1] * yc + planes[t, 0, 2]
            l1 = a1 * xc + planes[t, 1, 1] * yc + planes[t, 1, 2]
            l2 = a2 * xc + planes[t, 2, 1] * yc + planes[t, 2, 2]
            for x in range(span_x0[k], span_x1[k] + 1):
                if ids[y, x] == t:
                    b0, b1, b2 = l0 * w0, l1 * w1, l2 * w2
                    s = 1.0 / (b0 + b1 + b2)
                    b0, b1, b2 = b0 * s, b1 * s, b2 * s
                    px = b0 * pos[t, 0, 0] + b1 * pos[t, 1, 0] + b2 * pos[t, 2, 0]
                    py = b0 * pos[t, 0, 1] + b1 * pos[t, 1, 1] + b2 * pos[t, 2, 1]
                    pz = b0 * pos[t, 0, 2] + b1 * pos[t, 1, 2] + b2 * pos[t, 2, 2]
                    nx = b0 * nrm[t, 0, 0] + b1 * nrm[t, 1, 0] + b2 * nrm[t, 2, 0]
                    ny = b0 * nrm[t, 0, 1] + b1 * nrm[t, 1, 1] + b2 * nrm[t, 2, 1]
                    nz = b0 * nrm[t, 0, 2] + b1 * nrm[t, 1, 2] + b2 * nrm[t, 2, 2]
                    inv = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
                    r, g, b = shade_point(px, py, pz, nx * inv, ny * inv, nz * inv, m, mat_model,
                                          mat_ka, mat_kd, mat_ks, mat_n, light_kind, light_vec,
                                          light_rgb, ambient, eye)
                    out[y, x, 0] = r
                    out[y, x, 1] = g
                    out[y, x, 2] = b
                l0 += a0
                l1 += a1
                l2 += a2


@numba.njit(cache=True)
def gouraud_kernel(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0, span_x1,
                   perspective, mat_model, mat_ka, mat_kd, mat_ks, mat_n, light_kind, light_vec,
                   light_rgb, ambient, eye, out):
    vert = np.empty((3, 3))   # vertex colours
    weighted = np.empty((3, 4))  # per vertex: w_i * (I_r, I_g, I_b, 1)
    for t in range(planes.shape[0]):
        m = tri_mat[t]
        for i in range(3):
            nx, ny, nz = nrm[t, i, 0], nrm[t, i, 1], nrm[t, i, 2]
            inv = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
            r, g, b = shade_point(pos[t, i, 0], pos[t, i, 1], pos[t, i, 2], nx * inv, ny * inv,
                                  nz * inv, m, mat_model, mat_ka, mat_kd, mat_ks, mat_n,
                                  light_kind, light_vec, light_rgb, ambient, eye)
            w = inv_w[t, i] if perspective else 1.0
            vert[i, 0], vert[i, 1], vert[i, 2] = r, g, b
            weighted[i, 0], weighted[i, 1], weighted[i, 2], weighted[i, 3] = w * r, w * g, w * b, w
        # C-G1: the increments along x are per-triangle constants
        dr = planes[t, 0, 0] * weighted[0, 0] + planes[t, 1, 0] * weighted[1, 0] + planes[t, 2, 0] * weighted[2, 0]
        dg = planes[t, 0, 0] * weighted[0, 1] + planes[t, 1, 0] * weighted[1, 1] + planes[t, 2, 0] * weighted[2, 1]
        db = planes[t, 0, 0] * weighted[0, 2] + planes[t, 1, 0] * weighted[1, 2] + planes[t, 2, 0] * weighted[2, 2]
        dw = planes[t, 0, 0] * weighted[0, 3] + planes[t, 1, 0] * weighted[1, 3] + planes[t, 2, 0] * weighted[2, 3]
        for k in range(span_start[t], span_start[t + 1]):
            y = span_y[k]
            yc = y + 0.5
            xc = span_x0[k] + 0.5
            cr = cg = cb = cw = 0.0
            for i in range(3):
                lam = planes[t, i, 0] * xc + planes[t, i, 1] * yc + planes[t, i, 2]
                cr += lam * weighted[i, 0]
                cg += lam * weighted[i, 1]
                cb += lam * weighted[i, 2]
                cw += lam * weighted[i, 3]
            for x in range(span_x0[k], span_x1[k] + 1):
                if ids[y, x] == t:
                    s = 1.0 / cw
                    out[y, x, 0] = cr * s
                    out[y, x, 1] = cg * s
                    out[y, x, 2] = cb * s
                cr += dr
                cg += dg
                cb += db
                cw += dw


@numba.njit(cache=True)
def flat_kernel(ids, pos, tri_mat, span_start, span_y, span_x0, span_x1, mat_model, mat_ka,
                mat_kd, mat_ks, mat_n, light_kind, light_vec, light_rgb, ambient, eye, out):
    for t in range(pos.shape[0]):
        ux, uy, uz = pos[t, 1, 0] - pos[t, 0, 0], pos[t, 1, 1] - pos[t, 0, 1], pos[t, 1, 2] - pos[t, 0, 2]
        vx, vy, vz = pos[t, 2, 0] - pos[t, 0, 0], pos[t, 2, 1] - pos[t, 0, 1], pos[t, 2, 2] - pos[t, 0, 2]
        nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
        inv = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
        cx = (pos[t, 0, 0] + pos[t, 1, 0] + pos[t, 2, 0]) / 3.0
        cy = (pos[t, 0, 1] + pos[t, 1, 1] + pos[t, 2, 1]) / 3.0
        cz = (pos[t, 0, 2] + pos[t, 1, 2] + pos[t, 2, 2]) / 3.0
        r, g, b = shade_point(cx, cy, cz, nx * inv, ny * inv, nz * inv, tri_mat[t], mat_model,
                              mat_ka, mat_kd, mat_ks, mat_n, light_kind, light_vec, light_rgb,
                              ambient, eye)
        for k in range(span_start[t], span_start[t + 1]):
            y = span_y[k]
            for x in range(span_x0[k], span_x1[k] + 1):
                if ids[y, x] == t:
                    out[y, x, 0] = r
                    out[y, x, 1] = g
                    out[y, x, 2] = b


def _raster_args(raster):
    return (raster.ids, raster.planes, raster.inv_w, raster.positions, raster.normals,
            raster.material, raster.span_start, raster.span_y, raster.span_x0, raster.span_x1)


@register_method("phong", thesis_ids=("V0", "B0"), family="classic", nmse_bound=1e-6,
                 description="Phong shading: per-pixel normalised interpolated normal, exact pow")
def phong(scene, raster, out, perspective: bool = True):
    phong_kernel(*_raster_args(raster), bool(perspective), *scene.shading_args(), out)


@register_method("gouraud", thesis_ids=("C-G1",), family="classic", nmse_bound=None,
                 description="Gouraud shading: model at vertices, constant per-triangle increments")
def gouraud(scene, raster, out, perspective: bool = True):
    gouraud_kernel(*_raster_args(raster), bool(perspective), *scene.shading_args(), out)


@register_method("flat", thesis_ids=(), family="classic", nmse_bound=None,
                 description="flat shading: one colour per triangle (face normal at the centroid)")
def flat(scene, raster, out):
    flat_kernel(raster.ids, raster.positions, raster.material, raster.span_start, raster.span_y,
                raster.span_x0, raster.span_x1, *scene.shading_args(), out)
