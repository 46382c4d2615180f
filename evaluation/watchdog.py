"""Isolation of a method that hangs or crashes the process: a supervisor re-runs the command.

Compiled (Numba ``nopython``) code holds the GIL and cannot be interrupted from Python, and a
method may kill the process outright (a segmentation fault from an out-of-bounds write). So
the command line runs its work in a child process (:func:`supervise`); before each call of a
method the child writes a *pending* marker (the failure record it would leave) and arms
:func:`faulthandler.dump_traceback_later` (a C-level timer that needs no GIL) to end the
child after ``$SHADEBENCH_METHOD_TIMEOUT`` seconds. When the child dies with a marker
pending, the supervisor writes that (method, scene) record as failed, with the reason (timed
out, or the signal / exit status that ended the process), and runs the command again: it
resumes from the result cache, with that pair recorded as failed and every other result kept.

Without a supervisor (library use, tests) :func:`guard` only records an overrun after the
call returns (see ``evaluation.runner.frames``).
"""
from __future__ import annotations

import faulthandler
import json
import os
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

from shadebench.core.cache import cache_dir, read_json, write_json

CHILD_ENV = "SHADEBENCH_SUPERVISED"      # set in the child: arm the C-level timer
FAILED_ENV = "SHADEBENCH_TIMED_OUT"      # record keys the supervisor recorded as failed
MAX_RESTARTS = 50


def method_timeout() -> float:
    """Seconds one call of a method may take (``$SHADEBENCH_METHOD_TIMEOUT``, default 600:
    the first call includes the Numba compile)."""
    try:
        return float(os.environ.get("SHADEBENCH_METHOD_TIMEOUT", "600"))
    except ValueError:
        return 600.0


def supervised() -> bool:
    """Whether this process is a child run by :func:`supervise` (its parent set
    ``$SHADEBENCH_SUPERVISED`` to its own pid)."""
    return os.environ.get(CHILD_ENV) == str(os.getppid())


def failed_keys() -> set:
    """The record keys the supervisor recorded as failed after a hang or crash
    (``$SHADEBENCH_TIMED_OUT``)."""
    return {k for k in os.environ.get(FAILED_ENV, "").split(",") if k}


def _pending_dir() -> Path:
    return cache_dir("pending")


@contextmanager
def guard(rec_path: Path, failure_record: dict):
    """Around one call of a method: in a supervised child, leave ``failure_record`` pending
    for ``rec_path`` and end the process if the call overruns :func:`method_timeout`."""
    if not supervised():
        yield
        return
    limit = method_timeout()
    marker = _pending_dir() / f"{os.getpid()}-{rec_path.stem}.json"
    write_json(marker, {"record_path": str(rec_path), "record": failure_record,
                        "armed": time.time(), "limit": limit})
    faulthandler.dump_traceback_later(limit, exit=True)
    try:
        yield
    finally:
        faulthandler.cancel_dump_traceback_later()
        marker.unlink(missing_ok=True)


def _die_with_parent() -> None:
    """Linux: the child is killed when the supervisor dies (so a killed run leaves no orphan
    writing to the cache)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)  # the supervisor ignores it; the child not
    try:
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _reason(rc: int, marker: dict) -> str:
    if rc < 0:
        try:
            name = signal.Signals(-rc).name
        except ValueError:
            name = str(-rc)
        return f"crashed the process (signal {name}) during a call; the run was resumed without it"
    if time.time() >= marker["armed"] + marker["limit"] - 0.5:
        return (f"timed out: a call ran longer than {marker['limit']:g} s"
                " ($SHADEBENCH_METHOD_TIMEOUT) and was stopped; the run was resumed without it")
    return f"ended the process (exit status {rc}) during a call; the run was resumed without it"


def supervise(argv: list[str]) -> int:
    """Run ``python -m shadebench argv`` as a child until it ends without a pending method;
    each method that hung or crashed it is recorded as failed and the child is run again."""
    env = dict(os.environ, **{CHILD_ENV: str(os.getpid())})
    old_int = signal.signal(signal.SIGINT, signal.SIG_IGN)  # the child handles Ctrl-C
    try:
        for _ in range(MAX_RESTARTS):
            child = subprocess.Popen([sys.executable, "-m", "shadebench", *argv], env=env,
                                     preexec_fn=_die_with_parent)
            rc = child.wait()
            pending = sorted(_pending_dir().glob(f"{child.pid}-*.json"))
            if rc in (130, -signal.SIGINT):  # the user's Ctrl-C is not the method's failure
                for path in pending:
                    path.unlink(missing_ok=True)
                return 130
            if rc == 0 or not pending:
                return rc if rc >= 0 else 128 - rc
            keys = [k for k in env.get(FAILED_ENV, "").split(",") if k]
            for path in pending:
                marker = read_json(path)
                path.unlink(missing_ok=True)
                if marker is None:
                    continue
                rec = dict(marker["record"], status="failed", failure=_reason(rc, marker))
                write_json(Path(marker["record_path"]), rec)
                keys.append(Path(marker["record_path"]).stem)
                print(f"shadebench: {rec['method']} on {rec['scene']}: {rec['failure']}",
                      file=sys.stderr, flush=True)
            env[FAILED_ENV] = ",".join(keys)
        print(f"shadebench: error: gave up after {MAX_RESTARTS} restarts", file=sys.stderr)
        return 1
    finally:
        signal.signal(signal.SIGINT, old_int)
