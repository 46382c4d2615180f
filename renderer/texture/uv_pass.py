"""Run a texture-coordinate kernel of :mod:`renderer.texture.uv_kernels` (thesis chapter 4,
``P4``, ``P5`` and their baselines) and then the shared shading pass that lights ``kd T(u, v)``.

``run_kernel(name, scene, raster, out)`` is the whole of a texture method: the kernel fills a
``(H, W, 2)`` buffer of texture coordinates, ``shade_uv_kernel`` samples the texture there
and shades. The counting build (:func:`counting_module`) counts every operation of the
coordinate kernels in ``ops[3 * phase + kind]`` (phase: pixel, span/line, triangle; kind:
division, multiplication, addition; ``ops[9]``: lines).
"""
from __future__ import annotations

import numpy as np

from shadebench.renderer.codegen import instantiate
from shadebench.renderer.texture import uv_kernels as texture_shading
from shadebench.renderer.texture.sampling import raster_uvs

N_OPS = 10  # ops[3 * phase + kind] (phase: pixel, span/line, triangle; kind: div, mul, add), ops[9]: lines
LIGHTING = {"none": False, "phong": True}


def counting_module():
    """The kernels with ``COUNT = True``: every texture-coordinate operation is counted."""
    return instantiate(texture_shading, {"codegen: count": "COUNT = True"})


def _args(scene, raster):
    tex = scene.textures
    if tex is None or scene.uvs is None:
        raise ValueError("texture methods need a textured scene (SceneArrays.textures)")
    uvs = raster_uvs(scene, raster)
    return ((uvs, raster.planes, raster.inv_w, raster.span_start, raster.span_y,
             raster.span_x0, raster.span_x1, raster.ids),
            (raster.ids, raster.planes, raster.inv_w, raster.positions, raster.normals,
             raster.material, scene.mat_model, scene.mat_ka, scene.mat_kd, scene.mat_ks,
             scene.mat_n, scene.light_kind, scene.light_vec, scene.light_rgb, scene.ambient,
             scene.eye, tex.texels, tex.mat_tex, tex.height, tex.width, tex.filt, tex.wrap))


def _lit(lighting: str) -> bool:
    if lighting not in LIGHTING:
        raise ValueError(f"--param lighting: must be one of {sorted(LIGHTING)}, got {lighting!r}")
    return LIGHTING[lighting]


def run_kernel(name: str, scene, raster, out, lighting="phong", ops=None, module=None,
               extra=(), visits=None, shade=True):
    """The uv kernel ``name`` of ``module`` (default: the timed build) and, if ``shade``,
    the shared shading pass. ``ops`` receives counts when ``module`` is
    :func:`counting_module`. Returns ``(ops, visits, uvbuf)``."""
    mod = module or texture_shading
    ops = np.zeros(N_OPS, np.int64) if ops is None else ops
    lit = _lit(lighting)
    uv_args, shade_args = _args(scene, raster)
    uvbuf = np.full((raster.height, raster.width, 2), np.nan)
    fn = getattr(mod, name)
    if name == "constant_z_kernel":
        visits = np.zeros((raster.height, raster.width), np.int32) if visits is None else visits
        fn(uvbuf, ops, visits, *uv_args, *extra, raster.sx, raster.sy)
    else:
        fn(uvbuf, ops, *uv_args, *extra)
    if shade:
        mod.shade_uv_kernel(out, uvbuf, lit, *shade_args)
    return ops, visits, uvbuf
