"""A report is built in a staging folder beside its ``--out`` and published into it at the
end, under a lock, so that ``--out`` always holds one whole run's output.

Two reports started at once with one ``--out`` each build their own staging folder
(``OUT/.partial-<pid>``); whichever ends last publishes last, and the folder then holds its
REPORT.md, results.csv, claims.json, index.html and figures, never a mix of both runs (the
digest on REPORT.md's last line, :mod:`reporting.digest`, checks REPORT.md and results.csv
together). A report killed before it ends leaves ``--out`` as the previous run left it; its
staging folder is removed by the next report that finds its owner lock free (the process
that held it is gone). The image gallery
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


OWNER = ".owner"
_HELD: dict = {}  # staging folder -> its owner file, locked while this process builds in it


def _abandoned(stage: Path) -> bool:
    """Whether no live process builds in ``stage``: its owner lock can be taken (the kernel
    releases a dead process's locks, also while the process is an unreaped zombie, where a
    pid test would call it alive)."""
    try:
        f = open(stage / OWNER, "a")
    except OSError:
        return True
    with f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return False
        return True


def staging_dir(out: Path) -> Path:
    """A new empty staging folder for this process in ``out`` (created, its owner lock held
    until :func:`publish`); staging folders no live process holds (a killed report's) are
    removed first."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    stage = out / f"{PARTIAL}{os.getpid()}"
    _release(stage)
    for old in out.glob(f"{PARTIAL}*"):
        if _abandoned(old):
            shutil.rmtree(old, ignore_errors=True)
    shutil.rmtree(stage, ignore_errors=True)
    # made under another name, locked, then renamed: a folder named .partial-* always has
    # its owner lock (another report never takes a folder being made for abandoned)
    new = out / f".new{PARTIAL}{os.getpid()}"
    shutil.rmtree(new, ignore_errors=True)
    new.mkdir()
    f = open(new / OWNER, "a")
    fcntl.flock(f, fcntl.LOCK_EX)
    os.replace(new, stage)
    _HELD[stage] = f
    return stage


def _release(stage: Path) -> None:
    f = _HELD.pop(stage, None)
    if f is not None:
        f.close()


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
        files = sorted(p for p in stage.rglob("*") if p.is_file() and p.name != OWNER)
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
    _release(stage)
