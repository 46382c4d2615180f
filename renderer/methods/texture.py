"""Texture-mapping methods (thesis chapter 4): kernels in :mod:`renderer.texture_shading`.

All need a textured scene (``needs=("texture",)``) and light it with per-pixel Phong/Blinn
whose diffuse reflectance is ``kd T(u, v)`` (``lighting="none"``: the texture alone, for the
texturing speed venue; not comparable with the lit references). They differ only in how the
texture coordinates are found along a span:

- ``tex-perspective``: exact, ``q = 1/W``, ``u = U q``, ``v = V q``;
- ``tex-affine``: screen-linear ``u, v``;
- ``tex-subdivide``: exact every ``k`` pixels, linear between (``--param k=``);
- ``tex-heckbert``: Heckbert's incremental rational form, ``u = U/W``, ``v = V/W``;
- ``tex-cross-ratio`` (``P4``): the cross-ratio recurrences, one division per pixel;
- ``tex-constant-z`` (``P5``): lines of constant depth, ``R = 1/W`` once per line;
  ``fixed=False`` shows the holes and doubled pixels of unphased lines.
"""
from __future__ import annotations

import numpy as np

from shadebench.renderer import texture_shading
from shadebench.renderer.codegen import instantiate
from shadebench.renderer.registry import register_method
from shadebench.renderer.texture_sampling import raster_uvs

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


@register_method("tex-perspective", thesis_ids=("P4",), family="texture", nmse_bound=1e-6,
                 needs=("texture",),
                 description="exact perspective-correct texture coordinates: q = 1/W, u = U q,"
                             " v = V q (one division per pixel)")
def tex_perspective(scene, raster, out, lighting: str = "phong"):
    run_kernel("perspective_kernel", scene, raster, out, lighting)


@register_method("tex-affine", thesis_ids=("P4",), family="texture", nmse_bound=None,
                 needs=("texture",),
                 description="affine (screen-linear) texture coordinates: no division, swims"
                             " under perspective")
def tex_affine(scene, raster, out, lighting: str = "phong"):
    run_kernel("affine_kernel", scene, raster, out, lighting)


@register_method("tex-subdivide", thesis_ids=("P4",), family="texture", nmse_bound=None,
                 needs=("texture",),
                 description="exact every k pixels, linear between (software-renderer"
                             " compromise; --param k=)")
def tex_subdivide(scene, raster, out, k: int = 16, lighting: str = "phong"):
    if not isinstance(k, int) or isinstance(k, bool) or k < 1:
        raise ValueError(f"--param k: the subdivision step must be a positive integer, got {k!r}")
    run_kernel("subdivide_kernel", scene, raster, out, lighting, extra=(k,))


@register_method("tex-heckbert", thesis_ids=("P4",), family="texture", nmse_bound=1e-6,
                 needs=("texture",),
                 description="Heckbert's incremental rational form u = U/W, v = V/W (two"
                             " divisions per pixel; the thesis's baseline)")
def tex_heckbert(scene, raster, out, lighting: str = "phong"):
    run_kernel("heckbert_kernel", scene, raster, out, lighting)


@register_method("tex-cross-ratio", thesis_ids=("P4",), family="texture", nmse_bound=1e-6,
                 needs=("texture",),
                 description="P4: cross-ratio recurrences s = n/d along the span, u = u_A + s"
                             " (u_B - u_A) (one division per pixel)")
def tex_cross_ratio(scene, raster, out, lighting: str = "phong"):
    run_kernel("cross_ratio_kernel", scene, raster, out, lighting)


@register_method("tex-constant-z", thesis_ids=("P5",), family="texture", nmse_bound=None,
                 needs=("texture",),
                 description="P5: rasterisation along lines of constant depth, R = 1/W once"
                             " per line (fixed=false: unphased lines, holes and doubles)")
def tex_constant_z(scene, raster, out, fixed: bool = True, lighting: str = "phong"):
    if not isinstance(fixed, bool):
        raise ValueError(f"--param fixed: expected true or false, got {fixed!r}")
    run_kernel("constant_z_kernel", scene, raster, out, lighting, extra=(fixed,))
