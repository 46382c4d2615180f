"""Verdict rules on inputs with a known answer (evaluation/claims/verdicts.py): just above, at
and just below each rule's threshold, NaN, and readings of several venues."""
import math

import pytest

from shadebench.evaluation.claims.verdicts import (DEPENDS, FAILS, HOLDS, SHORT, about, at_least, at_most,
                                                   both, combine, half_unit, less, nearly, reading)

NAN = float("nan")


@pytest.mark.parametrize("printed,minsig,want", [
    ("1.7", 1, 0.05), ("0.29", 1, 0.005), ("3", 1, 0.5), ("10", 1, 5.0), ("2", 2, 0.05),
    ("12", 2, 0.5), ("2.56", 2, 0.005), ("0.00025", 1, 5e-6), ("1.27", 1, 0.005), ("0.5", 1, 0.05)])
def test_half_unit(printed, minsig, want):
    assert half_unit(printed, minsig) == pytest.approx(want)


RULES = [  # (the thesis's words as a rule, measurement, verdict of one reading, interval)
    # a bound is a bound: C-B4's 3.01 % fails "<= 3 %", C-B6's 0.291 % fails "<= 0.29 %"
    (at_most("3"), 3.0, HOLDS, None), (at_most("3"), 3.01, FAILS, None), (at_most("3"), 2.99, HOLDS, None),
    (at_most("0.29"), 0.291, FAILS, None), (at_most("0.015"), 0.0152, FAILS, None),
    (at_most("0.0025"), NAN, FAILS, None), (at_most("3"), None, FAILS, None),
    # "1.7 times faster" from 1.65; below, faster than the baseline: short; not faster: fails
    (at_least("1.7"), 1.65, HOLDS, (1.6, 1.7)), (at_least("1.7"), 1.649, SHORT, (1.6, 1.7)),
    (at_least("1.7"), 1.2, SHORT, (1.1, 1.3)), (at_least("1.7"), 1.05, FAILS, (0.98, 1.1)),
    (at_least("1.7"), 0.8, FAILS, (0.7, 0.9)), (at_least("1.7"), NAN, FAILS, (NAN, NAN)),
    (at_least("1.7"), 1.3, FAILS, None),  # no interval: no "short" (an accuracy ratio)
    # "up to 2x" is 2.0 at two significant digits (C-L2's 1.46x falls short)
    (at_least("2"), 1.95, HOLDS, (1.9, 2.0)), (at_least("2"), 1.46, SHORT, (1.44, 1.48)),
    (at_least("12"), 11.5, HOLDS, (11, 12)), (at_least("12"), 4.63, SHORT, (4.51, 4.82)),
    # "nearly 2x" from 1.8 (C-L5b's 1.40x falls short)
    (nearly("2"), 1.8, HOLDS, (1.7, 1.9)), (nearly("2"), 1.79, SHORT, (1.7, 1.85)),
    (nearly("2"), 1.4, SHORT, (1.36, 1.43)),
    # "15 % less computation" is 1/0.85 = 1.176x, not 1.15x (C-V4b)
    (less("15"), 1.15, SHORT, (1.1, 1.2)), (less("15"), 1.15, FAILS, (0.95, 1.3)),
    (less("15"), 1.18, HOLDS, (1.1, 1.2)),
    (less("15"), 1.1, SHORT, (1.05, 1.15)),
    # "~10 %": 5-15 % (C-SA1); "~4 per halving"; "1.27x" to its printed digits (C-L5a)
    (about("10"), 12.8, HOLDS, None), (about("10"), 15.01, FAILS, None), (about("10"), 4.9, FAILS, None),
    (about("4"), 4.0, HOLDS, None), (about("1.27"), 4 / math.pi, HOLDS, None),
    (about("1.27"), 1.0, FAILS, None), (about("1.27"), 2.24, FAILS, None),
    (about("3"), 2.91, HOLDS, None), (about("3"), 2.31, FAILS, None),
]


@pytest.mark.parametrize("rule,value,want,interval", RULES,
                         ids=[f"{r.words}-{v}" for r, v, _, _ in RULES])
def test_one_reading(rule, value, want, interval):
    assert reading(value, rule, interval) == want


def test_thresholds_from_the_words():
    assert less("15").threshold == pytest.approx(1 / 0.85)
    assert at_least("1.7").threshold == pytest.approx(1.65)
    assert at_least("2").threshold == pytest.approx(1.95)
    assert nearly("2").threshold == pytest.approx(1.8)
    assert at_most("3.14").threshold == 3.14
    assert about("10").tolerance == 5.0


@pytest.mark.parametrize("readings,want", [
    ({"a": HOLDS, "b": HOLDS}, HOLDS),
    ({"a": HOLDS, "b": FAILS}, DEPENDS),  # one venue of several: holds under another reading
    ({"a": FAILS, "b": HOLDS, "c": SHORT}, DEPENDS),
    ({"a": SHORT, "b": FAILS}, SHORT),  # none meets the figure, one is faster: falls short
    ({"a": SHORT, "b": SHORT}, SHORT),
    ({"a": FAILS, "b": FAILS}, FAILS),
    ({"a": DEPENDS, "b": HOLDS}, DEPENDS),
    ({}, FAILS),  # nothing measured is never a pass
])
def test_combine_readings(readings, want):
    assert combine(readings) == want


@pytest.mark.parametrize("speed,error,want", [
    (HOLDS, HOLDS, HOLDS), (HOLDS, FAILS, FAILS), (SHORT, HOLDS, SHORT), (SHORT, FAILS, FAILS),
    (DEPENDS, HOLDS, DEPENDS), (FAILS, HOLDS, FAILS)])
def test_both_parts_must_hold(speed, error, want):
    assert both(speed, error) == want


def test_a_rule_describes_itself_for_the_threshold_table():
    rec = less("15", "about 15 % less computation").as_record()
    assert rec["words"] == "about 15 % less computation" and rec["kind"] == "at_least"
    assert rec["rule"] == "holds if >= 1.176" and rec["threshold"] == pytest.approx(1.1765, abs=1e-4)
