"""The batched exact pow (renderer/shading/exact_pow.py) equals the C library's pow bit for bit,
and its certificate rejects what it must."""
from fractions import Fraction

import numba
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from shadebench.renderer.shading import classic_kernels as ck
from shadebench.renderer.shading import exact_pow as ep

C = ck.CHUNK


@numba.njit(error_model="numpy")
def _batched(xs, n, ks):
    """``ks * min(x, 1)^n`` (0 for ``x <= 0``) through the kernels' specular stage, a batch of
    ``CHUNK`` at a time; and the fraction the certificate kept."""
    out = np.empty_like(xs)
    sc = np.zeros(ck._ROWS * C)
    coef = np.zeros(8)
    coef[0] = n
    kept = 0
    lit = 0
    for lo in range(0, xs.shape[0], C):
        m = min(C, xs.shape[0] - lo)
        for i in range(m):
            sc[ck._S * C + i] = xs[lo + i]
        ck._exact_pow_stage(sc, m, ks, coef)
        j = 0
        for i in range(m):
            if xs[lo + i] > 0.0:
                kept += sc[ck._BH * C + j] != 0.0
                j += 1
        lit += j
        for i in range(m):
            out[lo + i] = sc[ck._SPEC * C + i]
    return out, kept / max(lit, 1)


@numba.njit(error_model="numpy")
def _library(xs, n, ks):
    """The same through the scalar ``spec_fn`` (the library's pow), as the oracle kernel does."""
    out = np.empty_like(xs)
    coef = np.zeros(8)
    coef[0] = n
    for i in range(xs.shape[0]):
        s = xs[i]
        out[i] = ks * ck.spec_fn(s, coef) if s > 0.0 else 0.0
    return out


def _arguments(rng, size):
    """Uniform in (0, 1), near 1, log-uniform down to tiny values, exact ones, 1, 0, > 1."""
    parts = [rng.uniform(0.0, 1.0, size), 1.0 - rng.uniform(0.0, 1e-6, size // 4),
             2.0 ** -rng.uniform(0.0, 60.0, size // 4), np.array([1.0, 0.5, 0.25, 0.0, -0.3,
                                                                   1.0000000000000002, 2.0])]
    return np.concatenate(parts)


@pytest.mark.parametrize("n", [1, 2, 3, 5, 20, 30, 40, 60, 100, 300, 1000, 4097, ep.MAX_N])
def test_equals_the_library_pow(n):
    xs = _arguments(np.random.default_rng(n), 400_000)
    got, kept = _batched(xs, float(n), 0.5)
    want = _library(xs, float(n), 0.5)
    bad = np.flatnonzero(got.view(np.uint64) != want.view(np.uint64))
    assert bad.size == 0, f"n={n}: {bad.size} differ, e.g. x={xs[bad[:3]]!r}"
    if n > 1:  # the point of it: most lit pixels need no library call (90 % by design)
        xs = np.exp(-np.random.default_rng(n).uniform(0.0, 20.0, 100_000) / n)  # x^n >= e^-20
        kept = _batched(xs, float(n), 0.5)[1]
        assert kept > 0.85, kept


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(min_value=2.0 ** -40, max_value=1.0), min_size=1, max_size=300),
       st.integers(min_value=1, max_value=ep.MAX_N))
def test_equals_the_library_pow_anywhere(xs, n):
    xs = np.array(xs)
    assert np.array_equal(_batched(xs, float(n), 0.7)[0].view(np.uint64),
                          _library(xs, float(n), 0.7).view(np.uint64))


@pytest.mark.parametrize("n", [0.5, 30.5, 0.0, -2.0, ep.MAX_N + 1.0, np.inf, np.nan])
def test_other_exponents_are_not_taken(n):
    assert not ep.integer_exponent(n)


@pytest.mark.parametrize("n", [1.0, 30.0, ep.MAX_N])
def test_integer_exponents_are_taken(n):
    assert ep.integer_exponent(n)


def test_mul_dd_relative_error():
    rng = np.random.default_rng(7)
    mul = ep.mul_dd
    worst = 0.0
    for _ in range(3000):
        ah, bh = rng.uniform(0.01, 1.0, 2)
        al, bl = ah * rng.uniform(-2 ** -53, 2 ** -53), bh * rng.uniform(-2 ** -53, 2 ** -53)
        h, lo = mul(ah, al, bh, bl)
        exact = (Fraction(ah) + Fraction(al)) * (Fraction(bh) + Fraction(bl))
        worst = max(worst, abs(float((Fraction(h) + Fraction(lo) - exact) / exact)))
        assert h == h + lo  # normalised: h = fl(h + lo)
    assert worst < 2.0 ** -102, worst


@numba.njit(error_model="numpy")
def _certify(h, lo, n):
    ah, al = np.array([h]), np.array([lo])
    ok = np.empty(1)
    ep.certify_rows(ah, al, ok, 1, n)
    return ok[0] != 0.0


def test_certificate_rejects_near_midpoints_powers_of_two_and_tiny_values():
    h = 1.5
    u = np.spacing(h)
    assert _certify(h, 0.1 * u, 30.0)
    assert _certify(h, -0.44 * u, 30.0)
    assert not _certify(h, 0.46 * u, 30.0)  # within 0.54 ULP of the other neighbour
    assert not _certify(h, -0.5 * u, 30.0)
    assert not _certify(0.125, 0.0, 30.0)  # a power of two: the spacing halves below it
    assert not _certify(1.0, 0.0, 30.0)
    assert not _certify(2.0 ** -950 * 1.5, 0.0, 30.0)  # low parts near the subnormal range
    assert _certify(2.0 ** -850 * 1.5, 0.0, 30.0)
    # the error bound E = n 2^-100 h counts: a huge n leaves less room
    assert not _certify(h, 0.449 * u, 2.0 ** 60)


@pytest.mark.parametrize("name,n", [("sphere-med", None), ("exponents", None),
                                    ("exponents-blinn", None), ("cylinder", None),
                                    ("sphere-med", 30.5), ("sphere-med", 1.0),
                                    ("sphere-med", ep.MAX_N + 1.0)])
def test_kernel_images_equal_the_pixel_at_a_time_kernel(name, n):
    """The batched kernel (the exact pow where the exponent is an integer, the library
    elsewhere) against the pixel-at-a-time one, which calls the library's pow everywhere."""
    from shadebench.core.corpus import get_scene
    from shadebench.core.geometry import scene_meshes
    from shadebench.renderer.scene_arrays import SceneArrays, prepare_raster
    from shadebench.renderer.shading.kernels import raster_args, shading_args
    spec = get_scene(name, True)
    scene = SceneArrays.from_spec(spec, scene_meshes(spec))
    if n is not None:
        scene.mat_n = np.full_like(scene.mat_n, n)
    r = prepare_raster(scene, diagnostics=False)
    a, s = raster_args(r), shading_args(scene, "b0")
    batched, scalar = np.zeros((r.height, r.width, 3)), np.zeros((r.height, r.width, 3))
    ck.phong_kernel(*a, True, *s, batched)
    ck.phong_kernel_scalar(*a, True, *s, scalar)
    assert np.array_equal(batched.view(np.uint64), scalar.view(np.uint64))


@numba.njit(error_model="numpy")
def _spacings(h):
    up, down = np.empty_like(h), np.empty_like(h)
    for i in range(h.shape[0]):
        e = ep._PHI * abs(h[i])
        up[i], down[i] = (h[i] + e) - h[i], h[i] - (h[i] - e)
    return up, down


def test_neighbour_spacings_equal_nextafter():
    rng = np.random.default_rng(11)
    h = np.concatenate([rng.uniform(0.0, 1.0, 200_000) * 2.0 ** rng.integers(-890, 0, 200_000),
                        2.0 ** np.arange(-899, 1, dtype=float),
                        np.nextafter(2.0 ** np.arange(-899, 1, dtype=float), 0.0)])
    h = h[h >= ep._TINY]
    up, down = _spacings(h)
    assert np.array_equal(up, np.nextafter(h, np.inf) - h)
    assert np.array_equal(down, h - np.nextafter(h, 0.0))


def test_fma_in_python_is_exact_and_equals_the_compiled_one():
    rng = np.random.default_rng(5)
    a, b = rng.uniform(0.1, 1.0, 500), rng.uniform(0.1, 1.0, 500)
    c = -(a * b)
    compiled = numba.njit(lambda a, b, c: ep.fma(a, b, c))
    for x, y, z in zip(a, b, c):
        exact = Fraction(x) * Fraction(y) + Fraction(z)
        assert ep.fma(x, y, z) == float(exact) == compiled(x, y, z)
