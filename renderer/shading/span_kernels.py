"""Span kernels with a normal strategy (``V*``, :mod:`renderer.shading.normals`) and a specular
function (``B*``) inlined, and structure-adaptive shading (``SA``); a kernel template that
:mod:`renderer.shading.kernels` instantiates per (normals, specular, dtype).

``sa_kernel``: for every span the perspective-correct unit normals at its two end pixels,
then the strategy's normals along it, the position perspective-correct per pixel, and the
model at each visible pixel, in the mode of its triangle, chosen in set-up (:mod:`renderer.shading.adaptive`):
``MODE_FULL`` = full model per pixel, ``MODE_DIFFUSE`` = diffuse + ambient per pixel,
``MODE_GOURAUD`` (diffuse + ambient at the vertices), ``MODE_FLAT`` (one diffuse + ambient colour).
"""
import math

import numba
import numpy as np

from shadebench.renderer.shading.adaptive import MODE_DIFFUSE, MODE_FLAT, MODE_FULL, MODE_GOURAUD

from shadebench.renderer.shading.normals import v0_init as n_init, v0_step as n_step  # codegen: normals
from shadebench.renderer.shading.classic_kernels import F, CHUNK, ROWS, L0, L1, L2, NX, NY, NZ, interpolate3, interpolate_positions, perspective_weights, plane_at, shade_batch_given_normals, shade_point  # codegen: shading


@numba.njit(cache=True, inline="always", error_model="numpy")
def _normal_at(t, planes, inv_w, nrm, xc, yc, perspective):
    b0, b1, b2 = plane_at(planes, t, xc, yc)
    if perspective:  # the normal is normalised below: the common 1/sum factor can be skipped
        b0, b1, b2 = b0 * inv_w[t, 0], b1 * inv_w[t, 1], b2 * inv_w[t, 2]
    nx, ny, nz = interpolate3(nrm, t, b0, b1, b2)
    q = nx * nx + ny * ny + nz * nz
    inv = F(1.0) / math.sqrt(q if q > F(1e-30) else F(1e-30))
    return (nx * inv, ny * inv, nz * inv)


@numba.njit(cache=True, error_model="numpy")
def pixel_kernel(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0, span_x1,
                 perspective, param, mode, mat_model, mat_ka, mat_kd, mat_ks, mat_coef,
                 light_kind, light_vec, light_rgb, ambient, eye, out):
    """The strategy's normals for the triangles in mode 0 (full model) or 1 (diffuse +
    ambient; others are skipped), shaded in batches as ``phong_kernel`` shades: per span the
    strategy's normals at every pixel in one branch-free loop (its recurrence runs along the
    whole span), then each pixel the triangle owns goes into the batch with its normal and
    screen-linear weights (each mode its own batch, so that SA's alternation of modes from
    triangle to triangle flushes nothing); every ``CHUNK`` pixels, or at a change of
    material, a batch's positions are interpolated and it is shaded stage by stage
    (``shade_batch_given_normals``). The image equals :func:`pixel_kernel_scalar`'s bit for
    bit: the same implementation effort as the ``phong`` baseline."""
    C = CHUNK
    width = ids.shape[1]
    buf = np.zeros((2 * out.shape[1] + 4, 3), dtype=F)
    scs = np.empty((2, ROWS * C), dtype=F)  # classic_kernels' batch layout, one per mode
    pixs = np.empty((2, C), dtype=np.int64)
    counts = np.zeros(2, dtype=np.int64)
    mats = np.full(2, -1, dtype=np.int64)
    nb = np.empty((out.shape[1] + 1, 3), dtype=F)  # one span's normals
    for t in range(planes.shape[0]):
        if mode[t] > MODE_DIFFUSE:
            continue
        spec_on = mode[t] == MODE_FULL
        b = 0 if spec_on else 1  # the mode's own batch: a change of mode flushes nothing
        sc, pix = scs[b], pixs[b]
        m_idx = tri_mat[t]
        count = counts[b]
        if count and m_idx != mats[b]:
            shade_batch_given_normals(sc, pix, np.int64(count), mats[b], mat_model, mat_ka, mat_kd, mat_ks,
                                      mat_coef, light_kind, light_vec, light_rgb, ambient, eye,
                                      out, spec_on)
            count = 0
        mats[b] = m_idx
        a0, a1, a2 = planes[t, 0, 0], planes[t, 1, 0], planes[t, 2, 0]
        if perspective:
            w0, w1, w2 = inv_w[t, 0], inv_w[t, 1], inv_w[t, 2]
        else:
            w0, w1, w2 = F(1.0), F(1.0), F(1.0)
        start = count
        for k in range(span_start[t], span_start[t + 1]):
            y, x0, x1 = span_y[k], span_x0[k], span_x1[k]
            uy = np.uint64(y)
            if x1 < x0:
                continue
            yc = F(y) + F(0.5)
            nl = _normal_at(t, planes, inv_w, nrm, F(x0) + F(0.5), yc, perspective)
            nr = _normal_at(t, planes, inv_w, nrm, F(x1) + F(0.5), yc, perspective)
            state = n_init(nl, nr, x1 - x0, param, buf)
            for i in range(x1 - x0 + 1):  # the strategy along the whole span, no branch
                nx, ny, nz, state = n_step(state, i, buf)
                nb[i, 0], nb[i, 1], nb[i, 2] = nx, ny, nz
            xc = F(x0) + F(0.5)
            l0, l1, l2 = plane_at(planes, t, xc, yc)
            for x in range(x0, x1 + 1):
                ux = np.uint64(x)  # unsigned: no wraparound test per access
                if ids[uy, ux] == t:
                    i = np.uint64(x - x0)
                    uc = np.uint64(count)  # unsigned indices, as in classic_kernels.phong_tris
                    sc[np.uint64(L0 * C) + uc] = l0
                    sc[np.uint64(L1 * C) + uc] = l1
                    sc[np.uint64(L2 * C) + uc] = l2
                    sc[np.uint64(NX * C) + uc] = nb[i, 0]
                    sc[np.uint64(NY * C) + uc] = nb[i, 1]
                    sc[np.uint64(NZ * C) + uc] = nb[i, 2]
                    pix[uc] = y * width + x
                    count += 1
                    if count == C:
                        interpolate_positions(sc, np.int64(start), np.int64(count), t, w0, w1, w2, pos)
                        shade_batch_given_normals(sc, pix, np.int64(count), np.int64(m_idx), mat_model, mat_ka,
                                                  mat_kd, mat_ks, mat_coef, light_kind,
                                                  light_vec, light_rgb, ambient, eye, out,
                                                  spec_on)
                        count = start = 0
                l0 += a0
                l1 += a1
                l2 += a2
        if count > start:
            interpolate_positions(sc, np.int64(start), np.int64(count), t, w0, w1, w2, pos)
        counts[b] = count
    for b in range(2):
        if counts[b]:
            shade_batch_given_normals(scs[b], pixs[b], counts[b], mats[b], mat_model, mat_ka,
                                      mat_kd, mat_ks, mat_coef, light_kind, light_vec,
                                      light_rgb, ambient, eye, out, b == 0)


@numba.njit(cache=True, error_model="numpy")
def pixel_kernel_scalar(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0, span_x1,
                 perspective, param, mode, mat_model, mat_ka, mat_kd, mat_ks, mat_coef,
                 light_kind, light_vec, light_rgb, ambient, eye, out):
    """The pixel-at-a-time form of :func:`pixel_kernel` (same arithmetic, same image): its
    oracle, and the venue of the same-kernel comparison before the batching."""
    buf = np.zeros((2 * out.shape[1] + 4, 3), dtype=F)
    for t in range(planes.shape[0]):
        if mode[t] > MODE_DIFFUSE:
            continue
        spec_on = mode[t] == MODE_FULL
        m_idx = tri_mat[t]
        a0, a1, a2 = planes[t, 0, 0], planes[t, 1, 0], planes[t, 2, 0]
        if perspective:
            w0, w1, w2 = inv_w[t, 0], inv_w[t, 1], inv_w[t, 2]
        else:
            w0, w1, w2 = F(1.0), F(1.0), F(1.0)
        for k in range(span_start[t], span_start[t + 1]):
            y, x0, x1 = span_y[k], span_x0[k], span_x1[k]
            uy = np.uint64(y)
            if x1 < x0:
                continue
            yc = F(y) + F(0.5)
            nl = _normal_at(t, planes, inv_w, nrm, F(x0) + F(0.5), yc, perspective)
            nr = _normal_at(t, planes, inv_w, nrm, F(x1) + F(0.5), yc, perspective)
            state = n_init(nl, nr, x1 - x0, param, buf)
            xc = F(x0) + F(0.5)
            l0, l1, l2 = plane_at(planes, t, xc, yc)
            i = 0
            for x in range(x0, x1 + 1):
                ux = np.uint64(x)  # unsigned: no wraparound test per access
                nx, ny, nz, state = n_step(state, i, buf)
                i += 1
                if ids[uy, ux] == t:
                    b0, b1, b2 = perspective_weights(l0, l1, l2, w0, w1, w2)
                    px, py, pz = interpolate3(pos, t, b0, b1, b2)
                    if spec_on:  # omitting the flag compiles a specialisation without the branch
                        r, g, b = shade_point(px, py, pz, nx, ny, nz, m_idx, mat_model, mat_ka,
                                              mat_kd, mat_ks, mat_coef, light_kind, light_vec,
                                              light_rgb, ambient, eye)
                    else:
                        r, g, b = shade_point(px, py, pz, nx, ny, nz, m_idx, mat_model, mat_ka,
                                              mat_kd, mat_ks, mat_coef, light_kind, light_vec,
                                              light_rgb, ambient, eye, False)
                    out[uy, ux, 0] = r
                    out[uy, ux, 1] = g
                    out[uy, ux, 2] = b
                l0 += a0
                l1 += a1
                l2 += a2


@numba.njit(cache=True, error_model="numpy")
def span_kernel(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0, span_x1,
                perspective, param, mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind,
                light_vec, light_rgb, ambient, eye, out):
    """Full model per pixel on every triangle."""
    pixel_kernel(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0, span_x1,
                 perspective, param, np.zeros(planes.shape[0], dtype=np.int64), mat_model,
                 mat_ka, mat_kd, mat_ks, mat_coef, light_kind, light_vec, light_rgb, ambient,
                 eye, out)


@numba.njit(cache=True, error_model="numpy")
def sa_kernel(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0, span_x1,
              perspective, param, mode, mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind,
              light_vec, light_rgb, ambient, eye, out):
    """SA: triangles in ``MODE_FULL`` and ``MODE_DIFFUSE`` are shaded per pixel with the
    strategy's normals (:func:`pixel_kernel`); ``MODE_GOURAUD`` interpolates the vertices'
    diffuse + ambient colours (perspective-correct or screen-linear), ``MODE_FLAT`` fills the
    mean of the vertices' diffuse + ambient colours."""
    pixel_kernel(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0, span_x1,
                 perspective, param, mode, mat_model, mat_ka, mat_kd, mat_ks, mat_coef,
                 light_kind, light_vec, light_rgb, ambient, eye, out)
    wgt = np.empty((3, 4), dtype=F)
    for t in range(planes.shape[0]):
        m_idx = tri_mat[t]
        md = mode[t]
        if md <= MODE_DIFFUSE:
            continue
        if md >= MODE_GOURAUD:  # Gouraud or flat: diffuse + ambient only
            for i in range(3):
                nx, ny, nz = nrm[t, i, 0], nrm[t, i, 1], nrm[t, i, 2]
                inv = F(1.0) / math.sqrt(nx * nx + ny * ny + nz * nz)
                r, g, b = shade_point(pos[t, i, 0], pos[t, i, 1], pos[t, i, 2], nx * inv,
                                      ny * inv, nz * inv, m_idx, mat_model, mat_ka, mat_kd,
                                      mat_ks, mat_coef, light_kind, light_vec, light_rgb,
                                      ambient, eye, False)
                w = inv_w[t, i] if perspective else F(1.0)
                wgt[i, 0], wgt[i, 1], wgt[i, 2], wgt[i, 3] = w * r, w * g, w * b, w
            if md == MODE_FLAT:
                third = F(1.0) / F(3.0)
                fr = (wgt[0, 0] / wgt[0, 3] + wgt[1, 0] / wgt[1, 3] + wgt[2, 0] / wgt[2, 3]) * third
                fg = (wgt[0, 1] / wgt[0, 3] + wgt[1, 1] / wgt[1, 3] + wgt[2, 1] / wgt[2, 3]) * third
                fb = (wgt[0, 2] / wgt[0, 3] + wgt[1, 2] / wgt[1, 3] + wgt[2, 2] / wgt[2, 3]) * third
        for k in range(span_start[t], span_start[t + 1]):
            y, x0, x1 = span_y[k], span_x0[k], span_x1[k]
            uy = np.uint64(y)
            if x1 < x0:
                continue
            if md <= MODE_DIFFUSE:
                continue  # shaded by pixel_kernel
            elif md == MODE_FLAT:
                for x in range(x0, x1 + 1):
                    ux = np.uint64(x)  # unsigned: no wraparound test per access
                    if ids[uy, ux] == t:
                        out[uy, ux, 0], out[uy, ux, 1], out[uy, ux, 2] = fr, fg, fb
            else:
                yc = F(y) + F(0.5)
                xc = F(x0) + F(0.5)
                cr, cg, cb, cw = F(0.0), F(0.0), F(0.0), F(0.0)
                for i in range(3):
                    lam = planes[t, i, 0] * xc + planes[t, i, 1] * yc + planes[t, i, 2]
                    cr += lam * wgt[i, 0]
                    cg += lam * wgt[i, 1]
                    cb += lam * wgt[i, 2]
                    cw += lam * wgt[i, 3]
                dr_ = planes[t, 0, 0] * wgt[0, 0] + planes[t, 1, 0] * wgt[1, 0] + planes[t, 2, 0] * wgt[2, 0]
                dg_ = planes[t, 0, 0] * wgt[0, 1] + planes[t, 1, 0] * wgt[1, 1] + planes[t, 2, 0] * wgt[2, 1]
                db_ = planes[t, 0, 0] * wgt[0, 2] + planes[t, 1, 0] * wgt[1, 2] + planes[t, 2, 0] * wgt[2, 2]
                dw_ = planes[t, 0, 0] * wgt[0, 3] + planes[t, 1, 0] * wgt[1, 3] + planes[t, 2, 0] * wgt[2, 3]
                for x in range(x0, x1 + 1):
                    ux = np.uint64(x)  # unsigned: no wraparound test per access
                    if ids[uy, ux] == t:
                        sc = F(1.0) / cw
                        out[uy, ux, 0], out[uy, ux, 1], out[uy, ux, 2] = cr * sc, cg * sc, cb * sc
                    cr += dr_
                    cg += dg_
                    cb += db_
                    cw += dw_
