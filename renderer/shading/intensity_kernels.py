"""Intensity-interpolating shading methods (thesis chapter 3), a kernel template that
:mod:`renderer.shading.kernels` instantiates per (specular, dtype):

- ``S1`` (``s1_kernel``): the model at the span's left, middle and right points, then
  ``I(t) = 2(I_p - 2I_c + I_l) t^2 + (4I_c - I_p - 3I_l) t + I_l`` by forward differences.
- ``S5`` (``s5_kernel``): the model at the borders of segments of ``seg`` pixels (a power of
  two), linear interpolation inside (additions only).
- ``S2`` (``s2_kernel``): a second-order surface ``I = a tau^2 + b eps^2 + c tau eps + d tau +
  e eps + f`` over the triangle's normalised coordinates (``tau``, ``eps``: the screen-space
  barycentrics of vertices 2 and 3), fitted to the model at the vertices and at three edge
  points (``edge_t[t, k]``: midpoints, or the edge maxima of ``SA``), evaluated along spans by
  ``I(x+1) = I(x) + P``, ``P(x+1) = P(x) + 2A``.

Positions and normals at the sample points are perspective-correct; the interpolation
between them is in screen space, as the thesis formulates it. The quadratic methods clamp
their output at 0 (their overshoot between samples would be negative light).
"""
import math

import numba
import numpy as np

from shadebench.renderer.shading.classic_kernels import F, CHUNK, ROWS, L0, L1, L2, interpolate3, interpolate_batch, perspective_weights, plane_at, shade_batch, shade_point  # codegen: shading


@numba.njit(cache=True, inline="always", error_model="numpy")
def _pos(v):
    """Quadratic interpolation can overshoot below zero between samples: no negative light."""
    return v if v > F(0.0) else F(0.0)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _samples(t, y, xs, count, planes, inv_w, pos, nrm, perspective, m_idx, mat_model, mat_ka,
             mat_kd, mat_ks, mat_coef, light_kind, light_vec, light_rgb, ambient, eye, res):
    """The model at pixel centres ``xs[:count]`` of row ``y`` into ``res[:count]`` (one loop,
    one copy of the code: a flat loop compiles much faster than repeated helper calls)."""
    yc = F(y) + F(0.5)
    for j in range(count):
        xc = xs[j]
        l0, l1, l2 = plane_at(planes, t, xc, yc)
        if perspective:
            b0, b1, b2 = perspective_weights(l0, l1, l2, inv_w[t, 0], inv_w[t, 1], inv_w[t, 2])
        else:
            b0, b1, b2 = perspective_weights(l0, l1, l2, F(1.0), F(1.0), F(1.0))
        px, py, pz = interpolate3(pos, t, b0, b1, b2)
        nx, ny, nz = interpolate3(nrm, t, b0, b1, b2)
        inv = F(1.0) / math.sqrt(nx * nx + ny * ny + nz * nz)
        r, g, b = shade_point(px, py, pz, nx * inv, ny * inv, nz * inv, m_idx, mat_model, mat_ka,
                              mat_kd, mat_ks, mat_coef, light_kind, light_vec, light_rgb, ambient,
                              eye)
        res[j, 0], res[j, 1], res[j, 2] = r, g, b


@numba.njit(cache=True, inline="always", error_model="numpy")
def _walk_quadratic(out, ids, t, y, x0, x1, cr, cg, cb, dr, dg, db, er, eg, eb):
    """A quadratic along pixels ``x0 .. x1`` of row ``y`` by forward differences (value
    ``c``, first difference ``d``, constant second difference ``e``), written, clamped at 0,
    where triangle ``t`` is visible: the per-pixel work of S1 and S2 (additions only)."""
    uy = np.uint64(y)  # unsigned: no wraparound test per access
    for x in range(x0, x1 + 1):
        ux = np.uint64(x)  # unsigned: no wraparound test per access
        if ids[uy, ux] == t:
            out[uy, ux, 0], out[uy, ux, 1], out[uy, ux, 2] = _pos(cr), _pos(cg), _pos(cb)
        cr += dr
        cg += dg
        cb += db
        dr += er
        dg += eg
        db += eb


@numba.njit(cache=True, inline="always", error_model="numpy")
def _s1_span(out, ids, t, y, x0, x1, res, j):
    """One span of S1 from its samples ``res[j:j+3]`` (``res[j]`` alone for one pixel)."""
    m = x1 - x0
    if m == 0:
        if ids[y, x0] == t:
            out[y, x0, 0], out[y, x0, 1], out[y, x0, 2] = res[j, 0], res[j, 1], res[j, 2]
        return
    dt = F(1.0) / F(m)
    ar = F(2.0) * (res[j + 2, 0] - F(2.0) * res[j + 1, 0] + res[j, 0])
    ag = F(2.0) * (res[j + 2, 1] - F(2.0) * res[j + 1, 1] + res[j, 1])
    ab = F(2.0) * (res[j + 2, 2] - F(2.0) * res[j + 1, 2] + res[j, 2])
    br = F(4.0) * res[j + 1, 0] - res[j + 2, 0] - F(3.0) * res[j, 0]
    bg = F(4.0) * res[j + 1, 1] - res[j + 2, 1] - F(3.0) * res[j, 1]
    bb = F(4.0) * res[j + 1, 2] - res[j + 2, 2] - F(3.0) * res[j, 2]
    cr, cg, cb = res[j, 0], res[j, 1], res[j, 2]
    dr, dg, db = (ar * dt + br) * dt, (ag * dt + bg) * dt, (ab * dt + bb) * dt  # I(dt) - I(0)
    dt2 = F(2.0) * dt * dt
    er, eg, eb = ar * dt2, ag * dt2, ab * dt2
    _walk_quadratic(out, ids, t, y, x0, x1, cr, cg, cb, dr, dg, db, er, eg, eb)


@numba.njit(cache=True, error_model="numpy")
def s1_kernel(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0, span_x1,
              perspective, mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind, light_vec,
              light_rgb, ambient, eye, out):
    """S1 with its samples shaded in batches, as ``phong_kernel`` shades its pixels: the
    left, middle and right points of a triangle's spans (up to ``CHUNK`` samples) go into
    one batch, which ``shade_batch`` shades stage by stage; then each span's forward
    differences. The image equals :func:`s1_kernel_scalar`'s bit for bit (the same
    implementation effort as the ``phong`` baseline)."""
    C = CHUNK
    sc = np.empty(ROWS * C, dtype=F)
    pix = np.arange(C).astype(np.int64)  # the batch's results go to res[0 .. count - 1]
    res = np.empty((C, 3), dtype=F)
    for t in range(planes.shape[0]):
        m_idx = tri_mat[t]
        if perspective:
            w0, w1, w2 = inv_w[t, 0], inv_w[t, 1], inv_w[t, 2]
        else:
            w0, w1, w2 = F(1.0), F(1.0), F(1.0)
        k, end = span_start[t], span_start[t + 1]
        while k < end:
            count = 0
            kk = k
            while kk < end and count + 3 <= C:  # the samples of spans k .. kk - 1
                y, x0, x1 = span_y[kk], span_x0[kk], span_x1[kk]
                kk += 1
                if x1 < x0:
                    continue
                yc = F(y) + F(0.5)
                xa, xb = F(x0) + F(0.5), F(x1) + F(0.5)
                xm = F(0.5) * F(x0 + x1) + F(0.5)
                l0, l1, l2 = plane_at(planes, t, xa, yc)
                sc[L0 * C + count], sc[L1 * C + count], sc[L2 * C + count] = l0, l1, l2
                count += 1
                if x1 > x0:
                    l0, l1, l2 = plane_at(planes, t, xm, yc)
                    sc[L0 * C + count], sc[L1 * C + count], sc[L2 * C + count] = l0, l1, l2
                    l0, l1, l2 = plane_at(planes, t, xb, yc)
                    sc[L0 * C + count + 1], sc[L1 * C + count + 1], sc[L2 * C + count + 1] = l0, l1, l2
                    count += 2
            if count:
                interpolate_batch(sc, np.int64(0), np.int64(count), t, w0, w1, w2, pos, nrm)
                shade_batch(sc, pix, np.int64(count), np.int64(m_idx), mat_model, mat_ka, mat_kd, mat_ks, mat_coef,
                            light_kind, light_vec, light_rgb, ambient, eye, res)
            j = 0
            for k2 in range(k, kk):
                y, x0, x1 = span_y[k2], span_x0[k2], span_x1[k2]
                if x1 < x0:
                    continue
                _s1_span(out, ids, t, y, x0, x1, res, j)
                j += 1 if x1 == x0 else 3
            k = kk


@numba.njit(cache=True, error_model="numpy")
def s1_kernel_scalar(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0, span_x1,
              perspective, mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind, light_vec,
              light_rgb, ambient, eye, out):
    """The pixel-at-a-time form of :func:`s1_kernel` (its oracle: the same image)."""
    xs = np.empty(3, dtype=F)
    res = np.empty((3, 3), dtype=F)
    for t in range(planes.shape[0]):
        m_idx = tri_mat[t]
        for k in range(span_start[t], span_start[t + 1]):
            y, x0, x1 = span_y[k], span_x0[k], span_x1[k]
            if x1 < x0:
                continue
            m = x1 - x0
            xs[0], xs[1], xs[2] = F(x0) + F(0.5), F(0.5) * F(x0 + x1) + F(0.5), F(x1) + F(0.5)
            _samples(t, y, xs, 1 if m == 0 else 3, planes, inv_w, pos, nrm, perspective, m_idx,
                     mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind, light_vec,
                     light_rgb, ambient, eye, res)
            _s1_span(out, ids, t, y, x0, x1, res, 0)


@numba.njit(cache=True, error_model="numpy")
def s5_kernel(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0, span_x1,
              perspective, seg, mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind,
              light_vec, light_rgb, ambient, eye, out):
    """S5: per span the full model at the borders ``x0, x0 + seg, ..., x1`` of segments of
    ``seg`` pixels (position and normal perspective-correct, or screen-linear without
    ``perspective``), the RGB intensity linearly interpolated between them by additions;
    written where the triangle is visible."""
    width = out.shape[1]
    xs = np.empty(width // seg + 3, dtype=F)
    res = np.empty((width // seg + 3, 3), dtype=F)
    for t in range(planes.shape[0]):
        m_idx = tri_mat[t]
        for k in range(span_start[t], span_start[t + 1]):
            y, x0, x1 = span_y[k], span_x0[k], span_x1[k]
            uy = np.uint64(y)
            if x1 < x0:
                continue
            count = 0
            xb = x0
            while True:  # segment borders x0, x0 + seg, ..., x1
                xs[count] = F(xb) + F(0.5)
                count += 1
                if xb == x1:
                    break
                xb = min(xb + seg, x1)
            _samples(t, y, xs, count, planes, inv_w, pos, nrm, perspective, m_idx, mat_model,
                     mat_ka, mat_kd, mat_ks, mat_coef, light_kind, light_vec, light_rgb, ambient,
                     eye, res)
            if count == 1:
                if ids[y, x0] == t:
                    out[y, x0, 0], out[y, x0, 1], out[y, x0, 2] = res[0, 0], res[0, 1], res[0, 2]
                continue
            for j in range(count - 1):
                xa = x0 + j * seg
                xe = min(xa + seg, x1)
                inv = F(1.0) / F(xe - xa)
                dr = (res[j + 1, 0] - res[j, 0]) * inv
                dg = (res[j + 1, 1] - res[j, 1]) * inv
                db = (res[j + 1, 2] - res[j, 2]) * inv
                cr, cg, cb = res[j, 0], res[j, 1], res[j, 2]
                last = xe if j == count - 2 else xe - 1
                for x in range(xa, last + 1):
                    ux = np.uint64(x)  # unsigned: no wraparound test per access
                    if ids[uy, ux] == t:
                        out[uy, ux, 0], out[uy, ux, 1], out[uy, ux, 2] = cr, cg, cb
                    cr += dr
                    cg += dg
                    cb += db


@numba.njit(cache=True, inline="always", error_model="numpy")
def s2_fit(i1, i2, i3, i12, i13, i23, t1, t2, t3):
    """The surface ``a tau^2 + b eps^2 + c tau eps + d tau + e eps + f`` through the vertex
    values at (0,0), (1,0), (0,1) and the edge values at (t1, 0), (0, t2), (1 - t3, t3),
    solved in closed form (for midpoints, t = 1/2: a = 2(I1 + I2 - 2 I12),
    b = 2(I1 + I3 - 2 I13), c = 4(I1 + I23 - I12 - I13); the abstract prints the first two
    as 2(I1 - I2 - 2 I12), 2(I3 - I1 - 2 I13): sign typos)."""
    f = i1
    a = (i12 - i1 - t1 * (i2 - i1)) / (t1 * (t1 - F(1.0)))
    d = i2 - i1 - a
    b = (i13 - i1 - t2 * (i3 - i1)) / (t2 * (t2 - F(1.0)))
    e = i3 - i1 - b
    u, v = F(1.0) - t3, t3
    c = (i23 - (a * u * u + b * v * v + d * u + e * v + f)) / (u * v)
    return a, b, c, d, e, f


@numba.njit(cache=True, error_model="numpy")
def s2_kernel(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0, span_x1,
              perspective, edge_t, mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind,
              light_vec, light_rgb, ambient, eye, out):
    """S2: per triangle the model at the vertices and at the edge points ``edge_t[t]`` (edges
    12, 13, 23), the surface ``A tau^2 + B eps^2 + C tau eps + D tau + E eps + F`` fitted per
    channel (:func:`s2_fit`), evaluated along each span by forward differences, clamped at 0."""
    vals = np.empty((6, 3), dtype=F)
    coef = np.empty((3, 7), dtype=F)
    for t in range(planes.shape[0]):
        m_idx = tri_mat[t]
        for i in range(3):
            nx, ny, nz = nrm[t, i, 0], nrm[t, i, 1], nrm[t, i, 2]
            inv = F(1.0) / math.sqrt(nx * nx + ny * ny + nz * nz)
            r, g, b = shade_point(pos[t, i, 0], pos[t, i, 1], pos[t, i, 2], nx * inv, ny * inv,
                                  nz * inv, m_idx, mat_model, mat_ka, mat_kd, mat_ks, mat_coef,
                                  light_kind, light_vec, light_rgb, ambient, eye)
            vals[i, 0], vals[i, 1], vals[i, 2] = r, g, b
        for e in range(3):  # edges 12, 13, 23
            ia, ib = (0, 1) if e == 0 else ((0, 2) if e == 1 else (1, 2))
            u = edge_t[t, e]  # screen-space parameter of the sample on the edge
            if perspective:  # the world point that projects there
                u = u * inv_w[t, ib] / ((F(1.0) - u) * inv_w[t, ia] + u * inv_w[t, ib])
            q = (pos[t, ia, 0] + u * (pos[t, ib, 0] - pos[t, ia, 0]),
                 pos[t, ia, 1] + u * (pos[t, ib, 1] - pos[t, ia, 1]),
                 pos[t, ia, 2] + u * (pos[t, ib, 2] - pos[t, ia, 2]))
            nx = nrm[t, ia, 0] + u * (nrm[t, ib, 0] - nrm[t, ia, 0])
            ny = nrm[t, ia, 1] + u * (nrm[t, ib, 1] - nrm[t, ia, 1])
            nz = nrm[t, ia, 2] + u * (nrm[t, ib, 2] - nrm[t, ia, 2])
            inv = F(1.0) / math.sqrt(nx * nx + ny * ny + nz * nz)
            r, g, b = shade_point(q[0], q[1], q[2], nx * inv, ny * inv, nz * inv, m_idx,
                                  mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind,
                                  light_vec, light_rgb, ambient, eye)
            vals[3 + e, 0], vals[3 + e, 1], vals[3 + e, 2] = r, g, b
        # tau = lambda_2 = ax x + ay y + a0, eps = lambda_3 = bx x + by y + b0
        ax, ay, a0 = planes[t, 1, 0], planes[t, 1, 1], planes[t, 1, 2]
        bx, by, b0 = planes[t, 2, 0], planes[t, 2, 1], planes[t, 2, 2]
        for c in range(3):
            A, B, C, D, E, Fc = s2_fit(vals[0, c], vals[1, c], vals[2, c], vals[3, c],
                                       vals[4, c], vals[5, c], edge_t[t, 0], edge_t[t, 1],
                                       edge_t[t, 2])
            coef[c, 0], coef[c, 1], coef[c, 2] = A, B, C
            coef[c, 3], coef[c, 4], coef[c, 5] = D, E, Fc
            coef[c, 6] = F(2.0) * (A * ax * ax + B * bx * bx + C * ax * bx)  # second difference
        for k in range(span_start[t], span_start[t + 1]):
            y, x0, x1 = span_y[k], span_x0[k], span_x1[k]
            if x1 < x0:
                continue
            yc = F(y) + F(0.5)
            xc = F(x0) + F(0.5)
            tu0, ep0 = ax * xc + ay * yc + a0, bx * xc + by * yc + b0
            tu1, ep1 = tu0 + ax, ep0 + bx
            i0r, d1r = _surface_start(coef, 0, tu0, ep0, tu1, ep1)
            i0g, d1g = _surface_start(coef, 1, tu0, ep0, tu1, ep1)
            i0b, d1b = _surface_start(coef, 2, tu0, ep0, tu1, ep1)
            d2r, d2g, d2b = coef[0, 6], coef[1, 6], coef[2, 6]
            _walk_quadratic(out, ids, t, y, x0, x1, i0r, i0g, i0b, d1r, d1g, d1b, d2r, d2g, d2b)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _surface_start(coef, c, tu0, ep0, tu1, ep1):
    A, B, C, D, E, Fc = coef[c, 0], coef[c, 1], coef[c, 2], coef[c, 3], coef[c, 4], coef[c, 5]
    i0 = A * tu0 * tu0 + B * ep0 * ep0 + C * tu0 * ep0 + D * tu0 + E * ep0 + Fc
    i1 = A * tu1 * tu1 + B * ep1 * ep1 + C * tu1 * ep1 + D * tu1 + E * ep1 + Fc
    return i0, i1 - i0
