"""The record schema, one for every kind of method: what ``shadebench score --json`` prints
and ``results.csv`` holds, one record per (method, scene).

Every record has

- ``scene``, ``method`` (the label: name and changed parameters), ``method_name``,
  ``params``, ``thesis_ids``, ``family``, ``nmse_bound``, ``resolution``, ``reference``;
- ``status``: ``"ok"`` or ``"failed"``, and ``failure``: the reason (None when ok). A failed
  record keeps NaN metrics: it is shown as a failure, never scored;
- ``time_ms`` (the median over the rounds of one interleaved run,
  :mod:`shadebench.evaluation.timing`), ``time_ms_low`` / ``time_ms_high`` (its 95 %
  bootstrap interval), ``rounds``, ``first_call_ms`` (compile and first call, not timed
  work); frames also ``times_ms`` (the rounds), ``timing_run`` (the run's id: a ratio of two
  records is defined only within one run, :func:`speedup`), ``timing_noise`` and
  ``timing_converged``;
- the metrics of its kind: frames ``nmse``, ``psnr``, ``ssim``, ``max_abs``,
  ``coverage_mismatch``, ...; primitives ``rms_coverage_error``, ``max_abs_coverage_error``,
  ``intensity_error``, ``endpoint_error``, ``ns_per_pixel``, ``ns_per_primitive``, ...
"""
from __future__ import annotations

NAN = float("nan")
OK = "ok"
FAILED = "failed"
# the timing fields of a record whose method never ran to the end
NO_TIMES = {"time_ms": NAN, "time_ms_low": NAN, "time_ms_high": NAN, "rounds": 0, "first_call_ms": NAN,
            "ns_per_pixel": NAN, "ns_per_primitive": NAN}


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
    """``(ratio, low, high)``: ``baseline``'s time over ``record``'s (> 1: ``record`` is faster),
    ``time_ms`` over ``time_ms`` exactly, with the 95 % interval of a paired bootstrap of
    their rounds (:func:`shadebench.evaluation.timing.ratio_of_medians`). Both records must
    come from one timing run of one scene; otherwise, or if either failed, NaN.

    >>> a = {"status": "ok", "timing_run": "r1", "time_ms": 2.0, "times_ms": [2.0, 2.2, 1.8]}
    >>> b = {"status": "ok", "timing_run": "r1", "time_ms": 1.0, "times_ms": [1.0, 1.1, 0.9]}
    >>> speedup(a, b)[0]
    2.0
    >>> speedup(a, dict(b, timing_run="r2"))[0]
    nan
    """
    from shadebench.evaluation.timing import ratio_of_medians
    if is_failed(baseline) or is_failed(record) or not baseline.get("timing_run") \
            or baseline.get("timing_run") != record.get("timing_run"):
        return NAN, NAN, NAN
    return ratio_of_medians(baseline.get("times_ms") or [], record.get("times_ms") or [])


def with_speedups(records, baseline: str = "phong") -> list[dict]:
    """``records`` with ``speedup``, ``speedup_low``, ``speedup_high``: the time of the
    ``baseline`` record of the same scene over the record's own (:func:`speedup`, same run
    only; NaN without a baseline record of that run)."""
    base = {r["scene"]: r for r in records if r.get("method") == baseline}
    out = []
    for r in records:
        b = base.get(r["scene"])
        ratio, lo, hi = speedup(b, r) if b is not None else (NAN, NAN, NAN)
        out.append({**r, "speedup": ratio, "speedup_low": lo, "speedup_high": hi})
    return out
