"""The benchmark machinery computes what it times (no timing is asserted here)."""
import numpy as np
import pytest

from shadebench.evaluation.benchmarks.specular_speed import inputs, packed_ops
from shadebench.renderer.shading.kernels import evaluate_specular, specular_loops
from shadebench.renderer.shading.specular import FUNCTIONS


@pytest.mark.parametrize("key", list(FUNCTIONS))
@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_loops_compute_the_function(key, dtype):
    mod = specular_loops(key, dtype)
    xs = inputs(dtype, size=257)
    c = FUNCTIONS[key].setup(30.0).astype(xs.dtype)
    out = np.empty_like(xs)
    mod.throughput(xs, c, out, 3)
    assert np.array_equal(out, evaluate_specular(key, xs, 30.0, dtype))
    assert np.isfinite(mod.latency(xs, c, xs.dtype.type(1e-30), 2))
    mod.copy(xs, c, out, 1)
    assert np.array_equal(out, xs)


def test_inputs_lie_in_the_epicentre():
    x = inputs("float64")
    assert (x ** 30 >= 0.5 - 1e-12).all() and len(np.unique(x)) == len(x)


def test_simd_detection_sees_vectorised_and_scalar_loops():
    assert packed_ops("b7", "float64") > 0   # arithmetic only: LLVM vectorises it
    assert packed_ops("b0", "float64") == 0  # a pow call per value: no vector form


def test_operation_counts_from_the_compiled_code():
    from shadebench.evaluation.benchmarks.specular_speed import operation_counts
    b0, b1, b7, b8 = (operation_counts(k) for k in ("b0", "b1", "b7", "b8k2"))
    assert b0["transcendental calls"] == 1 and b0["mul"] == 0      # one pow
    assert b1["div"] == 1 and b1["transcendental calls"] == 0     # Schlick's division
    assert b7["div"] == 0 and b7["mul"] == 2 and b7["transcendental calls"] == 0
    assert b8["transcendental calls"] == 2                        # acos and cos


def test_operations_counted_in_two_processes_are_the_counts_of_one():
    from shadebench.evaluation.analysis.op_counts import _table
    one = _table(True, "sphere-low", ("flat", "s1-quadratic"), processes=1)
    two = _table(True, "sphere-low", ("flat", "s1-quadratic"), processes=2)
    assert one == two and list(two) == ["flat", "s1-quadratic"] and two["s1-quadratic"]["total"] > 0


def test_report_repeats_reach_the_claims():
    """``report --repeats K``: every default_repeats of the run (the claims' too) is K, so the
    claims read the main table's records; outside the run, and after an error, the default."""
    import pytest

    from shadebench.evaluation.runner.frames import default_repeats, repeats_of_run
    assert (default_repeats(True), default_repeats(False)) == (5, 9)
    with repeats_of_run(3):
        assert (default_repeats(True), default_repeats(False)) == (3, 3)
        with repeats_of_run(None):
            assert default_repeats(False) == 3
    with pytest.raises(RuntimeError), repeats_of_run(4):
        raise RuntimeError
    assert (default_repeats(True), default_repeats(False)) == (5, 9)


def test_claim_provenance_says_where_its_timings_came_from(tmp_path, monkeypatch):
    """A claim measured now over timings read from the results cache says so, with the date
    they were timed, instead of 'measured in this run' alone."""
    import types

    from shadebench.core.cache import write_json
    from shadebench.evaluation import stored
    from shadebench.evaluation import timing
    monkeypatch.setenv("SHADEBENCH_CACHE", str(tmp_path))
    write_json(tmp_path / "results" / "k-old.json", {"timing_run": "run-old", "timed_at": "2026-01-02 03:04 UTC"})
    monkeypatch.setattr(timing, "TIMED_HERE", {"run-now"})
    res = types.SimpleNamespace(records=(("k-now", "run-now"), ("k-old", "run-old")))
    text = stored._timing_provenance(res)
    assert "1 were timed in this run" in text and "1 came from the results cache" in text
    assert "2026-01-02 03:04 UTC" in text
    res.records = (("k-now", "run-now"),)
    assert "all 1 timings it read were timed in this run" in stored._timing_provenance(res)


def test_the_normals_benchmark_runs_in_fresh_processes_and_pools_them():
    """Each process's rounds are kept apart (the interval resamples processes, then rounds);
    every strategy is timed in every process on every in-scope scene; the ratios the claims
    read equal the pooled ones recomputed from the rounds: one scene's, and the times summed
    over the scenes (the average triangle)."""
    import numpy as np
    from shadebench.evaluation.benchmarks.specular_speed import normals_benchmark
    from shadebench.evaluation.claims.shading_claims import MEDIUM, _normals_ratio
    from shadebench.evaluation.claims.verdicts import SUM
    from shadebench.evaluation.timing.engine import estimate, estimate_over, look_level
    df = normals_benchmark(MEDIUM, True)
    p = df.attrs["processes"]
    assert p >= 2 and not df.attrs["failures"] and isinstance(df.attrs["converged"], bool)
    assert all(len(r) == p and {len(x) for x in r} == {df.attrs["rounds"]} for r in df.runs_s)
    assert (df.ns_low <= df.ns).all() and (df.ns <= df.ns_high).all()
    assert set(df[df.dtype == "float64"].scene) == set(MEDIUM)
    assert set(df[df.dtype == "float32"].scene) == {MEDIUM[0]}  # float32: context, first scene only

    def runs(method, scene):
        return df[(df.method == method) & (df.dtype == "float64") & (df.scene == scene)].runs_s.iloc[0]
    one = _normals_ratio(df, "V3 direct", scenes=(MEDIUM[1],))
    assert one == estimate(list(zip(runs("V0", MEDIUM[1]), runs("V3 direct", MEDIUM[1]))), look_level()).as_tuple()
    summed = _normals_ratio(df, "V3 direct", aggregate=SUM)
    groups = [list(zip(runs("V0", s), runs("V3 direct", s))) for s in MEDIUM]
    assert summed == estimate_over(groups, "sum", look_level()).as_tuple()
    assert summed[1] <= summed[0] <= summed[2]
    v0 = df[(df.method == "V0") & (df.dtype == "float64") & (df.scene == MEDIUM[0])]
    from shadebench.evaluation.timing.engine import job_estimate
    assert np.isclose(v0.ns.iloc[0], job_estimate(v0.runs.iloc[0], look_level()).value)


def test_a_venue_without_pairs_runs_to_the_last_look():
    """A venue with no ratio to converge (e.g. the kernel benchmark of functions without
    Schlick or B7) is timed over every look of the engine instead of failing."""
    from shadebench.evaluation.benchmarks.venue import venue_runs
    from shadebench.evaluation.timing.engine import LOOKS
    from shadebench.evaluation.timing.pool import LocalPool
    runs, res = venue_runs("demo", "shadebench.evaluation.timing.engine:demo_jobs", (), [], 0.02, 60.0,
                           pool=LocalPool(2))
    assert len(runs) == 2 and res.stopped == "last look"
    assert all(len(o) == LOOKS[-1] for o in res.orders)  # every look timed
    kept = {len(v) for r in runs for v in r["times"].values()}  # disturbed rounds left out
    assert len(kept) == 1 and 0 < kept.pop() <= LOOKS[-1]
    assert "calibration" not in runs[0]["times"] and runs[0]["noise"] == runs[0]["noise"]

def test_line_verdicts_are_declared_to_the_engine_and_ratios_stay_within_one_run(monkeypatch):
    """The line claims' figures are pairs of the verdicts' run, each with its T (so the engine
    stops it when they are decided); a ratio of rows from two runs is refused."""
    import pandas as pd
    import pytest as _pytest

    from shadebench.evaluation.benchmarks import primitive_speed as primitives
    from shadebench.evaluation.claims import line_claims as lines
    seen = []

    def fake(scene, quick, repeats, names, venues, classes=(), class_kernels=None, verdicts=(), figures=(),
             budget=10.0):
        seen.append((venues, classes, class_kernels, verdicts, figures))
        rows = [{"method": n, "venue": v, "runs": [[1.0, 1.0]] * 2, "pixels": 1, "run": str(venues)}
                for n in names for v in venues]
        return pd.DataFrame(rows)
    monkeypatch.setattr(primitives, "line_benchmark", fake)
    df = lines.line_runs(True)
    (dv, dc, dk, verdicts, figures), (cv, *_, cverdicts, cfigures) = seen
    assert dv == ("compute",) and set(dk) == {"bresenham", "l2-counter"} and dc == lines.LENGTH_CLASSES
    assert ("l5-circular|compute", "l5-symmetric|compute", lines.L5B.part("speed").rule.threshold) in verdicts
    assert {v[0] for v in verdicts} >= {f"bresenham|compute {c}" for c, _, _ in lines.LENGTH_CLASSES}
    assert figures[0][2] == "median" and figures[0][3] == lines.LAA.part("speed").rule.threshold
    assert "compute" not in cv and not cverdicts and not cfigures  # the context run: no verdict reads it
    two_runs = pd.concat([df[df.method == "bresenham"].head(1),
                          df[df.method == "l2-counter"].head(1).assign(run="other")]).assign(venue="x")
    with _pytest.raises(ValueError, match="different runs"):
        primitives.ratio(two_runs, "bresenham", "l2-counter", "x")
