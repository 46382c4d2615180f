"""``shadebench animate`` and ``shadebench sweep`` through the command line, as a user runs
them: their outputs and JSON, and a bad argument's exit status 2 with the field named."""
import json
import os
import subprocess
import sys

import pytest


def _run(*argv, cwd=None, timeout=600):
    return subprocess.run([sys.executable, "-m", "shadebench", *argv], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, env=dict(os.environ, SHADEBENCH_PROGRESS="plain"))


def test_animate_writes_frames_and_metrics(tmp_path):
    out = tmp_path / "anim"
    proc = _run("animate", "gouraud", "sphere-low", "--frames", "3", "--quick", "--out", str(out), "--json")
    assert proc.returncode == 0, proc.stderr[-2000:]
    metrics = json.loads((out / "metrics.json").read_text())
    printed = json.loads(proc.stdout[proc.stdout.index("{"):])
    assert printed["summary"] == metrics["summary"]
    s = metrics["summary"]
    assert 0 < s["nmse_median"] < 1 and s["fps_median"] > 0
    assert len(list(out.glob("frame_*.png"))) == 3 and (out / "sequence.png").exists()


@pytest.mark.parametrize("argv, field", [
    (("animate", "gouraud", "sphere-low", "--frames", "0", "--quick"), "frames"),
    (("animate", "gouraud", "sphere-low", "--mode", "spin", "--quick"), "mode"),
    (("animate", "nosuch", "sphere-low", "--quick"), "nosuch"),
    (("sweep", "gouraud", "--exponent", "x", "--quick"), "exponent"),
])
def test_bad_arguments_exit_2_naming_the_field(argv, field, tmp_path):
    proc = _run(*argv, cwd=tmp_path, timeout=120)
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-1500:])
    assert field in proc.stderr and "Traceback" not in proc.stderr, proc.stderr[-1500:]


def test_sweep_on_a_local_cluster_prints_its_grid(tmp_path):
    pytest.importorskip("dask.distributed")
    proc = _run("sweep", "gouraud", "--scene", "sphere-low", "--exponent", "8,64", "--quick",
                "--workers", "1", "--json", cwd=tmp_path, timeout=900)
    assert proc.returncode == 0, proc.stderr[-2000:]
    d = json.loads(proc.stdout[proc.stdout.index("{"):])
    rows = d["records"]
    assert d["speedups_against"] == "gouraud"
    tasks = {r["task"] for r in rows}
    assert len(tasks) == 2, tasks  # one task per exponent of the grid
    assert {r["method"] for r in rows} == {"gouraud"}  # phong is timed with it, not listed
    assert all(r["status"] == "ok" and r["time_ms"] > 0 for r in rows), rows
