"""Verdict rules: how a measured figure meets the thesis's figure (``../shared/READINGS.md``).

Every claim declares, before anything is measured, its :class:`Reading`: the parts that
decide it (:class:`Part`: the deciding venue and unit, the baseline, the in-scope scenes,
how the scenes are aggregated, and the :class:`Rule` for the number), the secondary reading
the page lists (if any) and the context figures that are printed but never decide.

The general rules of the page, as implemented here:

**R2, numbers.** For a printed figure X, h is half a unit of its last printed digit and
``T(X) = max(X - h, 0.9 X)`` (:func:`threshold`): 1.7 -> 1.65, 1.83 -> 1.825, 12 -> 11.5,
6 -> 5.5, 3 -> 2.7, 2 -> 1.8.

=============================  =====================================================  ================
thesis's words                 a measurement ``v`` meets the figure when              builder
=============================  =====================================================  ================
"X times faster/more accurate" ``v >= T(X)``                                          :func:`times`
"nearly X" (майже)             ``v >= 0.9 X``                                         :func:`nearly`
"up to X" (до)                 the best in-scope case ``>= T(X)``                     :func:`up_to`
"X-Y" (a range)                the median over the in-scope cases ``>= T(X)``         :func:`range_of`
"productivity up by X %"       speed ratio ``>= 1 + T(X)/100``                        :func:`productivity`
"cost down by X %"             time ratio ``>= 1 / (1 - T(X)/100)``                   :func:`cost_down`
"<= X" (deterministic)         ``v <= X``, no tolerance                               :func:`at_most`
"~X", "about X"                ``|v - X| <=`` half a unit of X's last digit           :func:`about`
true by the method's design    the arithmetic condition holds                         :func:`by_construction`
=============================  =====================================================  ================

**R3, a timed figure** with 95 % interval ``[lo, hi]`` (:func:`timed_verdict`): *holds* if
``lo >= T``; *falls short* if ``hi < T`` and ``lo > 1``; *fails* if ``hi < T`` and
``lo <= 1``; *undecided* if ``lo < T <= hi``. A missing or non-finite figure fails.

**R4, several parts**: the weakest part's verdict (:func:`weakest`, in the order of
:data:`VERDICTS`); *holds under another reading* only where the claim's reading lists a
secondary one, the primary does not hold and the secondary does (:func:`with_secondary`).

**R5, by construction**: an arithmetic claim that is true by the method's design holds
"(by construction)" and is not an empirical finding (:attr:`Reading.by_construction`).

**R6, scope**: every :class:`Part` names its in-scope scenes; "average triangle" and "on
average" are the ratio of the times summed over them (``aggregate="sum"``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

HOLDS, DEPENDS, UNDECIDED, SHORT, FAILS = "holds", "depends", "undecided", "short", "fails"
VERDICTS = (HOLDS, DEPENDS, UNDECIDED, SHORT, FAILS)  # strongest first: R4 takes the last
WORDS = {HOLDS: "holds", DEPENDS: "holds under another reading", UNDECIDED: "undecided",
         SHORT: "falls short of the figure", FAILS: "fails"}
BY_CONSTRUCTION_WORDS = "holds (by construction)"

# how a part's figure is made from the in-scope scenes (R2, R6)
ONE, SUM, MEDIAN, BEST, EVERY = "one figure", "sum", "median", "best", "every"
AGGREGATES = {ONE: "one figure",
              SUM: "times summed: the average triangle",
              MEDIAN: "median over the in-scope cases",
              BEST: "the best in-scope case",
              EVERY: "every in-scope case"}


def half_unit(printed: str, significant: bool = False) -> float:
    """Half a unit of the last printed digit of ``printed`` ("1.7" -> 0.05, "12" -> 0.5,
    "20" -> 0.5, "0.00025" -> 5e-6: R2's h); with ``significant``, of its last significant
    digit, so an integer's trailing zeros do not count ("10" -> 5: R2's "about X").

    >>> half_unit("1.7"), half_unit("1.83"), half_unit("20"), half_unit("10", significant=True)
    (0.05, 0.005, 0.5, 5.0)
    """
    s = printed.strip().lower().split("e")[0].lstrip("-+")
    if "." in s:
        last = -len(s.split(".")[1])
    elif significant and s.strip("0"):
        last = len(s) - len(s.rstrip("0"))
    else:
        last = 0
    return 0.5 * 10.0 ** last


def threshold(printed: str) -> float:
    """R2's ``T(X) = max(X - h, 0.9 X)``, h half a unit of X's last printed digit.

    >>> [round(threshold(x), 6) for x in ("1.7", "1.83", "2.56", "12", "6", "5", "3", "2")]
    [1.65, 1.825, 2.555, 11.5, 5.5, 4.5, 2.7, 1.8]
    """
    x = float(printed)
    return max(x - half_unit(printed), 0.9 * x)


@dataclass(frozen=True)
class Rule:
    """A thesis figure and how a measurement meets it. ``kind``: ``at_least``, ``at_most``,
    ``about`` or ``by_construction``; ``threshold`` (and for ``about`` the half-width
    ``tolerance``) computed from the thesis's words by the builders; ``reading`` names the R2
    reading ("times", "up to", "range", ...)."""
    kind: str
    figure: float
    words: str  # the thesis's words for the figure, e.g. "up to 12 times"
    threshold: float
    tolerance: float = 0.0
    reading: str = ""

    def meets(self, value) -> bool:
        """Whether a deterministic ``value`` meets the figure; a missing or non-finite value
        never does."""
        v = _finite(value)
        if v is None:
            return False
        eps = 1e-12 * max(1.0, abs(self.threshold))  # float rounding only
        if self.kind == "at_most":
            return v <= self.threshold + eps
        if self.kind == "at_least":
            return v >= self.threshold - eps
        if self.kind == "about":
            return abs(v - self.figure) <= self.tolerance + eps
        if self.kind == "by_construction":
            return bool(value)
        raise ValueError(f"unknown rule kind {self.kind!r}")

    def decide(self, value, interval=None) -> str:
        """The verdict of one figure: R3 on ``interval`` (a timed figure's 95 % interval)
        for an ``at_least`` rule, else holds or fails on the value itself."""
        if interval is not None and self.kind == "at_least":
            return timed_verdict(interval[0], interval[1], self.threshold)
        return HOLDS if self.meets(value) else FAILS

    def describe(self) -> str:
        """The rule in words, for the claim's definition and the report's rules table."""
        t = format_threshold(self.threshold)
        if self.kind == "at_most":
            return f"holds if <= {t}"
        if self.kind == "at_least":
            return f"T = {t}: holds if >= T"
        if self.kind == "about":
            return f"holds if within {self.figure:g} ± {self.tolerance:.4g}"
        return "holds by construction if the arithmetic condition is met"

    def as_record(self) -> dict:
        return {"words": self.words, "figure": self.figure, "kind": self.kind,
                "threshold": self.threshold, "tolerance": self.tolerance,
                "reading": self.reading, "rule": self.describe()}


def format_threshold(t: float) -> str:
    """T as the rules table prints it: three decimals from 1 to 100 (1.170, 11.500), else four
    significant digits (0.00025, 1e-09).

    >>> format_threshold(1 / (1 - 0.145)), format_threshold(11.5), format_threshold(2.5e-4)
    ('1.170', '11.500', '0.00025')
    """
    if t != t:
        return ""
    return f"{t:.3f}" if 1 <= abs(t) < 100 else f"{t:.4g}"


def _finite(value):
    if isinstance(value, bool):
        return float(value)
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def timed_verdict(lo, hi, t: float) -> str:
    """R3: the verdict of a timed figure from its 95 % interval ``[lo, hi]`` against ``T``.

    >>> timed_verdict(1.7, 1.9, 1.65), timed_verdict(1.2, 1.6, 1.65), timed_verdict(0.9, 1.6, 1.65)
    ('holds', 'short', 'fails')
    >>> timed_verdict(1.5, 1.7, 1.65), timed_verdict(float("nan"), 2.0, 1.65)
    ('undecided', 'fails')
    """
    lo, hi = _finite(lo), _finite(hi)
    if lo is None or hi is None or lo > hi:
        return FAILS
    if lo >= t:
        return HOLDS
    if hi < t:
        return SHORT if lo > 1.0 else FAILS
    return UNDECIDED


# --- R2's builders -----------------------------------------------------------------------
def times(printed: str, words: str | None = None) -> Rule:
    """"X times faster", "accuracy X times higher": met from ``T(X)``."""
    return Rule("at_least", float(printed), words or f"{printed} times", threshold(printed), reading="times")


def nearly(printed: str, words: str | None = None) -> Rule:
    """"nearly X" (майже): met from ``0.9 X``."""
    x = float(printed)
    return Rule("at_least", x, words or f"nearly {printed} times", 0.9 * x, reading="nearly")


def up_to(printed: str, words: str | None = None) -> Rule:
    """"up to X" (до): the best in-scope case meets ``T(X)``."""
    return Rule("at_least", float(printed), words or f"up to {printed} times", threshold(printed),
                reading="up to")


def range_of(low: str, high: str, words: str | None = None) -> Rule:
    """"X-Y": the median over the in-scope cases meets ``T(X)`` (whether Y is reached is
    reported, never decides)."""
    return Rule("at_least", float(low), words or f"{low}-{high} times", threshold(low),
                reading=f"range (upper end {high} reported)")


def productivity(percent: str, words: str | None = None) -> Rule:
    """"productivity up by X %": the speed ratio meets ``1 + T(X)/100``."""
    return Rule("at_least", 1 + float(percent) / 100, words or f"{percent} % more productivity",
                1 + threshold(percent) / 100, reading="productivity")


def cost_down(percent: str, words: str | None = None) -> Rule:
    """"cost down by X %": the time ratio (old / new) meets ``1 / (1 - T(X)/100)``."""
    return Rule("at_least", 1 / (1 - float(percent) / 100), words or f"{percent} % less cost",
                1 / (1 - threshold(percent) / 100), reading="cost down")


def at_most(printed: str, words: str | None = None) -> Rule:
    """"<= X" on a deterministic quantity: met when it does not exceed X (no tolerance)."""
    x = float(printed)
    return Rule("at_most", x, words or f"<= {printed}", x, reading="bound")


def at_least(printed: str, words: str | None = None) -> Rule:
    """">= X" on a deterministic quantity: met when it is not below X (no tolerance)."""
    x = float(printed)
    return Rule("at_least", x, words or f">= {printed}", x, reading="bound")


def about(printed: str, words: str | None = None) -> Rule:
    """"~X", "about X": within half a unit of X's last printed digit either side."""
    x = float(printed)
    return Rule("about", x, words or f"~{printed}", x, half_unit(printed, significant=True), reading="about")


def by_construction(words: str) -> Rule:
    """R5: an arithmetic condition true by the method's design (no figure to meet)."""
    return Rule("by_construction", float("nan"), words, float("nan"), reading="by construction")


# --- a claim's declared reading ----------------------------------------------------------
@dataclass(frozen=True)
class Part:
    """One deciding part of a claim: its rule, the venue and unit that decide it, the
    baseline, the in-scope scenes (fixed before measuring) and how they are aggregated."""
    name: str
    rule: Rule
    venue: str = ""
    unit: str = ""
    baseline: str = ""
    scenes: tuple = ()
    aggregate: str = ONE

    def as_record(self) -> dict:
        return {"part": self.name, **self.rule.as_record(), "venue": self.venue, "unit": self.unit,
                "baseline": self.baseline, "scenes": list(self.scenes),
                "aggregate": AGGREGATES.get(self.aggregate, self.aggregate)}

    def describe(self) -> str:
        bits = [f"{self.name}: {self.venue}" if self.venue else self.name]
        if self.unit:
            bits.append(f"unit {self.unit}")
        if self.baseline:
            bits.append(f"baseline {self.baseline}")
        if self.scenes:
            bits.append(f"in-scope scenes {', '.join(self.scenes)} ({AGGREGATES.get(self.aggregate, self.aggregate)})")
        bits.append(f"thesis '{self.rule.words}', {self.rule.describe()}")
        return "; ".join(bits)


@dataclass(frozen=True)
class Reading:
    """How a claim is read (READINGS.md), declared when it is registered: its deciding
    ``parts`` (R4: the weakest decides), the ``secondary`` reading the page lists (the only
    source of "holds under another reading"), the ``context`` figures (printed, never
    deciding) and whether the claim is arithmetic (R5)."""
    parts: tuple
    secondary: str = ""
    context: str = ""
    by_construction: bool = False

    def part(self, name: str) -> Part:
        for p in self.parts:
            if p.name == name:
                return p
        raise KeyError(f"no part {name!r}; parts: {', '.join(p.name for p in self.parts)}")

    def describe(self) -> str:
        """The scope, printed at the head of the claim's definition."""
        s = "Reading (fixed before measuring): " + " | ".join(p.describe() for p in self.parts)
        if self.secondary:
            s += f" | secondary reading: {self.secondary}"
        if self.context:
            s += f" | context, never deciding: {self.context}"
        if self.by_construction:
            s += " | by construction (R5): not an empirical finding"
        return s

    def records(self) -> tuple:
        return tuple(p.as_record() for p in self.parts)


def weakest(*verdicts: str) -> str:
    """R4: the weakest of several parts' verdicts (holds > depends > undecided > short >
    fails); an unknown verdict counts as fails, and no parts at all fail."""
    if not verdicts:
        return FAILS
    return max((v if v in VERDICTS else FAILS for v in verdicts), key=VERDICTS.index)


def with_secondary(primary: str, secondary: str) -> str:
    """R4: "holds under another reading" (``depends``) when the primary reading does not hold
    and the page's secondary reading does; otherwise the primary verdict."""
    if primary != HOLDS and secondary == HOLDS:
        return DEPENDS
    return primary


def rule_records(*rules: Rule) -> tuple:
    """Rules as records (for claims that state extra rules beside their parts)."""
    return tuple(r.as_record() for r in rules)
