"""Each classic method against a per-pixel NumPy evaluation of the same formula."""
import numpy as np
import pytest

from shadebench.renderer.shading.numpy_model import shade_numpy
from tests.conftest import render_method

SCENES = ["sphere-low", "cylinder", "exponents", "near", "torus"]


def _pixel_weights(r, perspective):
    """Barycentric weights of every visible pixel from the triangle's screen vertices
    (edge functions, independent of the rasteriser's planes)."""
    ys, xs = np.nonzero(r.ids >= 0)
    t = r.ids[ys, xs]
    px, py = xs + 0.5, ys + 0.5
    x, y = r.sx[t], r.sy[t]
    def edge(j):  # twice the signed area of (pixel, v_j, v_j+1): the weight of the third vertex
        k = (j + 1) % 3
        return (x[:, j] - px) * (y[:, k] - py) - (x[:, k] - px) * (y[:, j] - py)
    lam = np.stack([edge(1), edge(2), edge(0)], axis=1)
    lam /= lam.sum(1, keepdims=True)
    if perspective:
        lam = lam * r.inv_w[t]
        lam /= lam.sum(1, keepdims=True)
    return ys, xs, t, lam


@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("perspective", [True, False])
def test_phong_matches_numpy(prepared, scene, perspective):
    prep = prepared[scene]
    img = render_method("phong", prep, perspective=perspective)
    r = prep.raster
    ys, xs, t, lam = _pixel_weights(r, perspective)
    P = np.einsum("ki,kij->kj", lam, r.positions[t])
    N = np.einsum("ki,kij->kj", lam, r.normals[t])
    expect = shade_numpy(P, N, r.material[t], prep.scene)
    assert np.abs(img[ys, xs] - expect).max() < 1e-9
    assert (img[r.ids < 0] == 0).all()


@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("perspective", [True, False])
def test_gouraud_matches_numpy(prepared, scene, perspective):
    prep = prepared[scene]
    img = render_method("gouraud", prep, perspective=perspective)
    r = prep.raster
    ys, xs, t, lam = _pixel_weights(r, perspective)
    T = len(r.positions)
    vert = shade_numpy(r.positions.reshape(-1, 3), r.normals.reshape(-1, 3),
                       np.repeat(r.material, 3), prep.scene).reshape(T, 3, 3)
    expect = np.einsum("ki,kic->kc", lam, vert[t])
    assert np.abs(img[ys, xs] - expect).max() < 1e-9


@pytest.mark.parametrize("scene", SCENES)
def test_flat_matches_numpy(prepared, scene):
    prep = prepared[scene]
    img = render_method("flat", prep)
    r = prep.raster
    p = r.positions
    fn = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    col = shade_numpy(p.mean(1), fn, r.material, prep.scene)
    ys, xs = np.nonzero(r.ids >= 0)
    assert np.abs(img[ys, xs] - col[r.ids[ys, xs]]).max() < 1e-9


def test_gouraud_increment_is_constant_per_triangle(prepared):
    """C-G1 in the screen-linear case: dI/dx is the same along every row of a triangle."""
    prep = prepared["sphere-low"]
    img = render_method("gouraud", prep, perspective=False)
    r = prep.raster
    checked = 0
    for t in np.unique(r.ids[r.ids >= 0])[:10]:
        rows = []
        for y in range(r.height):
            xs = np.nonzero(r.ids[y] == t)[0]
            if len(xs) >= 3 and np.all(np.diff(xs) == 1):
                rows.append(np.diff(img[y, xs], axis=0))
        if rows:
            d = np.concatenate(rows)
            assert np.abs(d - d[0]).max() < 1e-9
            checked += 1
    assert checked >= 5, f"only {checked} triangles had a row of 3 pixels: the test tested little"


def test_perspective_correct_differs_from_screen_linear_on_near(prepared):
    prep = prepared["near"]
    a = render_method("phong", prep, perspective=True)
    b = render_method("phong", prep, perspective=False)
    assert np.abs(a - b).max() > 1e-2


def test_specular_exponent_changes_highlight(prepared):
    """Sanity: higher n gives a smaller highlight on the exponents scene (n=5 vs n=1000)."""
    prep = prepared["exponents"]
    img = render_method("phong", prep)
    r = prep.raster
    mats = r.material[np.maximum(r.ids, 0)]
    lum = img.sum(-1)
    bright = [(lum[(r.ids >= 0) & (mats == m)] > 1.2 * np.median(lum[(r.ids >= 0) & (mats == m)])).mean()
              for m in (0, 4)]
    assert bright[0] > bright[1]
