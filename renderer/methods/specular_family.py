"""Phong shading (per-pixel normalised normals, ``V0``) with each approximation of the
specular term in place of ``pow`` (thesis chapter 2, ``B1``-``B8``; :mod:`renderer.shading.specular`).
The references keep the exact ``cos^n``, so the NMSE is the approximation's own error."""
from __future__ import annotations

from shadebench.renderer.registry import register_method
from shadebench.renderer.threads import phong_call
from shadebench.renderer.shading.kernels import kernels, raster_args, shading_args
from shadebench.renderer.shading.specular import FUNCTIONS

# Declared bounds are regression bounds, one per method: what the method is designed to
# meet on every corpus scene, 3x the largest NMSE measured on the quick corpus (128 px) when
# the method was validated (issue 14), rounded up to 1-2-5. A kernel change that makes any
# scene 3x worse fails the conformance suite (tests/test_reliability.py perturbs kernels to
# show it). Whether a method meets the thesis's own figure (visual identity, NMSE <= 2.5e-4)
# is judged by the claims (C-B9, C-V*, C-S*, C-SA*), which may fail.
NMSE_BOUNDS = {"b1": 0.05, "b2": 0.01, "b3": 0.005, "b4": 0.002, "b5": 0.01, "b6": 0.005, "b7": 0.005, "b8k2": 0.002, "b8k3": 0.001}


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
        f"phong-{_key}", thesis_ids=(_fn.thesis_id, "V0"), family="specular",
        nmse_bound=NMSE_BOUNDS[_key], needs=("specular",),  # an approximation of x^n needs a ks > 0
        description=f"Phong shading with {_fn.thesis_id}: {_fn.title}")(_make(_key))
