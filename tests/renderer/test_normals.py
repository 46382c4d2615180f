"""V0-V5 and S3 along a span, the V4 relations, S2's fit, SA's edge maxima, stability."""
import math

import numpy as np
import pytest

from shadebench.renderer.shading.adaptive import edge_t_star, extremes_over_triangle
from shadebench.renderer.shading.kernels import trace_span
from shadebench.renderer.shading.normals import STRATEGIES


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


NL, NR = unit([0.1, 0.2, 1.0]), unit([0.5, -0.1, 0.9])


def nlerp(nl, nr, m):
    t = np.arange(m + 1)[:, None] / m
    return unit((1 - t) * nl + t * nr)


def slerp(nl, nr, m):
    psi = math.acos(np.clip(nl @ nr, -1, 1))
    nk = unit(nr - nl * (nl @ nr))
    t = np.arange(m + 1)[:, None] / m
    return nl * np.cos(t * psi) + nk * np.sin(t * psi)


@pytest.mark.parametrize("m", [1, 2, 7, 16, 33])
def test_v0_v5_s3_equal_normalised_lerp(m):
    ref = nlerp(NL, NR, m)
    for s in ("v0", "v5", "s3"):
        assert np.abs(trace_span(s, NL, NR, m) - ref).max() < 1e-12, s
    assert np.abs(trace_span("v2", NL, NR, m, 0.0) - ref).max() < 1e-12  # tolerance 0: all classic


@pytest.mark.parametrize("m", [4, 16, 64])
def test_v3_quadratic_through_three_unit_points_and_fd_equals_direct(m):
    direct = trace_span("v3", NL, NR, m, 0.0)
    fd = trace_span("v3", NL, NR, m, 1.0)
    assert np.abs(direct - fd).max() < 1e-12
    ref = nlerp(NL, NR, m)
    assert np.allclose(direct[[0, m]], ref[[0, m]]) and np.allclose(direct[m // 2], ref[m // 2], atol=1e-12)


@pytest.mark.parametrize("m", [4, 16, 64, 1000])
def test_v4_exact_and_recurrence_follow_the_great_circle(m):
    ref = slerp(NL, NR, m)
    assert np.abs(trace_span("v4", NL, NR, m, 0.0) - ref).max() < 1e-12
    assert np.abs(trace_span("v4", NL, NR, m, 1.0) - ref).max() < 1e-9
    approx = trace_span("v4", NL, NR, m, 2.0)
    assert np.allclose(np.linalg.norm(approx, axis=1), 1, atol=1e-3)


def test_v4_parallel_relations_t2_holds_t3_as_printed_does_not():
    phi = 0.1
    c, c2 = math.cos(phi), math.cos(2 * phi)
    ang = np.arange(10) * phi
    n = np.stack([np.cos(ang), np.sin(ang), np.zeros(10)], 1)
    t = 4
    assert np.allclose(n[t + 2], n[t] * (2 * c2 + 1) - 2 * n[t - 1] * c)
    printed_t3 = c2 * (4 * n[t] * c - n[t - 1]) - 3 * n[t - 1]
    derived_t3 = 4 * c * c2 * n[t] - (2 * c2 + 1) * n[t - 1]
    assert np.allclose(n[t + 3], derived_t3) and not np.allclose(n[t + 3], printed_t3)


@pytest.mark.parametrize("m", [4, 8, 32])
def test_v1_exact_dichotomy_gives_equal_angles_on_the_extended_span(m):
    n = trace_span("v1", NL, NR, m, 0.0)
    big = 1 << (m - 1).bit_length()
    end = unit(NL + big / m * (NR - NL))
    assert np.abs(n - slerp(NL, end, big)[: m + 1]).max() < 1e-12


def test_strategies_stay_finite_in_degenerate_cases():
    cases = {"equal": (NL, NL), "opposite": (NL, -NL), "nearly opposite": (NL, unit(-NL + 1e-7)),
             "back-facing": (unit([0, 0, -1.0]), unit([0.1, 0, -1.0])), "nearly equal": (NL, unit(NL + 1e-9))}
    for name, (a, b) in cases.items():
        for s in STRATEGIES:
            for p in (0.0, 1.0, 2.0):
                for m in (0, 1, 5, 4096):
                    for dt in ("float64", "float32"):
                        n = trace_span(s, a, b, m, p, dtype=dt)
                        assert np.isfinite(n).all(), (name, s, p, m, dt)


def test_edge_t_star_is_the_maximum_on_the_edge():
    rng = np.random.default_rng(0)
    inner_cases = 0
    for _ in range(200):
        na, nb = unit(rng.normal(size=3) * [0.3, 0.3, 1] + [0, 0, 1]), unit(rng.normal(size=3) * [0.3, 0.3, 1] + [0, 0, 1])
        h = unit(rng.normal(size=3) * [0.3, 0.3, 1] + [0, 0, 1])
        t = np.linspace(0, 1, 20001)
        vals = (unit((1 - t)[:, None] * na + t[:, None] * nb) @ h)
        ts = edge_t_star(na, nb, h)
        inner = 0.001 < t[np.argmax(vals)] < 0.999
        if inner:
            assert abs(ts - t[np.argmax(vals)]) < 1e-3
            inner_cases += 1
    assert inner_cases >= 20, f"only {inner_cases} of 200 edges had an interior maximum"


def test_interior_highlight_is_detected():
    n = unit(np.array([[0.3, 0.0, 1], [-0.2, 0.25, 1], [-0.2, -0.25, 1.0]]))
    hi, lo = extremes_over_triangle(n, (0.0, 0.0, 1.0))
    assert hi == 1.0
    hi2, _ = extremes_over_triangle(n, tuple(unit([1.0, 0, 0.2])))
    assert hi2 < 1.0


def test_s2_closed_form_matches_the_linear_system_and_the_midpoint_formulas():
    from shadebench.renderer.shading.intensity_kernels import s2_fit
    rng = np.random.default_rng(2)
    for _ in range(20):
        vals = rng.uniform(0, 1, 6)
        ts = rng.uniform(0.2, 0.8, 3)
        a, b, c, d, e, f = s2_fit(*vals, *ts)
        pts = [(0, 0), (1, 0), (0, 1), (ts[0], 0), (0, ts[1]), (1 - ts[2], ts[2])]
        for (u, v), want in zip(pts, vals):
            assert a * u * u + b * v * v + c * u * v + d * u + e * v + f == pytest.approx(want, abs=1e-12)
    i1, i2, i3, i12, i13, i23 = rng.uniform(0, 1, 6)
    a, b, c, *_ = s2_fit(i1, i2, i3, i12, i13, i23, 0.5, 0.5, 0.5)
    assert a == pytest.approx(2 * (i1 + i2 - 2 * i12)) and b == pytest.approx(2 * (i1 + i3 - 2 * i13))
    assert c == pytest.approx(4 * (i1 + i23 - i12 - i13))


def test_v1_minimax_fits_are_the_thesis_error_figures_and_the_printed_ones_round_them():
    """The minimax (least max relative error) fits of 1/sqrt(2+z) on [1.4, 2], recomputed by
    linear programming, are the kernel's constants; their errors are the thesis's stated
    0.12 % and 0.004 %; the printed quadratic gives 0.499 at z = 2, the printed linear 0.5."""
    from scipy.optimize import linprog
    from shadebench.renderer.shading import normals
    a, b = normals.MINIMAX_RANGE
    z = np.linspace(a, b, 4001)
    f = 1 / np.sqrt(2 + z)
    for deg, coef, stated in ((1, normals.MINIMAX_LINEAR, 0.12e-2),
                              (2, normals.MINIMAX_QUADRATIC, 0.004e-2)):
        V = np.vander(z, deg + 1) / f[:, None]
        A = np.vstack([np.hstack([V, -np.ones((len(z), 1))]), np.hstack([-V, -np.ones((len(z), 1))])])
        res = linprog(np.r_[np.zeros(deg + 1), 1], A_ub=A, b_ub=np.r_[np.ones(len(z)), -np.ones(len(z))],
                      bounds=[(None, None)] * (deg + 2))
        assert np.allclose(res.x[:-1], coef, atol=2e-5)
        err = np.abs(np.polyval(coef, z) / f - 1).max()
        assert abs(err - stated) / stated < 0.05
    assert np.polyval([0.014, -0.119, 0.681], 2.0) == pytest.approx(0.499, abs=1e-12)
    assert np.polyval([-0.07, 0.64], 2.0) == pytest.approx(0.5, abs=1e-12)
    assert abs(np.polyval(normals.MINIMAX_QUADRATIC, 2.0) * 2 - 1) < 5e-5
