"""Texture x lighting (chapter 4 with chapters 2-3): existing shading methods on textured
scenes, ``<method>+tex`` (:mod:`renderer.texture.lighting`: the method's diffuse and specular
parts, the texture at the exact perspective-correct uv). Their error against the textured
reference is the lighting method's; their times (three passes) are not comparable with the
``tex-*`` methods'."""
from __future__ import annotations

from shadebench.renderer.methods import accelerated, classic, normal_family, specular_family  # noqa: F401  (the bases register first)
from shadebench.renderer.registry import get_method, register_method
from shadebench.renderer.texture.lighting import shade_textured

# the bases; each keeps its declared NMSE bound, but no tighter than the exact texture
# lookup's own (tex-perspective: Mitsuba interpolates uv in float32, so a few pixels fall on
# the other side of a texel edge, or bilinear weights differ in the 7th digit)
BASES = ("phong", "gouraud", "flat", "phong-b7", "v4-spherical", "s1-quadratic")
TEXTURE_BOUND = 1e-6


def _make(info):
    def shade(scene, raster, out):
        shade_textured(info.shade, dict(info.params), scene, raster, out)
    shade.__name__ = shade.__qualname__ = f"textured_{info.name.replace('-', '_')}"
    return shade


def _register():
    for base in BASES:
        info = get_method(base)
        register_method(f"{base}+tex", chapter=4, thesis_ids=info.thesis_ids, family="texture-lighting",
                        nmse_bound=None if info.nmse_bound is None else max(info.nmse_bound, TEXTURE_BOUND), needs=("texture",),
                        description=f"{base} on a textured scene: kd T(u, v) times its diffuse"
                                    " part plus its specular part (T at the exact uv)")(_make(info))


_register()
