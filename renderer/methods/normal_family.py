"""Phong shading with the normal vectors along each span computed by a thesis method
(``V0``-``V5``, ``S3``; :mod:`renderer.shading.normals`), the span's end normals perspective-correct.
Every method takes ``specular`` (a ``B*`` key of :mod:`renderer.shading.specular`, default exact ``pow``),
``perspective`` and ``dtype``."""
from __future__ import annotations

from shadebench.renderer.registry import register_method
from shadebench.renderer.shading import normals as N
from shadebench.renderer.shading.kernels import raster_args, shading_args, span_kernels

# (name, strategy, parameter, thesis IDs, declared NMSE bound, description).
# Declared bounds (nmse_bound) are what a method is designed to meet on every corpus scene:
# 3x the largest NMSE measured on the quick corpus (128 px) when the method was validated,
# rounded up to 1-2-5; loose by design, they catch gross breakage only. What
# catches a regression (a doubled error on any one scene) are the per-scene measured bounds
# of renderer/bounds.py (1.5x a measured run, tests/test_conformance.py). Whether a method
# meets the thesis's own figure (visual identity, NMSE <= 2.5e-4) is judged by the claims
# (C-B9, C-V*, C-S*, C-SA*), which may fail.
VARIANTS = (
    ("v0-span", "v0", 0.0, ("V0",), 5e-05, "classic normals per span (linear + normalise), span kernel"),
    ("v1-dichotomy", "v1", N.V1_CHEBYSHEV_QUADRATIC, ("V1", "C-V1b"), 0.01, "dichotomy on the power-of-two span, quadratic Chebyshev fit of 1/sqrt(2+z)"),
    ("v1-dichotomy-linear", "v1", N.V1_CHEBYSHEV_LINEAR, ("V1", "C-V1a"), 0.001, "dichotomy, linear Chebyshev fit of 1/sqrt(2+z)"),
    ("v1-dichotomy-exact", "v1", N.V1_EXACT, ("V1",), 0.0002, "dichotomy with exact 1/sqrt(2+z)"),
    ("v1-dichotomy-minimax-linear", "v1", N.V1_MINIMAX_LINEAR, ("V1", "C-V1a"), 2e-3, "dichotomy, minimax linear fit of 1/sqrt(2+z) on [1.4, 2] (0.124 %: the thesis's stated error)"),
    ("v1-dichotomy-minimax", "v1", N.V1_MINIMAX_QUADRATIC, ("V1", "C-V1b"), 2e-4, "dichotomy, minimax quadratic fit of 1/sqrt(2+z) on [1.4, 2] (0.0042 %: the thesis's stated error)"),
    ("v2-adaptive", "v2", 1e-3, ("V2",), 0.0002, "adaptive normalisation, tolerance 1e-3 on the unit-length deviation"),
    ("v3-quadratic", "v3", N.V3_DIRECT, ("V3", "C-V3b"), 5e-05, "quadratic interpolation of normals, evaluated directly"),
    ("v3-fd", "v3", N.V3_FORWARD_DIFFERENCES, ("V3", "C-V3c"), 5e-05, "quadratic interpolation by forward differences"),
    ("v4-spherical", "v4", N.V4_EXACT, ("V4",), 5e-05, "spherical-angular interpolation, exact cos/sin"),
    ("v4-recurrence", "v4", N.V4_RECURRENCE, ("V4",), 5e-05, "spherical-angular by N(t+1) = 2 cos(phi) N(t) - N(t-1)"),
    ("v4-approx", "v4", N.V4_COS_APPROX, ("V4", "C-V4a"), 5e-05, "recurrence with cos(psi/m) ~ (cos psi - 1)/m^2 + 1"),
    ("v5-fd", "v5", 0.0, ("V5",), 5e-05, "finite differences: components and squared length by additions"),
    ("s3-symmetric", "s3", N.S3_EXACT, ("S3",), 5e-05, "symmetric 1/|N| for half the span, mirrored"),
    ("s3-chebyshev", "s3", N.S3_CHEBYSHEV, ("S3", "C-S3a"), 0.005, "symmetric 1/|N| by the Chebyshev fit of 1/sqrt(M+1)"),
)


# what the report does with each beyond every table (registry.TAGS)
TAGS = {"v0-span": ("op-counts",), "v4-approx": ("op-counts",), "s3-chebyshev": ("op-counts",),
        "v4-spherical": ("error-budget",),  # V4's exact form
        "v1-dichotomy": ("v1-fit",), "v1-dichotomy-linear": ("v1-fit",),
        "v1-dichotomy-minimax": ("v1-fit",), "v1-dichotomy-minimax-linear": ("v1-fit",)}


def _make(strategy, param, name):
    def shade(scene, raster, out, specular: str = "b0", perspective: bool = True,
              dtype: str = "float64", param_value: float = param):
        span_kernels(strategy, specular, dtype).span_kernel(
            *raster_args(raster, dtype), bool(perspective), float(param_value),
            *shading_args(scene, specular, dtype), out)
    shade.__name__ = shade.__qualname__ = name.replace("-", "_")
    return shade


for _name, _strategy, _param, _ids, _bound, _desc in VARIANTS:
    globals()[_name.replace("-", "_")] = register_method(
        _name, chapter=3, thesis_ids=_ids, family="normals", nmse_bound=_bound,
        description=_desc, tags=TAGS.get(_name, ()),
        same_kernel=None if _name == "v0-span" else "v0-span")(_make(_strategy, _param, _name))
