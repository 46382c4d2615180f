"""Work and speed of the texture methods (chapter 4): counted operations, holes, timings.

Operation counts come from the counting build of :mod:`renderer.texture.uv_kernels`
(``COUNT = True``: every division, multiplication and addition on texture coordinates adds
to a counter as it executes), run on the textured corpus scenes. Per method and scene:
divisions, multiplications, additions per pixel walked (``P``: pixels of the spans) and per
span (``U``), per-triangle set-up, lines of constant depth, and for ``tex-constant-z`` the
holes (visible pixels no line reached) and doubles (extra visits).

Speed venues, both single-threaded compiled kernels, timed by the measurement engine
(:mod:`evaluation.timing.engine`, :func:`evaluation.benchmarks.venue.venue_runs`): every
(scene, venue, method) is one job of one comparison, built in each of the report's fresh
timing processes and timed there in rounds of random order, until every ratio the claims
read (``read``, the claims' pairs) is known to :data:`PRECISION` and every deciding figure is decided,
or the budget is spent:

- ``uv``: the method's own pass alone, texture coordinates of every visible pixel;
- ``texturing``: that pass and the texel fetch (``lighting = none``, ``kd T(u, v)`` per
  pixel): the texturing of the scene's triangles, the thesis's "texturing of a triangle";
- ``render``: the lit shading pass the runner times (per-pixel Phong x texture).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from shadebench.evaluation.stored import stored
from shadebench.renderer.texture.uv_pass import counting_module, run_kernel
from shadebench.evaluation.runner.frames import scaled_budget_s

TEXTURED_SCENES = ("checker-plane", "textured-cube", "textured-sphere")
VENUES = ("uv", "texturing", "render")
PRECISION = 0.03  # half-width of each read ratio's interval, relative
BUDGET_S = 15.0  # timed seconds at the default timing budget (scaled_budget_s)


def _prep(name, quick):
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import prepare
    return prepare(get_scene(name, quick))


def uv_configs() -> tuple:
    """(label, kernel, extra arguments) of every registered method that names its kernel of
    :mod:`renderer.texture.uv_kernels` (``shade.uv_kernel``, renderer/methods/texture.py), at
    its defaults and at each of its ``variants``, in registration order."""
    from shadebench.renderer.registry import methods
    out = []
    for m in methods().values():
        kernel, names = getattr(m.shade, "uv_kernel", (None, ()))
        for params in ({}, *m.variants) if kernel else ():
            shown = m.with_params(**params)
            out.append((shown.label, kernel, tuple(shown.params[k] for k in names)))
    return tuple(out)


@stored("texture-operation-counts")
def operation_table(quick: bool = True, scenes=TEXTURED_SCENES) -> pd.DataFrame:
    """Counted divisions, multiplications and additions of every texture method per textured scene
    (per pixel, per span, totals), its lines of constant depth, and holes and doubled pixels where
    the kernel reports visits; stored like the other analyses."""
    mod = counting_module()
    rows = []
    for name in scenes:
        prep = _prep(name, quick)
        r = prep.raster
        pixels = int(np.maximum(r.span_x1 - r.span_x0 + 1, 0).sum())
        spans = int((r.span_x1 >= r.span_x0).sum())
        tris = int((np.diff(r.span_start) > 0).sum())
        visible = r.ids >= 0
        for label, kernel, extra in uv_configs():
            out = np.zeros((r.height, r.width, 3))
            ops, visits, _ = run_kernel(kernel, prep.scene, r, out, "none", module=mod, extra=extra)
            total = ops[0:3] + ops[3:6] + ops[6:9]
            rec = {"scene": name, "method": label, "pixels": pixels, "spans": spans,
                   "triangles": tris,
                   "div_per_pixel": total[0] / pixels, "mul_per_pixel": total[1] / pixels,
                   "add_per_pixel": total[2] / pixels,
                   "div_inner_per_pixel": ops[0] / pixels,
                   "div_per_span": ops[3] / spans, "mul_per_span": ops[4] / spans,
                   "add_per_span": ops[5] / spans,
                   "div_total": int(total[0]), "mul_total": int(total[1]),
                   "add_total": int(total[2]), "lines": int(ops[9]),
                   "div_pixel_total": int(ops[0]), "div_span_total": int(ops[3]),
                   "div_triangle_total": int(ops[6])}
            if visits is not None:
                rec["holes"] = int((visible & (visits == 0)).sum())
                rec["doubles"] = int(np.maximum(visits - 1, 0).sum())
            rows.append(rec)
    return pd.DataFrame(rows)


def job_name(scene: str, venue: str, method: str) -> str:
    """The engine's name of the job timing ``method`` on ``scene`` in ``venue``."""
    return f"{scene}|{venue}|{method}"


def texturing_jobs(quick: bool, scenes: tuple, configs: tuple, venues: tuple, target_ms: float) -> dict:
    """The builder of :func:`texturing_benchmark`, run in each timing process: the textured
    scenes prepared here, and per (scene, venue, method) one job of ``n`` passes of the
    method's kernel (``n`` sized here to about ``target_ms``; ``units = n``: the engine
    reports seconds per pass)."""
    from shadebench.evaluation.timing import calibrate_reps
    jobs = {}
    for name in scenes:
        prep = _prep(name, quick)
        r = prep.raster
        for venue in venues:
            lighting = "phong" if venue == "render" else "none"
            out = np.zeros((r.height, r.width, 3))  # shared by the venue's methods, as a frame buffer

            def passes(n, kernel, extra, lighting=lighting, out=out, prep=prep, shade=venue != "uv"):
                for _ in range(n):
                    run_kernel(kernel, prep.scene, prep.raster, out, lighting, extra=extra, shade=shade)
            for label, kernel, extra in configs:
                n = calibrate_reps(lambda k, kernel=kernel, extra=extra: passes(k, kernel, extra),
                                   target_ms * 1e-3)

                def job(n=n, kernel=kernel, extra=extra, passes=passes):
                    passes(n, kernel, extra)
                job.units = n
                jobs[job_name(name, venue, label)] = job
    return jobs


def read_pairs(scenes, configs, venues, read) -> list:
    """(baseline job, method job) of every ratio ``read`` ((baseline, method, venues) triples)
    among ``configs``, ``venues`` and ``scenes``."""
    labels = {c[0] for c in configs}
    return [(job_name(s, v, a), job_name(s, v, b)) for a, b, vs in read if {a, b} <= labels
            for v in vs if v in venues for s in scenes]


@stored("texturing-benchmark")
def texturing_benchmark(quick: bool = True, scenes=TEXTURED_SCENES, configs=None, venues=VENUES,
                        target_ms: float | None = None, deciding: tuple = (), read: tuple = ()) -> pd.DataFrame:
    """Ms per pass of every (scene, venue, method) of ``configs`` (default :func:`uv_configs`),
    timed together by the measurement engine in the report's timing processes
    (:func:`texturing_jobs`), each measurement a loop of passes sized to about ``target_ms``
    (default 5 ms): until every ratio ``read`` ((baseline, method, venues) triples: the pairs
    the claims read) is known to +-:data:`PRECISION` and every ``deciding`` figure
    ``(baseline, method, venue, aggregate, T)`` (aggregate ``"sum"`` or ``"median"`` over the
    scenes) has its interval clear of T and 1, or :data:`BUDGET_S` (scaled,
    :func:`evaluation.runner.frames.scaled_budget_s`) is spent.

    Rows: scene, venue, method, ``time_ms`` / ``time_ms_low`` / ``time_ms_high`` (the engine's
    per-job figure, :func:`evaluation.timing.engine.job_estimate`: the geometric mean over the
    processes of each process's median, a Student-t interval over the processes), ``times_ms``
    (per process, the rounds the estimates rest on, ms per pass: every job's round ``r`` of a
    process is the same round), ``rounds`` (per process), ``timing_processes``,
    ``timing_stopped``, ``timing_noise`` (the worst process's calibration IQR / median).
    ``attrs``: ``timing`` (how it was timed, :meth:`~evaluation.timing.engine.Result.describe`),
    ``seed``, ``processes``, ``stopped``, ``precision``, ``budget_s``, ``figures`` (each
    ``deciding`` figure's (estimate, low, high) at the last look)."""
    from shadebench.evaluation.benchmarks.venue import venue_runs
    from shadebench.evaluation.timing.engine import Figure, job_estimate, look_level
    target_ms = target_ms or 5.0
    configs = uv_configs() if configs is None else configs
    args = (bool(quick), tuple(scenes), tuple(tuple(c) for c in configs), tuple(venues), float(target_ms))
    figures = tuple(Figure(f"{a} / {b}, {v}, {agg} over the scenes",
                           tuple((job_name(s, v, a), job_name(s, v, b)) for s in scenes), agg, float(t))
                    for a, b, v, agg, t in deciding)
    budget = scaled_budget_s(BUDGET_S)
    runs, res = venue_runs("texturing", "shadebench.evaluation.analysis.texture_costs:texturing_jobs", args,
                           read_pairs(scenes, configs, venues, read), PRECISION, budget, figures=figures)
    if res.failures:
        raise RuntimeError("texturing benchmark: " + "; ".join(f"{k}: {v}" for k, v in res.failures.items()))
    level = look_level()
    noise = max((r["noise"] for r in runs if r["noise"] == r["noise"]), default=math.nan)
    rows = []
    for name in scenes:
        for venue in venues:
            for label, _, _ in configs:
                ms = [[1e3 * x for x in r["times"][job_name(name, venue, label)]] for r in runs]
                t = job_estimate(ms, level)
                rows.append({"scene": name, "venue": venue, "method": label, "time_ms": t.value,
                             "time_ms_low": t.low, "time_ms_high": t.high, "times_ms": ms,
                             "rounds": min((len(v) for v in ms), default=0), "timing_processes": len(runs),
                             "timing_stopped": res.stopped, "timing_noise": noise})
    df = pd.DataFrame(rows)
    df.attrs.update(timing=res.describe(), seed=res.seed, processes=len(runs), stopped=res.stopped,
                    precision=PRECISION, budget_s=budget,
                    figures={f.name: res.figures[f.name].as_tuple() for f in figures if f.name in res.figures})
    return df


def time_ratio(df: pd.DataFrame, slow: str, fast: str, venue: str,
               aggregate: str = "median") -> tuple[float, tuple, list]:
    """``t(slow) / t(fast)`` over the scenes of ``df`` (:func:`texturing_benchmark`) in
    ``venue``, by the engine's estimator on the rounds of its one run
    (:func:`evaluation.timing.engine.estimate_over`): ``aggregate`` ``"median"`` (the median
    of the per-scene ratios) or ``"sum"`` (each round's times summed over the scenes: the
    average triangle), with its interval at the engine's look level, and the per-scene
    ratios (:func:`evaluation.timing.engine.estimate`)."""
    from shadebench.evaluation.timing.engine import estimate, estimate_over, look_level
    level = look_level()
    groups = []
    for _, g in df[df.venue == venue].groupby("scene"):
        groups.append(list(zip(g[g.method == slow].times_ms.iloc[0], g[g.method == fast].times_ms.iloc[0])))
    e = estimate_over(groups, aggregate, level)
    return e.value, (e.low, e.high), [estimate(g, level).value for g in groups]
