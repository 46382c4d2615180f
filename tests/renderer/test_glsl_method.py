"""GLSL method files (renderer/glsl_method.py): both forms parse, a file is a method that
every command takes by its path, its frame is scored like any method's, a shader that does
not compile is a failed record naming the file and line, and its time is a ratio against
the suite's GLSL Phong on the same GL device."""
import math
from pathlib import Path

import numpy as np
import pytest

from shadebench.renderer import glsl_method as gm

EXAMPLES = Path(gm.__file__).parent / "glsl_methods"


def _gl_or_skip():
    pytest.importorskip("moderngl")
    from shadebench.renderer.glsl import GLRenderer, GLUnavailable
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.prepared import prepare
    try:
        GLRenderer(prepare(get_scene("sphere-low", quick=True)).scene).release()
    except GLUnavailable as e:
        pytest.skip(f"no GL here: {e}")


def test_both_forms_parse_and_bad_files_name_file_and_line(tmp_path):
    spec = gm.parse(EXAMPLES / "b0.glsl")
    assert spec.form == gm.SPECULAR and spec.first_line == 1
    brdf = gm.parse(EXAMPLES / "blinn_phong.brdf")
    assert brdf.form == gm.BRDF and [q.name for q in brdf.parameters] == ["kd", "ks", "n", "blinn"]
    assert brdf.parameters[2] == gm.Parameter("n", "float", (32.0,))
    # the shader block's code starts on the line after '::begin shader'
    lines = (EXAMPLES / "blinn_phong.brdf").read_text().splitlines()
    assert lines[brdf.first_line - 1].startswith("vec3 BRDF(")
    src = gm.fragment_source(brdf)
    assert f"#line {brdf.first_line}\n" in src and "n = mat_n[m];" in src and "blinn = mat_model[m] == 1;" in src
    bad = tmp_path / "bad.brdf"
    bad.write_text("::begin parameters\nfloat n 1 x 3\n::end parameters\n::begin shader\n"
                   "vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { return vec3(1.0); }\n::end shader\n")
    with pytest.raises(gm.GLSLFileError, match=r"bad\.brdf:2: parameter 'n'"):
        gm.parse(bad)
    neither = tmp_path / "neither.glsl"
    neither.write_text("float f(float x) { return x; }\n")
    with pytest.raises(gm.GLSLFileError, match="neither.glsl: defines neither"):
        gm.parse(neither)


def test_a_file_is_a_method_by_its_path_and_its_fingerprint_follows_the_file(tmp_path):
    from shadebench.renderer.registry import RegistryError, get_method
    f = tmp_path / "mine.glsl"
    f.write_text("float specular(float x, float n) { return pow(x, n); }\n")
    m = get_method(str(f))
    assert m.family == "glsl" and m.name == str(f) and get_method(str(f)).shade is m.shade
    before = m.fingerprint()
    f.write_text("float specular(float x, float n) { return x; }\n")
    assert get_method(str(f)).fingerprint() != before
    with pytest.raises(RegistryError, match="defines neither"):
        (tmp_path / "x.glsl").write_text("void main() {}\n")
        get_method(str(tmp_path / "x.glsl"))


def test_phong_as_a_glsl_file_matches_the_reference_and_the_numba_phong():
    """The B0 file drawn by the GL device: the rasteriser's pixels exactly, the float32 model
    within float32 rounding of the float64 Phong; the BRDF form of the same model too, on a
    Phong and a Blinn scene."""
    _gl_or_skip()
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.metrics import nmse
    from shadebench.evaluation.runner.frames import render_checked
    from shadebench.evaluation.runner.prepared import prepare
    from shadebench.renderer.registry import get_method
    for scene in ("sphere-low", "torus", "exponents-blinn"):
        prep = prepare(get_scene(scene, quick=True))
        ref, fail = render_checked(get_method("phong"), prep)
        assert fail is None
        covered = prep.raster.ids >= 0
        for f in ("b0.glsl", "blinn_phong.brdf"):
            img, fail = render_checked(get_method(str(EXAMPLES / f)), prep)
            assert fail is None, (scene, f, fail)
            e = nmse(img, ref, covered)
            assert e < 1e-8, (scene, f, e)  # float32 against float64: rounding only


def test_a_shader_that_does_not_compile_is_a_failed_record_naming_file_and_line(tmp_path):
    _gl_or_skip()
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import score
    from shadebench.renderer.registry import get_method
    f = tmp_path / "broken.glsl"
    f.write_text("// a comment\nfloat specular(float x, float n) {\n    return pow(x, n) +;\n}\n")
    recs = score([get_method(str(f)), get_method("gouraud")], [get_scene("sphere-low", quick=True)],
                 repeats=1, log=lambda *_: None)
    by = {r["method"]: r for r in recs}
    bad = by[str(f)]
    assert bad["status"] == "failed" and f"{f}:3:" in bad["failure"] and "did not compile" in bad["failure"]
    assert math.isnan(bad["nmse"])
    assert by["gouraud"]["status"] == "ok"


def test_a_glsl_method_is_timed_against_glsl_phong_on_its_device(tmp_path):
    _gl_or_skip()
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import score
    from shadebench.evaluation.runner.records import with_speedups
    from shadebench.renderer.registry import get_method
    recs = score([get_method(str(EXAMPLES / "schlick.glsl")), get_method("phong")],
                 [get_scene("sphere-low", quick=True)], repeats=1, log=lambda *_: None)
    by = {r["method"]: r for r in with_speedups(recs)}
    r = by[str(EXAMPLES / "schlick.glsl")]
    assert r["status"] == "ok" and r["baseline"] == "glsl-phong"
    from shadebench.renderer.glsl import GLRenderer
    from shadebench.evaluation.runner.prepared import prepare
    gl = GLRenderer(prepare(get_scene("sphere-low", quick=True)).scene)
    assert r["timing_venue"] == f"{gl.renderer_name} ({gl.driver_version})"
    assert by["phong"]["timing_venue"] == "shadebench (Numba, 1 thread)"
    assert np.isfinite(r["speedup"]) and r["speedup_low"] <= r["speedup"] <= r["speedup_high"]
    assert len(r["baseline_times_ms"]) == len(r["times_ms"]) == r["timing_processes"]


def test_glsl_methods_pass_the_conformance_checks():
    """Finite, deterministic, writes only its coverage, the shared arrays untouched."""
    _gl_or_skip()
    from shadebench.conformance import check_frame
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.prepared import prepare
    from shadebench.renderer.registry import get_method
    prep = prepare(get_scene("sphere-low", quick=True))
    for f in ("b0.glsl", "schlick.glsl", "blinn_phong.brdf"):
        found = check_frame(get_method(str(EXAMPLES / f)), prep)
        assert found and not [x for x in found if x.passed is False], found


def test_a_report_with_a_glsl_method_gives_its_device_its_own_speed_table(tmp_path):
    """``report --method path/to/file.glsl``: its frames in the gallery (a path is no file
    name), its ratio in a table of its own device, not in phong's table."""
    _gl_or_skip()
    import os
    import subprocess
    import sys
    f = EXAMPLES / "schlick.glsl"
    out = tmp_path / "rep"
    proc = subprocess.run([sys.executable, "-m", "shadebench", "report", "--quick", "--no-chapters",
                           "--method", str(f), "--method", "phong", "--scene", "sphere-low", "--out", str(out)],
                          capture_output=True, text=True, timeout=900,
                          env=dict(os.environ, SHADEBENCH_PROGRESS="plain"))
    assert proc.returncode == 0, proc.stderr[-2000:]
    md = (out / "REPORT.md").read_text()
    own = md.index("### Speed-up against glsl-phong on ")
    phong_table = md[md.index("### Speed-up against phong"):own]
    assert str(f) not in phong_table and str(f) in md[own:md.index("###", own + 4)]
    from shadebench.reporting.gallery import image_stem
    assert (out / "gallery" / f"{image_stem('sphere-low', str(f))}.png").exists()
    assert "/" not in image_stem("sphere-low", str(f)) and image_stem("s", "phong") == "s-phong"


def test_the_suites_b_functions_are_method_files_that_match_their_numba_versions():
    """Each thesis B function is a specular-form file in the examples folder (the one a user's
    file is like); scored by its path it draws the GLSL venue's image of that function bit
    for bit, and its NMSE against the reference is the Numba ``phong-<key>``'s within 1 %
    (float32 against float64; B8's acos excepted: llvmpipe's float32 acos, 2 %)."""
    _gl_or_skip()
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.metrics import nmse
    from shadebench.evaluation.runner.frames import render_checked
    from shadebench.evaluation.runner.prepared import prepare
    from shadebench.renderer.glsl import GLSL_SPECULAR, GLRenderer
    from shadebench.renderer.registry import get_method
    from shadebench.renderer.shading.specular import FUNCTIONS
    assert set(FUNCTIONS) <= set(GLSL_SPECULAR)
    assert all(p.parent == EXAMPLES for p in GLSL_SPECULAR.values())
    prep = prepare(get_scene("exponents", quick=True))
    covered = prep.raster.ids >= 0
    exact, fail = render_checked(get_method("phong"), prep)
    assert fail is None
    gl = GLRenderer(prep.scene)
    for key, path in GLSL_SPECULAR.items():
        src = gm.parse(path)
        assert src.form == gm.SPECULAR and src.coefficients == ("b0" if key.startswith("b0") else key)
        img, fail = render_checked(get_method(str(path)), prep)
        assert fail is None, (key, fail)
        venue, _ = gl.render(key)
        assert np.array_equal(img[covered], venue[covered]), key
        if key.startswith("b0"):
            assert nmse(img, exact, covered) < 1e-8, key
            continue
        numba, fail = render_checked(get_method(f"phong-{key}"), prep)
        assert fail is None
        e_gl, e_nb = nmse(img, exact, covered), nmse(numba, exact, covered)
        assert e_gl == pytest.approx(e_nb, rel=0.02 if key.startswith("b8") else 0.01), key
    gl.release()


def test_a_file_naming_an_unknown_setup_is_refused_with_file_and_line(tmp_path):
    f = tmp_path / "mine.glsl"
    f.write_text("// mine\n// shadebench: coefficients b99\nfloat specular(float x, float n) { return sb_c0.x; }\n")
    with pytest.raises(gm.GLSLFileError, match=r"mine\.glsl:2: unknown coefficients 'b99'"):
        gm.parse(f)
    f.write_text("// shadebench: coefficients b7\nfloat specular(float x, float n) { return x; }\n")
    assert gm.parse(f).coefficients == "b7"


def test_a_pixel_the_device_does_not_draw_is_black_and_said(capsys):
    """An undrawn covered pixel counts as error (black), never as a better score, and is
    reported once per scene and file."""
    _gl_or_skip()
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import render_checked
    from shadebench.evaluation.runner.prepared import prepare
    from shadebench.renderer.registry import get_method
    prep = prepare(get_scene("sphere-low", quick=True))
    method = get_method(str(EXAMPLES / "b0.glsl"))
    gl = method.shade.renderer(prep.scene)
    real = gl.read
    row = np.nonzero(prep.raster.ids >= 0)[0][0]
    try:
        def holed():
            img, alpha = real()
            img[row, :], alpha[row, :] = 0.0, 0.0  # one row of the object undrawn
            return img, alpha
        gl.read = holed
        img, fail = render_checked(method, prep)
        render_checked(method, prep)
    finally:
        gl.read = real
    covered = prep.raster.ids >= 0
    assert fail is None and (img[row][covered[row]] == 0).all()
    err = capsys.readouterr().err
    assert err.count("covered pixels undrawn") == 1 and f"left {int(covered[row].sum())} of" in err
