"""Measured regression bounds: per method and per scene, about 1.5 times the error a measured
run gave, so that doubling a method's error on any one scene fails its conformance check.

``renderer/bounds.json`` is written by ``python scripts/generate_bounds.py`` from a run of
every registered method on the corpus (frame methods: NMSE against the ``local`` reference;
primitive methods: RMS coverage error against the exact coverage), and committed with that
run's commit, date, machine and libraries. A bound is

    bound = max(FACTOR * measured, FLOOR)

with ``FLOOR`` the float-rounding level of the metric (a method that matches the reference
to rounding gets the floor, not 1.5 times its rounding noise). These are not the bounds a
method is designed to meet (``nmse_bound`` at registration, e.g. the thesis's 0.00025): they
say how far today's error may drift before a check fails. After an intended change of a
method's error, regenerate the file and commit it with the change.
"""
from __future__ import annotations

import json
import math
from functools import lru_cache
from pathlib import Path

BOUNDS_FILE = Path(__file__).with_name("bounds.json")
FACTOR = 1.5
FLOOR = {"nmse": 1e-11, "rms_coverage_error": 1e-12}  # the rounding level of each metric:
# the references are float32 (llvm_ad_rgb): phong, exact to them, measures NMSE 1e-14-5e-13
CORPORA = ("quick", "full")


def corpus_name(quick: bool) -> str:
    """``quick`` (the 128x128 corpus the test suite runs) or ``full`` (512x512)."""
    return "quick" if quick else "full"


def bound_of(measured: float, metric: str = "nmse") -> float:
    """The regression bound for a measured error: ``max(FACTOR * measured, FLOOR[metric])``;
    NaN for a non-finite measurement (a failed pair has no bound)."""
    m = float(measured)
    if not math.isfinite(m):
        return float("nan")
    return max(FACTOR * m, FLOOR[metric])


@lru_cache(maxsize=1)
def _table(path: str) -> dict:
    p = Path(path)
    if not p.exists():
        return {}
    return json.loads(p.read_text())


def measured_bound(label: str, scene: str, quick: bool, path: Path = BOUNDS_FILE) -> dict | None:
    """``{"metric", "measured", "bound"}`` of method ``label`` on ``scene`` in the quick or
    full corpus, or None when the file has none for the pair."""
    entry = _table(str(path)).get(corpus_name(quick), {}).get(label, {}).get(scene)
    return dict(entry) if entry else None


def provenance(path: Path = BOUNDS_FILE) -> dict:
    """Where the bounds came from: commit, date, machine, libraries, command."""
    return dict(_table(str(path)).get("measured", {}))
