"""Report tables: 3 significant digits, log-scale colours, a missing pair shown as '-', a
non-finite result as 'n/a' on grey (never as a good number), wide Markdown tables split."""
import math

import numpy as np
import pandas as pd

from shadebench.reporting import tables


def test_html_table_formats_colours_and_flags_bad_values():
    df = pd.DataFrame({"s1": [1.23456e-5, float("nan")], "s2": [math.inf, 0.5]}, index=["a", "b"])
    html = tables.html_table(df, fmt=lambda v: f"{v:.2e}", colour=tables.nmse_colour)
    assert ">1.23e-05<" in html and "class='na' data-v=''>-<" in html
    assert "class='bad'" in html and ">n/a<" in html
    assert "class='t sortable'" in html and "data-v='1.23456e-05'" in html
    # log scale centred on the thesis's 0.00025: small errors green, large red, distinct
    small, mid, large = (tables.nmse_colour(v) for v in (1e-9, 2.5e-4, 1e-1))
    assert len({small, mid, large}) == 3
    assert tables.speedup_colour(2.0) != tables.speedup_colour(0.5)
    assert tables.nmse_colour(float("nan")) == "" and tables.nmse_colour(0.0) == ""


def test_markdown_tables_are_split_for_a_code_host():
    df = pd.DataFrame(np.arange(20.0).reshape(2, 10), index=["m1", "m2"],
                      columns=[f"scene{i}" for i in range(10)])
    md = tables.md_table(df, max_columns=4)
    blocks = md.split("\n\n")
    assert len(blocks) == 3 and all(b.splitlines()[0].startswith("| method |") for b in blocks)
    assert "| m2 | 18.0 | 19.0 |" in blocks[-1]


def test_frame_target_line_says_met_only_at_or_below_one():
    """The performance section's target line: float64 phong no slower than the
    faster llvmpipe shader; synthetic ratios just below, at and above 1, with intervals."""
    from shadebench.reporting.performance import frame_target_line

    def res(r, lo, hi, f32=None):
        out = {"headline": {"ratio": r, "low": lo, "high": hi, "vs": "gl"}, "ratios": {}}
        if f32:
            out["ratios"]["shadebench phong[dtype=float32]"] = {"gl": dict(zip(("ratio", "low", "high"), f32))}
        return out
    line = frame_target_line({"a": res(0.99, 0.95, 0.999), "b": res(1.0, 0.98, 1.02),
                              "c": res(1.01, 0.99, 1.05), "d": res(1.2, 1.1, 1.3, (0.9, 0.8, 1.0))})
    assert "a: met, 0.990 (whole interval <= 1)" in line
    assert "b: met, 1.000 (its interval reaches above 1)" in line
    assert "c: NOT met, 1.010 (its interval reaches below 1)" in line
    assert "d: NOT met, 1.200 (whole interval above 1); float32 `phong` (exact powf) 0.900" in line


def test_performance_section_reads_the_engine_timed_frame_and_glsl_results(monkeypatch, tmp_path):
    """The performance section's frame and GLSL tables from synthetic engine results: ms and
    intervals as the venue computed them, no alone-time column, the run's description, and the
    GLSL table's frame ms per scene the engine's per-job figure, its ratios glsl_ratio's."""
    from shadebench.evaluation.benchmarks import frame
    from shadebench.evaluation.timing.engine import job_estimate, look_level
    from shadebench.reporting import performance
    from shadebench.renderer.glsl import GLSL_BASELINE, GLSL_SPECULAR
    rng = np.random.default_rng(0)
    labels = ("shadebench phong", "shadebench phong[dtype=float32]", "llvmpipe glsl-b0",
              "llvmpipe glsl-b0 specialised")

    def frame_result(sc, k):
        rows = [{"venue": lb.split()[0], "label": lb, "threads": 1, "median_ms": 2.0 + i + k,
                 "low_ms": 1.9 + i + k, "high_ms": 2.1 + i + k, "first_call_ms": 50.0, "nmse": 1e-6,
                 "coverage_mismatch": 0} for i, lb in enumerate(labels)]
        ratios = {sb: {g: {"ratio": 0.5 + 0.1 * k, "low": 0.45, "high": 0.61} for g in labels[2:]}
                  for sb in labels[:2]}
        return {"scene": sc, "rows": rows, "ratios": ratios, "gl_renderer": "llvmpipe (test)", "block": 16,
                "discard": 8, "processes": 4, "environment": {}, "timing": f"engine run of {sc}",
                "headline": {"shadebench": labels[0], "vs": labels[3], **ratios[labels[0]][labels[3]]}}
    frames = {sc: frame_result(sc, k) for k, sc in enumerate(performance.FRAME_SCENES)}
    funcs = [GLSL_BASELINE, *GLSL_SPECULAR]
    glsl = {sc: {f: [list((1.0 + 0.1 * i) * rng.uniform(0.95, 1.05, 12)) for _ in range(3)]
                 for i, f in enumerate(funcs)} for sc in frame.RENDER_SCENES}
    stored = {"frames": frames, "big": {"rows": [{"subdivisions": 5, "raster ms": 1.0}], "refusal": "no"},
              "skips": {"rows": [{"scene": "x", "phong shading ms": 1.0, "time / corpus": 1.0}]}}
    monkeypatch.setattr(performance, "_cached", lambda name, quick, make, log: stored[name])
    monkeypatch.setattr(frame, "glsl_specular_benchmark_cached", lambda quick: (glsl, "llvmpipe (test)"))
    monkeypatch.setattr(frame, "glsl_timing", lambda quick: "glsl engine run")
    md, _ = performance.build(tmp_path, True, {}, log=lambda *_: None)
    text = "\n".join(md)
    assert "alone" not in text and "of_medians" not in text and "ratio of medians" not in text
    assert "Timing: sphere-med: engine run of sphere-med; sphere-high: engine run of sphere-high." in text
    assert "| sphere-med | shadebench phong | 2.00 | 1.90-2.10 | 50 | 1.00e-06 | 0 |" in text
    assert "| sphere-high | shadebench phong | llvmpipe glsl-b0 specialised | 0.600 | 0.450-0.610 |" in text
    assert "sphere-med: 0.500 (95 % 0.450-0.610) against llvmpipe glsl-b0 specialised" in text
    assert "Timing: glsl engine run." in text
    b1 = next(line for line in md if line.startswith("| b1 |"))
    cells = [c.strip() for c in b1.strip("|").split("|")]
    want = [format(job_estimate(glsl[sc]["b1"], look_level()).value, ".2f") for sc in frame.RENDER_SCENES]
    r = frame.glsl_ratio(glsl, "b1", "b7")
    assert cells[1:1 + len(want)] == want
    assert cells[1 + len(want)] == format(r["median"], ".2f") and cells[-1] == f"{r['low']:.2f}-{r['high']:.2f}"
