"""Verdict rules: how a measured figure meets the thesis's figure, from the thesis's own words.

Every claim states its rule once, as a :class:`Rule` built by one of the functions below, and
decides with :func:`reading` (one measured figure) and :func:`combine` (several readings:
definitions, venues, dtypes). The rules, by the thesis's words:

=====================  ===========================================================  ==========
thesis's words         a measurement ``v`` meets the figure ``X`` when               builder
=====================  ===========================================================  ==========
"<= X", "< X"          ``v <= X`` (a bound is a bound: no rounding tolerance)         at_most
"X times faster"       ``v >= X`` less half a unit of X's last printed digit, read    at_least
                       to two significant digits at least (1.7: 1.65; 2: 1.95;
                       2.56: 2.555): the thesis printed a measured figure rounded
"up to X times"        the best case (best scene) meets "X times faster"              at_least
"nearly X times"       ``v >= 0.9 X`` (nearly: within 10 % below)                     nearly
"~X", "about X"        ``|v - X|`` at most half a unit of X's last significant        about
                       digit (~10 %: 5-15 %; ~4: 3.5-4.5)
"X % less"             time ratio ``v >= 1 / (1 - X/100)`` (15 % less: 1.176x)        less
"X-Y times", "X-Y %"   the range's lower end as "X times faster" (20-30 % faster:     at_least
                       ratio >= 1.2 less 0.05)
=====================  ===========================================================  ==========

The verdicts: ``holds`` (every reading meets the figure); ``depends`` (some reading meets it,
another does not: "holds under another reading", the report names which); ``short`` (no
reading meets it but the effect is there: a speed-up whose whole 95 % interval is above 1,
"falls short of the figure"); ``fails`` (no reading meets it and there is no effect, or the
figure was not measured: NaN is never a pass).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

HOLDS, DEPENDS, SHORT, FAILS = "holds", "depends", "short", "fails"
VERDICTS = (HOLDS, DEPENDS, SHORT, FAILS)
WORDS = {HOLDS: "holds", DEPENDS: "holds under another reading", SHORT: "falls short of the figure",
         FAILS: "fails"}


def half_unit(printed: str, min_significant: int = 1) -> float:
    """Half a unit of the last significant digit of ``printed`` ("1.7" -> 0.05, "10" -> 5,
    "3" -> 0.5), read to at least ``min_significant`` significant digits ("2" with 2 -> 0.05):
    the rounding a measured figure printed so has been through.

    >>> half_unit("1.7"), half_unit("0.29"), half_unit("10"), half_unit("2", 2)
    (0.05, 0.005, 5.0, 0.05)
    """
    s = printed.strip().lower().split("e")[0].lstrip("-+")
    if "." in s:
        last = -len(s.split(".")[1])  # exponent of the last printed digit
    else:
        last = len(s) - len(s.rstrip("0")) if s.strip("0") else 0
    x = abs(float(s)) if s.strip("0.") else 0.0
    if x > 0:
        lead = math.floor(math.log10(x))
        last = min(last, lead - (min_significant - 1))
    return 0.5 * 10.0 ** last


@dataclass(frozen=True)
class Rule:
    """A thesis figure and how a measurement meets it: ``kind`` one of ``at_most``,
    ``at_least``, ``about``; ``threshold`` (and for ``about`` the half-width ``tolerance``)
    computed from the thesis's words by the builders."""
    kind: str
    figure: float
    words: str  # the thesis's words for the figure, e.g. "up to 12 times"
    threshold: float
    tolerance: float = 0.0

    def meets(self, value) -> bool:
        """Whether ``value`` meets the figure; a missing or non-finite value never does."""
        try:
            v = float(value)
        except (TypeError, ValueError):
            return False
        if not math.isfinite(v):
            return False
        eps = 1e-12 * max(1.0, abs(self.threshold))  # float rounding only
        if self.kind == "at_most":
            return v <= self.threshold + eps
        if self.kind == "at_least":
            return v >= self.threshold - eps
        if self.kind == "about":
            return abs(v - self.figure) <= self.tolerance + eps
        raise ValueError(f"unknown rule kind {self.kind!r}")

    def describe(self) -> str:
        """The rule in words, for the claim's definition and the report's threshold table."""
        t = f"{self.threshold:.4g}"
        if self.kind == "at_most":
            return f"holds if <= {t}"
        if self.kind == "at_least":
            return f"holds if >= {t}"
        return f"holds if within {self.figure:g} ± {self.tolerance:.4g}"

    def as_record(self) -> dict:
        """The JSON form (claims.json, the report's threshold table)."""
        return {"words": self.words, "figure": self.figure, "kind": self.kind,
                "threshold": self.threshold, "tolerance": self.tolerance, "rule": self.describe()}


def at_most(printed: str, words: str | None = None) -> Rule:
    """"<= X": a bound, met when the measurement does not exceed X."""
    x = float(printed)
    return Rule("at_most", x, words or f"<= {printed}", x)


def at_least(printed: str, words: str | None = None) -> Rule:
    """"X times faster" (or "up to X times", the best case; or "X-Y times", the lower end):
    met from X less half a unit of its last printed digit, read to two significant digits."""
    x = float(printed)
    return Rule("at_least", x, words or f"{printed}x", x - half_unit(printed, 2))


def nearly(printed: str, words: str | None = None) -> Rule:
    """"nearly X": met from 0.9 X (within 10 % below X)."""
    x = float(printed)
    return Rule("at_least", x, words or f"nearly {printed}x", 0.9 * x)


def about(printed: str, words: str | None = None) -> Rule:
    """"~X", "about X": met within half a unit of X's last printed digit either side."""
    x = float(printed)
    return Rule("about", x, words or f"~{printed}", x, half_unit(printed))


def less(percent: str, words: str | None = None) -> Rule:
    """"X % less computation", read as a time ratio (old / new): met from 1 / (1 - X/100)."""
    p = float(percent)
    return Rule("at_least", 1 / (1 - p / 100), words or f"{percent} % less", 1 / (1 - p / 100))


def rule_records(*rules: Rule) -> tuple:
    """The rules a claim applied, as :attr:`ClaimResult.rules` holds them."""
    return tuple(r.as_record() for r in rules)


def reading(value, rule: Rule, interval=None) -> str:
    """The verdict of one measured figure: ``holds`` if it meets the rule; for a speed-up
    (``interval`` given: its 95 % interval) ``short`` if it does not but the whole interval is
    above 1 (it is faster, by less than the figure); else ``fails``."""
    if rule.meets(value):
        return HOLDS
    if interval is not None and rule.kind == "at_least":
        lo = float(interval[0])
        if math.isfinite(lo) and lo > 1.0 and math.isfinite(float(value)):
            return SHORT
    return FAILS


def combine(readings: dict) -> str:
    """One verdict from the verdicts of several readings (definitions, venues, dtypes, or the
    parts of a two-part claim): ``holds`` if all hold, ``depends`` if some hold, ``short`` if
    none holds and some fall short, ``fails`` if all fail (and for no readings at all)."""
    vals = list(readings.values())
    if vals and all(v == HOLDS for v in vals):
        return HOLDS
    if any(v in (HOLDS, DEPENDS) for v in vals):
        return DEPENDS
    if any(v == SHORT for v in vals):
        return SHORT
    return FAILS


def both(first: str, second: str) -> str:
    """A claim of two conditions that must both hold ("N times faster at NMSE <= L"): the
    weaker of the two verdicts (holds > depends > short > fails)."""
    return max(first, second, key=VERDICTS.index)
