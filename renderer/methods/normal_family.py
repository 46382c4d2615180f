"""Phong shading with the normal vectors along each span computed by a thesis method
(``V0``-``V5``, ``S3``; :mod:`renderer.shading.normals`), the span's end normals perspective-correct.
Every method takes ``spec`` (a ``B*`` key of :mod:`renderer.shading.specular`, default exact ``pow``),
``perspective`` and ``dtype``."""
from __future__ import annotations

from shadebench.renderer.registry import register_method
from shadebench.renderer.shading.kernels import raster_args, shading_args, span_kernels

# (name, strategy, parameter, thesis IDs, description)
VARIANTS = (
    ("v0-span", "v0", 0.0, ("V0",), "classic normals per span (linear + normalise), span kernel"),
    ("v1-dichotomy", "v1", 2.0, ("V1", "C-V1b"), "dichotomy on the power-of-two span, quadratic Chebyshev fit of 1/sqrt(2+z)"),
    ("v1-dichotomy-linear", "v1", 1.0, ("V1", "C-V1a"), "dichotomy, linear Chebyshev fit of 1/sqrt(2+z)"),
    ("v1-dichotomy-exact", "v1", 0.0, ("V1",), "dichotomy with exact 1/sqrt(2+z)"),
    ("v1-dichotomy-minimax-linear", "v1", 3.0, ("V1", "C-V1a"), "dichotomy, minimax linear fit of 1/sqrt(2+z) on [1.4, 2] (0.124 %: the thesis's stated error)"),
    ("v1-dichotomy-minimax", "v1", 4.0, ("V1", "C-V1b"), "dichotomy, minimax quadratic fit of 1/sqrt(2+z) on [1.4, 2] (0.0042 %: the thesis's stated error)"),
    ("v2-adaptive", "v2", 1e-3, ("V2",), "adaptive normalisation, tolerance 1e-3 on the unit-length deviation"),
    ("v3-quadratic", "v3", 0.0, ("V3", "C-V3b"), "quadratic interpolation of normals, evaluated directly"),
    ("v3-fd", "v3", 1.0, ("V3", "C-V3c"), "quadratic interpolation by forward differences"),
    ("v4-spherical", "v4", 0.0, ("V4",), "spherical-angular interpolation, exact cos/sin"),
    ("v4-recurrence", "v4", 1.0, ("V4",), "spherical-angular by N(t+1) = 2 cos(phi) N(t) - N(t-1)"),
    ("v4-approx", "v4", 2.0, ("V4", "C-V4a"), "recurrence with cos(psi/m) ~ (cos psi - 1)/m^2 + 1"),
    ("v5-fd", "v5", 0.0, ("V5",), "finite differences: components and squared length by additions"),
    ("s3-symmetric", "s3", 0.0, ("S3",), "symmetric 1/|N| for half the span, mirrored"),
    ("s3-chebyshev", "s3", 1.0, ("S3", "C-S3a"), "symmetric 1/|N| by the Chebyshev fit of 1/sqrt(M+1)"),
)
# Declared bounds are regression bounds, one per method: what the method is designed to
# meet on every corpus scene, 3x the largest NMSE measured on the quick corpus (128 px) when
# the method was validated (issue 14), rounded up to 1-2-5. A kernel change that makes any
# scene 3x worse fails the conformance suite (tests/test_reliability.py perturbs kernels to
# show it). Whether a method meets the thesis's own figure (visual identity, NMSE <= 2.5e-4)
# is judged by the claims (C-V*, C-S*, C-SA*), which may fail.
NMSE_BOUNDS = {
    "v0-span": 5e-05,
    "v1-dichotomy": 0.01,
    "v1-dichotomy-exact": 0.0002,
    "v1-dichotomy-linear": 0.001,
    "v1-dichotomy-minimax": 2e-4,
    "v1-dichotomy-minimax-linear": 2e-3,
    "v2-adaptive": 0.0002,
    "v3-fd": 5e-05,
    "v3-quadratic": 5e-05,
    "v4-approx": 5e-05,
    "v4-recurrence": 5e-05,
    "v4-spherical": 5e-05,
    "v5-fd": 5e-05,
    "s3-symmetric": 5e-05,
    "s3-chebyshev": 0.005,
}


def _make(strategy, param, name):
    def shade(scene, raster, out, spec: str = "b0", perspective: bool = True,
              dtype: str = "float64", param_value: float = param):
        span_kernels(strategy, spec, dtype).span_kernel(
            *raster_args(raster, dtype), bool(perspective), float(param_value),
            *shading_args(scene, spec, dtype), out)
    shade.__name__ = shade.__qualname__ = name.replace("-", "_")
    return shade


for _name, _strategy, _param, _ids, _desc in VARIANTS:
    globals()[_name.replace("-", "_")] = register_method(
        _name, thesis_ids=_ids, family="normals", nmse_bound=NMSE_BOUNDS[_name],
        description=_desc)(_make(_strategy, _param, _name))
