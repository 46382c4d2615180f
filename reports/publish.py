"""A report is built in a staging folder beside its ``--out`` and published into it at the
end, under a lock, so that ``--out`` always holds one whole run's output.

Two reports started at once with one ``--out`` each build their own staging folder
(``OUT/.partial-<pid>``); whichever ends last publishes last, and the folder then holds its
REPORT.md, results.csv, claims.json, index.html and figures, never a mix of both runs (the
digest on REPORT.md's last line, :mod:`reports.digest`, checks REPORT.md and results.csv
together). A report killed before it ends leaves ``--out`` as the previous run left it; its
staging folder is removed by the next report that finds its process gone. The image gallery
(``OUT/gallery``) is not staged: it is a cache of PNG files keyed by what they show, each
written atomically, shared by every run.
"""
from __future__ import annotations

import fcntl
import os
import shutil
from contextlib import contextmanager
from pathlib import Path

PARTIAL = ".partial-"
LOCK = ".lock"
STAGED = ("img",)  # folders replaced as a whole set of files: stale ones from earlier runs go


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def staging_dir(out: Path) -> Path:
    """A new empty staging folder for this process in ``out`` (created); staging folders of
    processes that are gone (a killed report) are removed first."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for old in out.glob(f"{PARTIAL}*"):
        pid = old.name[len(PARTIAL):]
        if not pid.isdigit() or (int(pid) != os.getpid() and not _alive(int(pid))):
            shutil.rmtree(old, ignore_errors=True)
    stage = out / f"{PARTIAL}{os.getpid()}"
    shutil.rmtree(stage, ignore_errors=True)
    stage.mkdir()
    return stage


@contextmanager
def locked(out: Path):
    """An exclusive lock on ``out`` (``out/.lock``, ``fcntl.flock``): held while a report is
    published, waited for by another one."""
    with open(Path(out) / LOCK, "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def publish(stage: Path, out: Path) -> None:
    """Move every file of ``stage`` into ``out`` (each by ``os.replace``), under
    :func:`locked`; in the :data:`STAGED` folders, files this run did not write are removed;
    then ``stage`` is removed."""
    stage, out = Path(stage), Path(out)
    with locked(out):
        files = sorted(p for p in stage.rglob("*") if p.is_file())
        for sub in STAGED:
            keep = {p.relative_to(stage) for p in files if p.relative_to(stage).parts[0] == sub}
            for old in (out / sub).rglob("*") if (out / sub).is_dir() else ():
                if old.is_file() and old.relative_to(out) not in keep:
                    old.unlink()
        # REPORT.md last: it appears once everything it refers to is in place
        files.sort(key=lambda p: p.name == "REPORT.md")
        for p in files:
            dest = out / p.relative_to(stage)
            dest.parent.mkdir(parents=True, exist_ok=True)
            os.replace(p, dest)
    shutil.rmtree(stage, ignore_errors=True)
