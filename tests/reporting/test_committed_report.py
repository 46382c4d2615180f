"""The committed report is exactly one run's output: REPORT.md's last line is the digest of
the file above it and of results.csv as that run wrote them (reporting/digest.py)."""
import shutil
from pathlib import Path

import pytest

from shadebench.reporting.digest import check

COMMITTED = Path(__file__).resolve().parents[2] / "reports"


def test_the_committed_report_is_one_run_s_unedited_output():
    stated, actual = check(COMMITTED)
    assert stated is not None, "REPORT.md has no digest line: not written by the report builder"
    assert stated == actual, "REPORT.md or results.csv differ from what the run that wrote them wrote"


@pytest.mark.xdist_group("quick-report")
def test_a_report_states_its_digest_and_an_edit_breaks_it(quick_report, tmp_path):
    stated, actual = check(quick_report)
    assert stated == actual
    copy = tmp_path / "r"
    copy.mkdir()
    for f in ("REPORT.md", "results.csv"):
        shutil.copy(quick_report / f, copy / f)
    text = (copy / "REPORT.md").read_text(encoding="utf-8")
    (copy / "REPORT.md").write_text(text.replace("fails", "holds", 1), encoding="utf-8")
    assert check(copy)[0] != check(copy)[1]  # an edit by hand shows
