"""Speed verdicts read the runner's records: a claim's ratio is the ratio of the two records
(of one timing run) that results.csv holds, and a scene's records always share one run."""
import numpy as np
import pytest

from shadebench.core.corpus import get_scene
from shadebench.evaluation.runner.frames import score
from shadebench.evaluation.runner.records import speedup, with_speedups
from shadebench.renderer.registry import get_method


def _score(names, scenes, repeats=3):
    return score([get_method(n) for n in names], [get_scene(s, True) for s in scenes],
                 repeats=repeats, log=lambda *_: None)


def test_a_scene_s_records_share_one_timing_run_when_a_pair_is_added():
    first = {r["method"]: r for r in _score(["phong", "flat"], ["sphere-low"])}
    assert first["phong"]["timing_run"] == first["flat"]["timing_run"]
    # a new method on the scene: the cached pairs (phong, and flat although not asked for)
    # are timed again in the same run, so no ratio mixes runs
    second = {r["method"]: r for r in _score(["phong", "gouraud"], ["sphere-low"])}
    run = second["gouraud"]["timing_run"]
    assert second["phong"]["timing_run"] == run != first["phong"]["timing_run"]
    flat_again = {r["method"]: r for r in _score(["flat"], ["sphere-low"])}["flat"]
    assert flat_again["timing_run"] == run and flat_again["cached"]
    for r in second.values():
        assert len(r["times_ms"]) == r["rounds"] >= 3
        assert r["time_ms"] == float(np.median(r["times_ms"]))


def test_speedups_are_never_taken_across_runs():
    recs = _score(["phong", "flat"], ["torus"])
    a, b = recs
    assert speedup(a, b)[0] == pytest.approx(a["time_ms"] / b["time_ms"], rel=1e-15)
    assert np.isnan(speedup(a, dict(b, timing_run="another run"))[0])
    assert np.isnan(speedup(a, dict(b, status="failed"))[0])
    rows = {r["method"]: r for r in with_speedups(recs)}
    assert rows["phong"]["speedup"] == 1.0
    assert rows["flat"]["speedup_low"] <= rows["flat"]["speedup"] <= rows["flat"]["speedup_high"]


@pytest.mark.parametrize("claim_id", ["C-S1", "C-SA2"])
def test_a_speed_claim_s_ratios_equal_the_records_of_results_csv(claim_id):
    """Every (method, scene) pair the claim reads: its ratio is time_ms / time_ms of the two
    records (the speedup column of results.csv, :func:`with_speedups`), same run."""
    from shadebench.evaluation.claims.registry import get_claim
    from shadebench.evaluation.claims.shading import FLOOR
    res = get_claim(claim_id).measure(quick=True, log=lambda *_: None)
    scenes = list(res.measured["speedup"])
    method = res.unit.split("time(")[2].split(")")[0]
    recs = with_speedups(_score(["phong", method, FLOOR], scenes, repeats=5))
    table = {(r["method"], r["scene"]): r for r in recs}
    for s in scenes:
        assert res.measured["speedup"][s] == round(table[(method, s)]["speedup"], 3)
        assert res.measured["ceiling"][s] == round(table[(FLOOR, s)]["speedup"], 3)
        lo, hi = res.measured["interval_95"][s]
        assert lo <= res.measured["speedup"][s] <= hi
    assert {k for k, _ in res.records} >= {table[(method, s)]["key"] for s in scenes}
    lo, hi = res.headline_interval
    assert lo <= res.headline <= hi
    assert "ceiling" in res.summary and "95 %" in res.summary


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
