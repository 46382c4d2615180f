"""Dynamic mode (evaluation/animate.py): frame specs, temporal metrics that can fail."""
import numpy as np
import pytest

from shadebench.core.corpus import get_scene
from shadebench.core.geometry import rotation_matrix, scene_meshes
from shadebench.core.scenes import SceneError
from shadebench.evaluation.animate import animate, euler_xyz, frame_specs, write_sequence


@pytest.mark.parametrize("angles", [(0, 0, 0), (-60, 0, 15), (-55, 25, 0), (10, -80, 170)])
def test_euler_round_trip(angles):
    r = rotation_matrix(angles)
    assert np.allclose(rotation_matrix(euler_xyz(r)), r, atol=1e-12)


def test_turntable_turns_the_mesh_about_y_and_orbit_moves_the_camera():
    spec = get_scene("torus", quick=True)
    frames = frame_specs(spec, 4, "turntable")
    assert len({f.hash for f in frames}) == 4
    v0 = scene_meshes(frames[0])[0].vertices
    v1 = scene_meshes(frames[1])[0].vertices
    assert np.allclose(v1, v0 @ rotation_matrix((0, 90, 0)).T, atol=1e-5)
    orbit = frame_specs(spec, 4, "orbit")
    assert np.allclose(orbit[2].camera.origin, (0.0, 0.3, -4.2), atol=1e-9)
    assert orbit[2].objects == spec.objects
    with pytest.raises(SceneError, match="torus.*mode"):
        frame_specs(spec, 4, "spin")
    with pytest.raises(SceneError, match="frames"):
        frame_specs(spec, 1)


def test_flicker_is_zero_for_phong_and_positive_for_gouraud(tmp_path):
    from shadebench.renderer.registry import get_method
    spec = get_scene("sphere-low").with_resolution(64)
    ph = animate(get_method("phong"), spec, 4, repeats=1, log=lambda *_: None)
    go = animate(get_method("gouraud"), spec, 4, repeats=1, log=lambda *_: None)
    assert ph["summary"]["flicker_max"] < 1e-10
    assert go["summary"]["flicker_median"] > 1e-5
    assert "sa_flip_rate_mean" not in go["summary"]
    assert all(t["pixels"] > 500 for t in go["temporal"])
    sa = animate(get_method("sa-adaptive"), spec, 4, repeats=1, log=lambda *_: None)
    assert 0 <= sa["summary"]["sa_flip_rate_mean"] <= 1
    paths = write_sequence(go, tmp_path)
    from PIL import Image
    with Image.open(paths["animation"]) as im:
        assert im.n_frames == 4 and im.is_animated
