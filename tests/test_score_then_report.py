"""Scoring a new method, then the report: ``shadebench score M`` times M against phong alone
and writes only M's records; ``report --add-method M`` then shows M in every table from those
records, every other method's figures as they were (issue: scoring a new method in seconds)."""
import json
import os
import subprocess
import sys

import pandas as pd

TOON = '''
def toon(scene, raster, out):
    """One grey over the coverage."""
    out[raster.ids >= 0] = 0.5
'''


def _run(*argv, cwd):
    proc = subprocess.run([sys.executable, "-m", "shadebench", *argv], cwd=cwd, capture_output=True,
                          text=True, timeout=600, env=dict(os.environ))
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc


def test_a_scored_method_joins_the_report_and_moves_no_other_figure(tmp_path):
    (tmp_path / "toon.py").write_text(TOON)
    common = ("--quick", "--scene", "sphere-low", "--repeats", "1")
    base = ("report", "--no-chapters", "--method", "phong", "--method", "flat", *common)
    _run(*base, "--out", str(tmp_path / "before"), cwd=tmp_path)
    results = os.path.join(os.environ["SHADEBENCH_CACHE"], "results")
    files = {f: open(os.path.join(results, f), "rb").read() for f in os.listdir(results)}
    scored = _run("score", "toon.py:toon", "--json", *common, cwd=tmp_path)
    assert "[score] sphere-low: render and time toon.py:toon against phong" in scored.stderr  # the plan
    rec, = json.loads(scored.stdout)
    assert rec["timing_processes"] >= 2 and rec["speedup_low"] <= rec["speedup"] <= rec["speedup_high"]
    after = {f: open(os.path.join(results, f), "rb").read() for f in os.listdir(results)}
    assert {f: b for f, b in after.items() if f in files} == files  # no other record rewritten
    _run(*base, "--add-method", "toon.py:toon", "--out", str(tmp_path / "after"), cwd=tmp_path)
    old = pd.read_csv(tmp_path / "before" / "results.csv").set_index("method")
    new = pd.read_csv(tmp_path / "after" / "results.csv").set_index("method")
    cols = [c for c in old.columns if c != "cached"]
    pd.testing.assert_frame_equal(new.loc[old.index, cols], old[cols])  # no other figure moved
    assert new.loc["toon.py:toon", "speedup"] == rec["speedup"]  # the score's own run
    assert "toon.py:toon" in (tmp_path / "after" / "REPORT.md").read_text()
