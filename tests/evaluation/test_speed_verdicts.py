"""Speed verdicts read the runner's records: a claim's ratio is the engine's estimate on the
rounds of one timing run of the pair, the same as results.csv's speedup column; a new method
on a scene is timed against phong alone and no other record changes."""
import math

import numpy as np
import pytest

from shadebench.core.cache import cache_dir
from shadebench.core.corpus import get_scene
from shadebench.evaluation.runner.frames import score
from shadebench.evaluation.runner.records import speedup, with_speedups
from shadebench.renderer.registry import get_method


def _score(names, scenes, repeats=3):
    return score([get_method(n) for n in names], [get_scene(s, True) for s in scenes],
                 repeats=repeats, log=lambda *_: None)


def _files():
    return {p.name: p.read_bytes() for p in cache_dir("results").glob("*.json")}


def test_a_new_method_is_timed_against_phong_alone_and_no_other_record_changes():
    first = {r["method"]: r for r in _score(["phong", "flat"], ["sphere-low"])}
    assert first["phong"]["timing_run"] == first["flat"]["timing_run"]
    before = _files()
    second = {r["method"]: r for r in _score(["phong", "gouraud"], ["sphere-low"])}
    after = _files()
    assert {k: v for k, v in after.items() if k in before} == before  # nothing rewritten
    g = second["gouraud"]
    assert g["timing_run"] != first["phong"]["timing_run"] and second["phong"]["cached"]
    assert g["baseline"] == "phong" and len(g["baseline_times_ms"]) == len(g["times_ms"]) == g["timing_processes"] >= 2
    # its ratio is of its own run, whatever phong's record holds
    r, lo, hi = speedup(first["phong"], g)
    assert (r, lo, hi) == pytest.approx((g["speedup"], g["speedup_low"], g["speedup_high"]), rel=1e-12)
    assert lo <= r <= hi
    assert g["timing_stopped"] in ("decided", "budget", "last look")
    for rec in second.values():
        assert all(len(v) >= rec["rounds"] for v in rec["times_ms"])


def test_speedups_are_never_taken_across_runs():
    recs = _score(["phong", "flat"], ["torus"])
    a, b = recs
    r, lo, hi = speedup(a, b)
    assert lo <= r <= hi and r == pytest.approx(b["speedup"], rel=1e-12)
    assert np.isnan(speedup(a, dict(b, timing_run="another run", baseline="gouraud"))[0])
    assert np.isnan(speedup(a, dict(b, status="failed"))[0])
    rows = {r["method"]: r for r in with_speedups(recs)}
    assert rows["flat"]["speedup_low"] <= rows["flat"]["speedup"] <= rows["flat"]["speedup_high"]


@pytest.mark.xdist_group("quick-report")  # the session's one quick report, in its worker
@pytest.mark.parametrize("claim_id", ["C-S1", "C-SA2"])
def test_a_speed_claim_s_ratios_equal_the_records_of_results_csv(claim_id, quick_report):
    """Every (method, scene) pair the claim reads: its ratio is the speedup column of the
    report's results.csv (the engine's estimate of the pair's own run), the ceiling is flat's."""
    import json
    import pandas as pd
    from shadebench.evaluation.claims.shading_claims import FLOOR
    res = {r["id"]: r for r in json.loads((quick_report / "claims.json").read_text())}[claim_id]
    table = pd.read_csv(quick_report / "results.csv").set_index(["method", "scene"])
    scenes = list(res["measured"]["speedup"])
    method = {"C-S1": "s1-quadratic", "C-SA2": "sa-adaptive"}[claim_id]
    for s in scenes:
        assert res["measured"]["speedup"][s] == round(table.loc[(method, s), "speedup"], 3)
        assert res["measured"]["ceiling"][s] == round(table.loc[(FLOOR, s), "speedup"], 3)
        lo, hi = res["measured"]["interval_95"][s]
        assert lo <= res["measured"]["speedup"][s] <= hi
    lo, hi = res["interval_95"]
    assert lo <= res["headline"] <= hi
    assert "ceiling" in res["summary"] and "95 %" in res["summary"]


@pytest.mark.parametrize("name", ["phong", "s1-quadratic", "sa-adaptive", "v4-approx"])
def test_operation_counting_runs_the_method_s_own_code(name, prepared):
    """The counted run (kernels as Python over counted floats) writes the compiled method's
    image, so the counts are of the code that is timed; phong's count is its arithmetic."""
    from shadebench.evaluation.analysis import op_counts as oc
    prep = prepared["sphere-low"]
    m = get_method(name)
    r = prep.raster
    out = oc.counted_array(np.zeros((r.height, r.width, 3)))
    oc._State().plain(m.shade)(prep.scene, r, out, **m.params)
    ref = np.zeros((r.height, r.width, 3))
    m.shade(prep.scene, r, ref, **m.params)
    assert np.array_equal(out.astype(float), ref)
    c = oc.per_pixel(m, prep)
    assert c["total"] == pytest.approx(sum(c[k] for k in oc.KINDS))
    if name == "phong":  # 3 roots a pixel: the normal, V and L (point light), never more
        assert c["sqrt"] == pytest.approx(3.0) and c["div"] == pytest.approx(5.0)


def test_frame_and_primitive_records_share_one_schema():
    """The timing fields and the status of every record come from runner/records.py: a frame
    record and a primitive record carry the same TIME_FIELDS, failed or not."""
    from shadebench.core.primitive_sets import get_primitive_set
    from shadebench.evaluation.runner import score as score_any
    from shadebench.evaluation.runner.records import STATUSES, TIME_FIELDS, paired_rounds
    frame = _score(["flat", "phong"], ["sphere-low"], repeats=2)
    prim = score_any([get_method("bresenham"), get_method("l3-area")], [get_primitive_set("lines-star", True)],
                     repeats=2, log=lambda *_: None)
    for rec in frame + prim:
        assert set(TIME_FIELDS) <= set(rec), sorted(set(TIME_FIELDS) - set(rec))
        assert rec["status"] in STATUSES and rec["timing_processes"] >= 2
    a, b = prim
    assert paired_rounds(a, b) and math.isfinite(speedup(a, b)[0])  # records.speedup works on both kinds
