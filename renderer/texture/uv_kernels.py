"""Texture-mapping span kernels (thesis chapter 4, ``P4``, ``P5`` and their baselines).

A texture method is two passes: its own kernel finds the texture coordinates of every
visible pixel of each triangle (into ``uvbuf``, ``(H, W, 2)``), and the shared
``shade_uv_kernel`` shades them: per-pixel Phong/Blinn lighting (the exact perspective-
correct normal and position, as ``renderer.shading.classic_kernels``'s ``phong_kernel``) with the diffuse
reflectance ``kd * T(u, v)`` (``lit = False``: ``kd T`` alone, the texturing venue). (Not
one fused kernel with a per-pixel shading helper of ~25 array arguments: Numba reference-counts
the arrays at every inlined call, which made it several times slower; docs/measurements.md.)
The kernels differ only in how
``(u, v)`` is found along a span. With the screen-linear planes of ``W = 1/w`` (``w``:
camera depth), ``U = u/w`` and ``V = v/w`` (per triangle: ``dW, dU, dV`` per pixel step):

- ``perspective_kernel`` (exact): ``q = 1/W``, ``u = U q``, ``v = V q`` (1 division);
- ``heckbert_kernel``: Heckbert's incremental rational form ``u = U/W``, ``v = V/W`` with
  ``U, V, W`` stepped by additions (2 divisions per pixel: the thesis's baseline);
- ``affine_kernel``: screen-linear ``u, v`` (no division: swims under perspective);
- ``subdivide_kernel``: exact every ``k`` pixels, linear between (one division per ``k``
  pixels, seams where the linear pieces meet);
- ``cross_ratio_kernel`` (``P4``): the cross-ratio of the four collinear points ``A, X, B``
  and the vanishing point of the span is invariant under the projection, so the object-space
  parameter of the screen point ``t = i/m`` is ``s = t W_B / ((1 - t) W_A + t W_B)``
  (= ``t z_A / (z_B - t (z_B - z_A))``, ``P1``), with the recurrences ``n_{i+1} = n_i + W_B``,
  ``d_{i+1} = d_i + (W_B - W_A)`` (``n_0 = 0``, ``d_0 = m W_A``), ``s_i = n_i / d_i`` and
  ``u_i = u_A + s_i (u_B - u_A)``, ``v_i = v_A + s_i (v_B - v_A)``: one division per pixel;
- ``constant_z_kernel`` (``P5``): rasterisation along lines of constant depth. ``W = A x + B y
  + C`` is constant along the direction of slope ``k = -A/B`` (``|k| <= 1``; otherwise the
  roles of ``x`` and ``y`` swap). On such a line ``R = 1/W`` is computed once, and
  ``u_{x+1} = u_x + R (A_U + B_U k)`` (the thesis's ``X_{T,v+1} = X_{T,v} + R (a_v + b_v k)``).
  The line through ``y = eta + k x`` visits pixel row ``floor(eta + k x_c)`` of column
  ``x``; ``fixed = True`` phases all lines alike (``eta = j + 1/2``, integer ``j``) and walks the
  triangle's bounding rectangle, so every pixel is visited exactly once; ``fixed = False``
  starts one line at the first pixel of every span (each with its own phase), which leaves
  holes and visits some pixels twice. The texture is sampled on the line, up to half a
  pixel from the pixel centre (the method's own error).

Operation counts: every arithmetic operation on texture coordinates goes through ``_div``,
``_mul``, ``_add``, which add to ``ops`` when the module's ``COUNT`` is true (a counting
instantiation, :func:`counting_module`); the timed build has ``COUNT = False`` and the
counters compile away. ``ops[3 * phase + kind]``: phase 0 per pixel, 1 per span (or line),
2 per triangle; kind 0 divisions, 1 multiplications, 2 additions/subtractions.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from shadebench.renderer.texture.sampling import sample_texture

COUNT = False  # codegen: count


@numba.njit(cache=True, inline="always")
def _div(ops, phase, a, b):
    if COUNT:
        ops[3 * phase] += 1
    return a / b


@numba.njit(cache=True, inline="always")
def _mul(ops, phase, a, b):
    if COUNT:
        ops[3 * phase + 1] += 1
    return a * b


@numba.njit(cache=True, inline="always")
def _add(ops, phase, a, b):
    if COUNT:
        ops[3 * phase + 2] += 1
    return a + b


@numba.njit(cache=True, inline="always")
def _sub(ops, phase, a, b):
    if COUNT:
        ops[3 * phase + 2] += 1
    return a - b


@numba.njit(cache=True, error_model="numpy")
def shade_uv_kernel(out, uvbuf, lit, ids, planes, inv_w, positions, normals, material,
                    mat_model, mat_ka, mat_kd, mat_ks, mat_n, light_kind, light_vec, light_rgb,
                    ambient, eye, texels, mat_tex, tex_h, tex_w, tex_filt, tex_wrap):
    """The pass every texture method shares: for every visible pixel whose ``uvbuf`` a
    method wrote (not NaN), ``out[y, x] = kd T(u, v)`` (``lit`` False) or the lit model with
    reflectance ``kd T(u, v)`` and the exact perspective-correct normal and position."""
    height, width = ids.shape
    for y in range(height):
        uy = np.uint64(y)
        for x in range(width):
            ux = np.uint64(x)  # unsigned: no wraparound test per access
            t = ids[uy, ux]
            if t < 0:
                continue
            u, v = uvbuf[uy, ux, 0], uvbuf[uy, ux, 1]
            if u != u or v != v:  # no line reached the pixel (tex-constant-z without the fix)
                continue
            m = material[t]
            k = mat_tex[m]
            if k >= 0:
                tr, tg, tb = sample_texture(texels, k, tex_h[k], tex_w[k], tex_filt[k],
                                            tex_wrap[k], u, v)
            else:
                tr, tg, tb = 1.0, 1.0, 1.0
            kr, kg, kb = mat_kd[m, 0] * tr, mat_kd[m, 1] * tg, mat_kd[m, 2] * tb
            if not lit:
                out[uy, ux, 0] = kr
                out[uy, ux, 1] = kg
                out[uy, ux, 2] = kb
                continue
            xc, yc = x + 0.5, y + 0.5
            l0 = planes[t, 0, 0] * xc + planes[t, 0, 1] * yc + planes[t, 0, 2]
            l1 = planes[t, 1, 0] * xc + planes[t, 1, 1] * yc + planes[t, 1, 2]
            l2 = planes[t, 2, 0] * xc + planes[t, 2, 1] * yc + planes[t, 2, 2]
            b0, b1, b2 = l0 * inv_w[t, 0], l1 * inv_w[t, 1], l2 * inv_w[t, 2]
            s = 1.0 / (b0 + b1 + b2)
            b0, b1, b2 = b0 * s, b1 * s, b2 * s
            px = b0 * positions[t, 0, 0] + b1 * positions[t, 1, 0] + b2 * positions[t, 2, 0]
            py = b0 * positions[t, 0, 1] + b1 * positions[t, 1, 1] + b2 * positions[t, 2, 1]
            pz = b0 * positions[t, 0, 2] + b1 * positions[t, 1, 2] + b2 * positions[t, 2, 2]
            nx = b0 * normals[t, 0, 0] + b1 * normals[t, 1, 0] + b2 * normals[t, 2, 0]
            ny = b0 * normals[t, 0, 1] + b1 * normals[t, 1, 1] + b2 * normals[t, 2, 1]
            nz = b0 * normals[t, 0, 2] + b1 * normals[t, 1, 2] + b2 * normals[t, 2, 2]
            inv = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
            nx, ny, nz = nx * inv, ny * inv, nz * inv
            vx, vy, vz = eye[0] - px, eye[1] - py, eye[2] - pz
            inv = 1.0 / math.sqrt(vx * vx + vy * vy + vz * vz)
            vx, vy, vz = vx * inv, vy * inv, vz * inv
            ka, ks, blinn, n = mat_ka[m], mat_ks[m], mat_model[m] == 1, mat_n[m]
            r, g, b = ka * kr * ambient[0], ka * kg * ambient[1], ka * kb * ambient[2]
            for li in range(light_kind.shape[0]):
                if light_kind[li] == 0:
                    lx = light_vec[li, 0] - px
                    ly = light_vec[li, 1] - py
                    lz = light_vec[li, 2] - pz
                    d2 = lx * lx + ly * ly + lz * lz
                    inv = 1.0 / math.sqrt(d2)
                    lx, ly, lz = lx * inv, ly * inv, lz * inv
                    att = 1.0 / d2
                else:
                    lx, ly, lz = light_vec[li, 0], light_vec[li, 1], light_vec[li, 2]
                    att = 1.0
                ndl = nx * lx + ny * ly + nz * lz
                if ndl <= 0.0:
                    continue
                if blinn:
                    hx, hy, hz = lx + vx, ly + vy, lz + vz
                    hn = math.sqrt(hx * hx + hy * hy + hz * hz)
                    sc = (nx * hx + ny * hy + nz * hz) / hn if hn > 0.0 else 0.0
                else:
                    sc = 2.0 * ndl * (nx * vx + ny * vy + nz * vz) - (lx * vx + ly * vy + lz * vz)
                spec = ks * sc ** n if sc > 0.0 else 0.0
                r += att * light_rgb[li, 0] * (kr * ndl + spec)
                g += att * light_rgb[li, 1] * (kg * ndl + spec)
                b += att * light_rgb[li, 2] * (kb * ndl + spec)
            out[uy, ux, 0] = r
            out[uy, ux, 1] = g
            out[uy, ux, 2] = b


@numba.njit(cache=True, inline="always")
def _triangle_planes(ops, planes, inv_w, uvs, t):
    """Screen-linear planes ``(A, B, C)`` of ``W = 1/w``, ``U = u W``, ``V = v W``."""
    aw = bw = cw = au = bu = cu = av = bv = cv = 0.0
    for i in range(3):
        wi = inv_w[t, i]
        ui = _mul(ops, 2, uvs[t, i, 0], wi)
        vi = _mul(ops, 2, uvs[t, i, 1], wi)
        aw = _add(ops, 2, aw, _mul(ops, 2, planes[t, i, 0], wi))
        bw = _add(ops, 2, bw, _mul(ops, 2, planes[t, i, 1], wi))
        cw = _add(ops, 2, cw, _mul(ops, 2, planes[t, i, 2], wi))
        au = _add(ops, 2, au, _mul(ops, 2, planes[t, i, 0], ui))
        bu = _add(ops, 2, bu, _mul(ops, 2, planes[t, i, 1], ui))
        cu = _add(ops, 2, cu, _mul(ops, 2, planes[t, i, 2], ui))
        av = _add(ops, 2, av, _mul(ops, 2, planes[t, i, 0], vi))
        bv = _add(ops, 2, bv, _mul(ops, 2, planes[t, i, 1], vi))
        cv = _add(ops, 2, cv, _mul(ops, 2, planes[t, i, 2], vi))
    return aw, bw, cw, au, bu, cu, av, bv, cv


@numba.njit(cache=True, inline="always")
def _plane(ops, phase, a, b, c, xc, yc):
    return _add(ops, phase, _add(ops, phase, _mul(ops, phase, a, xc), _mul(ops, phase, b, yc)), c)


@numba.njit(cache=True, error_model="numpy")
def perspective_kernel(uvbuf, ops, uvs, planes, inv_w, span_start, span_y, span_x0, span_x1,
                       ids):
    """Exact texture coordinates: along each span ``W``, ``U``, ``V`` stepped by additions,
    ``q = 1/W``, ``u = U q``, ``v = V q`` (one division per pixel), written to ``uvbuf`` where
    the triangle is visible; operations counted in ``ops`` when ``COUNT``."""
    for t in range(span_start.shape[0] - 1):
        aw, bw, cw, au, bu, cu, av, bv, cv = _triangle_planes(ops, planes, inv_w, uvs, t)
        for k in range(span_start[t], span_start[t + 1]):
            y, x0, x1 = span_y[k], span_x0[k], span_x1[k]
            uy = np.uint64(y)
            if x1 < x0:
                continue
            yc, xc = y + 0.5, x0 + 0.5
            W = _plane(ops, 1, aw, bw, cw, xc, yc)
            U = _plane(ops, 1, au, bu, cu, xc, yc)
            V = _plane(ops, 1, av, bv, cv, xc, yc)
            for x in range(x0, x1 + 1):
                ux = np.uint64(x)  # unsigned: no wraparound test per access
                q = _div(ops, 0, 1.0, W)
                u = _mul(ops, 0, U, q)
                v = _mul(ops, 0, V, q)
                if ids[uy, ux] == t:
                    uvbuf[uy, ux, 0] = u
                    uvbuf[uy, ux, 1] = v
                W = _add(ops, 0, W, aw)
                U = _add(ops, 0, U, au)
                V = _add(ops, 0, V, av)


@numba.njit(cache=True, error_model="numpy")
def heckbert_kernel(uvbuf, ops, uvs, planes, inv_w, span_start, span_y, span_x0, span_x1, ids):
    """Heckbert's incremental rational form: ``U``, ``V``, ``W`` stepped by additions,
    ``u = U/W``, ``v = V/W`` (two divisions per pixel), into ``uvbuf``; operations counted in
    ``ops`` when ``COUNT``."""
    for t in range(span_start.shape[0] - 1):
        aw, bw, cw, au, bu, cu, av, bv, cv = _triangle_planes(ops, planes, inv_w, uvs, t)
        for k in range(span_start[t], span_start[t + 1]):
            y, x0, x1 = span_y[k], span_x0[k], span_x1[k]
            uy = np.uint64(y)
            if x1 < x0:
                continue
            yc, xc = y + 0.5, x0 + 0.5
            W = _plane(ops, 1, aw, bw, cw, xc, yc)
            U = _plane(ops, 1, au, bu, cu, xc, yc)
            V = _plane(ops, 1, av, bv, cv, xc, yc)
            for x in range(x0, x1 + 1):
                ux = np.uint64(x)  # unsigned: no wraparound test per access
                u = _div(ops, 0, U, W)
                v = _div(ops, 0, V, W)
                if ids[uy, ux] == t:
                    uvbuf[uy, ux, 0] = u
                    uvbuf[uy, ux, 1] = v
                W = _add(ops, 0, W, aw)
                U = _add(ops, 0, U, au)
                V = _add(ops, 0, V, av)


@numba.njit(cache=True, error_model="numpy")
def affine_kernel(uvbuf, ops, uvs, planes, inv_w, span_start, span_y, span_x0, span_x1, ids):
    """Affine texture coordinates: ``u``, ``v`` interpolated screen-linearly from the vertex
    uvs, stepped by additions (no division), into ``uvbuf``; operations counted in ``ops`` when
    ``COUNT``."""
    for t in range(span_start.shape[0] - 1):
        # screen-linear u = sum_i lambda_i u_i: planes of u and v
        au = bu = cu = av = bv = cv = 0.0
        for i in range(3):
            au = _add(ops, 2, au, _mul(ops, 2, planes[t, i, 0], uvs[t, i, 0]))
            bu = _add(ops, 2, bu, _mul(ops, 2, planes[t, i, 1], uvs[t, i, 0]))
            cu = _add(ops, 2, cu, _mul(ops, 2, planes[t, i, 2], uvs[t, i, 0]))
            av = _add(ops, 2, av, _mul(ops, 2, planes[t, i, 0], uvs[t, i, 1]))
            bv = _add(ops, 2, bv, _mul(ops, 2, planes[t, i, 1], uvs[t, i, 1]))
            cv = _add(ops, 2, cv, _mul(ops, 2, planes[t, i, 2], uvs[t, i, 1]))
        for k in range(span_start[t], span_start[t + 1]):
            y, x0, x1 = span_y[k], span_x0[k], span_x1[k]
            uy = np.uint64(y)
            if x1 < x0:
                continue
            yc, xc = y + 0.5, x0 + 0.5
            u = _plane(ops, 1, au, bu, cu, xc, yc)
            v = _plane(ops, 1, av, bv, cv, xc, yc)
            for x in range(x0, x1 + 1):
                ux = np.uint64(x)  # unsigned: no wraparound test per access
                if ids[uy, ux] == t:
                    uvbuf[uy, ux, 0] = u
                    uvbuf[uy, ux, 1] = v
                u = _add(ops, 0, u, au)
                v = _add(ops, 0, v, av)


@numba.njit(cache=True, error_model="numpy")
def subdivide_kernel(uvbuf, ops, uvs, planes, inv_w, span_start, span_y, span_x0, span_x1, ids,
                     step):
    """Texture coordinates exact (one division) every ``step`` pixels and at the span's end,
    linear between, into ``uvbuf``; operations counted in ``ops`` when ``COUNT``."""
    inv_step = 1.0 / step
    for t in range(span_start.shape[0] - 1):
        aw, bw, cw, au, bu, cu, av, bv, cv = _triangle_planes(ops, planes, inv_w, uvs, t)
        saw = _mul(ops, 2, aw, float(step))
        sau = _mul(ops, 2, au, float(step))
        sav = _mul(ops, 2, av, float(step))
        for k in range(span_start[t], span_start[t + 1]):
            y, x0, x1 = span_y[k], span_x0[k], span_x1[k]
            uy = np.uint64(y)
            if x1 < x0:
                continue
            yc, xc = y + 0.5, x0 + 0.5
            W = _plane(ops, 1, aw, bw, cw, xc, yc)
            U = _plane(ops, 1, au, bu, cu, xc, yc)
            V = _plane(ops, 1, av, bv, cv, xc, yc)
            q = _div(ops, 1, 1.0, W)
            u = _mul(ops, 1, U, q)
            v = _mul(ops, 1, V, q)
            xs = x0
            while xs <= x1:
                n = min(step, x1 - xs + 1)  # pixels in this piece; its end x_s + n is exact
                if n == step:
                    W = _add(ops, 0, W, saw)
                    U = _add(ops, 0, U, sau)
                    V = _add(ops, 0, V, sav)
                    inv_n = inv_step
                else:
                    W = _add(ops, 0, W, _mul(ops, 0, aw, float(n)))
                    U = _add(ops, 0, U, _mul(ops, 0, au, float(n)))
                    V = _add(ops, 0, V, _mul(ops, 0, av, float(n)))
                    inv_n = _div(ops, 0, 1.0, float(n))
                q = _div(ops, 0, 1.0, W)
                ue = _mul(ops, 0, U, q)
                ve = _mul(ops, 0, V, q)
                du = _mul(ops, 0, _sub(ops, 0, ue, u), inv_n)
                dv = _mul(ops, 0, _sub(ops, 0, ve, v), inv_n)
                for x in range(xs, xs + n):
                    ux = np.uint64(x)  # unsigned: no wraparound test per access
                    if ids[uy, ux] == t:
                        uvbuf[uy, ux, 0] = u
                        uvbuf[uy, ux, 1] = v
                    u = _add(ops, 0, u, du)
                    v = _add(ops, 0, v, dv)
                u, v = ue, ve  # the next piece starts exact
                xs += n


@numba.njit(cache=True, error_model="numpy")
def cross_ratio_kernel(uvbuf, ops, uvs, planes, inv_w, span_start, span_y, span_x0, span_x1,
                       ids):
    """P4: exact uvs at the span's end points ``A``, ``B``, then per pixel
    ``s_i = n_i / d_i`` with ``n_{i+1} = n_i + W_B``, ``d_{i+1} = d_i + (W_B - W_A)``
    (``n_0 = 0``, ``d_0 = m W_A``), ``u = u_A + s (u_B - u_A)``, ``v`` alike (one division per
    pixel), into ``uvbuf``; operations counted in ``ops`` when ``COUNT``."""
    for t in range(span_start.shape[0] - 1):
        aw, bw, cw, au, bu, cu, av, bv, cv = _triangle_planes(ops, planes, inv_w, uvs, t)
        for k in range(span_start[t], span_start[t + 1]):
            y, x0, x1 = span_y[k], span_x0[k], span_x1[k]
            uy = np.uint64(y)
            if x1 < x0:
                continue
            yc = y + 0.5
            # the span's end points A (first pixel centre) and B (last): W and exact uv
            wa = _plane(ops, 1, aw, bw, cw, x0 + 0.5, yc)
            qa = _div(ops, 1, 1.0, wa)
            ua = _mul(ops, 1, _plane(ops, 1, au, bu, cu, x0 + 0.5, yc), qa)
            va = _mul(ops, 1, _plane(ops, 1, av, bv, cv, x0 + 0.5, yc), qa)
            m = x1 - x0
            if m == 0:
                if ids[y, x0] == t:
                    uvbuf[y, x0, 0] = ua
                    uvbuf[y, x0, 1] = va
                continue
            wb = _plane(ops, 1, aw, bw, cw, x1 + 0.5, yc)
            qb = _div(ops, 1, 1.0, wb)
            dU = _sub(ops, 1, _mul(ops, 1, _plane(ops, 1, au, bu, cu, x1 + 0.5, yc), qb), ua)
            dV = _sub(ops, 1, _mul(ops, 1, _plane(ops, 1, av, bv, cv, x1 + 0.5, yc), qb), va)
            num = 0.0
            den = _mul(ops, 1, float(m), wa)
            dden = _sub(ops, 1, wb, wa)
            for x in range(x0, x1 + 1):
                ux = np.uint64(x)  # unsigned: no wraparound test per access
                s = _div(ops, 0, num, den)
                u = _add(ops, 0, ua, _mul(ops, 0, s, dU))
                v = _add(ops, 0, va, _mul(ops, 0, s, dV))
                if ids[uy, ux] == t:
                    uvbuf[uy, ux, 0] = u
                    uvbuf[uy, ux, 1] = v
                num = _add(ops, 0, num, wb)
                den = _add(ops, 0, den, dden)


@numba.njit(cache=True, error_model="numpy")
def constant_z_kernel(uvbuf, ops, visits, uvs, planes, inv_w, span_start, span_y, span_x0,
                      span_x1, ids, fixed, sx, sy):
    """``visits[y, x]`` counts how often a line reached the visible pixel ``(x, y)`` of its
    triangle; ``ops[9]`` counts the lines (``U``)."""
    height, width = ids.shape
    for t in range(span_start.shape[0] - 1):
        if span_start[t + 1] == span_start[t]:
            continue
        aw, bw, cw, au, bu, cu, av, bv, cv = _triangle_planes(ops, planes, inv_w, uvs, t)
        # bounding rectangle of the triangle's pixels
        bx0 = max(int(math.floor(min(sx[t, 0], sx[t, 1], sx[t, 2]))), 0)
        bx1 = min(int(math.floor(max(sx[t, 0], sx[t, 1], sx[t, 2]))), width - 1)
        by0 = max(int(math.floor(min(sy[t, 0], sy[t, 1], sy[t, 2]))), 0)
        by1 = min(int(math.floor(max(sy[t, 0], sy[t, 1], sy[t, 2]))), height - 1)
        along_x = abs(aw) <= abs(bw)
        if along_x:  # lines y = eta + k x, stepping x
            a_maj, b_min, a_u, b_u, a_v, b_v = aw, bw, au, bu, av, bv
            m0, m1, n0, n1 = bx0, bx1, by0, by1
        else:        # lines x = eta + k y, stepping y
            a_maj, b_min, a_u, b_u, a_v, b_v = bw, aw, bu, au, bv, av
            m0, m1, n0, n1 = by0, by1, bx0, bx1
        kk = -_div(ops, 2, a_maj, b_min) if b_min != 0.0 else 0.0
        ku = _add(ops, 2, a_u, _mul(ops, 2, b_u, kk))  # A_U + B_U k
        kv = _add(ops, 2, a_v, _mul(ops, 2, b_v, kk))
        if fixed:
            # a line eta visits a pixel centre (mc, q + 1/2) of the triangle only if
            # eta in (d_min - 1/2, d_max + 1/2], d = minor - k major over the triangle
            dmin, dmax = math.inf, -math.inf
            for i in range(3):
                d = (sy[t, i] - kk * sx[t, i]) if along_x else (sx[t, i] - kk * sy[t, i])
                dmin, dmax = min(dmin, d), max(dmax, d)
            # ... and it stays inside the bounding rectangle (clipped to the frame) only if
            # eta + k mc in [n0, n1 + 1) for some of its major coordinates mc
            klo = min(kk * (m0 + 0.5), kk * (m1 + 0.5))
            khi = max(kk * (m0 + 0.5), kk * (m1 + 0.5))
            dmin = max(dmin, n0 - khi - 0.5)
            dmax = min(dmax, n1 + 1 - klo + 0.5)
            j0 = int(math.floor(dmin)) - 1
            j1 = int(math.ceil(dmax)) + 1
            n_lines = max(j1 - j0 + 1, 0)
        else:
            n_lines = span_start[t + 1] - span_start[t]
        for li in range(n_lines):
            if fixed:
                eta = j0 + li + 0.5  # one phase for all lines: through pixel centres when k = 0
                if eta <= dmin - 0.5 or eta > dmax + 0.5:
                    continue  # misses the triangle: no division spent on it
                start = m0
            else:
                ks = span_start[t] + li
                if span_x1[ks] < span_x0[ks]:
                    continue
                if along_x:
                    start = span_x0[ks]
                    eta = (span_y[ks] + 0.5) - kk * (start + 0.5)
                else:
                    start = span_y[ks]
                    eta = (span_x0[ks] + 0.5) - kk * (start + 0.5)
            # first point of the line: major coordinate mc = start + 1/2, minor eta + k mc
            mc = start + 0.5
            minor = eta + kk * mc
            if along_x:
                W = _plane(ops, 1, aw, bw, cw, mc, minor)
                U = _plane(ops, 1, au, bu, cu, mc, minor)
                V = _plane(ops, 1, av, bv, cv, mc, minor)
            else:
                W = _plane(ops, 1, aw, bw, cw, minor, mc)
                U = _plane(ops, 1, au, bu, cu, minor, mc)
                V = _plane(ops, 1, av, bv, cv, minor, mc)
            if W <= 0.0:
                continue
            if COUNT:
                ops[9] += 1
            R = _div(ops, 1, 1.0, W)
            u = _mul(ops, 1, U, R)
            v = _mul(ops, 1, V, R)
            du = _mul(ops, 1, R, ku)
            dv = _mul(ops, 1, R, kv)
            for p in range(start, m1 + 1):
                q = int(math.floor(minor))
                if n0 <= q <= n1:
                    x, y = (p, q) if along_x else (q, p)
                    if ids[y, x] == t:
                        visits[y, x] += 1
                        uvbuf[y, x, 0] = u
                        uvbuf[y, x, 1] = v
                u = _add(ops, 0, u, du)
                v = _add(ops, 0, v, dv)
                minor = minor + kk  # the pixel walk (a DDA), not texture arithmetic
