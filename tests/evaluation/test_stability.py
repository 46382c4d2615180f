"""Every registered method on hostile geometry: a 4096-pixel-wide frame filled by two
triangles with strongly diverging normals (long spans: recurrences and forward differences
accumulate error), sliver and zero-area triangles, back-facing normals. No NaN or infinity
may reach a pixel, in the float64 and the float32 builds."""
import numpy as np
import pytest
import trimesh

from shadebench.renderer.registry import methods
from shadebench.core.scenes import Camera, Light, Material, SceneObject, SceneSpec


def _unit(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    from shadebench.evaluation.runner.frames import prepare
    d = tmp_path_factory.mktemp("hostile")
    v = [[-2, -0.5, 0], [2, -0.5, 0], [2, 0.5, 0], [-2, 0.5, 0]]          # the wide quad
    n = [[-0.85, 0, 0.5], [0.85, 0, 0.5], [0.6, 0.6, 0.5], [-0.2, -0.1, -1.0]]  # last back-facing
    f = [[0, 1, 2], [0, 2, 3]]
    base = len(v)
    for i in range(6):  # slivers: 1e-4 wide, and one zero-area triangle
        x = -1.5 + 0.5 * i
        v += [[x, -0.4, 0.01], [x + 1e-4, 0.4, 0.01], [x + 2e-4 * (i != 5), -0.4 + 0.8 * (i == 5), 0.01]]
        n += [[0, 0, 1], [0.3, 0, 0.9], [-0.3, 0, 0.9]]
        f.append([base + 3 * i, base + 3 * i + 1, base + 3 * i + 2])
    tm = trimesh.Trimesh(np.array(v, float), np.array(f), vertex_normals=_unit(np.array(n, float)),
                         process=False)
    path = d / "hostile.ply"
    path.write_bytes(trimesh.exchange.ply.export_ply(tm, vertex_normal=True))
    spec = SceneSpec(name="hostile", description="long spans, slivers, degenerate triangles",
                     objects=(SceneObject({"kind": "mesh", "path": str(path)},
                                          Material("blinn", kd=(0.7, 0.6, 0.5), ks=0.8, n=500.0)),),
                     lights=(Light("point", (0.3, 0.2, 1.0), (2.0, 2.0, 2.0)),),
                     camera=Camera((0, 0, 2.2), (0, 0, 0), (0, 1, 0), 90.0), resolution=(4096, 24))
    return prepare(spec)


@pytest.fixture(scope="module")
def hostile_textured(hostile):
    """The same triangles with texture coordinates and a repeating checker texture."""
    from shadebench.evaluation.runner.frames import prepare
    from shadebench.core.geometry import scene_meshes
    mesh = scene_meshes(hostile.spec)[0]
    uvs = (mesh.vertices[:, :2] * [3.0, 7.0]).tolist()
    obj = SceneObject({"kind": "triangles", "vertices": mesh.vertices.tolist(),
                       "faces": mesh.faces.tolist(), "uvs": uvs},
                      hostile.spec.objects[0].material,
                      texture={"source": "checker", "size": 64, "checks": 8, "filter": "bilinear"})
    return prepare(SceneSpec(name="hostile-textured", description="hostile, textured",
                             objects=(obj,), lights=hostile.spec.lights,
                             camera=hostile.spec.camera, resolution=hostile.spec.resolution))


@pytest.mark.parametrize("method", sorted(methods()))
@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_no_nan_reaches_a_pixel(hostile, hostile_textured, method, dtype):
    m = methods()[method]
    if "texture" in m.needs:
        hostile = hostile_textured
    params = {"dtype": dtype} if "dtype" in m.params else {}
    out = np.zeros((hostile.raster.height, hostile.raster.width, 3))
    m.shade(hostile.scene, hostile.raster, out, **{**m.params, **params})
    assert hostile.raster.span_x1.max() - hostile.raster.span_x0.min() > 3000  # long spans
    assert np.isfinite(out).all()
