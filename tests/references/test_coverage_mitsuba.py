"""The one-off cross-check of the exact coverage with Mitsuba 3 (orthographic camera, box
filter, 64 x 64 stratified samples without jitter): Mitsuba and the same grid evaluated on
the shapely polygons agree within one sample (1/4096) per pixel; the grid itself differs
from the exact area by its quantisation (<= 1/64 for an edge along a grid row)."""


def test_mitsuba_agrees_with_the_coverage_reference():
    from shadebench.references.coverage_mitsuba import crosscheck
    r = crosscheck()
    assert r["max_abs_mitsuba_vs_grid"] <= r["one_sample"] + 1e-6
    assert r["max_abs_mitsuba_vs_exact"] <= r["grid_row_bound"]
    assert r["max_abs_grid_vs_exact"] <= r["grid_row_bound"]
