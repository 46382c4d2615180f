"""Chapter 4 derivations: the P1 closed form, the corrected P2 factor and its
approximations, P3's unit length and limits."""
import numpy as np
import pytest

from shadebench.renderer.texture import perspective_math as pm

MUS = [0.02, 0.1, 0.5, 0.9, 1.1, 2.0, 7.0, 20.0, 100.0]


@pytest.mark.parametrize("mu", MUS)
def test_p1_closed_form_is_the_dense_numerical_maximum(mu):
    value, where = pm.p1_numerical_max(mu)
    assert abs(pm.p1_max_difference(mu) - value) < 1e-9
    assert abs(pm.p1_argmax(mu) - where) < 1e-4


def test_p1_printed_form_disagrees():
    mu = np.array([2.0, 7.0, 20.0])
    assert np.all(np.abs(pm.p1_printed(mu) - pm.p1_max_difference(mu)) > 0.1)
    assert np.all(pm.p1_printed(mu[1:]) > 1)  # more than the whole intensity range: impossible


def test_p1_formula_is_perspective_correct_interpolation():
    """I_u = I_A + u z_A / (z_B - u (z_B - z_A)) (I_B - I_A) equals interpolating in object space:
    the point at screen parameter u of the projected span is at s(u) on the 3-D segment."""
    rng = np.random.default_rng(2)
    for _ in range(20):
        a, b = rng.uniform(-1, 1, 3) + [0, 0, 3], rng.uniform(-1, 1, 3) + [0, 0, 9]
        s = rng.uniform(0, 1)
        p = a + s * (b - a)
        proj = lambda q: q[:2] / q[2]  # noqa: E731
        pa, pb, pp = proj(a), proj(b), proj(p)
        u = np.dot(pp - pa, pb - pa) / np.dot(pb - pa, pb - pa)
        assert abs(pm.s_exact(u, b[2] / a[2]) - s) < 1e-12


@pytest.mark.parametrize("mu", MUS)
def test_p2_corrected_factor_meets_the_end_conditions(mu):
    assert pm.s_exact(0.0, mu) == 0.0 and abs(pm.s_exact(1.0, mu) - 1.0) < 1e-15
    if abs(mu - 1) > 1e-9 and abs(2 * mu - 1) > 1e-9:  # printed: 1 / (2 mu - 1) (a pole at 1/2)
        assert abs(pm.s_printed(1.0, mu) - 1.0 / (2 * mu - 1)) < 1e-12
        assert abs(pm.s_printed(1.0, mu) - 1.0) > 1e-3
    for u in (0.0, 0.5, 1.0):
        assert abs(pm.s_quadratic(u, mu) - pm.s_exact(u, mu)) < 1e-12
    for u in (0.0, 1 / 3, 2 / 3, 1.0):
        assert abs(pm.s_cubic(u, mu) - pm.s_exact(u, mu)) < 1e-12
    u = np.linspace(0, 1, 101)
    e2 = max(abs(pm.s_quadratic(x, mu) - pm.s_exact(x, mu)) for x in u)
    e3 = max(abs(pm.s_cubic(x, mu) - pm.s_exact(x, mu)) for x in u)
    if 0.5 <= mu <= 2:
        assert e3 < e2


def _unit(v):
    return v / np.linalg.norm(v)


def test_p3_unit_length_and_limits():
    rng = np.random.default_rng(3)
    for _ in range(200):
        na, nb = _unit(rng.normal(size=3)), _unit(rng.normal(size=3))
        mu = rng.uniform(0.05, 20)
        for u in rng.uniform(1e-4, 1, 5):
            n = np.array(pm.p3_normal(na, nb, u, mu, False))
            assert abs(np.linalg.norm(n) - 1) < 1e-12
        assert np.allclose(pm.p3_normal(na, nb, 1.0, mu, False), nb, atol=1e-9)
        assert np.allclose(pm.p3_normal(na, nb, 0.0, mu, False), na)
        # mu = 1: screen-space slerp
        u = rng.uniform(0.01, 0.99)
        psi = np.arccos(np.clip(na @ nb, -1, 1))
        slerp = (np.sin((1 - u) * psi) * na + np.sin(u * psi) * nb) / np.sin(psi)
        assert np.allclose(pm.p3_normal(na, nb, u, 1.0, False), slerp, atol=1e-9)
        # exact variant: the perspective-correct slerp at s(u)
        s = pm.s_exact(u, mu)
        slerp = (np.sin((1 - s) * psi) * na + np.sin(s * psi) * nb) / np.sin(psi)
        assert np.allclose(pm.p3_normal(na, nb, u, mu, True), slerp, atol=1e-9)


def test_p3_printed_sigma_is_the_chord_transform():
    """sigma = ctg psi + (ctg(u psi) - ctg psi) mu: the perspective map 1/s - 1 = mu (1/u - 1)
    applied to ctg of the chord angle gives the perspective-correct *linear* (normalised)
    interpolation; the printed form applies it to the spherical angle instead."""
    rng = np.random.default_rng(4)
    for _ in range(50):
        na, nb = _unit(rng.normal(size=3)), _unit(rng.normal(size=3))
        psi = np.arccos(np.clip(na @ nb, -1, 1))
        u, mu = rng.uniform(0.05, 0.95), rng.uniform(0.1, 10)
        s = pm.s_exact(u, mu)
        chord_screen = lambda t: 1 / np.tan(psi) + (1 / t - 1) / np.sin(psi)  # noqa: E731
        assert abs(1 / np.tan(psi) + (chord_screen(u) - 1 / np.tan(psi)) * mu - chord_screen(s)) < 1e-8


@pytest.mark.parametrize("scene", ["near", "cylinder"])
def test_p2_linear_equals_per_pixel_perspective_phong(prepared, scene):
    from tests.conftest import render_method
    a = render_method("p2-linear", prepared[scene])
    b = render_method("phong", prepared[scene])
    assert np.abs(a - b).max() < 1e-9
