"""A claim's one-line form: the one measured figure that decides it, beside the thesis's.

:func:`headline` fills the headline fields of a :class:`~shadebench.evaluation.claims.claim_registry.ClaimResult`
from values the claim has just measured (never typed-in numbers) and writes the line the
report and ``shadebench claim ID`` show, e.g.::

    max relative error 3.16 % (thesis <= 3.14 %): fails; 9.05 % for cos^n >= 1/2

Numbers are printed with 3 significant digits (:func:`sig3`); a missing or non-finite
figure prints as ``n/a``, never as 0.
"""
from __future__ import annotations

import dataclasses
import math

from shadebench.evaluation.claims.verdicts import BY_CONSTRUCTION_WORDS, HOLDS, WORDS as VERDICT_WORDS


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


def figure(value, unit: str = "", spread=None, interval=None) -> str:
    """``1.52× ± 0.04`` / ``1.52× (95 % 1.48-1.56)`` / ``3.16 %`` / ``2.1e-05``: a value with
    its unit and spread or 95 % interval.

    >>> figure(1.523, "x", interval=(1.48, 1.561))
    '1.52× (95 % 1.48-1.56)'
    """
    u = "×" if unit.strip() == "x" else unit.strip()
    sep = "" if u == "×" or not u else " "
    s = f"{sig3(value)}{sep}{u}"
    if interval is not None:
        s += f" (95 % {sig3(interval[0])}-{sig3(interval[1])})"
    elif spread is not None:
        s += f" ± {sig3(spread)}"
    return s


def headline(res, *, what: str, value, unit: str = "", spread=None, thesis: str,
             note: str = "", interval=None, verdict_words: str | None = None,
             by_construction: bool = False, context: tuple = ()):
    """``res`` with headline, headline_unit, headline_spread (or headline_interval),
    thesis_figure and summary set.

    ``what`` names the figure ("max relative error"), ``value``/``unit``/``spread`` are the
    measured figure, ``interval`` its 95 % interval (speed figures; then the spread is half
    its width), ``thesis`` the thesis's figure in words ("<= 3.14 %"), ``note`` what a reader
    needs beside the verdict (the other definition, the other venues), ``verdict_words`` the
    qualifier of the verdict words ("unreachable in this venue" prints "fails: unreachable in
    this venue"). ``by_construction`` (R5): a claim true by the method's design reads "holds (by
    construction)". ``context``: lines of figures that never decide (other venues, dtypes,
    definitions), kept in the result for the report to print under the claim."""
    v = None if value is None else (int(value) if isinstance(value, int) else float(value))
    iv = None if interval is None else (float(interval[0]), float(interval[1]))
    sp = (iv[1] - iv[0]) / 2 if iv is not None else (None if spread is None else float(spread))
    words = (BY_CONSTRUCTION_WORDS if by_construction and res.verdict == HOLDS
             else VERDICT_WORDS.get(res.verdict, res.verdict))
    line = (f"{what} {figure(v, unit, None if iv else sp, iv)} (thesis {thesis}):"
            f" {words}" + (f": {verdict_words}" if verdict_words else ""))
    if note:
        line += f"; {note}"
    line = line.replace("<=", "≤").replace(">=", "≥")
    return dataclasses.replace(res, headline=v, headline_unit=unit, headline_spread=sp,
                               headline_interval=iv, thesis_figure=thesis, summary=line,
                               context=tuple(context) or res.context)
