"""The command line: every subcommand, JSON shapes, and clear errors with exit code 2."""
import json
import subprocess
import sys

import numpy as np
import pytest

from shadebench.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_help_for_every_command():
    for cmd in ("report", "score", "render", "reference", "list", "scene", "claim"):
        proc = subprocess.run([sys.executable, "-m", "shadebench", cmd, "--help"],
                              capture_output=True, text=True)
        assert proc.returncode == 0 and "usage: shadebench" in proc.stdout


def test_console_script_is_installed():
    proc = subprocess.run(["shadebench", "list", "scenes"], capture_output=True, text=True)
    assert proc.returncode == 0 and "sphere-low" in proc.stdout


def test_list(capsys):
    code, out, _ = run(capsys, "list", "methods", "--json")
    rows = json.loads(out)
    assert code == 0 and {"phong", "gouraud", "flat"} <= {r["name"] for r in rows}
    assert all({"name", "thesis_ids", "family", "description"} <= set(r) for r in rows)
    code, out, _ = run(capsys, "list", "claims", "--json")
    assert code == 0 and all({"id", "thesis", "description"} <= set(r) for r in json.loads(out))
    code, out, _ = run(capsys, "list", "scenes")
    assert code == 0 and "exponents" in out


def test_claim_json_has_the_one_line_fields(capsys):
    code, out, _ = run(capsys, "claim", "C-V1a", "--json")
    rec = json.loads(out)
    assert code == 0
    assert {"summary", "headline", "headline_unit", "headline_spread", "thesis_figure"} <= set(rec)
    # the headline is the measured figure the verdict reads (psi <= pi/2 range), not a typed number
    assert rec["headline"] == pytest.approx(rec["measured"]["z in [sqrt2, 2] (psi <= pi/2)"])
    assert rec["headline_unit"] == "%" and rec["verdict"] in rec["summary"]
    code, out, _ = run(capsys, "claim", "C-V1a")
    assert code == 0 and out.startswith("C-V1a: max relative error")


def test_score_json(capsys):
    code, out, err = run(capsys, "score", "phong", "--scene", "sphere-low", "--scene", "torus",
                         "--quick", "--json", "--repeats", "3")
    assert code == 0, err
    recs = json.loads(out)
    assert [r["scene"] for r in recs] == ["sphere-low", "torus"]
    for r in recs:
        assert {"scene", "method", "nmse", "coverage_mismatch", "psnr", "ssim", "max_abs",
                "time_ms", "time_ms_low", "time_ms_high", "rounds", "timing_run"} <= set(r)
        assert r["time_ms_low"] <= r["time_ms"] <= r["time_ms_high"] and r["rounds"] >= 3
        # phong is exact up to the float32 rounding of the reference (NMSE ~1e-13 measured)
        assert r["nmse"] <= 1e-11 and r["time_ms"] > 0
    assert "[1/2]" in err and "[2/2]" in err  # progress on stderr


def test_score_external_method_and_params(capsys):
    code, out, err = run(capsys, "score", "renderer.methods.classic:gouraud", "--scene",
                         "sphere-low", "--quick", "--json", "--param", "perspective=false",
                         "--repeats", "2")
    assert code == 0, err
    assert json.loads(out)[0]["params"]["perspective"] is False


def test_render_and_reference(tmp_path, capsys):
    from shadebench.core.image_io import read_exr
    code, _, err = run(capsys, "render", "flat", "cylinder", "--quick", "-o", str(tmp_path / "f.exr"))
    assert code == 0, err
    rgb, alpha, meta = read_exr(tmp_path / "f.exr")
    assert rgb.shape == (128, 128, 3) and meta["method"] == "flat" and alpha.max() == 1
    code, _, err = run(capsys, "reference", "cylinder", "--quick", "-o", str(tmp_path / "r.exr"))
    assert code == 0, err
    ref, ralpha, _ = read_exr(tmp_path / "r.exr")
    assert np.array_equal(ralpha, alpha)


def test_scene_json_and_export(tmp_path, capsys):
    code, out, _ = run(capsys, "scene", "near", "--json", "--export-mesh", str(tmp_path / "m.ply"))
    data = json.loads(out)
    assert code == 0 and data["camera"]["fov_x"] == 60.0 and data["lights"][0]["kind"] == "point"
    assert (tmp_path / "m.ply").stat().st_size > 0
    # the written spec is itself a valid scene file
    spec_path = tmp_path / "near.json"
    spec_path.write_text(out)
    code, out2, _ = run(capsys, "scene", str(spec_path), "--json")
    assert code == 0 and json.loads(out2)["hash"] == data["hash"]


@pytest.mark.parametrize("argv,message", [
    (["score", "phong", "--scene", "nope"], "unknown scene 'nope'"),
    (["score", "nomethod"], "unknown method 'nomethod'"),
    (["score", "nosuchmodule:fn"], "cannot import module"),
    (["score", "phong", "--param", "bogus=1", "--scene", "sphere-low"], "unknown parameter"),
    (["claim", "C-NOPE"], "unknown claim"),
    (["reference", "sphere-low", "--spp", "2", "-o", "/tmp/x.exr"], "square"),
])
def test_bad_input_exits_2_with_message(capsys, argv, message):
    code, _, err = run(capsys, *argv)
    assert code == 2 and message in err


def test_bad_scene_files_exit_2(tmp_path, capsys):
    bad_mesh = tmp_path / "broken.obj"
    bad_mesh.write_text("this is not a mesh\nf 1 2 3\n")
    spec = json.loads(subprocess.run([sys.executable, "-m", "shadebench", "scene", "sphere-low",
                                      "--json"], capture_output=True, text=True).stdout)
    spec["objects"][0]["geometry"] = {"kind": "mesh", "path": "broken.obj"}
    (tmp_path / "s.json").write_text(json.dumps(spec))
    code, _, err = run(capsys, "score", "phong", "--scene", str(tmp_path / "s.json"), "--quick")
    assert code == 2 and "broken.obj" in err
    spec["objects"][0]["geometry"] = {"kind": "icosphere"}
    spec["objects"][0]["material"]["n"] = 0
    (tmp_path / "s.json").write_text(json.dumps(spec))
    code, _, err = run(capsys, "score", "phong", "--scene", str(tmp_path / "s.json"))
    assert code == 2 and "exponent must be positive" in err and "s.json" in err


@pytest.mark.xdist_group("quick-report")  # the session's one quick report, in its worker
def test_report_quick(quick_report):
    tmp_path = quick_report
    md = (tmp_path / "REPORT.md").read_text()
    # the run's own stage table: in the page and as JSON
    stages = {r["stage"]: r for r in json.loads((tmp_path / "p.json").read_text())["stages"]}
    for name in ("references (local)", "main table (scored, timed) and gallery", "claims", "section chapter5", "total"):
        assert name in stages and stages[name]["wall_s"] >= 0, name
    # the main table times its pairs (a cold quick cache) or reads them; the references never time
    assert stages["references (local)"]["timed_s"] == 0.0
    assert 0.0 <= stages["main table (scored, timed) and gallery"]["timed_s"] <= stages["total"]["timed_s"]
    assert "### Stages of this run" in md and "| claims |" in md
    # every stage of the run has a budget (a renamed stage keeps its budget); a quick run uses none
    from shadebench.reporting.stage_budgets import BUDGETS
    assert set(stages) - {"total"} <= set(BUDGETS), set(stages) - set(BUDGETS)
    assert all(r["budget_s"] is None for r in stages.values())
    kernels = next(r for n, r in stages.items() if n.startswith("kernels"))
    assert {"aa references", "surface references", "gi references"} <= {p["stage"] for p in kernels["parts"]}
    assert "alongside: " in kernels["note"]
    assert "NMSE against the Mitsuba reference" in md
    assert "llvm_ad_rgb" in md or "scalar_rgb" in md
    # chapter 2: every B function as its GLSL file beside its Numba version
    ch2 = md[md.index("### The B functions in GLSL beside their Numba versions"):]
    ch2 = ch2[:ch2.index("\n### ")]
    from shadebench.renderer.shading.specular import FUNCTIONS
    assert all(f"renderer/glsl_methods/{k}.glsl" in ch2 for k in FUNCTIONS), ch2[:2000]
    html = (tmp_path / "index.html").read_text()
    for img in ("gallery/sphere-low-reference.png", "gallery/sphere-low-gouraud-error.png"):
        assert img in html and img not in md and (tmp_path / img).exists()  # gallery: HTML only
    for img in ("img/error-scale.png", "img/nmse-vs-density.png"):
        assert img in md and img in html and (tmp_path / img).exists()
    # the speed claims read exactly the records of results.csv (one timing run per scene)
    import pandas as pd
    results = pd.read_csv(tmp_path / "results.csv").set_index(["method", "scene"])
    claims = {c["id"]: c for c in json.loads((tmp_path / "claims.json").read_text())}
    # every record carries its deciding parts (the declared reading) and their verdicts
    for c in claims.values():
        assert {r["part"] for r in c["rules"]} == set(c["parts"]) and isinstance(c["context"], list), c["id"]
    for cid, method in (("C-S1", "s1-quadratic"), ("C-SA2", "sa-adaptive"), ("C-COMB", "comb-b7-v4-sa"),
                        ("C-S2", "s2-surface"), ("C-V4c", "v4-approx")):
        per_scene = claims[cid]["measured"]["speedup"]
        assert per_scene
        for scene, ratio in per_scene.items():
            assert ratio == round(results.loc[(method, scene), "speedup"], 3), (cid, scene)
            assert results.loc[(method, scene), "timing_stopped"] in ("decided", "budget", "last look")
    # results.csv holds the records as the run left them: every record's run is the one its
    # cache entry holds (a later stage never times a cached pair again)
    from shadebench.core.cache import cache_dir
    from shadebench.reporting.chapter4 import TEXTURED
    runs = {}
    for path in cache_dir("results").glob("*.json"):  # the report ran on this worker's cache
        rec = json.loads(path.read_text())
        runs[(rec["method"], rec["scene"], rec["reference"], rec["repeats"])] = rec.get("timing_run")
    rows = results.reset_index()
    rows = rows[rows.scene.isin(TEXTURED) & (rows.status == "ok")]
    assert len(rows) > 10
    for r in rows.itertuples():
        assert runs[(r.method, r.scene, r.reference, r.repeats)] == r.timing_run, (r.method, r.scene)


@pytest.mark.parametrize("processes", [1, 2])
def test_bench_frame_times_every_venue_with_the_engine(capsys, monkeypatch, processes):
    """``bench frame --json``: shadebench's two ``phong`` builds and llvmpipe's generic and
    specialised shader timed by the measurement engine in ``--processes`` timing processes;
    each row's ms and each ratio are the engine's estimators of the rounds the result carries,
    the headline is against the faster shader, every image scores against the reference
    (structure and consistency only: speeds are measured in benchmarks, not asserted)."""
    pytest.importorskip("moderngl")
    from shadebench.evaluation.timing.engine import estimate, job_estimate, look_level
    # an allocator setting is recorded and warned about (dask's nanny once set one unseen)
    monkeypatch.setenv("MALLOC_ARENA_MAX", "4")
    code, out, err = run(capsys, "bench", "frame", "--scene", "sphere-low", "--quick",
                         "--processes", str(processes), "--json")
    if code == 2 and "unavailable" in err:
        pytest.skip(err.strip())
    assert code == 0, err
    res = json.loads(out)
    assert res["environment"]["MALLOC_ARENA_MAX"] == "4" and res["environment"]["LP_NUM_THREADS"] == "1"
    assert "allocator is tuned" in err
    assert res["processes"] == processes and res["rounds"] >= 1  # disturbed rounds are left out
    assert res["stopped"] in ("decided", "budget", "last look")
    assert f"{processes} fresh processes x" in res["timing"] and str(res["seed"]) in res["timing"]
    assert not {"alone_frames", "per_process", "repeats"} & set(res)
    level = look_level()
    rows = {r["label"]: r for r in res["rows"]}
    assert set(rows) == {"shadebench phong", "shadebench phong[dtype=float32]", "llvmpipe glsl-b0",
                         "llvmpipe glsl-b0 specialised"}
    for r in rows.values():
        assert not {"alone_ms", "blocks_ms", "by_position_ms"} & set(r)
        assert r["nmse"] < 1e-3 and r["coverage_mismatch"] == 0 and r["first_call_ms"] > 0
        assert [len(t) for t in r["times_ms"]] == [res["rounds"]] * processes
        t = job_estimate(r["times_ms"], level)
        assert r["median_ms"] == pytest.approx(t.value, rel=1e-9) and r["median_ms"] > 0
        if processes > 1:
            assert r["low_ms"] == pytest.approx(t.low, rel=1e-9)
            assert r["low_ms"] <= r["median_ms"] <= r["high_ms"]
        else:  # the interval is over processes: none with one
            assert r["low_ms"] is None and r["high_ms"] is None
    assert set(res["ratios"]) == {"shadebench phong", "shadebench phong[dtype=float32]"}
    for sb, vs in res["ratios"].items():
        assert set(vs) == {"llvmpipe glsl-b0", "llvmpipe glsl-b0 specialised"}
        for g, x in vs.items():  # t(shadebench) / t(llvmpipe), the engine's estimator
            e = estimate(list(zip(rows[sb]["times_ms"], rows[g]["times_ms"])), level)
            assert x["ratio"] == pytest.approx(e.value, rel=1e-9)
            assert x["ratio"] != pytest.approx(1 / e.value, rel=1e-3)  # the orientation
            if processes > 1:
                assert x["low"] == pytest.approx(e.low, rel=1e-9) and x["low"] <= x["ratio"] <= x["high"]
    h = res["headline"]
    faster = min(("llvmpipe glsl-b0", "llvmpipe glsl-b0 specialised"), key=lambda g: rows[g]["median_ms"])
    assert h["shadebench"] == "shadebench phong"
    assert h["vs"] == faster and h["ratio"] == res["ratios"]["shadebench phong"][faster]["ratio"]
