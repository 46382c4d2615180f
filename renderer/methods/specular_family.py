"""Phong shading (per-pixel normalised normals, ``V0``) with each approximation of the
specular term in place of ``pow`` (thesis chapter 2, ``B1``-``B8``; :mod:`renderer.shading.specular`).
The references keep the exact ``cos^n``, so the NMSE is the approximation's own error. Each
method's declared bound is its function's (``SpecularFunction.nmse_bound``): a new ``B*``
function declared in :mod:`renderer.shading.specular` is a new method here."""
from __future__ import annotations

from shadebench.renderer.registry import register_method
from shadebench.renderer.threads import phong_call
from shadebench.renderer.shading.kernels import kernels, raster_args, shading_args
from shadebench.renderer.shading.specular import FUNCTIONS



def _make(key):
    def shade(scene, raster, out, perspective: bool = True, dtype: str = "float64"):
        phong_call(kernels(key, dtype))(*raster_args(raster, dtype), bool(perspective),
                                         *shading_args(scene, key, dtype), out)
    shade.__name__ = shade.__qualname__ = f"phong_{key}"
    shade.__doc__ = f"Phong shading with {FUNCTIONS[key].thesis_id} ({FUNCTIONS[key].title})."
    return shade


for _key, _fn in FUNCTIONS.items():
    if _key == "b0":
        continue
    globals()[f"phong_{_key}"] = register_method(
        f"phong-{_key}", chapter=2, thesis_ids=(_fn.thesis_id, "V0"), family="specular",
        nmse_bound=_fn.nmse_bound, needs=("specular",),  # an approximation of x^n needs a ks > 0
        tags=("error-budget",) if _key == "b7" else (),  # the thesis's recommended function
        description=f"Phong shading with {_fn.thesis_id}: {_fn.title}")(_make(_key))
