"""Numerical stability of the span methods (thesis chapters 2-3).

``error_growth``: for each normal strategy, float64 and float32 builds, and span lengths
``m`` = 16 ... 4096 (a triangle filling a 4096-pixel-wide frame), the max angle between the
strategy's normal and the exact one it approximates (normalised lerp for V0, V5, V2, S3;
the great circle for V4's recurrences; the dichotomy's own equal-angle points for V1;
V3 against its direct evaluation for the forward differences), with end normals 30 deg
apart. Recurrences and forward differences accumulate rounding with ``m``; the table shows
how much.

``extreme_cases``: every strategy and build on equal, nearly equal, nearly opposite,
opposite and back-facing end normals, spans of 0 ... 4096 pixels: all outputs finite.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from shadebench.renderer.shading.kernels import trace_span
from shadebench.renderer.shading import normals as N
from shadebench.renderer.shading.normals import STRATEGIES

LENGTHS = (16, 64, 256, 1024, 4096)
# (label, strategy, parameter, reference)
CASES = (("V0 classic", "v0", 0.0, "nlerp"), ("V5 finite differences", "v5", 0.0, "nlerp"),
         ("V3 forward differences", "v3", N.V3_FORWARD_DIFFERENCES, "v3-direct"),
         ("V4 recurrence", "v4", N.V4_RECURRENCE, "slerp"),
         ("V4 recurrence, cos approx", "v4", N.V4_COS_APPROX, "slerp"),
         ("V1 dichotomy (quadratic fit)", "v1", N.V1_CHEBYSHEV_QUADRATIC, "v1-exact"),
         ("V2 adaptive (tol 1e-3)", "v2", 1e-3, "nlerp"), ("S3 symmetric root", "s3", N.S3_EXACT, "nlerp"),
         ("S3 Chebyshev root", "s3", N.S3_CHEBYSHEV, "nlerp"))


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _reference(kind, nl, nr, m):
    t = np.arange(m + 1)[:, None] / m
    if kind == "nlerp":
        return _unit((1 - t) * nl + t * nr)
    if kind == "slerp":
        psi = math.acos(np.clip(nl @ nr, -1, 1))
        nk = _unit(nr - nl * (nl @ nr))
        return nl * np.cos(t * psi) + nk * np.sin(t * psi)
    if kind == "v3-direct":
        return trace_span("v3", nl, nr, m, 0.0)
    return trace_span("v1", nl, nr, m, 0.0)


def _angle_deg(a, b):
    """Max angle between corresponding rows, by atan2(|a x b|, a.b) (exact near 0)."""
    a = a.astype(np.float64)
    b = b.astype(np.float64)
    cross = np.linalg.norm(np.cross(a, b), axis=1)
    return float(np.degrees(np.arctan2(cross, (a * b).sum(1))).max())


def error_growth(psi_deg: float = 30.0) -> pd.DataFrame:
    """Max angle (degrees) between each strategy's normals and the exact ones it approximates, per
    build (float64, float32) and span length of :data:`LENGTHS`, end normals ``psi_deg`` apart
    (inf where an output is not finite)."""
    nl = np.array([0.0, 0.0, 1.0])
    nr = np.array([math.sin(math.radians(psi_deg)), 0.0, math.cos(math.radians(psi_deg))])
    rows = []
    for label, s, p, ref_kind in CASES:
        for dtype in ("float64", "float32"):
            row = {"method": label, "dtype": dtype}
            for m in LENGTHS:
                ref = _reference(ref_kind, nl, nr, m)
                n = trace_span(s, nl, nr, m, p, dtype)
                row[f"m={m}"] = _angle_deg(n, ref)
                if not np.isfinite(n).all():
                    row[f"m={m}"] = math.inf
            rows.append(row)
    return pd.DataFrame(rows).set_index(["method", "dtype"])


def extreme_cases() -> pd.DataFrame:
    """Per strategy and build: whether every output is finite on the extreme end-normal pairs and
    span lengths of the module docstring, and the largest component magnitude."""
    nl = _unit(np.array([0.1, 0.2, 1.0]))
    cases = {"equal": (nl, nl), "nearly equal": (nl, _unit(nl + 1e-9)),
             "nearly opposite": (nl, _unit(-nl + 1e-7)), "opposite": (nl, -nl),
             "back-facing": (_unit(np.array([0, 0, -1.0])), _unit(np.array([0.1, 0, -1.0])))}
    rows = []
    for s in STRATEGIES:
        for dtype in ("float64", "float32"):
            ok = True
            worst = 0.0
            for a, b in cases.values():
                for p in (0.0, 1.0, 2.0):
                    for m in (0, 1, 5, 4096):
                        n = trace_span(s, a, b, m, p, dtype)
                        ok &= bool(np.isfinite(n).all())
                        worst = max(worst, float(np.abs(n).max()))
            rows.append({"strategy": s, "dtype": dtype, "all finite": ok, "max |component|": worst})
    return pd.DataFrame(rows).set_index(["strategy", "dtype"])
