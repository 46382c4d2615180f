"""Texture x lighting: any untextured shading method on a textured scene.

Every method's radiance is linear in the diffuse reflectance: with ``kd`` replaced by
``kd T(u, v)``, ``I = kd T (.) D + S``, where ``D = ka A + sum_l E_l max(N.L, 0)`` (the method
run with ``kd = 1``, ``ks = 0``) and ``S = sum_l E_l ks spec [N.L > 0]`` (run with ``kd = 0``),
both as the method computes them (interpolated at its vertices, approximated, ...), and
``T`` is sampled at the exact perspective-correct ``(u, v)`` of the pixel
(``tex-perspective``'s pass). So the error against the textured reference is the lighting
method's own. Three passes are timed where a fused kernel would need one: the times of these
methods are not comparable with the ``tex-*`` methods'.
"""
from __future__ import annotations

import dataclasses

import numba
import numpy as np

from shadebench.renderer.texture.sampling import sample_texture
from shadebench.renderer.texture.uv_pass import run_kernel


@numba.njit(cache=True, error_model="numpy")
def modulate_kernel(out, diffuse, specular, uvbuf, ids, material, mat_kd, texels, mat_tex,
                    tex_h, tex_w, tex_filt, tex_wrap):
    """``out = kd T(uv) diffuse + specular`` on every visible pixel."""
    height, width = ids.shape
    for y in range(height):
        for x in range(width):
            t = ids[y, x]
            if t < 0:
                continue
            m = material[t]
            k = mat_tex[m]
            tr, tg, tb = 1.0, 1.0, 1.0
            u, v = uvbuf[y, x, 0], uvbuf[y, x, 1]
            if k >= 0 and u == u and v == v:
                tr, tg, tb = sample_texture(texels, k, tex_h[k], tex_w[k], tex_filt[k],
                                            tex_wrap[k], u, v)
            out[y, x, 0] = mat_kd[m, 0] * tr * diffuse[y, x, 0] + specular[y, x, 0]
            out[y, x, 1] = mat_kd[m, 1] * tg * diffuse[y, x, 1] + specular[y, x, 1]
            out[y, x, 2] = mat_kd[m, 2] * tb * diffuse[y, x, 2] + specular[y, x, 2]


def split_scenes(scene):
    """``(scene with kd = 1, ks = 0; scene with kd = 0)``, memoised on ``scene``."""
    memo = scene.__dict__.setdefault("_texture_split", {})
    if "pair" not in memo:
        memo["pair"] = (dataclasses.replace(scene, mat_kd=np.ones_like(scene.mat_kd),
                                            mat_ks=np.zeros_like(scene.mat_ks)),
                        dataclasses.replace(scene, mat_kd=np.zeros_like(scene.mat_kd)))
    return memo["pair"]


def shade_textured(base_shade, params, scene, raster, out):
    """Run ``base_shade`` (an untextured method) on a textured scene as described above."""
    lit_d, lit_s = split_scenes(scene)
    shape = (raster.height, raster.width, 3)
    diffuse, specular = np.zeros(shape), np.zeros(shape)
    base_shade(lit_d, raster, diffuse, **params)
    base_shade(lit_s, raster, specular, **params)
    _, _, uvbuf = run_kernel("perspective_kernel", scene, raster, out, shade=False)
    tex = scene.textures
    modulate_kernel(out, diffuse, specular, uvbuf, raster.ids, raster.material, scene.mat_kd,
                    tex.texels, tex.mat_tex, tex.height, tex.width, tex.filt, tex.wrap)
