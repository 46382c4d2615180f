"""The illumination model in vectorised NumPy: the test oracle for :mod:`renderer.shading.classic_kernels`.

Per RGB channel, with unit normal ``N``, unit view vector ``V = normalise(eye - P)``::

    I = ka kd A + sum_l E_l (kd max(N.L, 0) + ks spec(s, n) [N.L > 0])

``s = V.R = 2 (N.L)(N.V) - L.V`` (Phong, ``R`` the reflection of ``L``) or
``s = N.H``, ``H = normalise(L + V)`` (Blinn); ``s <= 0`` gives no highlight.
``E_l = I_l / d^2`` and ``L = (P_l - P)/d`` for a point light, ``E_l`` and the fixed ``L``
for a directional one; ``s^n`` exact (thesis ``B0``).
"""
from __future__ import annotations

import numpy as np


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
