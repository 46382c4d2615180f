"""Claims: every registered claim returns the same record shape with its one-line form;
C-G1 can fail."""
import copy
import math

import pytest

from shadebench.evaluation.claims.claim_registry import claims


@pytest.mark.xdist_group("quick-report")  # the session's one quick report, in its worker
@pytest.mark.parametrize("claim_id", sorted(claims()))
def test_claim_record_shape(claim_id, quick_report):
    """Every claim's record as the quick report wrote it (claims.json): no claim is measured
    again for this; each claim's rule is checked by the table-driven verdict tests."""
    import json
    info = claims()[claim_id]
    rows = {r["id"]: r for r in json.loads((quick_report / "claims.json").read_text())}
    assert claim_id in rows, f"{claim_id} is missing from the report's claims.json"
    res = rows[claim_id]
    from shadebench.evaluation.claims.verdicts import DEPENDS, VERDICTS, weakest
    assert res["verdict"] in VERDICTS
    assert res["definition"].startswith("Reading (fixed before measuring)")
    # every deciding part of the declared reading is recorded with its threshold (the report's
    # rules table) and has its own verdict; R4: the weakest part decides, and "holds under
    # another reading" only where the reading lists a secondary one
    assert [r["part"] for r in res["rules"]] == [p.name for p in info.reading.parts]
    for rule in res["rules"]:
        assert rule["words"] and "holds" in rule["rule"] and math.isfinite(rule["threshold"])
    assert set(res["parts"]) == {p.name for p in info.reading.parts}
    assert all(v in VERDICTS for v in res["parts"].values())
    if info.reading.secondary and res["verdict"] == DEPENDS:
        assert weakest(*res["parts"].values()) != "holds"
    else:
        assert res["verdict"] == weakest(*res["parts"].values()), (res["verdict"], res["parts"])
    assert res["measured"] is not None
    # the one-line form is built from a measured headline figure
    from shadebench.evaluation.claims.headline import VERDICT_WORDS, sig3
    assert res["headline"] is not None and math.isfinite(res["headline"]), res["headline"]
    assert res["thesis"] and res["summary"]
    assert sig3(res["headline"]) in res["summary"] and VERDICT_WORDS[res["verdict"]] in res["summary"]
    assert res["thesis"].replace("<=", "≤").replace(">=", "≥") in res["summary"]


def test_sig3_prints_three_significant_digits_and_never_hides_a_missing_value():
    from shadebench.evaluation.claims.headline import figure, sig3
    assert [sig3(v) for v in (3.14159, 0.0070123, 123456.0, 1.5e-13, 0.0)] == \
        ["3.14", "0.00701", "1.23e+05", "1.50e-13", "0"]
    assert sig3(None) == sig3(float("nan")) == "n/a"
    assert figure(1.716, "x", 0.0412) == "1.72× ± 0.0412"
    assert figure(3.157, "%") == "3.16 %"


def test_g1_detects_a_non_constant_increment(prepared):
    from shadebench.evaluation.claims.gouraud_claims import span_increment_deviation
    prep = prepared["sphere-low"]
    dev, spans = span_increment_deviation(prep)
    assert spans > 100 and dev < 1e-9
    broken = copy.copy(prep)
    broken.raster = copy.copy(prep.raster)
    broken.raster.planes = prep.raster.planes.copy()
    broken.raster.planes[:, 0, 0] *= 1.001  # a wrong per-triangle increment
    assert span_increment_deviation(broken)[0] > 1e-6
