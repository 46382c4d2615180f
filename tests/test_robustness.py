"""Robustness: fuzzed scene specs and meshes, SIGKILL-and-resume, two reports on one cache.

- Property-based (``hypothesis``) scene specs and meshes, valid and invalid: random fields,
  NaN/inf, huge and tiny coordinates and scales, cameras on, inside and behind the object,
  degenerate (zero-area, repeated-index) and sliver triangles, out-of-range indices. Every
  case must end in a clear ``shadebench: error: ...`` with exit status 2, a failed result
  with its reason (exit status 1), or finite images and finite scores (exit status 0);
  never a traceback, a hang, or a non-finite number passed off as a score.
- ``shadebench report --quick`` (a reduced method and scene set, ``--no-chapters``) killed
  with SIGKILL at random moments, then resumed: the results equal an uninterrupted run's
  and every cache entry is complete.
- Two such reports at once on one cache: both complete with the same results.

The counts are written to ``reporting/robustness.json`` (``$SHADEBENCH_ROBUSTNESS_LOG``),
which the report's reliability section quotes.
"""
import contextlib
import io
import json
import math
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from shadebench.cli import main
from shadebench.reporting.reliability import record_robustness

FUZZ_SETTINGS = settings(max_examples=int(os.environ.get("SHADEBENCH_FUZZ_EXAMPLES", 150)),
                         deadline=None, derandomize=True, database=None,
                         suppress_health_check=list(HealthCheck))


def _cli(*argv):
    """``(exit status, stdout, stderr)`` of the command run in this process."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(list(argv))
        except SystemExit as e:  # argparse
            rc = e.code
    return rc, out.getvalue(), err.getvalue()


FAILURES: dict = {}  # tally id -> the messages of its failed cases (the log records them)


NOTHING_SEEN = 2  # pixels the reference may cover where the image covers none (pixel-centre ties)
MIN_RENDERED = 0.2  # of the fuzz cases, at least this share must render and score (exit 0)
# of the fuzz cases, at most this share may draw nothing where the reference covers pixels: a
# rasteriser that draws nothing puts every case with a visible reference there
MAX_DREW_NOTHING = 1 / 3
DREW_NOTHING = "drew nothing where the reference covers pixels"


def _check_outcome(rc, out, err, tally, what):
    """The three acceptable outcomes; anything else fails the property. The case is counted
    (``cases``, and ``passed`` or ``failed`` with its message) before a failure is raised, so
    the log records failures too, not only the cases that passed."""
    tally["cases"] += 1
    try:
        _outcome(rc, out, err, tally, what)
    except AssertionError as e:
        tally["failed"] += 1
        FAILURES.setdefault(id(tally), []).append(f"{type(e).__name__}: {str(e)[:240]}")
        raise
    tally["passed"] += 1


def _outcome(rc, out, err, tally, what):
    if rc == 2:
        assert err.strip().splitlines()[-1].startswith("shadebench: error:"), (what, err)
        assert "Traceback" not in err, (what, err)
        tally["clear error (exit 2)"] += 1
        if os.environ.get("SHADEBENCH_FUZZ_VERBOSE"):
            print("ERR", err.strip().splitlines()[-1][:160])
        return
    recs = json.loads(out)
    if rc == 1:
        assert recs and any(r["status"] == "failed" and r["failure"] for r in recs), (what, recs)
        assert all(r["nmse"] is None for r in recs if r["status"] == "failed")
        assert "shadebench: warning:" in err
        tally["failed with a reason (exit 1)"] += 1
        for r in recs:
            if r["status"] == "failed":
                tally[f"  of which: {r['failure'].split(' (')[0].split(':')[0][:70]}"] += 1
                if r["failure"].startswith("no pixel is covered") and r["coverage_mismatch"] > NOTHING_SEEN:
                    # the image covers nothing where the reference covers pixels (a camera on or
                    # inside a surface: every face culled): counted apart, and bounded below
                    tally[DREW_NOTHING] += 1
        return
    assert rc == 0, (what, rc, err)
    for r in recs:
        assert r["status"] == "ok" and r["finite"] and r["pixels"] > 0, (what, r)
        assert isinstance(r["nmse"], float) and math.isfinite(r["nmse"]), (what, r)
    tally["finite images and scores (exit 0)"] += 1


# -- scene specs --------------------------------------------------------------------------

NASTY = st.sampled_from([0.0, -0.0, 1e-30, -1e-30, 1e30, -1e30, math.nan, math.inf, -math.inf,
                         1.0, -1.0, 0.5, 1e-7, 3.0])
COORD = st.one_of(st.floats(-6, 6, allow_nan=False), NASTY)
VEC3 = st.lists(COORD, min_size=3, max_size=3)
BAD_VALUE = st.sampled_from([None, "x", [], [1, 2], {"a": 1}, True])


@st.composite
def scene_specs(draw):
    """A small sphere scene with some fields replaced by random, extreme or invalid values."""
    spec = {"name": "fuzz", "description": "",
            "objects": [{"geometry": {"kind": "icosphere", "subdivisions": 1, "radius": 1.0},
                         "material": {"model": "phong", "ka": 0.1, "kd": [0.7, 0.6, 0.5],
                                      "ks": 0.5, "n": 30.0}, "transform": {}}],
            "lights": [{"kind": "point", "vector": [2.5, 3.0, 3.5], "intensity": [28.0] * 3}],
            "camera": {"origin": [0.0, 0.0, 4.0], "target": [0.0, 0.0, 0.0],
                       "up": [0.0, 1.0, 0.0], "fov_x": 40.0},
            "ambient": [1.0, 1.0, 1.0], "resolution": [draw(st.integers(4, 24))] * 2}
    ob, cam = spec["objects"][0], spec["camera"]
    mutations = draw(st.lists(st.sampled_from([
        "cam_on", "cam_inside", "cam_behind", "cam_far", "cam_origin", "cam_target", "cam_up",
        "fov", "material", "model", "light_inside", "light_on", "light_kind", "light_vec",
        "intensity", "no_lights", "scale", "translate", "rotate", "radius", "subdivisions",
        "kind", "resolution", "ambient", "bad_type", "extra_transform"]), max_size=4))
    for m in mutations:
        if m.startswith("light_") or m == "intensity":
            if not spec["lights"]:
                continue
        if m == "cam_on":
            cam["origin"] = [0.0, 0.0, draw(st.sampled_from([1.0, 0.999999, 1.000001]))]
        elif m == "cam_inside":
            cam["origin"] = [0.0, 0.0, draw(st.floats(-0.9, 0.9))]
            cam["target"] = [0.0, 0.0, -5.0]
        elif m == "cam_behind":
            cam["target"] = [0.0, 0.0, 10.0]
        elif m == "cam_far":
            cam["origin"] = [0.0, 0.0, draw(st.sampled_from([1e3, 1e6, 1e12, 1e30]))]
        elif m == "cam_origin":
            cam["origin"] = draw(VEC3)
        elif m == "cam_target":
            cam["target"] = draw(VEC3)
        elif m == "cam_up":
            cam["up"] = draw(st.one_of(VEC3, st.just([0.0, 0.0, -1.0]), st.just([0.0, 0.0, 0.0])))
        elif m == "fov":
            cam["fov_x"] = draw(st.one_of(st.floats(-10, 200), NASTY, st.sampled_from([1e-6, 179.999])))
        elif m == "material":
            key = draw(st.sampled_from(["ka", "ks", "n"]))
            ob["material"][key] = draw(st.one_of(NASTY, st.floats(-1, 2000), BAD_VALUE))
        elif m == "model":
            ob["material"]["model"] = draw(st.sampled_from(["phong", "blinn", "lambert", ""]))
        elif m == "light_inside":
            spec["lights"][0]["vector"] = [0.0, 0.0, draw(st.floats(-0.9, 0.9))]
        elif m == "light_on":
            spec["lights"][0]["vector"] = [0.0, 0.0, 1.0]
        elif m == "light_kind":
            spec["lights"][0]["kind"] = draw(st.sampled_from(["directional", "spot", "point"]))
        elif m == "light_vec":
            spec["lights"][0]["vector"] = draw(st.one_of(VEC3, st.just([0.0, 0.0, 0.0])))
        elif m == "intensity":
            spec["lights"][0]["intensity"] = draw(VEC3)
        elif m == "no_lights":
            spec["lights"] = []
        elif m == "scale":
            ob["transform"]["scale"] = draw(st.one_of(NASTY, VEC3))
        elif m == "translate":
            ob["transform"]["translate"] = draw(VEC3)
        elif m == "rotate":
            ob["transform"]["rotate_deg"] = draw(VEC3)
        elif m == "radius":
            ob["geometry"]["radius"] = draw(NASTY)
        elif m == "subdivisions":
            ob["geometry"]["subdivisions"] = draw(st.integers(-2, 3))
        elif m == "kind":
            ob["geometry"] = draw(st.sampled_from([{"kind": "torus"}, {"kind": "cylinder"},
                                                   {"kind": "cube"}, {}, {"kind": "mesh"}]))
        elif m == "resolution":
            spec["resolution"] = draw(st.sampled_from([[0, 8], [1, 1], [2, 3], [8], [-4, 4],
                                                       [8.5, 8], [20000, 8]]))
        elif m == "ambient":
            spec["ambient"] = draw(VEC3)
        elif m == "bad_type":
            key = draw(st.sampled_from(["camera", "lights", "objects", "ambient"]))
            spec[key] = draw(BAD_VALUE)
        elif m == "extra_transform":
            ob["transform"]["shear"] = 1.0
    return spec, mutations


SCENE_TALLY: Counter = Counter()


@FUZZ_SETTINGS
@given(case=scene_specs())
def _scene_property(case, tmp_path_factory):
    spec, mutations = case
    path = tmp_path_factory.mktemp("fuzz") / "scene.json"
    path.write_text(json.dumps(spec, allow_nan=True))
    rc, out, err = _cli("score", "phong", "--scene", str(path), "--json", "--repeats", "1",
                        "--no-cache")
    _check_outcome(rc, out, err, SCENE_TALLY, (spec, mutations))


# -- meshes ---------------------------------------------------------------------------------

def _write_ply(path: Path, vertices, faces, normals=None) -> None:
    head = ["ply", "format ascii 1.0", f"element vertex {len(vertices)}",
            "property float x", "property float y", "property float z"]
    if normals is not None:
        head += ["property float nx", "property float ny", "property float nz"]
    head += [f"element face {len(faces)}", "property list uchar int vertex_indices", "end_header"]
    rows = [" ".join(repr(float(c)) for c in (list(v) + (list(n) if normals is not None else [])))
            for v, n in zip(vertices, normals if normals is not None else [None] * len(vertices))]
    rows += [f"3 {a} {b} {c}" for a, b, c in faces]
    path.write_text("\n".join(head + rows) + "\n")


@st.composite
def meshes(draw):
    """A few triangles in front of the camera: random, degenerate (zero area, repeated index,
    collinear), slivers (aspect 1e6), extreme coordinates, NaN/inf, bad indices and normals."""
    n = draw(st.integers(3, 9))
    base = np.array(draw(st.lists(st.lists(st.floats(-1, 1), min_size=3, max_size=3),
                                  min_size=n, max_size=n)), float)
    faces = [[draw(st.integers(0, n - 1)) for _ in range(3)] for _ in range(draw(st.integers(1, 6)))]
    kinds = draw(st.lists(st.sampled_from(["sliver", "zero_area", "repeat", "collinear", "huge",
                                           "tiny", "nan", "inf", "bad_index", "neg_index",
                                           "normals", "nan_normal", "zero_normal", "no_faces",
                                           "scale_huge", "scale_tiny"]), max_size=3))
    normals = None
    scale = 1.0
    if draw(st.booleans()):  # a large triangle facing the camera: the case must render
        base = np.vstack([base, [[-0.8, -0.8, 0.0], [0.8, -0.8, 0.0], [0.0, 0.8, 0.0]]])
        faces.append([len(base) - 3, len(base) - 2, len(base) - 1])
        kinds = ["visible"] + kinds
    for k in kinds:
        if k == "sliver":
            base = np.vstack([base, [[0, 0, 0], [1, 0, 0], [0.5, 1e-6, 0]]])
            faces.append([len(base) - 3, len(base) - 2, len(base) - 1])
        elif k == "zero_area":
            base = np.vstack([base, [[0.2, 0.2, 0.2]] * 3])
            faces.append([len(base) - 3, len(base) - 2, len(base) - 1])
        elif k == "repeat":
            faces.append([0, 0, 1])
        elif k == "collinear":
            base = np.vstack([base, [[0, 0, 0], [0.5, 0.5, 0.5], [1, 1, 1]]])
            faces.append([len(base) - 3, len(base) - 2, len(base) - 1])
        elif k == "huge":
            base[draw(st.integers(0, n - 1))] *= 1e30
        elif k == "tiny":
            base *= 1e-30
        elif k == "nan":
            base[draw(st.integers(0, n - 1)), draw(st.integers(0, 2))] = math.nan
        elif k == "inf":
            base[draw(st.integers(0, n - 1)), draw(st.integers(0, 2))] = math.inf
        elif k == "bad_index":
            faces.append([0, 1, len(base) + 5])
        elif k == "neg_index":
            faces.append([0, 1, -1])
        elif k in ("normals", "nan_normal", "zero_normal"):
            normals = np.tile([0.0, 0.0, 1.0], (len(base), 1)) if normals is None else normals
            if k == "nan_normal":
                normals[0, 1] = math.nan
            elif k == "zero_normal":
                normals[0] = 0.0
        elif k == "no_faces":
            faces = []
        elif k == "scale_huge":
            scale = 1e20
        elif k == "scale_tiny":
            scale = 1e-20
    if normals is not None and len(normals) < len(base):
        normals = np.vstack([normals, np.tile([0.0, 0.0, 1.0], (len(base) - len(normals), 1))])
    return base, faces, normals, scale, kinds


MESH_TALLY: Counter = Counter()


@FUZZ_SETTINGS
@given(case=meshes())
def _mesh_property(case, tmp_path_factory):
    vertices, faces, normals, scale, kinds = case
    d = tmp_path_factory.mktemp("mesh")
    _write_ply(d / "m.ply", vertices, faces, normals)
    spec = {"name": "fuzzmesh", "objects": [{"geometry": {"kind": "mesh", "path": "m.ply"},
                                             "transform": {"scale": scale}}],
            "lights": [{"kind": "point", "vector": [1.0, 2.0, 3.0], "intensity": [20.0] * 3}],
            "camera": {"origin": [0.3, 0.2, 3.0], "target": [0.0, 0.0, 0.0]},
            "resolution": [16, 16]}
    (d / "scene.json").write_text(json.dumps(spec))
    rc, out, err = _cli("score", "phong", "--scene", str(d / "scene.json"), "--json",
                        "--repeats", "1", "--no-cache")
    _check_outcome(rc, out, err, MESH_TALLY, (kinds, vertices.tolist(), faces))


SCENE_WHAT = "random valid/invalid scene fields, NaN/inf, huge/tiny values, cameras on/inside/behind"
MESH_WHAT = "random, degenerate, sliver, NaN/inf, huge/tiny triangles, bad indices and normals"


def _run_property(prop, tally, name, what, tmp_path_factory):
    """Every example of ``prop`` (hypothesis), then its counts: recorded in the log, and
    checked (no case failed; enough rendered; not too many drew nothing)."""
    tally.clear()
    FAILURES.pop(id(tally), None)
    try:
        prop(tmp_path_factory=tmp_path_factory)
    finally:
        record_robustness(name, _summary(what, tally))
    assert not tally["failed"], f"fuzz cases failed (recorded in the log): {tally['failed']}"
    problems = _share_problems(name.removeprefix("fuzz "), tally)
    assert not problems, problems


@pytest.mark.xdist_group("fuzz")
def test_fuzzed_scene_specs_fail_clearly_or_render_finite(tmp_path_factory):
    _run_property(_scene_property, SCENE_TALLY, "fuzz scene specs", SCENE_WHAT, tmp_path_factory)


@pytest.mark.xdist_group("fuzz")
def test_fuzzed_meshes_fail_clearly_or_render_finite(tmp_path_factory):
    _run_property(_mesh_property, MESH_TALLY, "fuzz meshes", MESH_WHAT, tmp_path_factory)


def _share_problems(name, tally) -> list[str]:
    """What is wrong with a fuzz property's counts: a property whose cases all end before
    rendering tests nothing about the rasteriser, and one where many cases draw nothing where
    the reference covers pixels has a rasteriser that draws nothing."""
    rendered, out = tally["finite images and scores (exit 0)"], []
    if rendered < MIN_RENDERED * tally["cases"]:
        out.append(f"fuzz {name}: only {rendered} of {tally['cases']} cases rendered and scored")
    if tally[DREW_NOTHING] > MAX_DREW_NOTHING * tally["cases"]:
        out.append(f"fuzz {name}: {tally[DREW_NOTHING]} of {tally['cases']} cases drew nothing"
                   " where the reference covers pixels")
    return out


@pytest.mark.xdist_group("fuzz")
def test_the_fuzz_fails_a_rasteriser_that_draws_nothing(monkeypatch, tmp_path_factory):
    """The fixture zeroes the rasteriser's output (no pixel covered, every frame black): the
    same scene-spec fuzz, 40 cases, then fails its counts, where the real rasteriser passes."""
    from shadebench.evaluation.runner import prepared
    real = prepared.prepare_raster

    def draws_nothing(scene):
        raster = real(scene)
        raster.ids[...] = -1
        return raster
    monkeypatch.setattr(prepared, "prepare_raster", draws_nothing)
    from shadebench.core.lru import BoundedMemo
    monkeypatch.setattr(prepared, "_PREPARED", BoundedMemo(max_items=6, max_bytes=200 * 2**20))  # nothing kept from before
    tally: Counter = Counter()

    @settings(max_examples=40, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(case=scene_specs())
    def one(case):
        spec, mutations = case
        path = tmp_path_factory.mktemp("blank") / "scene.json"
        path.write_text(json.dumps(spec, allow_nan=True))
        rc, out, err = _cli("score", "phong", "--scene", str(path), "--json", "--repeats", "1", "--no-cache")
        try:
            _check_outcome(rc, out, err, tally, (spec, mutations))
        except AssertionError:
            pass  # counted as failed in the tally
    one()
    problems = _share_problems("scene specs (rasteriser zeroed)", tally)
    assert tally["cases"] == 40 and tally["finite images and scores (exit 0)"] == 0, tally
    assert problems and any("drew nothing" in p for p in problems), (problems, tally)


def _summary(what, tally) -> dict:
    """The log entry of one fuzz property: cases, passed, failed (with the first messages)."""
    return {"what": what, "cases": tally["cases"], "passed": tally["passed"], "failed": tally["failed"],
            "failures": FAILURES.get(id(tally), [])[:5],
            "detail": ", ".join(f"{k.strip()}: {v}" for k, v in sorted(
                tally.items(), key=lambda kv: (_ORDER.get(kv[0][:6], 9), kv[0]))
                if k not in ("cases", "passed", "failed"))}


def test_the_log_counts_a_failed_case():
    """A case that fails its outcome check is counted as failed, with its message, and the
    entry says so (passed < cases): the log can record a failure."""
    from collections import Counter
    tally = Counter()
    _check_outcome(2, "", "shadebench: error: bad field", tally, "ok case")
    with pytest.raises(AssertionError):
        _check_outcome(0, json.dumps([{"status": "ok", "finite": True, "pixels": 10, "nmse": float("nan")}]),
                       "", tally, "a NaN score passed off as a result")
    entry = _summary("synthetic", tally)
    assert (entry["cases"], entry["passed"], entry["failed"]) == (2, 1, 1)
    assert entry["failures"] and "nan" in entry["failures"][0].lower()


_ORDER = {"clear ": 0, "failed": 1, "  of w": 2, "finite": 3}


# -- SIGKILL and resume; concurrent reports ---------------------------------------------------

REPORT_ARGS = ["report", "--quick", "--no-chapters", "--repeats", "1",
               "--method", "phong", "--method", "gouraud", "--method", "v4-spherical",
               "--method", "sa-adaptive", "--method", "s5-segments",
               "--scene", "sphere-low", "--scene", "torus", "--scene", "cylinder",
               "--scene", "colours"]
COMPARED = ["status", "nmse", "nmse_interior", "nmse_silhouette", "coverage_mismatch",
            "pixels", "max_abs", "psnr", "ssim"]


def _report_cmd(out):
    return [sys.executable, "-m", "shadebench", *REPORT_ARGS, "--out", str(out)]


def _env(cache):
    return dict(os.environ, SHADEBENCH_CACHE=str(cache))


def _results(out) -> pd.DataFrame:
    df = pd.read_csv(Path(out) / "results.csv")
    return df.set_index(["method", "scene"]).sort_index()[COMPARED]


def _cache_entries_complete(cache: Path) -> tuple[int, int]:
    """(complete result entries, leftover temporary files); asserts every entry is whole."""
    from shadebench.core.image_io import read_exr
    entries = 0
    for rec in (cache / "results").glob("*.json"):
        data = json.loads(rec.read_text())  # raises on a torn file
        if data.get("status") != "failed":
            rgb, _, _ = read_exr(rec.with_suffix(".exr"))
            assert rgb.shape[:2] == tuple(data["resolution"][::-1])
        entries += 1
    for ref in (cache / "references").glob("*.exr"):
        read_exr(ref)
    temps = sum(len(list(cache.rglob(g))) for g in ("*.tmp", "*.tmp.exr", "*.tmp.npy"))
    return entries, temps


@pytest.fixture(scope="module")
def baseline(tmp_path_factory):
    """An uninterrupted run; its cache's compiled kernels are reused by the runs below (the
    results and references are not), so those runs spend their time on results."""
    root = tmp_path_factory.mktemp("baseline")
    proc = subprocess.run(_report_cmd(root / "out"), env=_env(root / "cache"),
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return root


def _fresh_cache(baseline, dest: Path) -> Path:
    dest.mkdir(parents=True)
    if (baseline / "cache" / "kernels").exists():
        shutil.copytree(baseline / "cache" / "kernels", dest / "kernels")
    return dest


def test_sigkill_at_random_moments_then_resume(baseline, tmp_path):
    cache = _fresh_cache(baseline, tmp_path / "cache")
    rng = random.Random(14)
    kills, survived = int(os.environ.get("SHADEBENCH_KILLS", 5)), 0
    for _ in range(kills):
        proc = subprocess.Popen(_report_cmd(tmp_path / "out"), env=_env(cache),
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                start_new_session=True)
        time.sleep(rng.uniform(1.0, 7.0))
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)  # the supervisor and its child
            survived += 1
        proc.wait()
        _cache_entries_complete(cache)
    final = subprocess.run(_report_cmd(tmp_path / "out"), env=_env(cache), capture_output=True,
                           text=True, timeout=900)
    failures = []
    if final.returncode != 0:
        failures.append(f"the resumed run exited {final.returncode}: {final.stderr[-300:]}")
    entries, temps = _cache_entries_complete(cache)
    expect = _results(baseline / "out")
    got = _results(tmp_path / "out") if not failures else expect.iloc[:0]
    if not failures:
        try:
            pd.testing.assert_frame_equal(got, expect)
        except AssertionError as e:
            failures.append(f"results differ from an uninterrupted run: {str(e)[:300]}")
    if survived < 1:
        failures.append("no kill landed while the report was running: the test tested nothing")
    # the kills that landed are the cases; all of them pass or fail together with the resume
    record_robustness("SIGKILL and resume", {
        "what": "`shadebench report --quick` (5 methods x 4 scenes, --no-chapters) killed with"
                " SIGKILL at random moments (1-7 s), then run to completion",
        "cases": survived, "passed": 0 if failures else survived, "failed": survived if failures else 0,
        "failures": failures,
        "detail": f"{survived} of {kills} kills landed mid-run (the others after the run ended); {len(got)} results"
                  + (" identical to" if not failures else " compared with") + " an"
                  f" uninterrupted run on {len(COMPARED)} columns; {entries} cache entries all"
                  f" complete; {temps} orphaned temporary files (never read)"})
    assert not failures, failures


def test_two_reports_on_one_cache_at_once(baseline, tmp_path):
    cache = _fresh_cache(baseline, tmp_path / "cache")
    procs = [subprocess.Popen(_report_cmd(tmp_path / f"out{i}"), env=_env(cache),
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for i in range(2)]
    errs = [p.communicate(timeout=900)[1] for p in procs]
    bad = {i: f"run {i} exited {p.returncode}: {errs[i][-300:]}" for i, p in enumerate(procs) if p.returncode}
    entries, temps = _cache_entries_complete(cache)
    expect = _results(baseline / "out")
    for i in range(2):
        if i in bad:
            continue
        try:
            pd.testing.assert_frame_equal(_results(tmp_path / f"out{i}"), expect)
        except AssertionError as e:
            bad[i] = f"run {i}'s results differ from an uninterrupted run: {str(e)[:300]}"
    record_robustness("two reports on one cache", {
        "what": "two `shadebench report --quick` runs (5 methods x 4 scenes) started together"
                " on one empty results cache",
        "cases": 2, "passed": 2 - len(bad), "failed": len(bad), "failures": list(bad.values()),
        "detail": ("both exit 0; " if not bad else f"{len(bad)} of 2 failed; ")
                  + f"{len(expect)} results each compared with an uninterrupted run;"
                  f" {entries} cache entries complete; {temps} temporary files left"})
    assert not bad, list(bad.values())
