"""The record schema, one for every kind of method: what ``shadebench score --json`` prints
and ``results.csv`` holds, one record per (method, scene).

Every record has

- ``scene``, ``method`` (the label: name and changed parameters), ``method_name``,
  ``params``, ``thesis_ids``, ``family``, ``nmse_bound``, ``resolution``, ``reference``;
- ``status``: ``"ok"`` or ``"failed"``, and ``failure``: the reason (None when ok). A failed
  record keeps NaN metrics: it is shown as a failure, never scored;
- ``time_ms`` (the measurement engine's figure, :mod:`shadebench.evaluation.timing.engine`:
  the geometric mean over the timing processes of each process's median), ``time_ms_low`` /
  ``time_ms_high`` (its 95 % interval over the processes), ``rounds``, ``first_call_ms``
  (compile and first call, not timed work); frames also the fields of
  :mod:`shadebench.evaluation.runner.frame_timing` (``times_ms`` per process, the baseline's
  rounds of the same run, ``speedup`` with its interval, ``timing_run``, why timing stopped),
  and ``timing_venue``: what ran the timed code (``shadebench (Numba, 1 thread)``, or a GLSL
  method's GL renderer and driver version; its ``baseline`` is then ``glsl-phong`` on that
  device);
- the metrics of its kind: frames ``nmse``, ``psnr``, ``ssim``, ``max_abs``,
  ``coverage_mismatch``, ...; primitives ``rms_coverage_error``, ``max_abs_coverage_error``,
  ``intensity_error``, ``endpoint_error``, ``ns_per_pixel``, ``ns_per_primitive``, ...
"""
from __future__ import annotations

NAN = float("nan")
OK = "ok"
FAILED = "failed"
STATUSES = (OK, FAILED)
# the timing fields of every record (frame and primitive), and their values in a record whose
# method was not timed or never ran to the end (timing: evaluation/runner/frame_timing.py and
# evaluation/runner/primitive_scores.py, both through the measurement engine)
TIME_FIELDS = ("time_ms", "time_ms_low", "time_ms_high", "times_ms", "baseline", "baseline_times_ms",
               "speedup", "speedup_low", "speedup_high", "rounds", "timing_processes", "timing_run",
               "timed_at", "timing_seed", "timing_stopped", "timing_target", "timing_noise",
               "timing_disturbed", "timing_dropped", "first_call_ms", "timing_venue")
NO_TIMES = {"time_ms": NAN, "time_ms_low": NAN, "time_ms_high": NAN, "times_ms": [], "baseline": None,
            "baseline_times_ms": [], "speedup": NAN, "speedup_low": NAN, "speedup_high": NAN, "rounds": 0,
            "timing_processes": 0, "timing_run": None, "timed_at": None, "timing_seed": None,
            "timing_stopped": None, "timing_target": None, "timing_noise": NAN, "timing_disturbed": False,
            "timing_dropped": 0, "first_call_ms": NAN, "timing_venue": None}
# a primitive record's per-primitive times (NaN when not timed)
PRIMITIVE_TIMES = {"ns_per_pixel": NAN, "ns_per_primitive": NAN}


def ok_status() -> dict:
    """The status fields of a record that scored."""
    return {"status": OK, "failure": None}


def failed_status(reason: str) -> dict:
    """The status fields of a failed record, with its reason.

    >>> failed_status("no pixels drawn")
    {'status': 'failed', 'failure': 'no pixels drawn'}
    """
    return {"status": FAILED, "failure": str(reason)}


def is_failed(record: dict) -> bool:
    """True when ``record`` is a failure (its metrics are NaN and must not be scored)."""
    return record.get("status") == FAILED


def speedup(baseline: dict, record: dict) -> tuple[float, float, float]:
    """``(ratio, low, high)``: ``baseline``'s time over ``record``'s (> 1: ``record`` is faster)
    by the measurement engine's estimator (:func:`evaluation.timing.engine.estimate`: per
    process the median of the rounds' log ratios, a Student-t interval over the processes)
    on rounds of one timing run: the two records' own rounds when they come from one run,
    else ``record``'s rounds and those of its baseline in its run (``baseline_times_ms``)
    when ``baseline`` is the method it was timed against; otherwise, or if either failed,
    NaN.

    >>> a = {"status": "ok", "method": "phong", "timing_run": "r1", "times_ms": [[2.0, 2.2, 1.8], [2.1, 2.0, 2.2]]}
    >>> b = {"status": "ok", "method": "m", "timing_run": "r1", "times_ms": [[1.0, 1.1, 0.9], [1.05, 1.0, 1.1]]}
    >>> round(speedup(a, b)[0], 6)
    2.0
    >>> speedup(a, dict(b, timing_run="r2"))[0]
    nan
    """
    from shadebench.evaluation.timing.engine import estimate, look_level
    rounds = paired_rounds(baseline, record)
    return estimate(rounds, look_level()).as_tuple() if rounds else (NAN, NAN, NAN)


def paired_rounds(baseline: dict, record: dict) -> list:
    """Per timing process, ``(baseline's rounds, record's rounds)`` of one run (ms), as
    :func:`speedup` pairs them; ``[]`` when there are none (different runs, a failure)."""
    if is_failed(baseline) or is_failed(record):
        return []
    run = record.get("timing_run")
    if run and baseline.get("timing_run") == run:
        a, b = baseline.get("times_ms") or [], record.get("times_ms") or []
    elif run and record.get("baseline") and record.get("baseline") == baseline.get("method"):
        a, b = record.get("baseline_times_ms") or [], record.get("times_ms") or []
    else:
        return []
    if not a or not b or len(a) != len(b) or not all(isinstance(x, list) for x in list(a) + list(b)):
        return []
    return [(x, y) for x, y in zip(a, b)]


def with_speedups(records, baseline: str = "phong") -> list[dict]:
    """``records`` with ``speedup``, ``speedup_low``, ``speedup_high``: the time of the
    ``baseline`` record of the same scene over the record's own (:func:`speedup`, same run
    only; NaN without a baseline record of that run)."""
    base = {r["scene"]: r for r in records if r.get("method") == baseline}
    out = []
    for r in records:
        if r.get("baseline") not in (None, baseline):  # timed against its own venue's baseline
            out.append(r)  # (a GLSL method: GLSL Phong on the same GL device), its ratio kept
            continue
        b = base.get(r["scene"])
        ratio, lo, hi = speedup(b, r) if b is not None else (NAN, NAN, NAN)
        out.append({**r, "speedup": ratio, "speedup_low": lo, "speedup_high": hi})
    return out
