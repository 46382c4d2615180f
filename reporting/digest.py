"""The committed report is one run's output: the last line of ``REPORT.md`` is the SHA-256 of
everything above it and of ``results.csv`` as that run wrote them, so an edit by hand to
either (or a report file from another run) shows (``tests/reporting/test_committed_report.py``)."""
from __future__ import annotations

import hashlib
from pathlib import Path

PREFIX = "Content digest (SHA-256 of this file above this line and of results.csv): "


def digest(body: str, results_csv: bytes) -> str:
    """The hex SHA-256 of ``body`` (REPORT.md without its digest line) then ``results_csv``."""
    h = hashlib.sha256(body.encode("utf-8"))
    h.update(results_csv)
    return h.hexdigest()


def stamped(body: str, results_csv: bytes) -> str:
    """``body`` (ending in a newline) with its digest line appended."""
    return body + PREFIX + digest(body, results_csv) + "\n"


def check(report_dir) -> tuple[str | None, str]:
    """(the digest the REPORT.md in ``report_dir`` states or None, the digest of its contents)."""
    d = Path(report_dir)
    text = (d / "REPORT.md").read_text(encoding="utf-8")
    body, _, last = text.rstrip("\n").rpartition("\n")
    stated = last[len(PREFIX):] if last.startswith(PREFIX) else None
    return stated, digest(body + "\n", (d / "results.csv").read_bytes())
