"""The record schema, one for every kind of method: what ``shadebench score --json`` prints
and ``results.csv`` holds, one record per (method, scene).

Every record has

- ``scene``, ``method`` (the label: name and changed parameters), ``method_name``,
  ``params``, ``thesis_ids``, ``family``, ``nmse_bound``, ``resolution``, ``reference``;
- ``status``: ``"ok"`` or ``"failed"``, and ``failure``: the reason (None when ok). A failed
  record keeps NaN metrics: it is shown as a failure, never scored;
- ``time_ms`` (median over the timed repeats, interleaved with the other methods of the
  call), ``time_ms_spread`` (their interquartile range), ``first_call_ms`` (compile and
  first call, not timed work);
- the metrics of its kind: frames ``nmse``, ``psnr``, ``ssim``, ``max_abs``,
  ``coverage_mismatch``, ...; primitives ``rms_coverage_error``, ``max_abs_coverage_error``,
  ``intensity_error``, ``endpoint_error``, ``ns_per_pixel``, ``ns_per_primitive``, ...
"""
from __future__ import annotations

NAN = float("nan")
OK = "ok"
FAILED = "failed"
# the timing fields of a record whose method never ran to the end
NO_TIMES = {"time_ms": NAN, "time_ms_spread": NAN, "first_call_ms": NAN,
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
