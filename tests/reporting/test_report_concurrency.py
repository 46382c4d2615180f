"""Two reports sharing the caches and one ``--out``, and a report killed while it builds its
chapters: the folder always holds one whole run's output (reporting/publish.py), and the run
started again ends it.

Both run on the session's cache, warm from the one quick report (tests/conftest.py), with
chapters on, on one scene: the claims are read from their cache and the main table from the
record cache, so the reports do the whole report's work without its cost (the killed run's
chapter sections are built again, so that the kill falls while they are being built).
"""
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from shadebench.reporting.digest import check

pytestmark = pytest.mark.xdist_group("quick-report")

SUBSET = ("--method", "phong", "--method", "flat", "--scene", "sphere-low")


def _report(out, *extra):
    return subprocess.Popen([sys.executable, "-m", "shadebench", "report", "--quick", "--out", str(out),
                             *SUBSET, *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "SHADEBENCH_PROGRESS": "plain"}, start_new_session=True)


def _one_whole_run(out):
    stated, actual = check(out)
    assert stated is not None and stated == actual, "REPORT.md and results.csv are not of one run"
    assert not list(out.glob(".partial-*")), "a staging folder was left behind"
    assert (out / "index.html").exists() and (out / "claims.json").exists()


def test_two_reports_at_once_share_the_caches_and_one_out(quick_report, tmp_path):
    out = tmp_path / "shared"
    a, b = _report(out), _report(out, "--method", "gouraud")  # two different outputs
    for p in (a, b):
        _, err = p.communicate(timeout=900)
        assert p.returncode == 0, err[-3000:]
    _one_whole_run(out)
    assert list((out / "img").glob("*.png")), "no figure was published"


def test_a_report_killed_in_its_chapters_leaves_the_last_report_and_resumes(quick_report, tmp_path):
    out = tmp_path / "killed"
    first = _report(out)
    _, err = first.communicate(timeout=900)
    assert first.returncode == 0, err[-3000:]
    before = (out / "REPORT.md").read_bytes()
    # another output (one method more), killed in the chapter sections, after the claims and
    # the main table: the stage where a report written in place had a new results.csv
    # beside the old REPORT.md
    # the chapter sections' cache is emptied, so that they are being built when the kill comes
    shutil.rmtree(Path(os.environ["SHADEBENCH_CACHE"]) / "sections", ignore_errors=True)
    second = _report(out, "--method", "gouraud")
    seen = []
    for line in second.stderr:
        seen.append(line)
        if line.startswith("[report] chapter "):
            break
    assert second.poll() is None, "the report ended before its chapters: nothing was killed"
    os.killpg(second.pid, signal.SIGKILL)  # the supervisor, its child and the timing processes
    second.wait(timeout=60)
    assert any(line.startswith("[report] chapter ") for line in seen), "".join(seen)[-3000:]
    stated, actual = check(out)
    assert stated == actual, "the killed run left REPORT.md and results.csv of two runs"
    assert (out / "REPORT.md").read_bytes() == before  # the last whole report, untouched
    assert list(out.glob(".partial-*")), "the killed run had no staging folder"
    third = _report(out, "--method", "gouraud")  # started again: it ends, and removes the killed run's staging folder
    _, err = third.communicate(timeout=900)
    assert third.returncode == 0, err[-3000:]
    _one_whole_run(out)


def test_a_staging_folder_is_taken_only_from_a_process_that_is_gone(tmp_path):
    """Another live process's staging folder stays; a dead one's (its owner lock free, also
    while the process is an unreaped zombie) is removed by the next report."""
    from shadebench.reporting import publish
    out = tmp_path / "out"
    hold = subprocess.Popen([sys.executable, "-c", (
        "import sys, time; from pathlib import Path; from shadebench.reporting.publish import staging_dir\n"
        f"print(staging_dir(Path({str(out)!r})), flush=True); time.sleep(600)")],
        stdout=subprocess.PIPE, text=True)
    theirs = Path(hold.stdout.readline().strip())
    try:
        mine = publish.staging_dir(out)
        assert theirs.is_dir() and mine.is_dir() and theirs != mine  # alive: kept
        (mine / "REPORT.md").write_text("x")
        publish.publish(mine, out)
        assert not mine.exists() and (out / "REPORT.md").read_text() == "x"
        hold.kill()
        os.waitid(os.P_PID, hold.pid, os.WEXITED | os.WNOWAIT)  # dead, not reaped: a zombie
        again = publish.staging_dir(out)
        assert not theirs.exists() and again.is_dir()
        publish.publish(again, out)
    finally:
        hold.kill()
        hold.wait()
