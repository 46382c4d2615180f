"""V2's tolerance, chosen from rendered images only.

V2 (adaptive normalisation, the registered method ``v2-adaptive``) renormalises a span's
interpolated normal only when its unit-length deviation exceeds a tolerance (the method's
``param_value``). The tolerance the normals-only venue times
(:func:`evaluation.benchmarks.specular_speed.normals_benchmark`'s ``v2_tolerance``) is chosen
here, never from timings: ``v2-adaptive`` is rendered at every tolerance of the ladder
:data:`TOLERANCES` (fixed before anything is measured) on each scene of :data:`SCENES`,
untimed (``score(..., repeats=0)``), and its NMSE against the Mitsuba ``local`` reference
read (:mod:`evaluation.metrics`, over the pixels covered in both images). The choice is
the loosest (largest) tolerance of the ladder whose NMSE is ``<= LIMIT`` on every scene
(:func:`loosest_tolerance`); a NaN NMSE (a failed or missing frame) never passes.
"""
from __future__ import annotations

import functools

TOLERANCES = (1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1)  # the ladder, tightest first
SCENES = ("sphere-med", "bumpy", "torus")  # the corpus's medium-detail objects
LIMIT = 2.5e-4  # the thesis's NMSE for realistic graphics (visual identity)
METHOD = "v2-adaptive"


def _passes(nmse_by_scene: dict, limit: float) -> bool:
    """Every scene's NMSE is a number ``<= limit`` (NaN fails; no scene at all fails)."""
    values = list(nmse_by_scene.values())
    return bool(values) and all(v is not None and v <= limit for v in values)


def loosest_tolerance(nmse_by_tol: dict, limit: float = LIMIT) -> float:
    """The largest tolerance of ``nmse_by_tol`` (``{tol: {scene: nmse}}``) whose NMSE is
    ``<= limit`` on every one of its scenes, or NaN when none is. A NaN (or None) NMSE
    fails, and so does a tolerance with no scene. Tighter tolerances that fail do not
    matter: only the largest passing one is returned.

    >>> loosest_tolerance({1e-3: {"a": 1e-5}, 1e-2: {"a": 1e-4}, 1e-1: {"a": 1e-3}}, 2.5e-4)
    0.01
    >>> loosest_tolerance({1e-3: {"a": float("nan")}}, 2.5e-4)
    nan
    """
    passing = [float(tol) for tol, by_scene in nmse_by_tol.items() if _passes(by_scene, limit)]
    return max(passing) if passing else float("nan")


@functools.lru_cache(maxsize=4)
def v2_tolerance(quick: bool = False) -> dict:
    """The tolerance of V2 chosen from images: ``v2-adaptive`` at every tolerance of
    :data:`TOLERANCES` on every scene of :data:`SCENES` (``quick``: the corpus's quick
    resolution), scored untimed against the Mitsuba ``local`` reference through
    :func:`evaluation.runner.frames.score` (records cached by the runner).

    Returns ``{"tolerance": loosest_tolerance(nmse, limit) (NaN if none passes),
    "nmse": {tol: {scene: NMSE}} (NaN for a failed frame), "limit": LIMIT, "scenes":
    SCENES, "ladder": TOLERANCES}``."""
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import score
    from shadebench.renderer.registry import get_method
    base = get_method(METHOD)
    methods = [base.with_params(param_value=float(tol)) for tol in TOLERANCES]
    recs = score(methods, [get_scene(s, quick) for s in SCENES], repeats=0, log=lambda *_: None)
    by_key = {(r["method"], r["scene"]): r for r in recs}
    nmse = {}
    for tol, m in zip(TOLERANCES, methods):
        nmse[tol] = {}
        for scene in SCENES:
            nmse[tol][scene] = _number((by_key.get((m.label, scene)) or {}).get("nmse"))
    return {"tolerance": loosest_tolerance(nmse, LIMIT), "nmse": nmse, "limit": LIMIT,
            "scenes": SCENES, "ladder": TOLERANCES}


def _number(v) -> float:
    """``v`` as a float; NaN for a missing or non-numeric value."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")
