"""Methods from other packages: the ``shadebench.methods`` entry-point group, and
``module:function`` / ``file.py:function`` on the command line."""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

FIXTURE = Path(__file__).parent / "fixtures" / "extmethod"


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """The fixture package built and installed (``pip install --no-deps --target``) into a
    directory of its own, put on ``PYTHONPATH`` only for the subprocesses below."""
    root = tmp_path_factory.mktemp("ext")
    src = root / "src"
    shutil.copytree(FIXTURE, src)
    target = root / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation",
                    "--disable-pip-version-check", "--target", str(target), str(src)],
                   check=True, capture_output=True, text=True)
    assert any(target.glob("sbext_demo-*.dist-info/entry_points.txt"))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(target), os.environ.get("PYTHONPATH")])))
    return env


def _shadebench(env, *argv, cwd=None):
    return subprocess.run([sys.executable, "-m", "shadebench", *argv], env=env, cwd=cwd,
                          capture_output=True, text=True, timeout=600)


def test_entry_point_methods_are_listed(installed):
    proc = _shadebench(installed, "list", "methods", "--json")
    assert proc.returncode == 0, proc.stderr
    rows = {r["name"]: r for r in json.loads(proc.stdout)}
    assert rows["ext-phong-half"]["family"] == "external"
    assert rows["sbext-plain"]["family"] == "plug-in"
    # without the package on the path, neither is there
    plain_env = dict(os.environ)
    rows = {r["name"] for r in json.loads(_shadebench(plain_env, "list", "methods", "--json").stdout)}
    assert "ext-phong-half" not in rows and "sbext-plain" not in rows


def test_entry_point_method_is_scored(installed):
    recs = {}
    for name in ("ext-phong-half", "sbext-plain"):
        proc = _shadebench(installed, "score", name, "--scene", "sphere-low", "--quick", "--json",
                           "--repeats", "1")
        assert proc.returncode == 0, proc.stderr
        recs[name] = json.loads(proc.stdout)[0]
    # sbext-plain is Phong: float rounding against Mitsuba; half intensity: NMSE = 0.25
    assert recs["sbext-plain"]["nmse"] < 1e-9
    assert abs(recs["ext-phong-half"]["nmse"] - 0.25) < 1e-6


def test_a_glsl_file_registered_by_entry_point_is_listed_and_scored(installed):
    """An entry point whose value is the path of a GLSL method file (in the package's data)
    is that file's method, under the entry point's name: listed, and scored as the same file
    given by its path."""
    from tests.renderer.test_glsl_method import EXAMPLES, _gl_or_skip
    rows = {r["name"]: r for r in json.loads(_shadebench(installed, "list", "methods", "--json").stdout)}
    assert rows["sbext-schlick-glsl"]["family"] == "glsl"
    _gl_or_skip()
    nmse = {}
    for name in ("sbext-schlick-glsl", str(EXAMPLES / "schlick.glsl")):
        proc = _shadebench(installed, "score", name, "--scene", "sphere-low", "--quick", "--json",
                           "--repeats", "1")
        assert proc.returncode == 0, proc.stderr
        rec = json.loads(proc.stdout)[0]
        assert rec["status"] == "ok" and rec["baseline"] == "glsl-phong", rec
        nmse[name] = rec["nmse"]
    by_entry_point, by_path = nmse.values()
    assert 0 < by_entry_point == pytest.approx(by_path, rel=1e-9)


def test_module_in_current_directory_and_file_path(tmp_path):
    (tmp_path / "mymod.py").write_text(
        "from shadebench.renderer.registry import get_method\n"
        "def shade(scene, raster, out):\n"
        "    get_method('phong').shade(scene, raster, out)\n")
    for spec in ("mymod:shade", str(tmp_path / "mymod.py") + ":shade"):
        proc = _shadebench(dict(os.environ), "score", spec, "--scene", "sphere-low", "--quick",
                           "--json", "--repeats", "1", cwd=tmp_path if spec.startswith("mymod") else None)
        assert proc.returncode == 0, (spec, proc.stderr)
        assert json.loads(proc.stdout)[0]["nmse"] < 1e-9
    proc = _shadebench(dict(os.environ), "score", str(tmp_path / "nofile.py") + ":shade", "--quick")
    assert proc.returncode == 2 and "no such file" in proc.stderr


def test_conformance_check_runs_on_a_plug_in_method(tmp_path):
    """shadebench.conformance.check, as a plug-in author runs it: a good method passes every
    check; one that writes NaN, one that leaves pixels unshaded and one whose image is off
    its declared bound fail, each named."""
    import shadebench
    from shadebench.renderer.registry import register_method, unregister
    (tmp_path / "plug.py").write_text(
        "import numpy as np\n"
        "from shadebench.renderer.registry import get_method\n"
        "def good(scene, raster, out):\n"
        "    get_method('phong').shade(scene, raster, out)\n"
        "def nan(scene, raster, out):\n"
        "    get_method('phong').shade(scene, raster, out)\n"
        "    out[raster.ids >= 0] = np.nan\n"
        "def holes(scene, raster, out):\n"
        "    tmp = out.copy()\n"
        "    get_method('phong').shade(scene, raster, tmp)\n"
        "    keep = (raster.ids >= 0) & (np.arange(raster.width)[None, :] % 2 == 0)\n"
        "    out[keep] = tmp[keep]\n")
    path = tmp_path / "plug.py"
    df = shadebench.conformance.check(f"{path}:good", scenes=["sphere-low", "torus"])
    assert len(df) == 16 and (df.passed.dropna() == True).all()  # noqa: E712 - 8 checks x 2 scenes
    assert df[df.check == "within-bound"].passed.isna().all()  # an unregistered function declares none
    # nor has it a measured bound: skipped, saying how to make one, never passed
    mb = df[df.check == "within-measured-bound"]
    assert mb.passed.isna().all() and mb.message.str.contains("generate_bounds").all()
    for name, check in (("nan", "finite"), ("holes", "all-covered")):
        with pytest.raises(shadebench.conformance.ConformanceError) as e:
            shadebench.conformance.check(f"{path}:{name}", scenes=["sphere-low"])
        assert {f.check for f in e.value.findings if f.passed is False} == {check}, name
    # a registered bound is enforced: half of phong is NMSE 0.25
    from shadebench.renderer.registry import get_method

    @register_method("test-half-phong", family="test", description="half of phong", nmse_bound=0.01)
    def half(scene, raster, out):
        get_method("phong").shade(scene, raster, out)
        out *= 0.5
    try:
        df = shadebench.conformance.check("test-half-phong", scenes=["sphere-low"], raise_on_failure=False)
        row = df[df.check == "within-bound"].iloc[0]
        assert row.passed is False or row.passed == False  # noqa: E712
        assert "> declared bound" in row.message
    finally:
        unregister("test-half-phong")
