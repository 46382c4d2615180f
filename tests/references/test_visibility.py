"""Mitsuba's visible triangle per pixel centre (references/visibility.py) and the score that
tells visibility ties from shading error: a cube seen face-on."""
import json

import numpy as np

from tests.conftest import write_face_normal_cube


def _cube_scene(tmp_path):
    from shadebench.core.corpus import get_scene
    from shadebench.core.scenes import load_spec_file
    write_face_normal_cube(tmp_path / "cube.obj")
    base = get_scene("sphere-low").to_dict()
    spec = {**base, "name": "cube-face-on", "resolution": [256, 256],
            "camera": {**base["camera"], "origin": [0.0, 0.0, 4.0], "target": [0.0, 0.0, 0.0], "up": [0.0, 1.0, 0.0]},
            "objects": [{**base["objects"][0], "geometry": {"kind": "mesh", "path": str(tmp_path / "cube.obj")}}]}
    (tmp_path / "cube.json").write_text(json.dumps(spec))
    return load_spec_file(tmp_path / "cube.json")


def test_visible_triangles_match_the_rasteriser_on_the_corpus():
    """On corpus scenes (one and several objects) Mitsuba's triangle numbering is the
    rasteriser's wherever both see something (the shape index is a registry index, not the
    object's position: this checks the mapping)."""
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import prepare
    from shadebench.references.visibility import visible_triangles
    for name in ("sphere-low", "colours", "exponents"):
        spec = get_scene(name, quick=True)
        r = prepare(spec).raster
        ours = np.where(r.ids >= 0, r.source[np.maximum(r.ids, 0)], -1)
        theirs = visible_triangles(spec, log=lambda *_: None)
        both = (ours >= 0) & (theirs >= 0)
        assert both.sum() > 1000 and (ours[both] == theirs[both]).mean() > 0.99, name
        assert ((ours >= 0) == (theirs >= 0)).mean() > 0.99, name


def test_a_cube_face_on_is_exact_where_both_see_the_same_triangle(tmp_path):
    """phong against Mitsuba on a cube seen face-on: the NMSE over all covered pixels is set
    by a few pixels where the renderers see different triangles; where they see the same
    one phong is exact to float32 rounding, and the ties are counted, not hidden."""
    from shadebench.evaluation.runner.frames import score
    from shadebench.renderer.registry import get_method
    spec = _cube_scene(tmp_path)
    rec = score([get_method("phong")], [spec], repeats=0, log=lambda *_: None)[0]
    assert rec["status"] == "ok" and rec["normals"] == "file"
    assert rec["nmse_same_triangle"] <= 1e-9, rec
    assert rec["visibility_mismatch"] >= 1 and rec["nmse"] > 1e3 * rec["nmse_same_triangle"], rec
    assert rec["same_triangle_pixels"] + rec["visibility_mismatch"] == rec["pixels"]
