"""Texture x lighting (chapter 4 with chapters 2-3): existing shading methods on textured
scenes, ``<method>+tex`` (:mod:`renderer.texture_lighting`: the method's diffuse and specular
parts, the texture at the exact perspective-correct uv). Their error against the textured
reference is the lighting method's; their times (three passes) are not comparable with the
``tex-*`` methods'."""
from __future__ import annotations

from shadebench.renderer.methods import accelerated, classic, normal_family, specular_family  # noqa: F401  (the bases register first)
from shadebench.renderer.registry import get_method, register_method
from shadebench.renderer.texture_lighting import shade_textured

# the bases; each keeps its declared NMSE bound (the texture is exact)
BASES = ("phong", "gouraud", "flat", "phong-b7", "v4-spherical", "s1-quadratic")


def _make(info):
    def shade(scene, raster, out):
        shade_textured(info.shade, dict(info.params), scene, raster, out)
    shade.__name__ = shade.__qualname__ = f"textured_{info.name.replace('-', '_')}"
    return shade


def _register():
    for base in BASES:
        info = get_method(base)
        register_method(f"{base}+tex", thesis_ids=info.thesis_ids, family="texture-lighting",
                        nmse_bound=info.nmse_bound, needs=("texture",),
                        description=f"{base} on a textured scene: kd T(u, v) times its diffuse"
                                    " part plus its specular part (T at the exact uv)")(_make(info))


_register()
