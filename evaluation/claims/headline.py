"""A claim's one-line form: the one measured figure that decides it, beside the thesis's.

:func:`headline` fills the headline fields of a :class:`~shadebench.evaluation.claims.registry.ClaimResult`
from values the claim has just measured (never typed-in numbers) and writes the line the
report and ``shadebench claim ID`` show, e.g.::

    max relative error 3.16 % (thesis <= 3.14 %): fails; 9.05 % for cos^n >= 1/2

Numbers are printed with 3 significant digits (:func:`sig3`); a missing or non-finite
figure prints as ``n/a``, never as 0.
"""
from __future__ import annotations

import dataclasses
import math

VERDICT_WORDS = {"holds": "holds", "fails": "fails", "depends": "holds in part"}


def sig3(v) -> str:
    """``v`` with 3 significant digits (no exponent between 1e-3 and 1e5); ``n/a`` if missing."""
    if v is None:
        return "n/a"
    try:
        x = float(v)
    except (TypeError, ValueError):
        return str(v)
    if not math.isfinite(x):
        return "n/a" if math.isnan(x) else ("inf" if x > 0 else "-inf")
    if x == 0:
        return "0"
    if isinstance(v, int) or (hasattr(v, "dtype") and getattr(v.dtype, "kind", "") in "iu"):
        return str(int(v))  # counts print as counts
    if 1e-3 <= abs(x) < 1e5:
        digits = max(0, 2 - int(math.floor(math.log10(abs(x)))))
        return f"{x:.{digits}f}"
    return f"{x:.2e}"


def figure(value, unit: str = "", spread=None) -> str:
    """``1.52× ± 0.04`` / ``3.16 %`` / ``2.1e-05``: a value with its unit and spread."""
    u = "×" if unit.strip() == "x" else unit.strip()
    sep = "" if u == "×" or not u else " "
    s = f"{sig3(value)}{sep}{u}"
    if spread is not None:
        s += f" ± {sig3(spread)}"
    return s


def headline(res, *, what: str, value, unit: str = "", spread=None, thesis: str,
             note: str = ""):
    """``res`` with headline, headline_unit, headline_spread, thesis_figure and summary set.

    ``what`` names the figure ("max relative error"), ``value``/``unit``/``spread`` are the
    measured figure, ``thesis`` the thesis's figure in words ("<= 3.14 %"), ``note`` what a
    reader needs beside the verdict (the other definition, the other venues)."""
    v = None if value is None else (int(value) if isinstance(value, int) else float(value))
    sp = None if spread is None else float(spread)
    line = (f"{what} {figure(v, unit, sp)} (thesis {thesis}):"
            f" {VERDICT_WORDS.get(res.verdict, res.verdict)}")
    if note:
        line += f"; {note}"
    line = line.replace("<=", "≤").replace(">=", "≥")
    return dataclasses.replace(res, headline=v, headline_unit=unit, headline_spread=sp,
                               thesis_figure=thesis, summary=line)
