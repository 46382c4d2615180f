"""Chapter 5: the 2-D corpus, the exact coverage, the line/circle/curve methods and their
derivations (17/32, the L6 fits), bad input, and property tests over random primitives."""
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from shadebench.core.primitive_sets import PRIMITIVE_CORPUS, PRIMITIVE_CORPUS_QUICK, PrimitiveError, PrimitiveSet
from shadebench.references.coverage import exact_coverage
from shadebench.renderer.registry import PRIMITIVE, get_method, methods


def lines_set(rows, res=(64, 64), width=1.0, name="t"):
    return PrimitiveSet(name, "line", "test", res, {"generator": "explicit", "lines": rows}, width)


def draw(name, prims, **params):
    m = get_method(name, PRIMITIVE).with_params(**params)
    return m.shade(prims, **m.params)


def pixels(f, pid=None):
    sel = np.ones(len(f.pid), bool) if pid is None else f.pid == pid
    return set(zip(f.x[sel].tolist(), f.y[sel].tolist()))


# ------------------------------------------------------------------------------- corpus
def test_corpus_hashes_are_stable_distinct_and_sets_build():
    assert len({s.hash for s in PRIMITIVE_CORPUS.values()}) == len(PRIMITIVE_CORPUS)
    assert PRIMITIVE_CORPUS["lines-star"].hash == PrimitiveSet(**{
        k: v for k, v in PRIMITIVE_CORPUS["lines-star"].__dict__.items()}).hash
    star = PRIMITIVE_CORPUS_QUICK["lines-star"].build()
    ang = np.degrees(np.arctan2(star.lines[:, 3] - star.lines[:, 1], star.lines[:, 2] - star.lines[:, 0])) % 360
    for a in (0, 45, 90, 135, 180, 225, 270, 315):
        assert np.min(np.abs(ang - a)) < 1e-6  # axes and exact diagonals present
    rnd = PRIMITIVE_CORPUS["lines-random"].build()
    L = np.hypot(rnd.lines[:, 2] - rnd.lines[:, 0], rnd.lines[:, 3] - rnd.lines[:, 1])
    assert len(rnd.lines) == 2000 and L.min() >= 1.0 - 1e-9 and L.max() <= 500 + 1e-9


def test_conic_general_form_vanishes_on_the_arc():
    for a in PRIMITIVE_CORPUS_QUICK["conics"].build().conics:
        c = a.coefficients()
        x, y = a.polyline(0.5).T
        f = c[0] * x * x + c[1] * y * y + 2 * c[2] * x * y + 2 * c[3] * x + 2 * c[4] * y + c[5]
        assert np.abs(f).max() < 1e-9, a.type


@pytest.mark.parametrize("recipe,field", [
    ({"lines": [[0, 0, float("nan"), 3]]}, "lines[0].x1"),
    ({"lines": [[0, 0, 1]]}, "lines"),
])
def test_bad_lines_name_the_field(recipe, field):
    with pytest.raises(PrimitiveError, match=field.replace("[", r"\[").replace("]", r"\]")):
        PrimitiveSet("bad", "line", "", (32, 32), {"generator": "explicit", **recipe}).build()


def test_bad_widths_radii_and_conics():
    with pytest.raises(PrimitiveError, match="width"):
        lines_set([[0, 0, 5, 5]], width=-1).build()
    with pytest.raises(PrimitiveError, match="width"):
        lines_set([[0, 0, 5, 5]], width=0).build()
    with pytest.raises(PrimitiveError, match=r"circles\[1\]\.r"):
        PrimitiveSet("c", "circle", "", (32, 32), {"circles": [[5, 5, 2], [5, 5, -1]]}).build()
    with pytest.raises(PrimitiveError, match="degenerate ellipse"):
        PrimitiveSet("k", "conic", "", (32, 32), {"conics": [{"type": "ellipse", "params": [5, 5, 0, 2, 0]}]}).build()
    with pytest.raises(PrimitiveError, match=r"circles\[0\]\.r"):
        PrimitiveSet("c", "circle", "", (32, 32), {"circles": [[5, 5, 1e9]]}).build()
    with pytest.raises(PrimitiveError, match=r"triangles\[0\]\.y2"):
        PrimitiveSet("m", "triangles", "", (32, 32), {"triangles": [[[0, 0], [5, 0], [0, 1e12]]]}).build()
    with pytest.raises(PrimitiveError, match="collinear"):
        PrimitiveSet("k", "conic", "", (32, 32), {"conics": [{"type": "parabola", "params": [0, 0, 1, 1, 2, 2]}]}).build()


def test_out_of_frame_lines_are_clipped_and_zero_length_lines_are_empty():
    p = lines_set([[-50, 10, 100, 10], [5, 5, 5, 5], [-9, -9, -3, -3], [1e5, 3, 2e5, 3]]).build()
    assert p.dropped == 3 and len(p.lines) == 1
    assert np.allclose(p.lines[0], [-0.5, 10, 63.5, 10])
    for name, m in methods(PRIMITIVE).items():
        if "line" in m.needs:
            f = draw(name, p)
            assert np.isfinite(f.v).all() and f.x.min() >= -1 and f.x.max() <= 64


# ------------------------------------------------------------------------------ coverage
def test_exact_coverage_areas():
    p = PRIMITIVE_CORPUS_QUICK["lines-random"].build()
    f = exact_coverage(p)
    area = np.bincount(f.pid, f.v, len(p.lines))
    L = np.hypot(p.lines[:, 2] - p.lines[:, 0], p.lines[:, 3] - p.lines[:, 1])
    assert np.allclose(area, L, atol=1e-9)  # width 1, inside the frame
    assert f.v.min() > 0 and f.v.max() <= 1
    c = PrimitiveSet("c", "circle", "", (64, 64), {"circles": [[31.3, 30.8, 12.0], [10.2, 11.7, 0.2]]}).build()
    f = exact_coverage(c)
    area = np.bincount(f.pid, f.v, 2)
    assert abs(area[0] - 2 * math.pi * 12) < 2e-5  # annulus 11.5..12.5
    assert abs(area[1] - math.pi * 0.7 ** 2) < 2e-5  # r < w/2: a disk of radius r + 1/2


# ------------------------------------------------------------------------- line methods
def test_l1_equals_bresenham_and_l2_is_symmetric_within_half_a_step():
    for name in ("lines-star", "lines-random"):
        p = PRIMITIVE_CORPUS_QUICK[name].build()
        b, l1, l2 = draw("bresenham", p), draw("l1-statistical", p), draw("l2-counter", p)
        assert np.array_equal(np.c_[b.pid, b.x, b.y], np.c_[l1.pid, l1.x, l1.y]) or \
            all(pixels(b, i) == pixels(l1, i) for i in range(len(p.lines)))
        for i, (x0, y0, x1, y1) in enumerate(np.floor(p.lines + 0.5)):
            got = pixels(l2, i)
            mirror = {(int(x0 + x1 - x), int(y0 + y1 - y)) for x, y in got}
            # point symmetric, except the centre pixel when the centre is a tie (BP even, MP odd)
            assert len(got ^ mirror) <= 2
            assert got == pixels(b, i) or len(got ^ pixels(b, i)) <= 2 * max(abs(x1 - x0), abs(y1 - y0))
            steep = abs(y1 - y0) > abs(x1 - x0)
            for x, y in got:  # maximal accuracy: within 1/2 of the line on the minor axis
                if steep:
                    ideal = x0 + (x1 - x0) * (y - y0) / (y1 - y0)
                    assert abs(x - ideal) <= 0.5 + 1e-9
                elif x1 != x0:
                    ideal = y0 + (y1 - y0) * (x - x0) / (x1 - x0)
                    assert abs(y - ideal) <= 0.5 + 1e-9


def test_l3_is_exact_away_from_the_ends():
    p = lines_set([[3.2, 10.7, 60.1, 31.4], [5.5, 3.3, 9.1, 60.2]]).build()
    f, ref = draw("l3-area", p), exact_coverage(p)
    for i, (x0, y0, x1, y1) in enumerate(p.lines):
        got = {(x, y): v for x, y, v in zip(f.x[f.pid == i], f.y[f.pid == i], f.v[f.pid == i])}
        exp = {(x, y): v for x, y, v in zip(ref.x[ref.pid == i], ref.y[ref.pid == i], ref.v[ref.pid == i])}
        for (x, y), v in exp.items():
            if min(math.hypot(x - x0, y - y0), math.hypot(x - x1, y - y1)) > 3:
                assert abs(got.get((x, y), 0.0) - v) < 1e-9


def test_17_32_is_the_minimax_offset_rounded_to_32nds():
    from shadebench.renderer.primitives.pixel_models import disk_fraction, minimax_offset
    c = minimax_offset()
    assert abs(c - 0.5289) < 1e-3 and round(c * 32) == 17
    h = np.linspace(0, 0.5, 1001)
    # the condition: the best slope-1 line; 17/32 is within 1/64 of it
    assert np.abs(disk_fraction(h) - (h + c)).max() < np.abs(disk_fraction(h) - (h + 0.5)).max()
    assert abs(disk_fraction(0.0) - 0.5) < 1e-12 and abs(disk_fraction(0.5) - 1.0) < 1e-12


def test_l6_fits_are_least_squares_fits_of_the_slab_volume():
    from shadebench.renderer.primitives.pixel_models import L6A, cone_slab_volume, cone_strip
    h = np.linspace(0, 1, 20001)
    V = cone_slab_volume(h)
    assert abs(V[-1] - 0.5) < 1e-9 and abs(V[0]) < 1e-12
    fit = np.polyfit(h, V, 2)
    assert np.allclose(fit, L6A, atol=1e-3)  # the printed coefficients, recovered
    d = np.linspace(0, 1.5, 7)
    assert np.allclose(cone_strip(d), cone_slab_volume(d + 0.5) - cone_slab_volume(d - 0.5), atol=1e-9)


def test_peer_ellipse_orientation_matches_the_parametric_ellipse():
    p = PrimitiveSet("e", "conic", "", (128, 128), {"conics": [{"type": "ellipse",
                                                               "params": [60, 60, 40, 15, 30]}]}).build()
    f = draw("skimage-ellipse", p)
    pts = p.conics[0].polyline(0.1)
    d = np.min(np.hypot(f.x[:, None] - pts[None, :, 0], f.y[:, None] - pts[None, :, 1]), axis=1)
    assert d.mean() < 0.6


# --------------------------------------------------------------------------- properties
coord = st.floats(-20, 84, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(coord, coord, coord, coord), min_size=1, max_size=4))
def test_line_methods_in_range_and_inside_the_bounding_box(rows):
    p = lines_set([list(r) for r in rows]).build()
    for name, m in methods(PRIMITIVE).items():
        if "line" not in m.needs:
            continue
        f = draw(name, p)
        assert np.isfinite(f.v).all() and (f.v >= 0).all() and (f.v <= 1 + 1e-12).all(), name
        for i, (x0, y0, x1, y1) in enumerate(p.lines):
            s = f.pid == i
            if s.any():  # 1.5 px of cone filter + 1/2 of end-point rounding
                assert f.x[s].min() >= min(x0, x1) - 2.5 and f.x[s].max() <= max(x0, x1) + 2.5, name
                assert f.y[s].min() >= min(y0, y1) - 2.5 and f.y[s].max() <= max(y0, y1) + 2.5, name
    ref = exact_coverage(p)
    assert (ref.v >= 0).all() and (ref.v <= 1).all()


def _has_tie(x0, y0, x1, y1):
    dx, dy = abs(x1 - x0), abs(y1 - y0)
    dx, dy = max(dx, dy), min(dx, dy)
    return dx > 0 and any((2 * dy * t + dx) % (2 * dx) == 0 for t in range(dx + 1))  # delta = 1/2


@settings(max_examples=30, deadline=None)
@given(st.integers(2, 60), st.integers(2, 60), st.integers(2, 60), st.integers(2, 60))
def test_reflection_symmetry(x0, y0, x1, y1):
    from hypothesis import assume
    assume(not _has_tie(x0, y0, x1, y1))
    # L5's promise I(BP - x, MP - y) = I(x, y): the full loop's image is point symmetric,
    # and the half loop with mirroring (C-L5b) reproduces it exactly
    p = lines_set([[x0, y0, x1, y1]]).build()
    full, half = draw("l5-circular", p), draw("l5-circular", p, symmetric=True)
    a = {(int(x), int(y)): v for x, y, v in zip(full.x, full.y, full.v)}
    b = {(int(x), int(y)): v for x, y, v in zip(half.x, half.y, half.v)}
    assert a == b
    assert all(abs(a[(x0 + x1 - x, y0 + y1 - y)] - v) < 1e-12 for (x, y), v in a.items())
    l2 = pixels(draw("l2-counter", p))
    assert l2 == pixels(draw("bresenham", p))  # no tie: L2 is Bresenham
    # L3 (sub-pixel ends) is mirror symmetric about x = 31.5
    r = lines_set([[63 - x0 + 0.3, y0 + 0.2, 63 - x1 + 0.3, y1 + 0.7]]).build()
    s = lines_set([[x0 - 0.3, y0 + 0.2, x1 - 0.3, y1 + 0.7]]).build()
    a, b = draw("l3-area", r), draw("l3-area", s)
    da = {(int(x), int(y)): v for x, y, v in zip(a.x, a.y, a.v)}
    db = {(63 - int(x), int(y)): v for x, y, v in zip(b.x, b.y, b.v)}
    assert da.keys() == db.keys() and all(abs(da[k] - db[k]) < 1e-9 for k in da)


@settings(max_examples=25, deadline=None)
@given(st.floats(0, 63), st.floats(0, 63), st.floats(0, 30))
def test_circle_methods_in_range_and_inside_the_bounding_box(cx, cy, r):
    p = PrimitiveSet("c", "circle", "", (64, 64), {"circles": [[cx, cy, r]]}).build()
    for name, m in methods(PRIMITIVE).items():
        if "circle" not in m.needs and "curve" not in m.needs:
            continue
        f = draw(name, p)
        assert np.isfinite(f.v).all() and (f.v >= 0).all() and (f.v <= 1 + 1e-12).all(), name
        if len(f.x):
            assert np.abs(f.x - cx).max() <= r + 3 and np.abs(f.y - cy).max() <= r + 3, name


# -------------------------------------------------------------------------- conformance
# every primitive method goes through shadebench.conformance's named checks, measured bounds
# included: tests/test_conformance.py

# ----------------------------------------------------------------------------- scoring
def test_score_records_and_failures_are_not_zero(tmp_path):
    from shadebench.core.primitive_sets import Fragments
    from shadebench.evaluation.runner.primitive_scores import compare, score_primitives
    spec = PRIMITIVE_CORPUS_QUICK["lines-star"]
    recs = score_primitives([get_method("l3-area", PRIMITIVE), get_method("bresenham", PRIMITIVE)], [spec],
                            repeats=2, use_cache=False, log=lambda *a: None)
    by = {r["method"]: r for r in recs}
    assert by["l3-area"]["status"] == "ok" and by["l3-area"]["rms_coverage_error"] < 0.03
    assert by["bresenham"]["rms_coverage_error"] > 5 * by["l3-area"]["rms_coverage_error"]
    prims = spec.build()
    ref = exact_coverage(prims)
    empty = compare(Fragments.empty(), ref, prims)
    assert empty["status"] == "failed" and empty["failure"] and math.isnan(empty["rms_coverage_error"])
    nan = Fragments(ref.pid, ref.x, ref.y, np.where(np.arange(len(ref.v)) == 3, np.nan, ref.v))
    assert compare(nan, ref, prims)["status"] == "failed"
    assert compare(ref, ref, prims)["rms_coverage_error"] == 0.0
    # a fragment past the image edge is no pixel of it: dropped, not scored on another pixel
    # (x = -1 would key as the previous row's last pixel)
    W, _ = prims.resolution
    row = ref.y[0]
    assert (ref.pid[0], row, W - 1) not in set(zip(ref.pid, ref.y, ref.x))  # that pixel is uncovered
    past = Fragments(np.r_[ref.pid, ref.pid[0]], np.r_[ref.x, -1], np.r_[ref.y, row + 1], np.r_[ref.v, 1.0])
    assert compare(past, ref, prims)["rms_coverage_error"] == 0.0


def test_l10_fix_removes_the_missed_pixels():
    from shadebench.evaluation.runner.primitive_scores import score_primitives
    spec = PRIMITIVE_CORPUS_QUICK["mesh-edges"]
    recs = score_primitives([get_method("trajectory-raster", PRIMITIVE), get_method("l10-crack-fill", PRIMITIVE)],
                            [spec], repeats=1, use_cache=False, log=lambda *a: None)
    by = {r["method"]: r for r in recs}
    assert by["trajectory-raster"]["missed_pixels"] > 0
    assert by["l10-crack-fill"]["missed_pixels"] == 0


def test_cli_score_list_and_bad_input(tmp_path, capsys):
    from shadebench.cli import main
    assert main(["list", "primitives", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    ids = {i for r in rows for i in r.get("thesis_ids", [])}
    assert {f"L{k}" for k in range(1, 11)} <= ids
    good = tmp_path / "two.json"
    good.write_text(json.dumps({"kind": "line", "resolution": [32, 32], "lines": [[1, 1, 30, 12], [3, 30, 3, 2]]}))
    assert main(["score", "l5-circular", "--scene", str(good), "--json", "--repeats", "1"]) == 0
    rec = json.loads(capsys.readouterr().out)[0]
    for k in ("rms_coverage_error", "max_abs_coverage_error", "intensity_error", "endpoint_error",
              "time_ms", "time_ms_low", "time_ms_high", "ns_per_pixel", "status", "scene", "method"):
        assert k in rec
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"kind": "circle", "circles": [[1, 1, -2]]}))
    assert main(["score", "l7-circle", "--scene", str(bad)]) == 2
    assert "circles[0].r" in capsys.readouterr().err
    assert main(["score", "l7-circle", "--scene", "lines-star", "--quick"]) == 2


def _perp(f, line):
    x0, y0, x1, y1 = np.floor(np.asarray(line) + 0.5)
    return np.abs((f.x - x0) * (y1 - y0) - (f.y - y0) * (x1 - x0)) / math.hypot(x1 - x0, y1 - y0)


def test_l5_decision_function_is_the_distance_and_gs_is_the_cone_filter():
    """h = (BP/2 - OF)/sqrt(BP^2 + MP^2) from the integer decision function equals
    BP/(2L) - d (d: the pixel centre's distance from the line; the distance to the edge of a
    strip of minor-axis thickness 1), and Gupta-Sproull's table
    reproduces the cone-filtered strip to its quantisation; the cone has unit volume."""
    from shadebench.renderer.primitives.pixel_models import OFFSET_17_32, cone_marginal, cone_strip
    u = np.linspace(-1, 1, 200001)
    assert abs(np.trapezoid(cone_marginal(u), u) - 1) < 1e-6
    p = lines_set([[2, 3, 57, 21], [60, 2, 41, 58], [5, 50, 50, 50]]).build()
    f5, fg = draw("l5-circular", p), draw("gupta-sproull", p)
    for i, line in enumerate(p.lines):
        s = f5.pid == i
        d = _perp(f5, line)[s]
        x0, y0, x1, y1 = np.floor(line + 0.5)
        bp, mp = max(abs(x1 - x0), abs(y1 - y0)), min(abs(x1 - x0), abs(y1 - y0))
        h = bp / (2 * math.hypot(bp, mp)) - d
        assert np.allclose(f5.v[s], np.clip(h + OFFSET_17_32, 0, 1), atol=1e-12)
        s = fg.pid == i
        d = _perp(fg, line)[s]
        assert np.abs(fg.v[s] - cone_strip(d)).max() < 0.05


def test_l9_shades_and_antialiases_edges_within_its_sampling_bound():
    from shadebench.evaluation.runner.primitive_scores import score_primitives
    rec = score_primitives([get_method("l9-abuffer", PRIMITIVE)], [PRIMITIVE_CORPUS_QUICK["mesh-edges"]],
                           repeats=1, use_cache=False, log=lambda *a: None)[0]
    # 16 samples per pixel: coverage error per edge pixel <~ 1/16; the RMS over all pixels less
    assert rec["rms_coverage_error"] < 0.01 and rec["max_abs_coverage_error"] < 0.1
    assert rec["rms_intensity_error"] < 0.01 and rec["missed_pixels"] == 0


@settings(max_examples=20, deadline=None)
@given(st.floats(10, 54), st.floats(10, 54), st.floats(0.5, 30), st.floats(0.5, 30), st.floats(-180, 180))
def test_conic_methods_in_range_and_inside_the_bounding_box(cx, cy, a, b, th):
    p = PrimitiveSet("e", "conic", "", (64, 64), {"conics": [{"type": "ellipse", "params": [cx, cy, a, b, th]}]}).build()
    for name, m in methods(PRIMITIVE).items():
        if "conic" not in m.needs and "curve" not in m.needs:
            continue
        f = draw(name, p)
        assert np.isfinite(f.v).all() and (f.v >= 0).all() and (f.v <= 1 + 1e-12).all(), name
        if len(f.x):
            r = max(a, b) + 3
            assert np.abs(f.x - cx).max() <= r and np.abs(f.y - cy).max() <= r, name


def test_a_crashing_method_is_a_failure_not_a_zero():
    from shadebench.evaluation.runner.primitive_scores import score_primitives
    from shadebench.renderer.registry import MethodInfo

    def boom(prims, raster=None, out=None):
        raise RuntimeError("boom")
    m = MethodInfo("boom", boom, (), "line", "crashes", None, {}, ("primitives", "line"))
    rec = score_primitives([m], [PRIMITIVE_CORPUS_QUICK["lines-star"]], repeats=1, use_cache=False,
                           log=lambda *a: None)[0]
    assert rec["status"] == "failed" and rec["failure"].startswith("RuntimeError") and rec["rms_coverage_error"] is None
