"""Each stage's budget (reporting/stage_budgets.py): declared, summing to the run's, shown."""
from shadebench.reporting.stage_budgets import BUDGETS, TOTAL_S, budget_table_md, with_budgets


def test_the_budgets_sum_to_the_runs_target_and_say_what_they_pay_for():
    assert abs(sum(b.seconds for b in BUDGETS.values()) - TOTAL_S) < 1e-9
    assert all(b.seconds > 0 and len(b.reason) > 10 for b in BUDGETS.values())
    assert len(budget_table_md()) == len(BUDGETS) + 3


def test_a_stage_past_its_budget_is_marked_and_a_quick_run_has_none():
    name = "section chapter6"
    rows = [{"stage": name, "wall_s": BUDGETS[name].seconds + 5, "note": "Mach table 20 s"},
            {"stage": "summary plots", "wall_s": 0.5, "note": ""},
            {"stage": "a stage without a budget", "wall_s": 1e6, "note": ""},
            {"stage": "total", "wall_s": TOTAL_S + 1, "note": ""}]
    over, within, unbudgeted, total = with_budgets(rows, quick=False)
    assert over["budget_s"] == BUDGETS[name].seconds and over["note"].startswith("OVER BUDGET")
    assert over["note"].endswith("Mach table 20 s")  # the measured parts stay
    assert within["budget_s"] == BUDGETS["summary plots"].seconds and "OVER" not in within["note"]
    assert unbudgeted["budget_s"] is None and "OVER" not in unbudgeted["note"]
    assert total["budget_s"] == TOTAL_S and total["note"].startswith("OVER BUDGET")
    assert all(r["budget_s"] is None and "OVER" not in r["note"] for r in with_budgets(rows, quick=True))
    assert rows[0]["note"] == "Mach table 20 s"  # the caller's rows are not changed
