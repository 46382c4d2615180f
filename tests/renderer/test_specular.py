"""B0-B8: each derived function satisfies the conditions the thesis states, for n in
[1, 1000]; range, monotonicity and the edge cases x = 0, x = 1, x < 0 and n = 1."""
import math

import numpy as np
import pytest

from shadebench.renderer.shading import specular as sp
from shadebench.renderer.shading.kernels import specular_module

NS = [1.0, 1.5, 2.0, 5.0, 10.0, 30.0, 100.0, 300.0, 1000.0]
NS_GT1 = [n for n in NS if n > 1.5]


def ev(key, x, n, dtype="float64"):
    mod = specular_module(dtype)
    f = sp.FUNCTIONS[key]
    fn = getattr(mod, f.scalar.py_func.__name__)
    c = f.setup(n).astype(np.float32 if dtype == "float32" else np.float64)
    return np.array([fn(v, c) for v in np.atleast_1d(x).astype(c.dtype)])


def deriv(key, x, n, h=1e-6):
    return (ev(key, x + h, n)[0] - ev(key, x - h, n)[0]) / (2 * h)


@pytest.mark.parametrize("key", list(sp.FUNCTIONS))
@pytest.mark.parametrize("n", NS)
def test_range_endpoints_and_back_faces(key, n):
    x = np.linspace(0, 1, 2001)
    y = ev(key, x, n)
    assert np.isfinite(y).all() and (y >= 0).all() and (y <= 1 + 1e-12).all()
    assert ev(key, 1.0, n)[0] == pytest.approx(1.0, abs=1e-12)
    assert ev(key, [-0.5, -1e-9, 0.0], n).tolist() == [0.0, 0.0, 0.0]
    assert np.isfinite(ev(key, 1.0 + 1e-7, n)).all()


@pytest.mark.parametrize("key", [k for k in sp.FUNCTIONS if k not in ("b7",)])
@pytest.mark.parametrize("n", NS)
def test_zero_at_grazing(key, n):
    if key.startswith("b8") and sp.eta_b8(n, int(key[-1])) < 1 - 1e-12:
        # finding: eta < 1 for small n (n < 2 for k = 2, n < 3 for k = 3), so
        # eta * pi/2 < pi/2 and cos^k(eta gamma) stays positive at grazing
        assert n < 3 and ev(key, 1e-12, n)[0] > 0
    else:
        assert ev(key, 1e-12, n)[0] < 1e-6


def test_b7_is_not_zero_at_grazing_for_small_n():
    """A finding, not a bug: (zeta (x-1) + 1)^2 with zeta = 7n/16 has its root at
    x = 1 - 16/(7n) < 0 for n < 16/7, so it does not reach 0 at x = 0."""
    assert ev("b7", 0.0 + 1e-12, 1.0)[0] == pytest.approx((1 - 7 / 16) ** 2, rel=1e-6)
    assert ev("b7", 1e-12, 3.0)[0] < 1e-6


@pytest.mark.parametrize("key", list(sp.FUNCTIONS))
@pytest.mark.parametrize("n", NS_GT1)
def test_monotone_non_decreasing(key, n):
    y = ev(key, np.linspace(0, 1, 4001), n)
    assert not (np.diff(y) < -1e-12).any()


@pytest.mark.parametrize("key", ["b3", "b4"])
@pytest.mark.parametrize("n", NS_GT1)
def test_cubic_cutoff_is_where_the_raw_cubic_turns(key, n):
    """Below the cut-off the raw cubic would rise again (a spurious grazing highlight)."""
    c = sp.FUNCTIONS[key].setup(n)
    raw = lambda x: 1 + (x - 1) * (c[0] + (x - 1) * (c[1] + (x - 1) * c[2]))
    x = np.linspace(c[3], 0.5 ** (1 / n), 500)
    assert (np.diff(raw(x)) >= -1e-9).all()
    if c[3] > 0:
        below = np.linspace(max(c[3] - 0.05, 0.0), c[3], 50)
        assert raw(below).min() < 0 or (np.diff(raw(below)) <= 1e-9).all()


@pytest.mark.parametrize("n", NS_GT1)
def test_b1_schlick_formula(n):
    x = np.linspace(0.01, 1, 50)
    assert np.allclose(ev("b1", x, n), x / (n - n * x + x), rtol=1e-12)


@pytest.mark.parametrize("n", NS_GT1)
def test_b2_matches_at_inflection_level(n):
    x_i, q = sp.inflection(n)
    assert math.tan(math.acos(x_i)) ** 2 == pytest.approx(1 / (n - 1), rel=1e-9)
    x_q = q ** (1 / n)
    assert ev("b2", x_q, n)[0] == pytest.approx(q, rel=1e-9)
    a, b = sp.setup_b2(n)[:2]
    assert a + b == pytest.approx(1.0)  # c = 0, b = 1 - a


def _raw_cubic(c):
    return lambda x: 1 + (x - 1) * (c[0] + (x - 1) * (c[1] + (x - 1) * c[2]))


@pytest.mark.parametrize("n", NS_GT1)
def test_b3_value_and_slope_conditions(n):
    x_q = 0.5 ** (1 / n)
    c = sp.setup_b3(n)
    cubic = _raw_cubic(c)
    slope = (cubic(x_q + 1e-7) - cubic(x_q - 1e-7)) / 2e-7
    assert cubic(1.0) == 1.0 and cubic(x_q) == pytest.approx(0.5, abs=1e-9)
    assert ev("b3", x_q, n)[0] == pytest.approx(0.5, abs=1e-9)
    assert slope == pytest.approx(n * 0.5 / x_q, rel=1e-5)
    assert cubic(0.0) == pytest.approx(0.0, abs=1e-6 * n * n)  # d1 = 0
    # the same polynomial as the monomial form a x^3 + b x^2 + c x
    a3, b3, c3 = sp.cubic_value_slope(n)
    x = np.linspace(x_q, 1, 7)
    assert np.allclose(cubic(x), a3 * x ** 3 + b3 * x ** 2 + c3 * x, atol=1e-8)


@pytest.mark.parametrize("n", NS_GT1)
def test_b4_three_value_conditions(n):
    xq, xg = 0.5 ** (1 / n), (1 / 18) ** (1 / n)
    cubic = _raw_cubic(sp.setup_b4(n))
    assert [cubic(1.0), cubic(xq), cubic(xg)] == pytest.approx([1.0, 0.5, 1 / 18], abs=1e-9)
    assert cubic(0.0) == pytest.approx(0.0, abs=1e-6 * n * n)


@pytest.mark.parametrize("n", NS_GT1)
def test_b5_matches_value_and_slope_at_join(n):
    x_q = 0.5 ** (1 / n)
    c = sp.setup_b5(n)
    assert c[4] == pytest.approx(2 * n * 0.5 ** (1 / n)) and c[5] == pytest.approx(2 * (n - 1))
    left, right = ev("b5", x_q - 1e-9, n)[0], ev("b5", x_q + 1e-9, n)[0]
    assert left == pytest.approx(0.5, abs=1e-6) and right == pytest.approx(0.5, abs=1e-6)
    rational = lambda x: x / (c[4] - c[5] * x)
    d_rat = (rational(x_q + 1e-7) - rational(x_q - 1e-7)) / 2e-7
    assert d_rat == pytest.approx(n * 0.5 / x_q, rel=1e-5)


@pytest.mark.parametrize("n", NS_GT1)
def test_b6_exact_at_u_0_and_1(n):
    assert ev("b6", 1.0, n)[0] == 1.0
    assert ev("b6", 0.5 ** (1 / n), n)[0] == pytest.approx(0.5, abs=1e-9)


@pytest.mark.parametrize("n", NS_GT1)
def test_b7_root_and_curvature(n):
    zeta = 7 * n / 16
    root = 1 - 16 / (7 * n)
    if root > 0:
        assert ev("b7", root + 1e-12, n)[0] < 1e-18 and ev("b7", root - 1e-3, n)[0] == 0
        # radius of curvature of y(gamma) at the root: 4/(7n - 8)
        g0, h = math.acos(root), 1e-5
        y = lambda g: (max(zeta * (math.cos(g) - 1) + 1, 0.0)) ** 2
        y2 = (y(g0 - h) - 2 * y(g0) + y(g0 + h)) / h ** 2  # one-sided: the right side is 0
        y2_left = (y(g0 - 2 * h) - 2 * y(g0 - h) + y(g0)) / h ** 2
        assert 1 / y2_left == pytest.approx(4 / (7 * n - 8), rel=1e-3)
        assert y2 > 0


@pytest.mark.parametrize("k", [2, 3])
@pytest.mark.parametrize("n", NS_GT1)
def test_b8_agrees_at_inflection_point(n, k):
    x_i, q = sp.inflection(n)
    key = f"b8k{k}"
    assert ev(key, x_i, n)[0] == pytest.approx(q, rel=1e-9)
    assert math.isnan(sp.printed_b8_eta(n, k))  # the printed base n/(n-1) > 1: undefined


@pytest.mark.parametrize("n", NS_GT1)
def test_printed_b2_coefficient_fails_its_condition(n):
    x_i, q = sp.inflection(n)
    x_q = q ** (1 / n)
    a = sp.printed_b2_a(n)
    miss = abs(a * x_q ** 2 + (1 - a) * x_q - q)
    assert miss > (1e-3 if n >= 5 else 1e-4)


@pytest.mark.parametrize("key", list(sp.FUNCTIONS))
def test_float32_build_agrees_with_float64(key):
    x = np.linspace(0.0, 1.0, 513)
    for n in (5.0, 100.0):
        a, b = ev(key, x, n, "float64"), ev(key, x, n, "float32")
        assert np.abs(a - b).max() < 2e-4 * max(1.0, n / 100)
