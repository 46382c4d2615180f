"""Work and speed of the texture methods (chapter 4): counted operations, holes, timings.

Operation counts come from the counting build of :mod:`renderer.texture.uv_kernels`
(``COUNT = True``: every division, multiplication and addition on texture coordinates adds
to a counter as it executes), run on the textured corpus scenes. Per method and scene:
divisions, multiplications, additions per pixel walked (``P``: pixels of the spans) and per
span (``U``), per-triangle set-up, lines of constant depth, and for ``tex-constant-z`` the
holes (visible pixels no line reached) and doubles (extra visits).

Speed venues, both single-threaded compiled kernels, rounds interleaved across the methods
in one process (:mod:`evaluation.timing`), median with its 95 % interval:

- ``uv``: the method's own pass alone, texture coordinates of every visible pixel;
- ``texturing``: that pass and the texel fetch (``lighting = none``, ``kd T(u, v)`` per
  pixel): the texturing of the scene's triangles, the thesis's "texturing of a triangle";
- ``render``: the lit shading pass the runner times (per-pixel Phong x texture).
"""
from __future__ import annotations

import time

import numpy as np
import pandas as pd

from shadebench.evaluation.timing import bootstrap_interval, calibration_job, interleaved, median_ratio

from shadebench.evaluation.stored import stored
from shadebench.renderer.texture.uv_pass import counting_module, run_kernel
from shadebench.evaluation.runner.frames import scaled_budget_s

TEXTURED_SCENES = ("checker-plane", "textured-cube", "textured-sphere")
# (label, kernel, extra arguments)
CONFIGS = (("tex-affine", "affine_kernel", ()),
           ("tex-subdivide[k=8]", "subdivide_kernel", (8,)),
           ("tex-subdivide[k=16]", "subdivide_kernel", (16,)),
           ("tex-subdivide[k=32]", "subdivide_kernel", (32,)),
           ("tex-perspective", "perspective_kernel", ()),
           ("tex-heckbert", "heckbert_kernel", ()),
           ("tex-cross-ratio", "cross_ratio_kernel", ()),
           ("tex-constant-z", "constant_z_kernel", (True,)),
           ("tex-constant-z[fixed=False]", "constant_z_kernel", (False,)))


def _prep(name, quick):
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import prepare
    return prepare(get_scene(name, quick))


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
        for label, kernel, extra in CONFIGS:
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


@stored("texturing-benchmark")
def texturing_benchmark(quick: bool = True, repeats: int = 9, scenes=TEXTURED_SCENES,
                        configs=CONFIGS, venues=("uv", "texturing", "render"),
                        target_ms: float | None = None) -> pd.DataFrame:
    """Median ms per pass with its 95 % interval per (scene, venue, method); the methods
    timed in interleaved rotated rounds (:func:`shadebench.evaluation.timing.interleaved`, at
    least ``repeats``, until every median is known to +-2 % or 20 s have passed), each
    measurement a loop of passes sized to about ``target_ms`` (default 5 ms quick, 20 ms
    full)."""
    target_ms = target_ms or (5.0 if quick else 20.0)
    rows = []
    for name in scenes:
        prep = _prep(name, quick)
        r = prep.raster
        for venue in venues:
            lighting = "phong" if venue == "render" else "none"
            kw = {"shade": venue != "uv"}
            out = np.zeros((r.height, r.width, 3))
            runs = [(label, kernel, extra) for label, kernel, extra in configs]
            for _, kernel, extra in runs:  # compile / load, warm up
                run_kernel(kernel, prep.scene, r, out, lighting, extra=extra, **kw)
                run_kernel(kernel, prep.scene, r, out, lighting, extra=extra, **kw)
            reps = {}
            for label, kernel, extra in runs:  # calls per measurement: about target_ms
                t0 = time.perf_counter()
                run_kernel(kernel, prep.scene, r, out, lighting, extra=extra, **kw)
                one = max(time.perf_counter() - t0, 1e-6)
                reps[label] = max(1, int(round(target_ms * 1e-3 / one)))
            def job(kernel, extra, n):
                def go():
                    for _ in range(n):
                        run_kernel(kernel, prep.scene, r, out, lighting, extra=extra, **kw)
                return go
            t = interleaved({label: job(kernel, extra, reps[label]) for label, kernel, extra in runs},
                            (), min_rounds=repeats, max_rounds=6 * repeats + 1, precision=0.02,
                            budget_s=scaled_budget_s(20.0), warmup=0, calibration=calibration_job())
            for label, _, _ in runs:
                ms = np.array(t.times[label]) * 1e3 / reps[label]
                med, lo, hi = bootstrap_interval(ms)
                rows.append({"scene": name, "venue": venue, "method": label, "time_ms": med,
                             "time_ms_low": lo, "time_ms_high": hi, "times": ms.tolist(),
                             "timing_noise": t.noise})
    return pd.DataFrame(rows)


def time_ratio(df: pd.DataFrame, slow: str, fast: str, venue: str) -> tuple[float, tuple, list]:
    """Median over scenes of per-scene ratios ``median(slow) / median(fast)`` (each within
    one interleaved run), its 95 % interval (:func:`shadebench.evaluation.timing.median_ratio`),
    and the per-scene ratios."""
    pairs = []
    for name, g in df[df.venue == venue].groupby("scene"):
        pairs.append((g[g.method == slow].times.iloc[0], g[g.method == fast].times.iloc[0]))
    med, lo, hi = median_ratio(pairs)
    return med, (lo, hi), [float(np.median(a) / np.median(b)) for a, b in pairs]
