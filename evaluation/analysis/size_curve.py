"""Speed-up and NMSE against triangle size: the thesis's speed figures are for "an
average triangle"; how a method compares with ``phong`` depends on how many pixels a span
has, since the span methods pay a set-up per span and save per pixel.

The grid: icospheres of four densities (20 triangles, then ``sphere-low``, ``sphere-med``,
``sphere-high``) at several resolutions, so that the mean span length (``pixels_per_span`` of the runner's
records) runs from about 2 to about 200 pixels. Every grid point is one
:func:`shadebench.evaluation.sweep.run_task` (on ``dask.distributed``, one worker: the timed
work runs alone), so its fresh methods, with the floor ``flat``, are timed with ``phong`` in one
run of the measurement engine (a cached record keeps its own run); a point's speed-up is the
engine's estimate ``t(phong) / t(method)`` of the method's run with its 95 % interval over the
timing processes (:func:`shadebench.evaluation.runner.records.speedup`).

:func:`reached_at` reads a curve: the smallest span length at which the thesis's figure is
reached (linear interpolation in log(pixels per span)), or, if never, the largest speed-up
measured (the curve's end, the asymptote as far as the grid shows it).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from shadebench.evaluation.analysis.op_counts import counted_methods
from shadebench.evaluation.stored import stored

COARSE = "sphere-coarse"  # sphere-low's icosphere without subdivision (20 triangles)
GRID = {COARSE: (512, 1024, 2048), "sphere-low": (256, 512, 1024, 2048),
        "sphere-med": (256, 512, 1024, 2048), "sphere-high": (128, 256, 512, 1024)}
QUICK_GRID = {"sphere-low": (64, 256), "sphere-med": (64, 256), "sphere-high": (64, 128)}


def _scene(name: str, quick: bool):
    import dataclasses
    from shadebench.core.corpus import get_scene
    if name != COARSE:
        return get_scene(name, quick)
    low = get_scene("sphere-low", quick)
    objs = tuple(dataclasses.replace(o, geometry={**o.geometry, "subdivisions": 0}) for o in low.objects)
    return dataclasses.replace(low, name=COARSE, objects=objs,
                               description="sphere-low's icosphere, not subdivided (20 triangles)")


def tasks(quick: bool = False, methods=None, repeats: int | None = None):
    """The sweep's tasks: one per (scene, resolution), every method in each (default: the
    methods whose operations are counted, :func:`counted_methods`); scored without SSIM (the
    curve reads NMSE and speed; SSIM is most of a large frame's scoring)."""
    import dataclasses

    from shadebench.evaluation.runner.frames import default_repeats
    from shadebench.evaluation.sweep import grid
    out = []
    for name, resolutions in (QUICK_GRID if quick else GRID).items():
        out += grid(list(methods or counted_methods()), [_scene(name, quick)], resolutions=list(resolutions),
                    repeats=repeats or default_repeats(quick), run="size-curve")
    return [dataclasses.replace(t, with_ssim=False) for t in out]


@stored("size-curve")
def size_curve(quick: bool = False, methods: tuple | None = None, workers: int = 1) -> pd.DataFrame:
    """Rows: task, scene, resolution, method, pixels_per_span, speedup (vs phong, same run),
    speedup_low, speedup_high, ceiling (phong / flat), nmse, time_ms, status."""
    from shadebench.evaluation.runner.records import speedup
    from shadebench.evaluation.sweep import run_sweep
    recs = run_sweep(tasks(quick, methods), workers=workers, log=lambda *_: None)
    rows = []
    by_task: dict = {}
    for r in recs:
        by_task.setdefault(r["task"], {})[r["method"]] = r
    for task, group in by_task.items():
        base, floor = group.get("phong"), group.get("flat")
        for label, r in group.items():
            ratio, lo, hi = speedup(base, r) if base else (math.nan,) * 3
            rows.append({"task": task, "scene": task.split("@")[0], "resolution": r["resolution"][0],
                         "method": label, "pixels_per_span": r.get("pixels_per_span", math.nan),
                         "speedup": ratio, "speedup_low": lo, "speedup_high": hi,
                         "ceiling": speedup(base, floor)[0] if base and floor else math.nan,
                         "nmse": r["nmse"], "time_ms": r["time_ms"], "status": r["status"]})
    return pd.DataFrame(rows).sort_values(["method", "pixels_per_span"]).reset_index(drop=True)


def reached_at(curve: pd.DataFrame, method: str, figure: float) -> dict:
    """Where ``method``'s speed-up reaches ``figure`` along the curve: ``{"reached": True,
    "pixels_per_span": p}`` (interpolated in log p), or ``{"reached": False, "best": s,
    "at_pixels_per_span": p}`` (the largest speed-up measured and where).

    >>> c = pd.DataFrame({"method": ["m"] * 3, "pixels_per_span": [4.0, 16.0, 64.0],
    ...                   "speedup": [1.0, 2.0, 3.0], "status": ["ok"] * 3})
    >>> round(reached_at(c, "m", 2.5)["pixels_per_span"], 6)
    32.0
    >>> reached_at(c, "m", 5.0)["reached"]
    False
    """
    sel = curve[(curve.method == method) & (curve.status == "ok")].sort_values("pixels_per_span")
    p, s = sel.pixels_per_span.to_numpy(float), sel.speedup.to_numpy(float)
    ok = np.isfinite(p) & np.isfinite(s)
    p, s = p[ok], s[ok]
    if not p.size:
        return {"reached": False, "best": math.nan, "at_pixels_per_span": math.nan}
    hit = np.nonzero(s >= figure)[0]
    if hit.size:
        i = hit[0]
        if i == 0:
            return {"reached": True, "pixels_per_span": float(p[0])}
        f = (figure - s[i - 1]) / (s[i] - s[i - 1])
        return {"reached": True,
                "pixels_per_span": float(math.exp(math.log(p[i - 1]) + f * (math.log(p[i]) - math.log(p[i - 1]))))}
    j = int(np.argmax(s))
    return {"reached": False, "best": float(s[j]), "at_pixels_per_span": float(p[j])}


def curve_of(curve: pd.DataFrame, method: str) -> list[dict]:
    """``method``'s points (pixels per span, speed-up with interval, ceiling, NMSE), for a
    claim's detail."""
    sel = curve[curve.method == method].sort_values("pixels_per_span")
    return [{"task": r.task, "pixels_per_span": round(float(r.pixels_per_span), 2),
             "speedup": round(float(r.speedup), 3),
             "interval_95": [round(float(r.speedup_low), 3), round(float(r.speedup_high), 3)],
             "ceiling": round(float(r.ceiling), 3), "nmse": float(f"{r.nmse:.3g}")}
            for r in sel.itertuples()]


def plot(curve: pd.DataFrame, methods, path, title: str = "") -> None:
    """Speed-up against pixels per span (log x), one line per method, with intervals and the
    venue's ceiling (phong / flat) as a dashed line."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for m in methods:
        sel = curve[(curve.method == m) & (curve.status == "ok")].sort_values("pixels_per_span")
        if sel.empty:
            continue
        ax.errorbar(sel.pixels_per_span, sel.speedup,
                    yerr=[sel.speedup - sel.speedup_low, sel.speedup_high - sel.speedup],
                    marker="o", ms=3, capsize=2, label=m)
    ceil = curve[curve.method == "phong"].sort_values("pixels_per_span")
    ax.plot(ceil.pixels_per_span, ceil.ceiling, "k--", lw=1, label="ceiling (phong / flat)")
    ax.axhline(1.0, color="grey", lw=0.6)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("mean pixels per span")
    ax.set_ylabel("time(phong) / time(method)")
    ax.set_title(title)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
