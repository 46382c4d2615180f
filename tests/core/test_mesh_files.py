"""Users' mesh files (core/mesh_files.py): the file's own normals honoured (PLY and OBJ
alike, per corner), recomputed only where a file has none, every format read, every bad
line named."""
import numpy as np
import pytest
import trimesh

from tests.conftest import write_face_normal_cube

from shadebench.core.geometry import build_mesh
from shadebench.core.scenes import SceneError, SceneObject


def _ico():
    ico = trimesh.creation.icosphere(subdivisions=2)
    bent = ico.vertices + 0.4 * np.array([1.0, 0.3, 0.0])  # deliberately not the sphere's
    return ico.vertices, ico.faces, bent / np.linalg.norm(bent, axis=1, keepdims=True)


def _obj(path, v, f, n=None, uv=None, objects=1):
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in v]
    lines += [f"vn {x:.9g} {y:.9g} {z:.9g}" for x, y, z in n] if n is not None else []
    lines += [f"vt {a:.9g} {b:.9g}" for a, b in uv] if uv is not None else []
    per = -(-len(f) // objects)
    for k in range(0, len(f), per):
        if objects > 1:
            lines.append(f"o part{k // per}")
        for a, b, c in f[k:k + per] + 1:
            ref = (lambda i: f"{i}/{i}/{i}") if (n is not None and uv is not None) else \
                  (lambda i: f"{i}//{i}") if n is not None else (lambda i: f"{i}/{i}") if uv is not None else str
            lines.append(f"f {ref(a)} {ref(b)} {ref(c)}")
    path.write_text("\n".join(lines) + "\n")
    return path


def _mesh(path):
    return build_mesh(SceneObject({"kind": "mesh", "path": str(path)}))


def test_bent_normals_are_honoured_from_ply_and_obj_alike(tmp_path):
    v, f, bent = _ico()
    ply = tmp_path / "bent.ply"
    ply.write_bytes(trimesh.exchange.ply.export_ply(
        trimesh.Trimesh(v, f, vertex_normals=bent, process=False), vertex_normal=True, encoding="ascii"))
    a, b = _mesh(ply), _mesh(_obj(tmp_path / "bent.obj", v, f, bent))
    plain = _mesh(_obj(tmp_path / "plain.obj", v, f))
    assert a.normals_source == b.normals_source == "file" and plain.normals_source == "faces"
    assert np.abs(a.normals - b.normals).max() < 1e-6  # equal to each other (float32 in the PLY)
    assert np.abs(a.normals - bent).max() < 1e-6       # and to the file's
    assert np.abs(a.normals - plain.normals).max() > 0.1  # not the recomputed ones
    assert np.abs(plain.normals - v / np.linalg.norm(v, axis=1, keepdims=True)).max() < 0.05


def test_bent_normals_reach_the_frame(tmp_path):
    """phong renders the file's normals: PLY and OBJ give the same image, unlike the same
    icosphere without normals."""
    import json

    from shadebench.core.scenes import load_spec_file
    from shadebench.evaluation.runner.frames import prepare
    from shadebench.renderer.registry import get_method
    v, f, bent = _ico()
    ply = tmp_path / "bent.ply"
    ply.write_bytes(trimesh.exchange.ply.export_ply(
        trimesh.Trimesh(v, f, vertex_normals=bent, process=False), vertex_normal=True))
    paths = {"ply": ply, "obj": _obj(tmp_path / "bent.obj", v, f, bent), "none": _obj(tmp_path / "p.obj", v, f)}
    from shadebench.core.corpus import get_scene
    base = get_scene("sphere-low").to_dict()
    imgs = {}
    for k, p in paths.items():
        spec = {**base, "name": f"user-{k}", "resolution": [64, 64],
                "objects": [{**base["objects"][0], "geometry": {"kind": "mesh", "path": str(p)}}]}
        (tmp_path / f"{k}.json").write_text(json.dumps(spec))
        prep = prepare(load_spec_file(tmp_path / f"{k}.json"))
        out = np.zeros((64, 64, 3))
        get_method("phong").shade(prep.scene, prep.raster, out)
        imgs[k] = out
    assert np.abs(imgs["ply"] - imgs["obj"]).max() < 1e-5
    assert np.abs(imgs["ply"] - imgs["none"]).max() > 0.05


def test_per_corner_normals_split_vertices(tmp_path):
    """A cube written with one normal per face (hard edges, ``f 1//1 2//1 3//1``) keeps them:
    24 vertices, every corner's normal its face's."""
    write_face_normal_cube(tmp_path / "cube.obj")
    m = _mesh(tmp_path / "cube.obj")
    assert len(m.vertices) == 24 and m.normals_source == "file"
    fn = np.cross(m.vertices[m.faces[:, 1]] - m.vertices[m.faces[:, 0]],
                  m.vertices[m.faces[:, 2]] - m.vertices[m.faces[:, 0]])
    fn /= np.linalg.norm(fn, axis=1, keepdims=True)
    assert np.abs(m.normals[m.faces] - fn[:, None, :]).max() < 1e-6


def test_back_to_back_faces_with_file_normals_score(tmp_path):
    """Suzanne's case: two faces that are one triangle with opposite windings make the
    recomputed normal of their vertices zero (refused, naming the vertex); with the file's
    normals the mesh is read."""
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float)
    f = np.array([[0, 1, 2], [0, 2, 1], [1, 3, 2]])
    n = np.tile([0.0, 0.0, 1.0], (4, 1))
    with pytest.raises(SceneError, match=r"vertex 0: the normal recomputed from the faces is zero"):
        _mesh(_obj(tmp_path / "flat.obj", v, f))
    m = _mesh(_obj(tmp_path / "flat-n.obj", v, f, n))
    assert m.normals_source == "file" and np.allclose(m.normals, n)
    # and it scores: phong against Mitsuba, finite, over the covered pixels
    import json

    from shadebench.core.corpus import get_scene
    from shadebench.core.scenes import load_spec_file
    from shadebench.evaluation.runner.frames import score
    from shadebench.renderer.registry import get_method
    base = get_scene("sphere-low").to_dict()
    spec = {**base, "name": "back-to-back", "resolution": [64, 64],
            "objects": [{**base["objects"][0], "geometry": {"kind": "mesh", "path": str(tmp_path / "flat-n.obj")}}]}
    (tmp_path / "s.json").write_text(json.dumps(spec))
    rec = score([get_method("phong")], [load_spec_file(tmp_path / "s.json")], repeats=0, log=lambda *_: None)[0]
    assert rec["status"] == "ok" and rec["pixels"] > 100 and np.isfinite(rec["nmse"]), rec


@pytest.mark.parametrize("text,line,what", [
    ("v 0 0 0\nv 1 0 0\nv 0 1\nf 1 2 3\n", 3, "a vertex needs 3 coordinates"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", 4, "refers to v 4; the file has 3"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", 4, "a face needs at least 3 vertices"),
    ("v 0 0 0\nv 1 0 x\nv 0 1 0\nf 1 2 3\n", 2, "value 3 ('x') is not a number"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0\nf 1//1 2//1 3//1\n", 4, "a normal needs 3 components"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n", 4, "refers to vn 1; the file has 0"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", 4, "refers to v 0"),
])
def test_a_malformed_obj_names_file_and_line(tmp_path, text, line, what):
    p = tmp_path / "bad.obj"
    p.write_text(text)
    with pytest.raises(SceneError) as e:
        _mesh(p)
    assert f"bad.obj: line {line}:" in str(e.value) and what in str(e.value), str(e.value)


def test_the_cli_names_the_bad_obj_line(tmp_path, capsys):
    import json

    from shadebench.cli import main
    (tmp_path / "bad.obj").write_text("v 0 1\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    from shadebench.core.corpus import get_scene
    spec = get_scene("sphere-low").to_dict()
    spec["objects"][0]["geometry"] = {"kind": "mesh", "path": str(tmp_path / "bad.obj")}
    (tmp_path / "s.json").write_text(json.dumps(spec))
    assert main(["score", "phong", "--scene", str(tmp_path / "s.json"), "--repeats", "1"]) == 2
    err = capsys.readouterr().err
    assert "bad.obj: line 1:" in err and "a vertex needs 3 coordinates" in err and "got 2" in err, err


def test_formats_users_have(tmp_path):
    """OBJ with and without normals and uvs, quads, several objects; PLY; STL; GLB (with a
    node transform): what is read from each."""
    v, f, bent = _ico()
    uv = np.c_[np.arctan2(v[:, 1], v[:, 0]) / (2 * np.pi) + 0.5, v[:, 2] * 0.5 + 0.5]
    m = _mesh(_obj(tmp_path / "nuv.obj", v, f, bent, uv, objects=3))
    assert m.normals_source == "file" and m.uvs is not None and len(m.faces) == len(f)
    assert np.abs(m.uvs - uv).max() < 1e-6
    m = _mesh(_obj(tmp_path / "uv.obj", v, f, None, uv))
    assert m.normals_source == "faces" and m.uvs is not None
    (tmp_path / "quad.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    q = _mesh(tmp_path / "quad.obj")
    assert len(q.faces) == 2 and q.normals_source == "faces" and np.allclose(q.normals, [0, 0, 1])
    tm = trimesh.Trimesh(v, f, vertex_normals=bent, process=False)
    tm.export(tmp_path / "m.stl")
    s = _mesh(tmp_path / "m.stl")
    assert s.normals_source == "faces" and len(s.faces) == len(f)  # STL has facet normals only
    scene = trimesh.Scene()
    scene.add_geometry(tm, transform=trimesh.transformations.translation_matrix([2.0, 0, 0]))
    scene.export(tmp_path / "m.glb")
    g = _mesh(tmp_path / "m.glb")
    assert g.normals_source == "file" and np.abs(g.normals - bent).max() < 1e-6
    assert np.abs(g.vertices - (v + [2.0, 0, 0])).max() < 1e-6  # the node transform applied
