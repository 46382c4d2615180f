"""Accelerated shading methods of chapter 3 (kernels in :mod:`renderer.shading.intensity_kernels`,
:mod:`renderer.shading.span_kernels`, set-up in :mod:`renderer.shading.adaptive`): ``S1``, ``S2`` (midpoint
and edge-maximum variants), ``S5`` (segment size as a parameter), ``SA`` and the combination
``C-COMB`` (``B7`` + ``V4`` + ``SA``). Each takes ``specular`` (a ``B*`` key), ``perspective`` and
``dtype``; set-up work done per frame (``SA``'s classification, ``S2``'s edge maxima) is part
of the timed call."""
from __future__ import annotations

import numpy as np

from shadebench.renderer.registry import register_method
from shadebench.renderer.shading import normals as N
from shadebench.renderer.shading import adaptive
from shadebench.renderer.shading.kernels import intensity_kernels, raster_args, shading_args, span_kernels

# Declared bounds (nmse_bound) are what a method is designed to meet on every corpus scene:
# 3x the largest NMSE measured on the quick corpus (128 px) when the method was validated,
# rounded up to 1-2-5; loose by design, they catch gross breakage only. What
# catches a regression (a doubled error on any one scene) are the per-scene measured bounds
# of renderer/bounds.py (1.5x a measured run, tests/test_conformance.py). Whether a method
# meets the thesis's own figure (visual identity, NMSE <= 2.5e-4) is judged by the claims
# (C-B9, C-V*, C-S*, C-SA*), which may fail.
# SA and its combination declare the thesis's visual-identity NMSE 2.5e-4: keeping visual
# identity while skipping work is what SA is for (thesis, SA); renderer/shading/adaptive.py says how
# the classification keeps it with a local light and viewer.
VISUAL_IDENTITY = 2.5e-4


@register_method("s1-quadratic", chapter=3, thesis_ids=("S1",), family="accelerated", nmse_bound=2e-2,
                 description="model at span ends and middle, quadratic intensity by forward differences",
                 tags=("error-budget", "op-counts"))
def s1_quadratic(scene, raster, out, specular: str = "b0", perspective: bool = True, dtype: str = "float64"):
    """S1: per span the full model at the left, middle and right points, the intensity
    ``I(t) = 2(I_p - 2I_c + I_l) t^2 + (4I_c - I_p - 3I_l) t + I_l`` between them by forward
    differences; ``specular`` a ``B*`` key."""
    intensity_kernels(specular, dtype).s1_kernel(*raster_args(raster, dtype), bool(perspective),
                                             *shading_args(scene, specular, dtype), out)


def _s2(scene, raster, out, specular, perspective, dtype, edge_t):
    intensity_kernels(specular, dtype).s2_kernel(*raster_args(raster, dtype), bool(perspective),
                                             edge_t, *shading_args(scene, specular, dtype), out)


# S2 declares no bound: a quadratic in screen space cannot follow the intensity over the
# `near` scene's huge perspective triangles (NMSE ~0.06 there, 1e-4 on sphere-med).
@register_method("s2-surface", chapter=3, thesis_ids=("S2", "C-S2"), family="accelerated",
                 nmse_bound=None, tags=("op-counts",),
                 description="second-order intensity surface through vertices and edge midpoints")
def s2_surface(scene, raster, out, specular: str = "b0", perspective: bool = True, dtype: str = "float64"):
    """S2: the second-order intensity surface per triangle, fitted to the model at the
    vertices and the edge midpoints, evaluated incrementally along the spans."""
    _s2(scene, raster, out, specular, perspective, dtype, np.full((len(raster.positions), 3), 0.5))


@register_method("s2-surface-edgemax", chapter=3, thesis_ids=("S2", "SA"), family="accelerated",
                 nmse_bound=None,
                 description="second-order intensity surface through vertices and the edge maxima t*")
def s2_surface_edgemax(scene, raster, out, specular: str = "b0", perspective: bool = True,
                       dtype: str = "float64"):
    """S2 with SA's edge maxima: the surface fitted to the model at the vertices and at each
    edge's ``t*`` of the first light (:func:`adaptive.edge_maxima`; ``t = 1/2`` where ``t*``
    is outside (0.02, 0.98)); the maxima are computed per frame."""
    edge_t = adaptive.edge_maxima(raster.positions, raster.normals, scene.eye, scene.light_kind,
                                  scene.light_vec)
    _s2(scene, raster, out, specular, perspective, dtype, edge_t)


@register_method("s5-segments", chapter=3, thesis_ids=("S5",), family="accelerated", nmse_bound=5e-3,
                 description="model at the borders of power-of-two segments, linear inside")
def s5_segments(scene, raster, out, seg: int = 8, specular: str = "b0", perspective: bool = True,
                dtype: str = "float64"):
    """S5: the full model at the borders of segments of ``seg`` pixels along each span (a
    power of two, else ValueError), linear intensity interpolation inside."""
    if seg < 1 or seg & (seg - 1):
        raise ValueError(f"s5-segments: seg must be a power of two, got {seg}")
    intensity_kernels(specular, dtype).s5_kernel(*raster_args(raster, dtype), bool(perspective),
                                             int(seg), *shading_args(scene, specular, dtype), out)


def _sa(scene, raster, out, normals, param, specular, perspective, dtype, threshold, gouraud_delta,
        flat_delta):
    mode = adaptive.sa_modes(scene, raster, threshold, gouraud_delta, flat_delta)
    span_kernels(normals, specular, dtype).sa_kernel(*raster_args(raster, dtype), bool(perspective),
                                                 float(param), mode,
                                                 *shading_args(scene, specular, dtype), out)


@register_method("sa-adaptive", chapter=3, thesis_ids=("SA",), family="adaptive", nmse_bound=VISUAL_IDENTITY,
                 description="structure-adaptive: full / diffuse / Gouraud / flat per triangle",
                 tags=("error-budget", "op-counts"), same_kernel="v0-span")
def sa_adaptive(scene, raster, out, threshold: float = 2e-3, gouraud_delta: float = 0.05,
                flat_delta: float = 0.004, specular: str = "b0", perspective: bool = True,
                dtype: str = "float64"):
    """SA: per triangle the cheapest of full model, diffuse + ambient, Gouraud or flat that
    the thresholds allow (:func:`adaptive.sa_modes`: ``threshold`` for the specular term,
    ``gouraud_delta`` and ``flat_delta`` for the diffuse range), classic V0 normals per pixel."""
    _sa(scene, raster, out, "v0", 0.0, specular, perspective, dtype, threshold, gouraud_delta,
        flat_delta)


@register_method("comb-b7-v4-sa", chapter=3, thesis_ids=("C-COMB", "B7", "V4", "SA"), family="adaptive",
                 nmse_bound=5e-3,  # B7's own error (phong-b7's bound): SA adds none by design
                 description="the thesis's combination: cosine-quadratic B7 + spherical-angular V4 + SA",
                 tags=("error-budget", "op-counts"), same_kernel="v0-span",
                 animations=(("torus", "orbit"),))
def comb_b7_v4_sa(scene, raster, out, threshold: float = 2e-3, gouraud_delta: float = 0.05,
                  flat_delta: float = 0.004, perspective: bool = True, dtype: str = "float64"):
    """C-COMB: SA's per-triangle modes with the cosine-quadratic B7 specular function and V4
    spherical-angular normals (recurrence with the approximated ``cos(psi/m)``)."""
    _sa(scene, raster, out, "v4", N.V4_COS_APPROX, "b7", perspective, dtype, threshold, gouraud_delta,
        flat_delta)
