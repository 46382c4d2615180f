"""S3's diffuse and specular term loops (renderer/shading/term_kernels.py, claim C-S3b's venue)
against the classic term: exact with the exact symmetric root, within the Chebyshev fit's
error (C-S3a's fit) with it; short spans, the mirrored halves, the clamp, the checksum."""
import math

import numpy as np
import pytest

from shadebench.renderer.shading import term_kernels as T

A, B = -T.CHEB_1, T.CHEB_2  # the fit 1 + A M + B M^2
MAX_DEG = 40.0  # the widest span (angle between its end normals) the tests generate


def fit(mm):
    return 1.0 + A * mm + B * mm * mm


def fit_error(mm):
    """Relative error of the fit: fit(M) sqrt(1 + M) - 1."""
    return fit(mm) * np.sqrt(1.0 + mm) - 1.0


def fit_bound(lo: float) -> float:
    """max |relative error| of the fit on [lo, 0], exactly: at the ends or where
    d/dM [fit(M) sqrt(1 + M)] = 0, i.e. 2 fit'(M)(1 + M) + fit(M) = 0, which is
    5B M^2 + (3A + 4B) M + (2A + 1) = 0."""
    roots = np.roots([5 * B, 3 * A + 4 * B, 2 * A + 1])
    cand = [lo, 0.0] + [r.real for r in roots if abs(r.imag) < 1e-12 and lo <= r.real <= 0]
    return float(max(abs(fit_error(np.array(cand)))))


def m_low(deg: float) -> float:
    """The smallest M = |N|^2 - 1 along a linearly interpolated span between unit normals
    ``deg`` apart: at its middle, |N|^2 = cos^2(psi/2)."""
    return -math.sin(math.radians(deg) / 2) ** 2


EPS = fit_bound(m_low(MAX_DEG))  # 0.52 %: the bound the S3 / classic comparisons assert


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def random_spans(seed=0, count=300, max_deg=MAX_DEG, max_m=64):
    """Unit end normals within 60 deg of +z, ``psi`` uniform in [0, max_deg] (every tenth
    exactly max_deg), pixel counts 0..max_m (0 and 1 included); the light near +z."""
    rng = np.random.default_rng(seed)
    nl = unit(rng.normal(size=(count, 3)) * [0.6, 0.6, 0.0] + [0, 0, 1])
    u = unit(np.cross(nl, rng.normal(size=(count, 3))))  # perpendicular to nl
    psi = np.radians(rng.uniform(0, max_deg, count))
    psi[::10] = math.radians(max_deg)
    nr = nl * np.cos(psi)[:, None] + u * np.sin(psi)[:, None]
    m = rng.integers(0, max_m + 1, count).astype(np.int64)
    m[:4] = [0, 1, 2, 3]
    nr[0] = nl[0]  # a one-pixel span has one normal
    return nl, nr, m


L = unit([0.3, -0.2, 1.0])
H = unit(L + unit([0.0, 0.1, 1.0]))


def per_span(loop, nl, nr, m, *args):
    """Each span's written values (one call per span, ``out`` with NaN sentinels past m)."""
    rows = []
    for k in range(len(m)):
        out = np.full(int(m[k]) + 3, np.nan)
        loop(nl[k:k + 1], nr[k:k + 1], m[k:k + 1], *args, out)
        assert np.isnan(out[m[k] + 1:]).all(), "wrote past the span"
        assert np.isfinite(out[:m[k] + 1]).all(), "a pixel not written"
        rows.append(out[:m[k] + 1].copy())
    return rows


def reference(nl, nr, m, v, n=None):
    rows = []
    for a, b, mk in zip(nl, nr, m):
        t = np.arange(mk + 1)[:, None] / max(mk, 1)
        nn = a + t * (b - a)
        x = np.maximum(nn @ v / np.linalg.norm(nn, axis=1), 0.0)
        rows.append(x if n is None else x ** n)
    return rows


def test_fit_bound_on_the_stated_ranges():
    # the bound is attained (the fit is exact at M = 0 and below the root elsewhere) and
    # matches a dense grid; on [-0.134, 0] (spans up to ~43 deg) it is within 0.6 %
    for lo in (m_low(MAX_DEG), -0.134):
        grid = np.linspace(lo, 0, 200_001)
        assert fit_bound(lo) == pytest.approx(abs(fit_error(grid)).max(), rel=1e-6)
        assert (fit_error(grid) <= 1e-15).all()  # the fit never overestimates 1/sqrt(1 + M)
    assert m_low(MAX_DEG) == pytest.approx(-0.11698, abs=1e-5)
    assert EPS == pytest.approx(0.0052035, abs=1e-6)
    assert fit_bound(-0.134) <= 0.006


def test_q_symmetric_exactly_for_equal_end_lengths():
    nl, nr, m = random_spans(count=50)
    for a, b, mk in zip(nl, nr, m):
        d = (b - a) / max(mk, 1)
        q = ((a + np.arange(mk + 1)[:, None] * d) ** 2).sum(1)
        assert np.abs(q - q[::-1]).max() < 1e-14
    a, b, mk = nl[20], 1.1 * nr[20], 10  # |N_l| != |N_p|: not symmetric
    d = (b - a) / mk
    q = ((a + np.arange(mk + 1)[:, None] * d) ** 2).sum(1)
    assert np.abs(q - q[::-1]).max() > 0.01


@pytest.mark.parametrize("term", ["diffuse", "specular"])
def test_classic_equals_numpy_reference(term):
    nl, nr, m = random_spans()
    if term == "diffuse":
        got, ref = per_span(T.classic_diffuse_spans, nl, nr, m, L), reference(nl, nr, m, L)
    else:
        got = per_span(T.classic_specular_spans, nl, nr, m, H, 30.0)
        ref = reference(nl, nr, m, H, 30.0)
    for g, r in zip(got, ref):
        np.testing.assert_allclose(g, r, rtol=0, atol=1e-13)


@pytest.mark.parametrize("term", ["diffuse", "specular"])
def test_s3_exact_root_equals_classic(term):
    nl, nr, m = random_spans(seed=1)
    if term == "diffuse":
        a = per_span(T.s3_exact_diffuse_spans, nl, nr, m, L)
        b = per_span(T.classic_diffuse_spans, nl, nr, m, L)
    else:
        a = per_span(T.s3_exact_specular_spans, nl, nr, m, H, 30.0)
        b = per_span(T.classic_specular_spans, nl, nr, m, H, 30.0)
    assert max(np.abs(x - y).max() for x, y in zip(a, b)) < 1e-12


def test_s3_diffuse_within_the_fit_error():
    nl, nr, m = random_spans(seed=2)
    s3 = per_span(T.s3_diffuse_spans, nl, nr, m, L)
    cl = per_span(T.classic_diffuse_spans, nl, nr, m, L)
    worst = 0.0
    for a, b in zip(s3, cl):
        # both clamp the same sign (the fit is positive): |a - b| <= EPS b, plus rounding
        assert (np.abs(a - b) <= EPS * b + 1e-12).all()
        pos = b > 1e-6
        worst = max(worst, (np.abs(a - b)[pos] / b[pos]).max(initial=0.0))
    assert worst > 0.9 * EPS  # the bound is reached (40 deg spans with a middle pixel)


def test_s3_specular_within_the_fit_error():
    # x_s3 = x (1 + e), |e| <= EPS, so |x_s3^n - x^n| <= ((1 + EPS)^n - 1) x^n
    n = 30.0
    nl, nr, m = random_spans(seed=3)
    s3 = per_span(T.s3_specular_spans, nl, nr, m, H, n)
    cl = per_span(T.classic_specular_spans, nl, nr, m, H, n)
    bound = (1 + EPS) ** n - 1
    for a, b in zip(s3, cl):
        assert (np.abs(a - b) <= bound * b + 1e-12).all()


@pytest.mark.parametrize("loop,args", [
    (T.classic_diffuse_spans, (L,)), (T.s3_diffuse_spans, (L,)), (T.s3_exact_diffuse_spans, (L,)),
    (T.classic_specular_spans, (H, 30.0)), (T.s3_specular_spans, (H, 30.0))])
def test_one_and_two_pixel_spans(loop, args):
    v, n = args[0], (args[1] if len(args) > 1 else 1.0)
    nl = unit(np.array([[0.1, 0.2, 1.0], [0.1, 0.2, 1.0]]))
    nr = np.array([nl[0], unit([0.5, -0.1, 0.9])])
    m = np.array([0, 1], np.int64)
    rows = per_span(loop, nl, nr, m, *args)
    # m = 0: the one pixel is N_l.V; m = 1: the two end pixels, N_l.V and N_p.V (M = 0 there,
    # where the fit is exact)
    assert rows[0] == pytest.approx([max(nl[0] @ v, 0) ** n], abs=1e-14)
    assert rows[1] == pytest.approx([max(nl[1] @ v, 0) ** n, max(nr[1] @ v, 0) ** n], abs=1e-14)


def test_clamped_at_zero():
    nl = unit(np.array([[0.0, 0.0, 1.0]]))
    nr = unit(np.array([[0.6, 0.0, -0.3]]))  # the span turns away from the light
    m = np.array([9], np.int64)
    v = unit([-0.2, 0.0, 1.0])
    for loop, args in ((T.classic_diffuse_spans, (v,)), (T.s3_diffuse_spans, (v,)),
                       (T.classic_specular_spans, (v, 20.0)), (T.s3_specular_spans, (v, 20.0))):
        row = per_span(loop, nl, nr, m, *args)[0]
        assert row.min() == 0.0 and row[0] > 0 and (row >= 0).all()


def test_checksums_finite_and_reusable_buffer():
    nl, nr, m = random_spans(seed=4)
    out = np.zeros(int(m.max()) + 1)  # the smallest buffer: each span overwrites it
    for loop, args in ((T.classic_diffuse_spans, (L,)), (T.s3_diffuse_spans, (L,)),
                       (T.classic_specular_spans, (H, 30.0)), (T.s3_specular_spans, (H, 30.0))):
        total = loop(nl, nr, m, *args, out)
        rows = per_span(loop, nl, nr, m, *args)
        assert math.isfinite(total) and total > 0
        assert total == pytest.approx(sum(r[-1] + r[(len(r) - 1) // 2] for r in rows), rel=1e-12)
        assert np.isfinite(out).all()
