"""Scene specs: validation, stable hashes, the corpus's promised contents, mesh files."""
import dataclasses
import json

import numpy as np
import pytest

from shadebench.core.corpus import CORPUS, get_scene
from shadebench.core.geometry import build_mesh, scene_meshes
from shadebench.core.scenes import Light, Material, SceneError, SceneObject, load_spec_file, spec_from_dict
from shadebench.renderer.raster.camera import View


def test_hash_is_stable_and_content_based():
    a = CORPUS["sphere-low"]
    b = spec_from_dict(json.loads(json.dumps(a.to_dict())))
    assert a.hash == b.hash
    assert a.with_resolution(128).hash != a.hash
    c = dataclasses.replace(a, lights=(Light("point", (2.5, 3.0, 3.6), (28.0, 28.0, 28.0)),))
    assert c.hash != a.hash
    assert len({s.hash for s in CORPUS.values()}) == len(CORPUS)


def test_corpus_contents():
    counts = {n: sum(m.triangle_count for m in scene_meshes(s)) for n, s in CORPUS.items()}
    assert counts["sphere-low"] == 80 and counts["sphere-med"] == 1280 and counts["sphere-high"] == 20480
    assert {"torus", "cylinder", "bumpy", "colours", "exponents", "near"} <= set(CORPUS)
    assert len(CORPUS["colours"].objects) == 7
    assert sorted(o.material.n for o in CORPUS["exponents"].objects) == [5, 30, 100, 300, 1000]
    models = {o.material.model for s in CORPUS.values() for o in s.objects}
    kinds = {lt.kind for s in CORPUS.values() for lt in s.lights}
    assert models == {"phong", "blinn"} and kinds == {"point", "directional"}
    assert all(s.resolution == (512, 512) for s in CORPUS.values())
    assert get_scene("torus", quick=True).resolution == (128, 128)


def test_near_scene_has_strong_perspective():
    spec = CORPUS["near"]
    (mesh,) = scene_meshes(spec)
    view = View.from_camera(spec.camera, *spec.resolution)
    w = view.to_camera(mesh.vertices[mesh.faces])[..., 2]
    assert (w > 0).all()
    assert (w.max(1) / w.min(1)).max() >= 4


def test_cylinder_caps_have_split_normals():
    (mesh,) = scene_meshes(CORPUS["cylinder"])
    pos = [tuple(p) for p in mesh.vertices]
    assert len(set(pos)) < len(pos)  # some positions carry two normals
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1, atol=1e-6)


def test_meshes_are_float32_exact_and_unit_normals():
    for spec in CORPUS.values():
        for m in scene_meshes(spec):
            assert np.array_equal(m.vertices, m.vertices.astype(np.float32))
            assert np.allclose(np.linalg.norm(m.normals, axis=1), 1, atol=1e-6)


@pytest.mark.parametrize("bad,match", [
    (dict(n=0), "exponent must be positive"),
    (dict(n=-3), "exponent must be positive"),
    (dict(model="cook"), "must be 'phong' or 'blinn'"),
    (dict(kd=(1, 2)), "kd"),
])
def test_bad_materials_are_named(bad, match):
    with pytest.raises(SceneError, match=match):
        dataclasses.replace(CORPUS["sphere-low"], objects=(
            SceneObject({"kind": "icosphere"}, Material(**bad)),))


def test_bad_scene_fields_are_named(tmp_path):
    with pytest.raises(SceneError, match="unknown scene 'nope'"):
        get_scene("nope")
    with pytest.raises(SceneError, match="lights"):
        dataclasses.replace(CORPUS["sphere-low"], lights=())
    p = tmp_path / "s.json"
    p.write_text("{not json")
    with pytest.raises(SceneError, match="not valid JSON"):
        load_spec_file(p)
    p.write_text(json.dumps({"name": "x", "objects": [{"geometry": {"kind": "icosphere"}}]}))
    with pytest.raises(SceneError, match="malformed scene spec"):
        load_spec_file(p)


def test_mesh_file_round_trip_and_malformed(tmp_path):
    from shadebench.core.geometry import export_ply
    mesh = build_mesh(CORPUS["sphere-low"].objects[0])
    export_ply(mesh, tmp_path / "m.ply")
    again = build_mesh(SceneObject({"kind": "mesh", "path": str(tmp_path / "m.ply")}))
    assert np.allclose(again.vertices, mesh.vertices) and np.array_equal(again.faces, mesh.faces)
    assert np.allclose(again.normals, mesh.normals, atol=1e-6)
    bad = tmp_path / "bad.ply"
    bad.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n")
    with pytest.raises(SceneError, match="bad.ply"):
        build_mesh(SceneObject({"kind": "mesh", "path": str(bad)}))
    with pytest.raises(SceneError, match="not found"):
        build_mesh(SceneObject({"kind": "mesh", "path": str(tmp_path / "missing.obj")}))
