"""The GLSL venue of the chapter-2 speed claims (evaluation/benchmarks/frame.py): its jobs
draw each scene in its own GL context, the engine times them, and ``glsl_ratio`` is the
engine's estimator per scene with the median over the scenes."""
import math

import numpy as np
import pytest

from shadebench.evaluation.benchmarks.frame import glsl_ratio
from shadebench.evaluation.timing.engine import estimate, estimate_over, look_level


def _times(rng, scenes=3, processes=3, rounds=12):
    """Synthetic rounds in ms: b1 = none + 3 s, b7 = none + s per round (s: the specular
    cost, varying per scene and process), so t(b1)/t(b7) per round lies between 1 and 3 and
    the specular-only ratio is exactly 3."""
    out = {}
    for k in range(scenes):
        per = {"none": [], "b1": [], "b7": []}
        for p in range(processes):
            z = (2.0 + k) * rng.uniform(0.9, 1.1, rounds)
            s = (0.5 + 0.2 * p) * rng.uniform(0.8, 1.2, rounds)
            per["none"].append(list(z))
            per["b1"].append(list(z + 3 * s))
            per["b7"].append(list(z + s))
        out[f"scene{k}"] = per
    return out


def test_glsl_ratio_is_the_engines_estimator_per_scene_and_their_median():
    t = _times(np.random.default_rng(3))
    level = look_level()
    r = glsl_ratio(t, "b1", "b7")
    groups = [list(zip(t[sc]["b1"], t[sc]["b7"])) for sc in t]
    want = estimate_over(groups, "median", level)
    assert (r["median"], r["low"], r["high"]) == pytest.approx(want.as_tuple(), rel=1e-12)
    for sc, g in zip(t, groups):
        # per scene: exp(mean over processes of each process's median log ratio)
        m = np.mean([np.median(np.log(np.asarray(a) / np.asarray(b))) for a, b in g])
        assert r["per_scene"][sc] == pytest.approx(math.exp(m), rel=1e-12)
        assert r["per_scene"][sc] == pytest.approx(estimate(g, level).value, rel=1e-12)
    assert r["median"] == pytest.approx(float(np.median(list(r["per_scene"].values()))))
    assert r["low"] <= r["median"] <= r["high"] and 1 < r["median"] < 3
    # above the diffuse-only frame, round by round: the specular functions' own ratio
    own = glsl_ratio(t, "b1", "b7", "none")
    assert own["median"] == pytest.approx(3.0, rel=1e-9) and all(
        v == pytest.approx(3.0, rel=1e-9) for v in own["per_scene"].values())
    assert own["low"] == pytest.approx(3.0, rel=1e-9) and own["high"] == pytest.approx(3.0, rel=1e-9)
    # the other orientation is the reciprocal
    assert glsl_ratio(t, "b7", "b1")["median"] == pytest.approx(1 / r["median"], rel=1e-9)


def test_glsl_jobs_draw_each_scene_in_its_own_context():
    """The builder holds a context per scene; a job's setup makes its context current, so a
    scene drawn after another scene's context was made is still its own image."""
    pytest.importorskip("moderngl")
    from shadebench.core.corpus import get_scene
    from shadebench.core.geometry import scene_meshes
    from shadebench.evaluation.benchmarks.frame import glsl_jobs
    from shadebench.renderer.glsl import GLSL_BASELINE, GLSL_SPECULAR, GLRenderer, GLUnavailable
    from shadebench.renderer.scene_arrays import SceneArrays
    scenes = ("sphere-low", "exponents")
    try:
        jobs = glsl_jobs(scenes, True)
    except GLUnavailable as e:
        pytest.skip(str(e))
    assert set(jobs) == {(sc, f) for sc in scenes for f in [GLSL_BASELINE, *GLSL_SPECULAR]}
    job = jobs[("sphere-low", "b7")]
    assert getattr(job, "units", 1) == 1
    job.setup()
    job()
    gl = job.args[0]
    got, alpha = gl.read()
    spec = get_scene("sphere-low", True)
    fresh = GLRenderer(SceneArrays.from_spec(spec, scene_meshes(spec)))
    try:
        want, want_alpha = fresh.render("b7")
    finally:
        fresh.release()
    assert alpha.any() and np.array_equal(got, want) and np.array_equal(alpha, want_alpha)


def test_glsl_specular_benchmark_times_every_scene_and_function():
    pytest.importorskip("moderngl")
    from shadebench.evaluation.benchmarks.frame import glsl_specular_benchmark
    from shadebench.renderer.glsl import GLSL_BASELINE, GLSL_SPECULAR, GLUnavailable
    try:
        times, name, how = glsl_specular_benchmark(True, scenes=("sphere-low",), log=lambda *_: None)
    except GLUnavailable as e:
        pytest.skip(str(e))
    assert "llvmpipe" in name and "fresh processes x" in how
    per = times["sphere-low"]
    assert set(per) == {GLSL_BASELINE, *GLSL_SPECULAR}
    lengths = {tuple(len(p) for p in v) for v in per.values()}
    assert len(lengths) == 1  # every job: the same processes and kept rounds
    (k,) = lengths
    # at least one kept round per process (disturbed rounds are left out, as many in each)
    assert len(k) >= 2 and min(k) >= 1 and all(x > 0 for v in per.values() for p in v for x in p)
    r = glsl_ratio(times, "b1", "b7")
    assert r["low"] <= r["median"] <= r["high"] and set(r["per_scene"]) == {"sphere-low"}
