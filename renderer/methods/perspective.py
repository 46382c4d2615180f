"""Perspective-correct colour and normals (thesis chapter 4, ``P1``-``P3``).

- ``p1-gouraud``: Gouraud intensities interpolated with the ``P1`` correction
  ``I_A + s(u) (I_B - I_A)`` (the kernel steps ``I/z`` and ``1/z``; ``perspective=false``:
  screen-linear, the error ``C-P1`` bounds);
- ``p2-linear``, ``p2-quadratic``, ``p2-cubic``: normals ``N_A + f(u) (N_B - N_A)`` between
  the span's end points with the corrected rational factor ``f = s`` (the printed factor is
  wrong at ``u = 1``) or its quadratic / cubic approximation;
- ``p3-spherical``: the spherical-angular form with the printed ``sigma`` (``sigma=exact``:
  the exact perspective-correct slerp).

Kernels: :mod:`renderer.texture.perspective_normals` (``P2``, ``P3``), :mod:`renderer.shading.classic_kernels`
(``P1``).
"""
from __future__ import annotations

from shadebench.renderer.shading.kernels import kernels, raster_args, shading_args
from shadebench.renderer.texture.perspective_normals import corrected_normals_kernel
from shadebench.renderer.registry import register_method


def _run(scene, raster, out, mode):
    corrected_normals_kernel(*raster_args(raster), mode, *shading_args(scene), out)


@register_method("p1-gouraud", chapter=4, thesis_ids=("P1",), family="perspective", nmse_bound=None,
                 description="Gouraud with the P1 perspective correction of intensities"
                             " (perspective=false: screen-linear)")
def p1_gouraud(scene, raster, out, perspective: bool = True):
    """P1: Gouraud intensities with the perspective correction (the kernel steps ``I/z`` and
    ``1/z``); ``perspective=False``: screen-linear intensities."""
    kernels("b0").gouraud_kernel(*raster_args(raster), bool(perspective), *shading_args(scene),
                                 out)


@register_method("p2-linear", chapter=4, thesis_ids=("P2",), family="perspective", nmse_bound=1e-6,
                 description="P2: linear normal interpolation along the span with the"
                             " corrected rational factor s(u) = u/(mu - u(mu - 1))")
def p2_linear(scene, raster, out):
    """P2: normals ``N_A + s(u) (N_B - N_A)`` between a span's end points, normalised, with the
    corrected factor ``s(u) = u / (mu - u (mu - 1))``."""
    _run(scene, raster, out, 0)


@register_method("p2-quadratic", chapter=4, thesis_ids=("P2",), family="perspective", nmse_bound=None,
                 description="P2 with the quadratic approximation of the factor (exact at"
                             " u = 0, 1/2, 1)")
def p2_quadratic(scene, raster, out):
    """P2 with the quadratic approximation of ``s(u)`` (exact at ``u = 0, 1/2, 1``)."""
    _run(scene, raster, out, 1)


@register_method("p2-cubic", chapter=4, thesis_ids=("P2",), family="perspective", nmse_bound=None,
                 description="P2 with the cubic approximation of the factor (exact at"
                             " u = 0, 1/3, 2/3, 1)")
def p2_cubic(scene, raster, out):
    """P2 with the cubic (Lagrange) approximation of ``s(u)`` (exact at ``u = 0, 1/3, 2/3, 1``)."""
    _run(scene, raster, out, 2)


@register_method("p3-spherical", chapter=4, thesis_ids=("P3",), family="perspective", nmse_bound=None,
                 description="P3: perspective-corrected spherical-angular interpolation"
                             " (N_A sigma + N_k)/sqrt(1 + sigma^2), printed sigma"
                             " (sigma=exact: exact perspective-correct slerp)")
def p3_spherical(scene, raster, out, sigma: str = "printed"):
    """P3: normals ``(N_A sigma + N_k) / sqrt(1 + sigma^2)`` along a span, with the printed
    ``sigma = ctg psi + (ctg(u psi) - ctg psi) mu`` or (``sigma='exact'``) the exact
    perspective-correct slerp; another ``sigma`` raises ValueError."""
    if sigma not in ("printed", "exact"):
        raise ValueError(f"--param sigma: must be 'printed' or 'exact', got {sigma!r}")
    _run(scene, raster, out, 3 if sigma == "printed" else 4)
