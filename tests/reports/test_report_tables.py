"""Report tables: 3 significant digits, log-scale colours, a missing pair shown as '-', a
non-finite result as 'n/a' on grey (never as a good number), wide Markdown tables split."""
import math

import numpy as np
import pandas as pd

from shadebench.reports import tables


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
    """The performance section's target line (issue 21): float64 phong no slower than the
    faster llvmpipe shader; synthetic ratios just below, at and above 1, with intervals."""
    from shadebench.reports.performance import frame_target_line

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
