"""The rasteriser: fill rule, z-buffer, clipping, culling, interpolation planes."""
import numpy as np
import pytest

from shadebench.renderer.raster.camera import View
from shadebench.renderer.raster.clipping import clip_near, front_facing
from shadebench.renderer.raster.spans import barycentric_planes, rasterise


def _raster_2d(sx, sy, inv_w=None, w=64, h=64):
    t = len(sx)
    inv_w = np.ones((t, 3)) if inv_w is None else inv_w
    z = np.zeros((t, 3, 3))
    return rasterise(z, z, np.zeros(t, np.int64), np.arange(t), np.asarray(sx, float),
                     np.asarray(sy, float), inv_w, w, h)


def _jittered_grid(n=9, lo=4.0, hi=60.0, seed=0, snap=False):
    """A square split into 2 n^2 triangles with jittered interior vertices."""
    rng = np.random.default_rng(seed)
    g = np.linspace(lo, hi, n + 1)
    X, Y = np.meshgrid(g, g)
    inner = (slice(1, -1), slice(1, -1))
    step = (hi - lo) / n
    X[inner] += rng.uniform(-0.3, 0.3, X[inner].shape) * step
    Y[inner] += rng.uniform(-0.3, 0.3, Y[inner].shape) * step
    if snap:  # put vertices exactly on pixel centres and half-integers: fill-rule ties
        X[inner], Y[inner] = np.round(X[inner] * 2) / 2, np.round(Y[inner] * 2) / 2
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    tris = []
    for i in range(n):
        for j in range(n):
            a, b, c, d = idx[i, j], idx[i, j + 1], idx[i + 1, j], idx[i + 1, j + 1]
            tris += [(a, b, d), (a, d, c)] if (i + j) % 2 else [(a, b, c), (b, d, c)]
    tris = np.array(tris)
    return X.ravel()[tris], Y.ravel()[tris]


@pytest.mark.parametrize("seed,snap", [(0, False), (1, False), (2, True), (3, True)])
def test_closed_mesh_covers_every_interior_pixel_exactly_once(seed, snap):
    sx, sy = _jittered_grid(seed=seed, snap=snap)
    r = _raster_2d(sx, sy)
    centres = np.arange(64) + 0.5
    inside = (centres[None, :] >= 4) & (centres[None, :] < 60) & (centres[:, None] >= 4) & (centres[:, None] < 60)
    assert r.coverage.max() == 1, "a pixel was covered twice"
    assert np.array_equal(r.coverage == 1, inside), "cracks or spill outside the square"


def test_sphere_front_faces_cover_silhouette_once(prepared):
    r = prepared["sphere-med"].raster
    assert r.coverage.max() == 1
    assert np.array_equal(r.coverage == 1, r.ids >= 0)


def test_pixels_strictly_inside_are_covered_and_outside_not():
    rng = np.random.default_rng(5)
    for _ in range(20):
        sx, sy = rng.uniform(0, 64, (1, 3)), rng.uniform(0, 64, (1, 3))
        if not front_facing(sx, sy)[0]:
            sx = sx[:, ::-1].copy(); sy = sy[:, ::-1].copy()
        r = _raster_2d(sx, sy)
        px, py = np.meshgrid(np.arange(64) + 0.5, np.arange(64) + 0.5)
        lam = [barycentric_planes(sx, sy)[0, i] @ np.stack([px, py, np.ones_like(px)]).reshape(3, -1)
               for i in range(3)]
        lam = np.array(lam).reshape(3, 64, 64)
        strictly_in = (lam > 1e-9).all(0)
        strictly_out = (lam < -1e-9).any(0)
        assert r.coverage[strictly_in].min(initial=1) == 1
        assert r.coverage[strictly_out].max(initial=0) == 0


def test_zbuffer_keeps_nearest_regardless_of_order():
    sx = np.array([[10, 50, 10], [12, 52, 12.0]])
    sy = np.array([[10, 30, 50], [10, 30, 50.0]])
    for near_first in (True, False):
        inv_w = np.array([[1.0] * 3, [0.5] * 3]) if near_first else np.array([[0.5] * 3, [1.0] * 3])
        r = _raster_2d(sx, sy, inv_w)
        nearest = 0 if near_first else 1
        both = r.coverage == 2
        assert both.sum() > 100
        assert (r.ids[both] == nearest).all()
        assert np.allclose(r.depth[both], 1.0)


def test_barycentric_planes_reproduce_vertices():
    rng = np.random.default_rng(1)
    sx, sy = rng.uniform(0, 100, (5, 3)), rng.uniform(0, 100, (5, 3))
    planes = barycentric_planes(sx, sy)
    for t in range(5):
        for v in range(3):
            lam = planes[t, :, 0] * sx[t, v] + planes[t, :, 1] * sy[t, v] + planes[t, :, 2]
            assert np.allclose(lam, np.eye(3)[v])


def test_near_plane_clipping():
    near = 0.5
    cam = np.array([[[0, 0, 1.0], [1, 0, 0.0], [0, 1, 0.0]],   # crosses: 1 vertex in front
                    [[0, 0, -1.0], [1, 0, -1], [0, 1, -2]],    # wholly behind: dropped
                    [[0, 0, 2.0], [1, 0, 2], [0, 1, 3]]])      # wholly in front: kept
    attr = cam.copy()
    out, (a,), src = clip_near(cam, [attr], near)
    assert set(src) == {0, 2}
    assert (out[:, :, 2] >= near - 1e-12).all()
    assert np.allclose(out, a)  # attributes interpolated with the positions
    cam2 = np.array([[[0, 0, 0.0], [1, 0, 1.0], [0, 1, 1.0]]])  # 2 in front: a quad, 2 triangles
    out2, _, src2 = clip_near(cam2, [cam2.copy()], near)
    assert len(out2) == 2 and (src2 == 0).all()


def test_back_faces_are_culled():
    sx = np.array([[10.0, 50, 10]]); sy = np.array([[10.0, 30, 50]])
    assert front_facing(sx, sy)[0] != front_facing(sx[:, ::-1], sy[:, ::-1])[0]


def test_view_projects_target_to_centre_and_right_to_right():
    from shadebench.core.scenes import Camera
    v = View.from_camera(Camera((0, 0, 5), (0, 0, 0), (0, 1, 0), 60.0), 100, 50)
    sx, sy, inv_w = v.to_screen(v.to_camera(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])))
    assert np.allclose([sx[0], sy[0]], [50, 25])
    assert sx[1] > 50 and sy[2] < 25  # world +x right, world +y up
    assert np.allclose(inv_w, 0.2)
