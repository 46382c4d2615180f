"""Texture-mapping methods (thesis chapter 4): kernels in :mod:`renderer.texture.uv_kernels`.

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

from shadebench.renderer.registry import register_method
from shadebench.renderer.texture.uv_pass import run_kernel


def uv_kernel(kernel: str, *params: str):
    """Mark a method's shading function with its kernel of :mod:`renderer.texture.uv_kernels`
    and the parameters passed to it as ``extra`` (in order): the texture analyses
    (:mod:`evaluation.analysis.texture_costs`) run that kernel alone, counted or timed."""
    def deco(fn):
        fn.uv_kernel = (kernel, params)
        return fn
    return deco

@register_method("tex-perspective", chapter=4, thesis_ids=("P4",), family="texture", nmse_bound=1e-6,
                 needs=("texture",),
                 description="exact perspective-correct texture coordinates: q = 1/W, u = U q,"
                             " v = V q (one division per pixel)")
@uv_kernel("perspective_kernel")
def tex_perspective(scene, raster, out, lighting: str = "phong"):
    """Texture coordinates exact per pixel, ``q = 1/W``, ``u = U q``, ``v = V q``; lit by
    ``lighting`` (``phong``: per-pixel Phong/Blinn with ``kd T(u, v)``; ``none``: the texture
    alone)."""
    run_kernel("perspective_kernel", scene, raster, out, lighting)


@register_method("tex-affine", chapter=4, thesis_ids=("P4",), family="texture", nmse_bound=None,
                 needs=("texture",), figures=(("checker-plane", {}, "affine mapping swims: checks bend"),),
                 description="affine (screen-linear) texture coordinates: no division, swims"
                             " under perspective")
@uv_kernel("affine_kernel")
def tex_affine(scene, raster, out, lighting: str = "phong"):
    """Texture coordinates interpolated screen-linearly (no division); lit by ``lighting``."""
    run_kernel("affine_kernel", scene, raster, out, lighting)


@register_method("tex-subdivide", chapter=4, thesis_ids=("P4",), family="texture", nmse_bound=None,
                 needs=("texture",), variants=({"k": 4}, {"k": 8}, {"k": 32}),
                 figures=(("textured-cube", {"k": 32},
                           "subdivision every 32 pixels: seams where the linear pieces meet"),),
                 description="exact every k pixels, linear between (software-renderer"
                             " compromise; --param k=)")
@uv_kernel("subdivide_kernel", "k")
def tex_subdivide(scene, raster, out, k: int = 16, lighting: str = "phong"):
    """Texture coordinates exact every ``k`` pixels (a positive integer, else ValueError),
    linear between; lit by ``lighting``."""
    if not isinstance(k, int) or isinstance(k, bool) or k < 1:
        raise ValueError(f"--param k: the subdivision step must be a positive integer, got {k!r}")
    run_kernel("subdivide_kernel", scene, raster, out, lighting, extra=(k,))


@register_method("tex-heckbert", chapter=4, thesis_ids=("P4",), family="texture", nmse_bound=1e-6,
                 needs=("texture",),
                 description="Heckbert's incremental rational form u = U/W, v = V/W (two"
                             " divisions per pixel; the thesis's baseline)")
@uv_kernel("heckbert_kernel")
def tex_heckbert(scene, raster, out, lighting: str = "phong"):
    """Texture coordinates by Heckbert's incremental rational form ``u = U/W``, ``v = V/W``;
    lit by ``lighting``."""
    run_kernel("heckbert_kernel", scene, raster, out, lighting)


@register_method("tex-cross-ratio", chapter=4, thesis_ids=("P4",), family="texture", nmse_bound=1e-6,
                 needs=("texture",),
                 description="P4: cross-ratio recurrences s = n/d along the span, u = u_A + s"
                             " (u_B - u_A) (one division per pixel)")
@uv_kernel("cross_ratio_kernel")
def tex_cross_ratio(scene, raster, out, lighting: str = "phong"):
    """P4: texture coordinates by the cross-ratio recurrences along the span,
    ``u = u_A + s (u_B - u_A)``; lit by ``lighting``."""
    run_kernel("cross_ratio_kernel", scene, raster, out, lighting)


@register_method("tex-constant-z", chapter=4, thesis_ids=("P5",), family="texture", nmse_bound=None,
                 needs=("texture",), variants=({"fixed": False},),
                 figures=(("textured-cube", {"fixed": False},
                           "constant-depth lines without the fix: holes and doubled pixels"),
                          ("textured-cube", {}, "constant-depth lines, phased (the fix)")),
                 description="P5: rasterisation along lines of constant depth, R = 1/W once"
                             " per line (fixed=false: unphased lines, holes and doubles)")
@uv_kernel("constant_z_kernel", "fixed")
def tex_constant_z(scene, raster, out, fixed: bool = True, lighting: str = "phong"):
    """P5: rasterisation along lines of constant depth, ``R = 1/W`` once per line
    (``fixed=False``: unphased lines, with holes and doubled pixels); lit by ``lighting``."""
    if not isinstance(fixed, bool):
        raise ValueError(f"--param fixed: expected true or false, got {fixed!r}")
    run_kernel("constant_z_kernel", scene, raster, out, lighting, extra=(fixed,))
