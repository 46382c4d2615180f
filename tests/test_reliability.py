"""No number reads better than the truth; bad input and broken methods are isolated.

Regression tests: a comparison over zero common pixels (camera inside a
sphere), a method that writes NaN, raises, writes outside its pixels, hangs in compiled
code or crashes the process, and a PLY with a NaN vertex normal."""
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from shadebench.evaluation import metrics

BROKEN = '''
import os, signal
import numpy as np
import numba
from shadebench.renderer.registry import get_method

def shade(scene, raster, out):
    get_method("phong").shade(scene, raster, out)

def nanshade(scene, raster, out):
    out[raster.ids >= 0] = np.nan

def infshade(scene, raster, out):
    get_method("phong").shade(scene, raster, out)
    out[raster.ids >= 0][:5] = np.inf
    out[np.argwhere(raster.ids >= 0)[0][0], np.argwhere(raster.ids >= 0)[0][1]] = np.inf

def boom(scene, raster, out):
    raise RuntimeError("kaputt")

def spill(scene, raster, out):
    get_method("phong").shade(scene, raster, out)
    out[0, 0] = 0.5          # the corner is background in every corpus scene

def holes(scene, raster, out):
    pass                     # writes nothing

@numba.njit
def _spin(n):
    i = 0
    while n > 0:
        i += 1
    return i

def hang(scene, raster, out):
    _spin(1)                 # compiled code: holds the GIL, no Python signal gets in

def segv(scene, raster, out):
    os.kill(os.getpid(), signal.SIGSEGV)
'''


def _run(*argv, cwd=None, env=None, timeout=600):
    return subprocess.run([sys.executable, "-m", "shadebench", *argv], cwd=cwd,
                          env=dict(os.environ, **(env or {})), capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    d = tmp_path_factory.mktemp("broken")
    (d / "mymod.py").write_text(BROKEN)
    return d


def _inside_scene(d: Path) -> Path:
    """The issue's case 1: sphere-low with the camera at [0, 0, 0.5], inside the sphere:
    the rasteriser culls every face (all back-facing), Mitsuba sees the inside."""
    from shadebench.core.corpus import get_scene
    data = get_scene("sphere-low").to_dict()
    data["name"] = "inside"
    data["camera"]["origin"] = [0.0, 0.0, 0.5]
    path = d / "inside.json"
    path.write_text(json.dumps(data))
    return path


# -- case 1 -----------------------------------------------------------------------------

def test_metrics_over_no_pixels_are_nan_never_zero():
    img = ref = np.zeros((8, 8, 3))
    empty = np.zeros((8, 8), bool)
    assert math.isnan(metrics.nmse(img, ref, empty))
    assert math.isnan(metrics.max_abs(img, ref, empty))
    full = np.ones((8, 8), bool)
    assert math.isnan(metrics.nmse(img, ref, full))  # 0/0: a black reference proves nothing
    rec = metrics.score_image(img, ref, np.zeros((8, 8)), -np.ones((8, 8), int))
    assert rec["pixels"] == 0 and "no pixel is covered" in rec["failure"]


def test_camera_inside_sphere_is_a_failure_not_a_perfect_score(workdir):
    scene = _inside_scene(workdir)
    proc = _run("score", "phong", "--scene", str(scene), "--quick", "--json", "--repeats", "1")
    assert proc.returncode == 1, proc.stderr
    rec = json.loads(proc.stdout)[0]
    assert rec["nmse"] is None  # NaN in JSON
    assert rec["status"] == "failed" and "no pixel is covered" in rec["failure"]
    assert rec["pixels"] == 0 and rec["coverage_mismatch"] == 128 * 128
    assert "shadebench: warning: phong on inside failed" in proc.stderr


# -- case 2 and isolation ------------------------------------------------------------------

def test_nanshade_from_the_current_directory_warns_and_exits_1(workdir):
    proc = _run("score", "mymod:nanshade", "--scene", "sphere-low", "--quick", "--repeats", "1",
                cwd=workdir)
    assert proc.returncode == 1, proc.stderr
    assert "shadebench: warning: mymod:nanshade on sphere-low failed" in proc.stderr
    assert "NaN or infinite" in proc.stderr
    # issue case 3: ``mymod:shade`` next to mymod.py is found
    proc = _run("score", "mymod:shade", "--scene", "sphere-low", "--quick", "--json",
                "--repeats", "1", cwd=workdir)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)[0]["nmse"] < 1e-9


def test_each_broken_method_is_failed_with_its_reason_and_the_rest_kept(workdir):
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner import failures
    from shadebench.evaluation.runner.frames import score
    from shadebench.renderer.registry import get_method
    names = ["nanshade", "infshade", "boom", "spill", "holes"]
    ms = [get_method("phong")] + [get_method(f"{workdir / 'mymod.py'}:{n}") for n in names]
    specs = [get_scene("sphere-low", quick=True), get_scene("torus", quick=True)]
    recs = score(ms, specs, repeats=1, use_cache=False, log=lambda *_: None)
    assert len(recs) == 2 * len(ms)
    by = {(r["method"].rsplit(":", 1)[-1], r["scene"]): r for r in recs}
    for scene in ("sphere-low", "torus"):
        ok = by["phong", scene]
        assert ok["status"] == "ok" and ok["nmse"] < 1e-9 and ok["failure"] is None
        reasons = {n: by[n, scene]["failure"] for n in names}
        assert all(by[n, scene]["status"] == "failed" for n in names)
        assert all(math.isnan(by[n, scene]["nmse"]) for n in names)
        assert "NaN or infinite" in reasons["nanshade"]
        assert "NaN or infinite" in reasons["infshade"]
        assert "RuntimeError: kaputt" in reasons["boom"]
        assert "outside the covered pixels" in reasons["spill"]
        assert "unwritten" in reasons["holes"]
    assert len(failures(recs)) == 2 * len(names)


@pytest.mark.parametrize("fn,reason", [("hang", "timed out"), ("segv", "signal SIGSEGV")])
def test_hanging_or_crashing_method_is_recorded_and_the_run_resumes(workdir, fn, reason):
    proc = _run("score", f"mymod:{fn}", "--scene", "sphere-low", "--scene", "torus", "--quick",
                "--json", "--repeats", "1", cwd=workdir,
                env={"SHADEBENCH_METHOD_TIMEOUT": "4"}, timeout=300)
    assert proc.returncode == 1, proc.stderr
    recs = json.loads(proc.stdout)
    assert [r["scene"] for r in recs] == ["sphere-low", "torus"]
    assert all(r["status"] == "failed" and reason in r["failure"] for r in recs), recs


def test_report_lists_failures_and_keeps_them_out_of_tables():
    import pandas as pd
    from shadebench.reporting import reliability
    recs = [{"method": "a", "scene": "s", "status": "ok", "failure": None, "nmse": 1e-5},
            {"method": "b", "scene": "s", "status": "failed", "failure": "raised X",
             "nmse": float("nan")}]
    ok, df, failed = reliability.split(recs, pd.DataFrame(recs))
    assert [r["method"] for r in ok] == ["a"] and list(df.method) == ["a"]
    md, html = reliability.build(None, True, {}, print, failed=failed)
    text = "\n".join(md)
    assert "| b " in text and "raised X" in text and "1 failed" in text


# -- case 4 ---------------------------------------------------------------------------------

def test_nan_normal_in_a_ply_names_the_file_and_vertex(tmp_path):
    import trimesh
    from shadebench.core.corpus import get_scene
    from shadebench.core.geometry import scene_meshes
    mesh = scene_meshes(get_scene("sphere-low"))[0]
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, vertex_normals=mesh.normals, process=False)
    for encoding in ("ascii", "binary"):
        ply = tmp_path / f"nan-{encoding}.ply"
        data = trimesh.exchange.ply.export_ply(tm, vertex_normal=True, encoding=encoding)
        if encoding == "ascii":
            lines = data.decode().split("\n")
            first = lines.index("end_header") + 1
            fields = lines[first].split()
            fields[3] = "nan"  # vertex 0, nx
            lines[first] = " ".join(fields)
            ply.write_text("\n".join(lines))
        else:
            head, _, body = data.partition(b"end_header\n")
            arr = np.frombuffer(body[:4 * 6 * len(mesh.vertices)], "<f4").copy()
            arr[6 * 7 + 4] = np.inf  # vertex 7, ny
            ply.write_bytes(head + b"end_header\n" + arr.tobytes() + body[arr.nbytes:])
        spec = get_scene("sphere-low").to_dict()
        spec["name"] = f"nan-{encoding}"
        spec["objects"][0]["geometry"] = {"kind": "mesh", "path": ply.name}
        (tmp_path / f"{encoding}.json").write_text(json.dumps(spec))
        proc = _run("score", "phong", "--scene", str(tmp_path / f"{encoding}.json"), "--quick",
                    "--repeats", "1")
        assert proc.returncode == 2, proc.stderr
        want = "vertex 0: field nx = nan" if encoding == "ascii" else "vertex 7: field ny = inf"
        assert "shadebench: error:" in proc.stderr and ply.name in proc.stderr
        assert want in proc.stderr, proc.stderr


# -- case 6: a declared bound is one a regression fails ------------------------------------

def _exponent(scale):
    import dataclasses
    return lambda sc: dataclasses.replace(sc, mat_n=sc.mat_n * scale)


PERTURBED = [  # (method, scene, what is perturbed, scene-arrays change, parameter change, stand-in)
    ("phong", "sphere-med", "specular exponent +10 % in the kernel", _exponent(1.1), {}, None),
    ("v0-span", "exponents", "specular exponent +10 %", _exponent(1.1), {}, None),
    ("v4-spherical", "exponents", "specular exponent +10 %", _exponent(1.1), {}, None),
    ("v3-fd", "exponents", "specular exponent +10 %", _exponent(1.1), {}, None),
    ("v4-spherical", "sphere-med", "B7 in place of pow", None, {"specular": "b7"}, None),
    ("v1-dichotomy-minimax", "sphere-med", "the printed quadratic in place of the minimax one",
     None, {"param_value": 2.0}, None),
    ("v2-adaptive", "sphere-low", "tolerance 1e-3 -> 3e-2", None, {"param_value": 3e-2}, None),
    ("phong-b8k3", "sphere-med", "B1's kernel in place of B8 k=3", None, {}, "phong-b1"),
    ("phong-b4", "torus", "B5's kernel in place of B4", None, {}, "phong-b5"),
    ("sa-adaptive", "sphere-med", "specular threshold 2e-3 -> 1: highlights skipped", None,
     {"threshold": 1.0}, None),
    ("sa-adaptive", "near", "Gouraud/flat thresholds x100: flat where the diffuse term varies",
     None, {"gouraud_delta": 5.0, "flat_delta": 0.4}, None),
    ("comb-b7-v4-sa", "sphere-med", "specular threshold 2e-3 -> 1", None, {"threshold": 1.0}, None),
    ("s5-segments", "sphere-low", "segments 8 -> 32 pixels", None, {"seg": 32}, None),
]


@pytest.mark.parametrize("method,scene,what,change,params,standin", PERTURBED,
                         ids=[f"{p[0]}-{p[1]}-{i}" for i, p in enumerate(PERTURBED)])
def test_perturbed_kernel_fails_its_declared_bound(method, scene, what, change, params, standin,
                                                   prepared):
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.metrics import score_image
    from shadebench.references.render import render_reference
    from shadebench.renderer.registry import get_method
    prep = prepared[scene]
    ref = render_reference(get_scene(scene, quick=True))
    bound = get_method(method).nmse_bound

    def nmse(m, scene_arrays):
        out = np.zeros((prep.raster.height, prep.raster.width, 3))
        m.shade(scene_arrays, prep.raster, out, **m.params)
        return score_image(out, ref.rgb, ref.alpha, prep.raster.ids)["nmse"]

    assert nmse(get_method(method), prep.scene) <= bound  # as declared
    bad = get_method(standin or method).with_params(**params)
    assert nmse(bad, change(prep.scene) if change else prep.scene) > bound, what


# -- case 5: which renderer is wrong on the dense icosphere ----------------------------------

def test_reference_rays_slip_through_shared_edges_of_tiny_triangles():
    """The documented limit (references/watertight.py): Mitsuba's float32 ray-triangle test
    misses some rays through a shared edge of ico8-sized triangles, within ~2e-5 edge
    lengths of the edge, and the gap shrinks with the triangle (fixed float32 ulps)."""
    from shadebench.references.watertight import shared_edge_misses
    dense = shared_edge_misses(edge=0.0043, rays=50_000, log=lambda *_: None)
    coarse = shared_edge_misses(edge=0.27, rays=50_000, log=lambda *_: None)
    assert dense["misses"] > 0 and dense["gap"] < 1e-4
    assert coarse["gap"] < dense["gap"] / 10


def test_report_with_a_broken_method_keeps_the_rest_and_exits_1(workdir, tmp_path):
    proc = _run("report", "--quick", "--no-chapters", "--repeats", "1", "--method", "phong",
                "--method", "mymod:boom", "--method", "mymod:nanshade", "--scene", "sphere-low",
                "--out", str(tmp_path), cwd=workdir)
    assert proc.returncode == 1, proc.stderr[-2000:]
    text = (tmp_path / "REPORT.md").read_text()
    reliability = text[text.index("## Reliability"):]
    assert "2 failed (method, scene) results" in reliability
    assert "RuntimeError: kaputt" in reliability and "NaN or infinite" in reliability
    tables = text[text.index("### NMSE against"):text.index("### Scenes")]  # every score table (the methods list after it names every method run)
    assert "mymod:boom" not in tables and "mymod:nanshade" not in tables and "phong" in tables
    import pandas as pd
    res = pd.read_csv(tmp_path / "results.csv").set_index("method")
    assert res.loc["phong", "status"] == "ok" and res.loc["phong", "nmse"] < 1e-9
    assert set(res.status) == {"ok", "failed"} and len(res) == 3


VANDAL = '''
def vandal(scene, raster, out):
    out[raster.ids >= 0] = 0.5
    raster.normals[...] = -raster.normals
    scene.mat_kd[...] = 0.0


def replacer(scene, raster, out):
    out[raster.ids >= 0] = 0.5
    raster.ids = raster.ids * 0 - 1  # the attribute replaced, not written in place
'''


def test_a_method_that_writes_the_shared_arrays_fails_and_spoils_no_other_score(tmp_path):
    """The vandal plug-in of the reliability issue: it fails, naming what it wrote, and phong
    after it scores exactly as in a run without it (the shared arrays are restored)."""
    (tmp_path / "vandal.py").write_text(VANDAL)
    out = tmp_path / "rep"
    proc = _run("report", "--quick", "--no-chapters", "--method", "vandal.py:vandal", "--method",
                "vandal.py:replacer", "--method", "phong", "--scene", "sphere-low", "--out", str(out),
                "--repeats", "1", cwd=tmp_path)
    assert proc.returncode == 1, proc.stderr[-2000:]
    import pandas as pd
    res = pd.read_csv(out / "results.csv").set_index("method")
    assert res.loc["vandal.py:vandal", "status"] == "failed"
    why = res.loc["vandal.py:vandal", "failure"]
    assert "wrote to the shared" in why and "raster (normals)" in why and "scene (mat_kd)" in why, why
    assert "raster (ids)" in res.loc["vandal.py:replacer", "failure"]
    assert res.loc["phong", "status"] == "ok" and res.loc["phong", "nmse"] < 1e-11  # its own score: ~3e-13


def test_a_primitive_method_that_writes_its_primitives_fails_and_spoils_no_other_score(tmp_path, monkeypatch):
    """A line method that moves the lines it is given: a failed record naming the set's
    arrays, and the method after it scores as in a run without it (the set restored)."""
    import dataclasses
    from shadebench.core.primitive_sets import get_primitive_set
    from shadebench.evaluation.runner.primitive_scores import score_primitives
    from shadebench.renderer.registry import get_method
    monkeypatch.setenv("SHADEBENCH_CACHE", str(tmp_path / "cache"))
    l1 = get_method(_first_line_method())
    spec = get_primitive_set(_first_line_set(), quick=True)

    def mover(prims, **params):
        prims.lines[:, :2] += 3.0
        return l1.shade(prims, **l1.params)
    vandal = dataclasses.replace(l1, name="mover", shade=mover, params={})
    alone = score_primitives([l1], [spec], repeats=1, use_cache=False, log=lambda *_: None)[0]
    both = score_primitives([vandal, l1], [spec], repeats=1, use_cache=False, log=lambda *_: None)
    by = {r["method"]: r for r in both}
    assert by["mover"]["status"] == "failed" and "wrote to the shared prims (lines)" in by["mover"]["failure"]
    assert by[l1.label]["status"] == "ok"
    assert by[l1.label]["rms_coverage_error"] == alone["rms_coverage_error"]


def _first_line_method():
    from shadebench.renderer.registry import PRIMITIVE, methods
    return next(n for n, m in methods(PRIMITIVE).items() if "line" in m.needs)


def _first_line_set():
    from shadebench.core.primitive_sets import get_primitive_set, primitive_set_names
    return next(n for n in primitive_set_names() if get_primitive_set(n, quick=True).kind == "line")


def test_a_truncated_result_image_in_the_cache_is_computed_again(tmp_path, monkeypatch, capsys):
    """A cached frame cut to half its size beside its valid JSON: the pair is computed again
    (logged), the run goes on, and the record is the one a fresh run gives."""
    from shadebench.core.cache import cache_dir
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import score
    from shadebench.renderer.registry import get_method
    monkeypatch.setenv("SHADEBENCH_CACHE", str(tmp_path / "cache"))
    spec, m = get_scene("sphere-low", True), get_method("gouraud")
    first = score([m], [spec], repeats=1, log=lambda *_: None)[0]
    exr = cache_dir("results") / f"{first['key']}.exr"
    exr.write_bytes(exr.read_bytes()[: exr.stat().st_size // 2])
    lines = []
    again = score([m], [spec], repeats=1, keep_images=True, log=lines.append)[0]
    assert capsys.readouterr().err.count(f"{exr}: unreadable entry") == 1
    assert not again["cached"] and again["status"] == "ok" and again["nmse"] == first["nmse"]
    assert again["image"] is not None
    from shadebench.core.image_io import read_exr
    assert read_exr(exr)[0].shape == (128, 128, 3)  # written whole again


def _mesh_scene(d: Path, mesh_name: str) -> Path:
    spec = {"name": "usermesh", "objects": [{"geometry": {"kind": "mesh", "path": mesh_name}}],
            "lights": [{"kind": "point", "vector": [1.0, 2.0, 3.0], "intensity": [20.0] * 3}],
            "camera": {"origin": [0.3, 0.2, 3.0], "target": [0.0, 0.0, 0.0]}, "resolution": [64, 64]}
    path = d / "scene.json"
    path.write_text(json.dumps(spec))
    return path


@pytest.mark.parametrize("ext", ["ply", "stl", "obj", "glb"])
def test_a_user_mesh_too_large_for_memory_is_refused_before_it_is_loaded(tmp_path, ext):
    """Mesh files count their triangles from the file (not as 0) in the up-front memory check."""
    import trimesh
    trimesh.creation.icosphere(4).export(tmp_path / f"m.{ext}")  # 5 120 triangles
    scene = _mesh_scene(tmp_path, f"m.{ext}")
    proc = _run("score", "phong", "--scene", str(scene), "--repeats", "1",
                env={"SHADEBENCH_MAX_FRAME_GB": "0.000001"})
    assert proc.returncode == 2, proc.stderr[-1500:]
    assert "5,120 triangles" in proc.stderr and "usermesh" in proc.stderr, proc.stderr[-800:]


@pytest.mark.parametrize("ext", ["ply", "stl", "glb"])
def test_a_truncated_binary_mesh_is_a_clear_error_naming_the_file(tmp_path, ext):
    import trimesh
    path = tmp_path / f"m.{ext}"
    trimesh.creation.icosphere(3).export(path)  # binary PLY / STL / GLB
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    scene = _mesh_scene(tmp_path, path.name)
    proc = _run("score", "phong", "--scene", str(scene), "--repeats", "1", "--quick")
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-1500:])
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith("shadebench: error:") and path.name in last and "Traceback" not in proc.stderr, last
