"""The illumination model both renderers evaluate, as a Numba scalar function.

Per RGB channel, with unit normal ``N``, unit view vector ``V = normalise(eye - P)``::

    I = ka kd A + sum_l E_l (kd max(N.L, 0) + ks spec(s, n) [N.L > 0])

``s = V.R = 2 (N.L)(N.V) - L.V`` (Phong, ``R`` the reflection of ``L``) or
``s = N.H``, ``H = normalise(L + V)`` (Blinn); ``s <= 0`` gives no highlight.
``E_l = I_l / d^2`` and ``L = (P_l - P)/d`` for a point light, ``E_l`` and the fixed ``L``
for a directional one. ``spec(s, n) = s^n`` is thesis method ``B0`` (exact ``pow``).
"""
from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def spec_pow(s, n):
    """B0: the exact specular term ``s^n``."""
    return s ** n


@numba.njit(cache=True)
def shade_point(px, py, pz, nx, ny, nz, m, mat_model, mat_ka, mat_kd, mat_ks, mat_n,
                light_kind, light_vec, light_rgb, ambient, eye):
    """RGB radiance at world point P with unit normal N for material ``m``."""
    vx, vy, vz = eye[0] - px, eye[1] - py, eye[2] - pz
    inv = 1.0 / math.sqrt(vx * vx + vy * vy + vz * vz)
    vx, vy, vz = vx * inv, vy * inv, vz * inv
    ka = mat_ka[m]
    kr, kg, kb = mat_kd[m, 0], mat_kd[m, 1], mat_kd[m, 2]
    ks, n, blinn = mat_ks[m], mat_n[m], mat_model[m] == 1
    r, g, b = ka * kr * ambient[0], ka * kg * ambient[1], ka * kb * ambient[2]
    for li in range(light_kind.shape[0]):
        if light_kind[li] == 0:
            lx, ly, lz = light_vec[li, 0] - px, light_vec[li, 1] - py, light_vec[li, 2] - pz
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
            s = (nx * hx + ny * hy + nz * hz) / hn if hn > 0.0 else 0.0
        else:
            s = 2.0 * ndl * (nx * vx + ny * vy + nz * vz) - (lx * vx + ly * vy + lz * vz)
        spec = ks * spec_pow(s, n) if s > 0.0 else 0.0
        r += att * light_rgb[li, 0] * (kr * ndl + spec)
        g += att * light_rgb[li, 1] * (kg * ndl + spec)
        b += att * light_rgb[li, 2] * (kb * ndl + spec)
    return r, g, b


def shade_numpy(P, N, m, scene):
    """Vectorised NumPy form of :func:`shade_point` (a test oracle): ``P, N`` (k, 3),
    ``m`` (k,) material indices, ``scene`` a :class:`renderer.scene_arrays.SceneArrays`."""
    N = N / np.linalg.norm(N, axis=1, keepdims=True)
    V = scene.eye - P
    V /= np.linalg.norm(V, axis=1, keepdims=True)
    kd = scene.mat_kd[m]
    out = scene.mat_ka[m, None] * kd * scene.ambient
    for kind, vec, rgb in zip(scene.light_kind, scene.light_vec, scene.light_rgb):
        if kind == 0:
            L = vec - P
            d2 = (L * L).sum(1)
            L = L / np.sqrt(d2)[:, None]
            E = rgb / d2[:, None]
        else:
            L = np.broadcast_to(vec, P.shape)
            E = np.broadcast_to(rgb, P.shape)
        ndl = (N * L).sum(1)
        H = L + V
        s_blinn = (N * H).sum(1) / np.linalg.norm(H, axis=1)
        s_phong = 2 * ndl * (N * V).sum(1) - (L * V).sum(1)
        s = np.where(scene.mat_model[m] == 1, s_blinn, s_phong)
        spec = scene.mat_ks[m] * np.where(s > 0, np.maximum(s, 0) ** scene.mat_n[m], 0.0)
        lit = ndl > 0
        out = out + np.where(lit[:, None], E * (kd * ndl[:, None] + spec[:, None]), 0.0)
    return out
