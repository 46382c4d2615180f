"""The classic shading methods the thesis compares against (kernels in
:mod:`renderer.shading.classic_kernels`):

- ``flat``: one colour per triangle, the model at the centroid with the face normal;
- ``gouraud``: the model at the vertices, intensities interpolated with per-triangle
  constant increments (``C-G1``);
- ``phong``: per pixel the interpolated normal normalised, exact ``pow`` (thesis "classic":
  ``V0`` + ``B0``).

Each takes ``perspective`` (default True: perspective-correct attributes; False:
screen-linear) and ``dtype`` (``float64`` or ``float32`` build of the kernel).
"""
from __future__ import annotations

from shadebench.renderer.fused_frame import phong_frame
from shadebench.renderer.registry import register_method
from shadebench.renderer.threads import phong_call
from shadebench.renderer.shading.kernels import kernels, raster_args, shading_args


@register_method("phong", chapter=3, thesis_ids=("V0", "B0"), family="classic", nmse_bound=1e-10,  # float rounding
                 description="Phong shading: per-pixel normalised interpolated normal, exact pow",
                 tags=("error-budget", "op-counts"), fused_frame=phong_frame)
def phong(scene, raster, out, perspective: bool = True, dtype: str = "float64"):
    """Phong shading (classic, V0 + B0): per pixel the interpolated normal normalised, the full
    model with exact ``pow``; on the threads set by :func:`threads.set_render_threads` (the
    same image)."""
    phong_call(kernels("b0", dtype))(*raster_args(raster, dtype), bool(perspective),
                                      *shading_args(scene, "b0", dtype), out)


@register_method("gouraud", chapter=3, thesis_ids=("C-G1",), family="classic", nmse_bound=None,
                 description="Gouraud shading: model at vertices, constant per-triangle increments",
                 tags=("error-budget",), animations=(("sphere-low", "turntable"),))
def gouraud(scene, raster, out, perspective: bool = True, dtype: str = "float64"):
    """Gouraud shading (C-G1): the full model at the vertices, intensities interpolated with
    per-triangle constant increments (``perspective``: perspective-correct)."""
    kernels("b0", dtype).gouraud_kernel(*raster_args(raster, dtype), bool(perspective),
                                        *shading_args(scene, "b0", dtype), out)


@register_method("flat", chapter=3, thesis_ids=(), family="classic", nmse_bound=None,
                 description="flat shading: one colour per triangle (face normal at the centroid)",
                 tags=("error-budget", "op-counts"))
def flat(scene, raster, out, dtype: str = "float64"):
    """Flat shading: one colour per triangle, the model at the centroid with the face normal."""
    r = raster_args(raster, dtype)
    kernels("b0", dtype).flat_kernel(r[0], r[3], r[5], r[6], r[7], r[8], r[9],
                                     *shading_args(scene, "b0", dtype), out)
