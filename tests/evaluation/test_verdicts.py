"""Verdict rules (evaluation/claims/verdicts.py, ../shared/READINGS.md R2-R5) on inputs with a
known answer: R2's T at the page's examples, R3's four verdicts at each boundary (lo = T,
hi = T, lo = 1, NaN), R4's weakest part and its secondary reading."""
import math

import pytest

from shadebench.evaluation.claims.verdicts import (DEPENDS, FAILS, HOLDS, SHORT, UNDECIDED, VERDICTS, about, at_most,
                                                   by_construction, cost_down, half_unit, nearly, productivity,
                                                   range_of, threshold, timed_verdict, times, up_to, weakest,
                                                   with_secondary)

NAN = float("nan")


@pytest.mark.parametrize("printed,want", [
    ("1.7", 0.05), ("1.83", 0.005), ("2.56", 0.005), ("12", 0.5), ("20", 0.5), ("0.00025", 5e-6), ("3", 0.5)])
def test_half_unit_of_the_last_printed_digit(printed, want):
    assert half_unit(printed) == pytest.approx(want)


def test_half_unit_of_the_last_significant_digit_for_about():
    assert half_unit("10", significant=True) == 5.0
    assert about("10").tolerance == 5.0  # "~10 %": 5-15 %


# R2's examples, as printed on the page
@pytest.mark.parametrize("printed,want", [
    ("1.7", 1.65), ("1.83", 1.825), ("2.56", 2.555), ("12", 11.5), ("6", 5.5), ("5", 4.5), ("3", 2.7),
    ("2", 1.8)])
def test_t_of_x_is_the_page_s(printed, want):
    assert threshold(printed) == pytest.approx(want, abs=1e-12)


def test_each_builder_s_number_is_the_page_s():
    assert times("1.7").threshold == pytest.approx(1.65)
    assert nearly("5").threshold == pytest.approx(4.5)  # "nearly five"
    assert nearly("2").threshold == pytest.approx(1.8)
    assert up_to("12").threshold == pytest.approx(11.5)
    assert up_to("2").threshold == pytest.approx(1.8)  # "up to 2" is T(2), not 1.95
    assert range_of("3", "5").threshold == pytest.approx(2.7)
    assert range_of("1.5", "2").threshold == pytest.approx(1.45)
    assert range_of("2.2", "4.4").threshold == pytest.approx(2.15)
    assert productivity("20").threshold == pytest.approx(1.195)  # "20 %": 1 + T(20)/100
    assert cost_down("15").threshold == pytest.approx(1 / (1 - 0.145))  # 1.170
    assert round(cost_down("15").threshold, 3) == 1.170
    assert at_most("3.14").threshold == 3.14


# R3 at each boundary
T = 1.65


@pytest.mark.parametrize("lo,hi,want", [
    (T, 2.0, HOLDS),            # lo = T: holds
    (T + 1e-9, T + 1e-9, HOLDS),
    (1.2, T, UNDECIDED),        # hi = T: the interval contains T
    (1.2, T - 1e-9, SHORT),     # just below T, lo above 1
    (1.0, 1.5, FAILS),          # lo = 1: no speed-up shown
    (1.0 + 1e-9, 1.5, SHORT),
    (0.8, 1.2, FAILS),
    (0.9, 3.0, UNDECIDED),      # straddles both T and 1: undecided, never a pass
    (1.5, 1.7, UNDECIDED),
    (NAN, 2.0, FAILS), (1.7, NAN, FAILS), (NAN, NAN, FAILS),  # NaN is never a pass
    (None, 2.0, FAILS),
    (2.0, 1.8, FAILS),          # an inverted interval is no measurement
])
def test_r3_verdicts_at_each_boundary(lo, hi, want):
    assert timed_verdict(lo, hi, T) == want


def test_a_timed_rule_decides_by_its_interval_not_its_point():
    rule = times("1.7")
    assert rule.decide(1.7, (1.6, 1.8)) == UNDECIDED  # the point alone would "hold"
    assert rule.decide(1.6, (1.66, 1.9)) == HOLDS
    assert rule.decide(1.3, (1.2, 1.4)) == SHORT


@pytest.mark.parametrize("rule,value,want", [
    (at_most("3"), 3.0, HOLDS), (at_most("3"), 3.01, FAILS), (at_most("0.29"), 0.291, FAILS),
    (at_most("0.0025"), NAN, FAILS), (at_most("3"), None, FAILS),
    (about("10"), 12.8, HOLDS), (about("10"), 15.01, FAILS), (about("10"), 4.9, FAILS),
    (about("4"), 4.0, HOLDS),
    (times("1.27"), 1.265, HOLDS), (times("1.27"), 1.264, FAILS),  # a deterministic ratio
    (times("1.27"), 4 / math.pi, HOLDS),
    (by_construction("x"), True, HOLDS), (by_construction("x"), False, FAILS),
])
def test_deterministic_figures(rule, value, want):
    assert rule.decide(value) == want


@pytest.mark.parametrize("parts,want", [
    ((HOLDS, HOLDS), HOLDS), ((HOLDS, FAILS), FAILS), ((SHORT, HOLDS), SHORT), ((SHORT, FAILS), FAILS),
    ((UNDECIDED, HOLDS), UNDECIDED), ((UNDECIDED, SHORT), SHORT), ((UNDECIDED, FAILS), FAILS),
    ((DEPENDS, HOLDS), DEPENDS), ((), FAILS), (("nonsense", HOLDS), FAILS)])
def test_r4_the_weakest_part_decides(parts, want):
    assert weakest(*parts) == want


@pytest.mark.parametrize("primary,secondary,want", [
    (HOLDS, FAILS, HOLDS), (FAILS, HOLDS, DEPENDS), (SHORT, HOLDS, DEPENDS), (UNDECIDED, HOLDS, DEPENDS),
    (FAILS, FAILS, FAILS), (SHORT, UNDECIDED, SHORT)])
def test_r4_holds_under_another_reading_only_from_a_secondary(primary, secondary, want):
    assert with_secondary(primary, secondary) == want


def test_there_is_no_any_of_n_rule():
    import shadebench.evaluation.claims.verdicts as v
    assert not hasattr(v, "combine")
    assert VERDICTS == (HOLDS, DEPENDS, UNDECIDED, SHORT, FAILS)


def test_a_rule_describes_itself_for_the_rules_table():
    rec = cost_down("15", "about 15 % less computation").as_record()
    assert rec["words"] == "about 15 % less computation" and rec["kind"] == "at_least"
    assert rec["rule"] == "T = 1.170: holds if >= T" and rec["threshold"] == pytest.approx(1.16959, abs=1e-5)
