"""Phong shading with the normal vectors along each span computed by a thesis method
(``V0``-``V5``, ``S3``; :mod:`renderer.normals`), the span's end normals perspective-correct.
Every method takes ``spec`` (a ``B*`` key of :mod:`renderer.specular`, default exact ``pow``),
``perspective`` and ``dtype``."""
from __future__ import annotations

from shadebench.renderer.registry import register_method
from shadebench.renderer.kernels import raster_args, shading_args, span_kernels

# (name, strategy, parameter, thesis IDs, description)
VARIANTS = (
    ("v0-span", "v0", 0.0, ("V0",), "classic normals per span (linear + normalise), span kernel"),
    ("v1-dichotomy", "v1", 2.0, ("V1", "C-V1b"), "dichotomy on the power-of-two span, quadratic Chebyshev fit of 1/sqrt(2+z)"),
    ("v1-dichotomy-linear", "v1", 1.0, ("V1", "C-V1a"), "dichotomy, linear Chebyshev fit of 1/sqrt(2+z)"),
    ("v1-dichotomy-exact", "v1", 0.0, ("V1",), "dichotomy with exact 1/sqrt(2+z)"),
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
NMSE_GUARD = 5e-2  # gross-error guard (see specular_family); thesis figures are claims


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
        _name, thesis_ids=_ids, family="normals", nmse_bound=NMSE_GUARD,
        description=_desc)(_make(_strategy, _param, _name))
