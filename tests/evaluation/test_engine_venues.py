"""Timings moved onto the measurement engine (evaluation/timing/engine.py): the chapter-4
texturing benchmark, the primitive methods' records, the performance section's big scenes and
skip savings, and the claim cache's wall seconds. Each keeps one list of rounds per timing
process and its figures are the engine's estimators on exactly those rounds."""
import math
import pickle
import time

import numpy as np
import pytest

from shadebench.evaluation.timing.engine import (LOOKS, PROCESSES, estimate, estimate_over, job_estimate,
                                                 look_level)


def _per_process(times_ms):
    assert len(times_ms) == PROCESSES, "one list of rounds per timing process"
    n = {len(v) for v in times_ms}
    assert len(n) == 1 and n.pop() >= 1, "as many rounds in every process"
    return times_ms


# ------------------------------------------------------------------------ texturing (chapter 4)
def test_texturing_read_pairs_are_those_the_claims_read():
    from shadebench.evaluation.analysis.texture_costs import TEXTURED_SCENES, VENUES, read_pairs, uv_configs
    from shadebench.evaluation.claims.perspective_claims import READ_PAIRS
    CONFIGS = uv_configs()
    pairs = read_pairs(TEXTURED_SCENES, CONFIGS, VENUES, READ_PAIRS)
    assert len(pairs) == len(set(pairs)) == 3 * (3 + 1 + 3)
    assert ("textured-cube|texturing|tex-heckbert", "textured-cube|texturing|tex-cross-ratio") in pairs
    assert ("checker-plane|uv|tex-perspective", "checker-plane|uv|tex-constant-z") in pairs
    assert ("checker-plane|uv|tex-perspective", "checker-plane|uv|tex-cross-ratio") not in pairs
    # only pairs whose methods and venues are timed
    assert read_pairs(("checker-plane",), [c for c in CONFIGS if c[0] != "tex-cross-ratio"][:2], VENUES,
                      READ_PAIRS) == []
    assert read_pairs(("checker-plane",), CONFIGS, ("render",), READ_PAIRS) == [
        ("checker-plane|render|tex-heckbert", "checker-plane|render|tex-cross-ratio"),
        ("checker-plane|render|tex-perspective", "checker-plane|render|tex-constant-z")]


def test_texturing_jobs_time_passes_per_unit():
    from shadebench.evaluation.analysis.texture_costs import texturing_jobs, uv_configs
    CONFIGS = uv_configs()
    jobs = texturing_jobs(True, ("checker-plane",), CONFIGS[:2], ("uv", "render"), 1.0)
    assert set(jobs) == {f"checker-plane|{v}|{c[0]}" for v in ("uv", "render") for c in CONFIGS[:2]}
    for name, job in jobs.items():
        assert isinstance(job.units, int) and job.units >= 1, name
        job()
    # the lit pass costs more per pass than the uv pass alone: fewer passes per job
    assert jobs["checker-plane|render|tex-affine"].units < jobs["checker-plane|uv|tex-affine"].units


def test_time_ratio_is_the_engines_estimator_over_the_scenes():
    import pandas as pd
    from shadebench.evaluation.analysis.texture_costs import time_ratio
    rng = np.random.default_rng(4)
    rows, groups = [], []
    for s, k in (("a", 2.0), ("b", 1.5), ("c", 1.2)):
        slow = [list(k * np.exp(rng.normal(0, 0.02, 8))) for _ in range(3)]
        fast = [list(np.exp(rng.normal(0, 0.02, 8))) for _ in range(3)]
        rows += [{"scene": s, "venue": "v", "method": "slow", "times_ms": slow},
                 {"scene": s, "venue": "v", "method": "fast", "times_ms": fast}]
        groups.append(list(zip(slow, fast)))
    df = pd.DataFrame(rows)
    med, (lo, hi), each = time_ratio(df, "slow", "fast", "v")
    assert (med, lo, hi) == estimate_over(groups, "median", look_level()).as_tuple()
    assert each == [estimate(g, look_level()).value for g in groups]
    assert med == pytest.approx(1.5, rel=0.05) and lo < med < hi
    total, (lo, hi), _ = time_ratio(df, "slow", "fast", "v", aggregate="sum")
    assert (total, lo, hi) == estimate_over(groups, "sum", look_level()).as_tuple()
    assert total == pytest.approx((2.0 + 1.5 + 1.2) / 3, rel=0.05)


def test_texturing_benchmark_is_timed_by_the_engine():
    from shadebench.evaluation.analysis.texture_costs import texturing_benchmark, time_ratio, uv_configs
    configs = tuple(c for c in uv_configs() if c[0] in ("tex-perspective", "tex-heckbert", "tex-cross-ratio"))
    scenes = ("checker-plane", "textured-cube")
    deciding = (("tex-heckbert", "tex-cross-ratio", "texturing", "sum", 1.195),)
    df = texturing_benchmark.__wrapped__(True, scenes, configs, ("uv", "texturing"), 1.0, deciding)
    assert len(df) == 2 * 2 * 3 and set(df.method) == {c[0] for c in configs}
    level = look_level()
    for r in df.itertuples():
        _per_process(r.times_ms)
        assert r.rounds == len(r.times_ms[0]) and r.timing_processes == PROCESSES
        assert r.timing_stopped in ("decided", "budget", "last look")
        e = job_estimate(r.times_ms, level)
        assert (r.time_ms, r.time_ms_low, r.time_ms_high) == e.as_tuple()
        assert r.time_ms_low <= r.time_ms <= r.time_ms_high and 0 < r.time_ms < 50
    # the rounds of one process are shared by its jobs: a sum over the scenes is the figure
    # the engine decided on, to the last digit
    (name, fig), = df.attrs["figures"].items()
    assert name.startswith("tex-heckbert / tex-cross-ratio, texturing, sum")
    total, interval, each = time_ratio(df, "tex-heckbert", "tex-cross-ratio", "texturing", aggregate="sum")
    assert (total, *interval) == pytest.approx(fig, rel=1e-12)
    assert len(each) == 2 and all(np.isfinite(x) and x > 0 for x in each)  # a ratio per scene; its size is the benchmark's
    assert "random order" in df.attrs["timing"] and df.attrs["processes"] == PROCESSES
    assert df.attrs["precision"] == 0.03


# ---------------------------------------------------------------------- primitive records
def test_primitive_records_are_timed_by_the_engine():
    from shadebench.core.primitive_sets import PRIMITIVE_CORPUS_QUICK
    from shadebench.evaluation.runner.primitive_scores import score_primitives
    from shadebench.evaluation.runner.records import speedup
    from shadebench.renderer.registry import PRIMITIVE, get_method
    spec = PRIMITIVE_CORPUS_QUICK["lines-star"]
    recs = score_primitives([get_method("bresenham", PRIMITIVE), get_method("l3-area", PRIMITIVE)], [spec],
                            repeats=1, use_cache=False, log=lambda *a: None)
    a, b = recs
    level = look_level(LOOKS[:1])  # timed in the engine's first look
    for r in recs:
        assert r["status"] == "ok", r["failure"]
        ms = _per_process(r["times_ms"])
        assert r["rounds"] == len(ms[0]) <= LOOKS[0] and r["timing_processes"] == PROCESSES
        assert r["timing_stopped"] in ("budget", "last look")
        assert (r["time_ms"], r["time_ms_low"], r["time_ms_high"]) == job_estimate(ms, level).as_tuple()
        assert r["time_ms_low"] <= r["time_ms"] <= r["time_ms_high"]
        assert r["ns_per_pixel"] == pytest.approx(1e6 * r["time_ms"] / r["fragments"])
        assert r["first_call_ms"] > 0 and math.isfinite(r["first_call_ms"])
    assert a["timing_run"] == b["timing_run"] and a["timing_seed"] == b["timing_seed"]
    ratio, lo, hi = speedup(a, b)  # records of one run: the engine's paired estimator
    assert (ratio, lo, hi) == estimate(list(zip(a["times_ms"], b["times_ms"])), look_level()).as_tuple()
    assert lo <= ratio <= hi


class _LoadsNowhere:
    """Pickles, but cannot be unpickled anywhere: a method no timing process can load."""

    def __call__(self, *args, **kwargs):
        return get_bresenham().shade(*args, **kwargs)

    def __reduce__(self):
        return (_explode, ())


def _explode():
    raise RuntimeError("this method cannot be loaded here")


def get_bresenham():
    from shadebench.renderer.registry import PRIMITIVE, get_method
    return get_method("bresenham", PRIMITIVE)


def test_a_method_registered_only_here_is_timed_by_value_and_an_unloadable_one_fails():
    from shadebench.core.primitive_sets import PRIMITIVE_CORPUS_QUICK
    from shadebench.evaluation.runner.primitive_scores import score_primitives
    from shadebench.evaluation.runner.records import NO_TIMES
    import dataclasses
    # no timing process knows this name: it is sent by value (cloudpickle) and timed
    local = dataclasses.replace(get_bresenham(), name="registered-only-here")
    ok = score_primitives([local], [PRIMITIVE_CORPUS_QUICK["lines-star"]], repeats=1, use_cache=False,
                          log=lambda *a: None)[0]
    assert ok["status"] == "ok" and ok["timing_processes"] >= 2 and ok["time_ms"] > 0
    # draws here (its first call), but no timing process can load it: a failure, never a time
    bad = dataclasses.replace(get_bresenham(), name="loads-nowhere", shade=_LoadsNowhere())
    r = score_primitives([bad], [PRIMITIVE_CORPUS_QUICK["lines-star"]], repeats=1, use_cache=False,
                         log=lambda *a: None)[0]
    assert r["status"] == "failed" and "timing processes could not run it" in r["failure"]
    assert all(r[k] == v or (v != v and r[k] is None) or (v == [] and r[k] == []) for k, v in NO_TIMES.items())


# ------------------------------------------------------------------- performance section
def test_skip_savings_are_timed_by_the_engine():
    from shadebench.reporting.performance import SKIP_BASE, skip_savings
    out = skip_savings(True)
    rows = {r["scene"]: r for r in out["rows"]}
    assert set(rows) == {SKIP_BASE, "ks = 0", "directional light"}
    assert rows[SKIP_BASE]["time / corpus"] == 1.0
    for k, r in rows.items():
        lo, hi = map(float, r["95 % interval ms"].split("-"))
        assert lo <= float(f"{r['phong shading ms']:.3g}") <= hi and r["phong shading ms"] > 0
        if k != SKIP_BASE:
            lo, hi = map(float, r["95 % interval"].split("-"))
            assert lo <= float(f"{r['time / corpus']:.3g}") <= hi and 0.3 < r["time / corpus"] < 2
    assert "random order" in out["timing"]


def test_big_scenes_are_timed_by_the_engine():
    from shadebench.reporting.performance import big_scenes
    out = big_scenes(True)
    assert [r["subdivisions"] for r in out["rows"]] == [5, 6] and len(out["timing"]) == 2
    for r in out["rows"]:
        lo, hi = map(float, r["raster 95 % interval ms"].split("-"))
        assert lo <= round(r["raster ms"], 1) <= hi and r["raster ms"] > 0
        assert r["ns per triangle"] == pytest.approx(1e6 * r["raster ms"] / r["triangles"])
    assert all("random order" in t for t in out["timing"])
    assert "refused" in out["refusal"] or "GiB" in out["refusal"] or out["refusal"]


# -------------------------------------------------------------------------- claim cache
def test_the_claim_cache_records_the_claims_wall_seconds():
    from shadebench.evaluation import stored as claim_cache
    from shadebench.evaluation.claims.claim_registry import ClaimInfo, ClaimResult

    def measure(quick=False, log=print):
        time.sleep(0.05)
        return ClaimResult(measured={"x": 1.0}, spread=None, unit="u", definition="d", verdict="holds",
                           headline=1.0)
    measure.__module__ = "shadebench.evaluation.claims.specular_claims"
    claim = ClaimInfo("C-TEST-SECONDS", "thesis", "a test claim", measure)
    res = claim_cache.measure(claim, quick=True, log=lambda *_: None, use_cache=False)
    with open(claim_cache._path(claim, True), "rb") as f:
        seconds = pickle.load(f)["seconds"]
    assert 0.05 <= seconds < 5.0
    assert res.provenance.startswith(f"measured in this run, in {seconds:.1f} s")
