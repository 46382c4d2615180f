"""The normals-only venue over several scenes, and the choice of V2's tolerance from images
(fast: no multi-process timing, no rendering)."""
import math

import numpy as np
import pytest

from shadebench.evaluation.analysis.v2_tolerance import LIMIT, TOLERANCES, loosest_tolerance
from shadebench.evaluation.benchmarks import specular_speed as shading
from shadebench.evaluation.benchmarks.specular_speed import FLOOR, V2, _normals_jobs, _normals_keys, normal_variants

SCENES = ("sphere-med", "bumpy", "torus")
LABELS = [label for label, _, _ in normal_variants()] + [FLOOR]


@pytest.fixture(scope="module")
def venue():
    return _normals_jobs(SCENES, True, 3e-3)


def test_one_job_per_label_dtype_scene_float32_on_the_first_scene_only(venue):
    jobs, spans, normals, v1_vectors = venue
    want = [(label, "float64", s) for s in SCENES for label in LABELS]
    want += [(label, "float32", SCENES[0]) for label in LABELS]
    assert sorted(jobs) == sorted(want) and len(jobs) == len(set(jobs))
    assert {s for _, d, s in jobs if d == "float32"} == {SCENES[0]}
    # the timing order: the first scene's float64, its float32, then the other scenes
    assert list(jobs)[:2 * len(LABELS)] == ([(label, "float64", SCENES[0]) for label in LABELS]
                                            + [(label, "float32", SCENES[0]) for label in LABELS])
    for d in (spans, normals, v1_vectors):
        assert set(d) == set(SCENES) and all(isinstance(v, int) and v > 0 for v in d.values())
    assert all(normals[s] > spans[s] and v1_vectors[s] >= normals[s] for s in SCENES)


def test_the_v2_job_uses_the_given_tolerance(venue):
    jobs = venue[0]
    assert "V2 tol 1e-3" not in {k[0] for k in jobs}
    for (label, dtype, scene), job in jobs.items():
        if label == V2:
            p = job.args[4]
            assert p.dtype == np.dtype(dtype) and p == np.dtype(dtype).type(3e-3)
    assert [p for label, _, p, _, _ in _normals_keys(SCENES, 0.02) if label == V2] == [0.02] * 4
    assert [p for label, _, p, _, _ in _normals_keys(SCENES) if label == V2] == [1e-3] * 4


def test_every_job_computes_finite_normals(venue):
    jobs = venue[0]
    for key in [(V2, "float64", "torus"), (V2, "float32", "sphere-med"), ("V0", "float64", "bumpy"),
                (FLOOR, "float64", "torus")]:
        assert np.isfinite(jobs[key]())


def test_the_benchmark_pools_per_scene_rows_and_raw_seconds(monkeypatch):
    """The frame from synthetic process runs (no timing): one row per job key, ``runs`` the
    seconds per normal of each scene, ``runs_s`` the raw seconds, attrs keyed by scene,
    and every ratio against V0 of the same dtype and scene in the stopping rule."""
    scenes = ("sphere-med", "torus")
    keys = [(label, d, s) for label, _, _, d, s in _normals_keys(scenes)]
    seen = {}

    from shadebench.evaluation.benchmarks import venue
    from shadebench.evaluation.timing.engine import Comparison, Result

    def fake(name, builder, args, pairs, precision, budget_s, processes=None, pool=None, figures=()):
        seen.update(args=args, pairs=pairs, builder=builder)
        run = {"times": {k: [1e-3 * (i + 1)] * 3 for i, k in enumerate(keys)}, "noise": 0.01, "failures": {}}
        res = Result(Comparison(name, builder), [run["times"]] * 2, [[]] * 2, stopped="decided")
        return [run, run], res
    monkeypatch.setattr(venue, "venue_runs", fake)
    monkeypatch.setattr(shading, "normals_counts", lambda s, q: ({x: 10 for x in s}, {"sphere-med": 1000, "torus": 500},
                                                                 {x: 2000 for x in s}))
    df = shading.normals_benchmark.__wrapped__.__wrapped__(scenes, True, 3, (2, 2), 0.01)
    assert seen["args"] == (scenes, True, 0.01) and seen["builder"].endswith(":normals_jobs")
    assert len(seen["pairs"]) == len(keys) - 3  # V0 in 3 (dtype, scene) groups
    assert all(a[0] == "V0" and a[1:] == b[1:] for a, b in seen["pairs"])
    assert list(zip(df.method, df.dtype, df.scene)) == keys
    row = df[(df.method == V2) & (df.scene == "torus")].iloc[0]
    i = keys.index((V2, "float64", "torus"))
    assert row.runs_s == [[1e-3 * (i + 1)] * 3] * 2
    assert np.isclose(row.ns, 1e-3 * (i + 1) / 500 * 1e9) and np.allclose(row.runs, row.ns)
    assert df.attrs["scenes"] == scenes and df.attrs["v2_tolerance"] == 0.01
    assert df.attrs["normals"] == {"sphere-med": 1000, "torus": 500} and df.attrs["processes"] == 2
    assert df.attrs["converged"] is True


def test_the_loosest_passing_tolerance_is_chosen():
    table = {1e-4: {"a": 1e-6, "b": 2e-6}, 1e-3: {"a": 1e-5, "b": 2.5e-4},
             1e-2: {"a": 1e-4, "b": 3e-4}, 1e-1: {"a": 1e-3, "b": 1e-3}}
    assert loosest_tolerance(table, 2.5e-4) == 1e-3  # at the limit passes
    assert loosest_tolerance(table, 3e-4) == 1e-2
    # not monotone: a tighter tolerance failing does not stop a looser one that passes
    assert loosest_tolerance({1e-3: {"a": 1.0}, 1e-2: {"a": 1e-5}}, LIMIT) == 1e-2


def test_a_nan_nmse_never_passes():
    table = {1e-4: {"a": 1e-6, "b": 1e-6}, 1e-3: {"a": 1e-6, "b": float("nan")},
             1e-2: {"a": None, "b": 1e-6}}
    assert loosest_tolerance(table, LIMIT) == 1e-4
    assert math.isnan(loosest_tolerance({1e-3: {"a": float("nan")}}, LIMIT))


def test_none_passing_gives_nan():
    assert math.isnan(loosest_tolerance({t: {"a": 1.0, "b": 1e-9} for t in TOLERANCES}, LIMIT))
    assert math.isnan(loosest_tolerance({}, LIMIT))
    assert math.isnan(loosest_tolerance({1e-3: {}}, LIMIT))  # no scene: no evidence


def test_the_ladder_is_fixed_in_the_code():
    assert TOLERANCES == (1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1) and LIMIT == 0.00025


def test_the_venue_is_timed_until_the_claims_figures_are_decided():
    """The normals venue's stopping figures are the claims' declared readings: the same
    baseline, method, aggregate, in-scope scenes and T (C-V1c's scaled per computed vector)."""
    from shadebench.evaluation.claims.shading_claims import MEDIUM, V1C, V4B, normals_figures
    f = {x.name: x for x in normals_figures(1.3)}
    assert f["C-V4b"].pairs == tuple((("V4 recurrence", "float64", s), ("V4 cos approx", "float64", s)) for s in MEDIUM)
    assert f["C-V4b secondary"].pairs[0][0][0] == "V0"
    assert f["C-V4b"].threshold == V4B.part("speed").rule.threshold
    assert f["C-V1c"].threshold == V1C.part("speed").rule.threshold and f["C-V1c"].scale == 1.3
    assert f["C-V2b"].aggregate == "median" and f["C-V3a"].aggregate == "sum" and f["C-V3b"].threshold == 1.65
