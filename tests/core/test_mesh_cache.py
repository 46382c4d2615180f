"""A recipe's mesh is kept on disk: a second process reads the same arrays without trimesh."""
import json
import os
import subprocess
import sys

import numpy as np

from shadebench.core import geometry
from shadebench.core.scenes import SceneObject

PROBE = """
import json, sys
import numpy as np
from shadebench.core.geometry import build_mesh
from shadebench.core.scenes import SceneObject
obj = SceneObject(**json.loads(sys.argv[1]))
m = build_mesh(obj)
print(json.dumps({"trimesh": "trimesh" in sys.modules, "v": m.vertices.tolist(),
                  "f": m.faces.tolist(), "n": m.normals.tolist()}))
"""


def _object(**geometry_fields):
    return {"geometry": {"kind": "cylinder", "radius": 0.7, "sections": 9, **geometry_fields},
            "transform": {"scale": [1.0, 2.0, 1.0], "translate": [0.1, 0, 0]},
            "material": {"diffuse": [0.5, 0.5, 0.5]}}


def _probe(tmp_path, obj):
    env = dict(os.environ, SHADEBENCH_CACHE=str(tmp_path))
    out = subprocess.run([sys.executable, "-c", PROBE, json.dumps(obj)], env=env,
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)


def test_second_process_reads_the_built_mesh_without_trimesh(tmp_path):
    obj = _object()
    first = _probe(tmp_path, obj)
    assert first["trimesh"]  # built: needed trimesh
    assert len(list((tmp_path / "meshes").glob("*.npz"))) == 1
    second = _probe(tmp_path, obj)
    assert not second["trimesh"]
    for k in ("v", "f", "n"):
        assert np.array_equal(np.asarray(first[k]), np.asarray(second[k])), k


def test_a_different_recipe_or_an_unreadable_file_is_built_again(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SHADEBENCH_CACHE", str(tmp_path))
    a = geometry.build_mesh(SceneObject(**_object()))
    b = geometry.build_mesh(SceneObject(**_object(sections=10)))
    assert a.triangle_count != b.triangle_count
    files = sorted((tmp_path / "meshes").glob("*.npz"))
    assert len(files) == 2
    files[0].write_bytes(b"not an npz")
    files[1].write_bytes(files[1].read_bytes()[: files[1].stat().st_size // 2])  # truncated
    for obj, built in ((_object(), a), (_object(sections=10), b)):
        again = geometry.build_mesh(SceneObject(**obj))
        assert np.array_equal(again.vertices, built.vertices) and np.array_equal(again.faces, built.faces)
    warned = capsys.readouterr().err
    assert warned.count("unreadable entry") == 2 and all(str(f) in warned for f in files)
    # written again: read without a warning
    geometry.build_mesh(SceneObject(**_object()))
    assert "unreadable" not in capsys.readouterr().err
