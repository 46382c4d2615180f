"""Claims: every registered claim returns the same record shape; C-G1 can fail."""
import copy

import pytest

from shadebench.evaluation.registry import claims


@pytest.mark.parametrize("claim_id", sorted(claims()))
def test_claim_record_shape(claim_id):
    res = claims()[claim_id].measure(quick=True, log=lambda *_: None)
    assert res.verdict in ("holds", "fails", "depends")
    assert res.definition and res.unit
    assert res.measured is not None


def test_g1_detects_a_non_constant_increment(prepared):
    from shadebench.evaluation.claims.gouraud import span_increment_deviation
    prep = prepared["sphere-low"]
    dev, spans = span_increment_deviation(prep)
    assert spans > 100 and dev < 1e-9
    broken = copy.copy(prep)
    broken.raster = copy.copy(prep.raster)
    broken.raster.planes = prep.raster.planes.copy()
    broken.raster.planes[:, 0, 0] *= 1.001  # a wrong per-triangle increment
    assert span_increment_deviation(broken)[0] > 1e-6
