"""An installed shadebench (``pip install .``, not editable) writes its report under the current
directory and nothing into its installation.

The venv sees this interpreter's packages (``--system-site-packages``), so only shadebench
itself is installed (``--no-deps``, from a copy of the checkout without its caches); the
report is a small one (one method, one scene, no chapters) on this session's warm caches,
which is enough to show where it writes: ``./reports/quick/`` in an empty folder.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _files(folder: Path) -> set:
    """Every file under ``folder`` but Python's byte code (pip compiles it at install time)."""
    return {p.relative_to(folder) for p in folder.rglob("*") if p.is_file() and p.suffix != ".pyc"}


def test_pip_install_then_report_quick_writes_under_the_current_folder_only(tmp_path):
    src = tmp_path / "src"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        ".git", "__pycache__", "*.nbi", "*.nbc", "*.egg-info", "build", "reports", ".pytest_cache"))
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True)
    py = venv / "bin" / "python"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR")}
    # the wheel is built by this interpreter's setuptools (no download), installed by the venv's pip
    wheel = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                            "-w", str(tmp_path / "dist"), str(src)], capture_output=True, text=True, env=env, timeout=300)
    assert wheel.returncode == 0, wheel.stderr[-3000:]
    install = subprocess.run([str(py), "-m", "pip", "install", "--no-deps", "-q", *map(str, (tmp_path / "dist").glob("*.whl"))],
                             capture_output=True, text=True, env=env, timeout=300)
    assert install.returncode == 0, install.stderr[-3000:]
    site = Path(subprocess.run([str(py), "-c", "import shadebench, os; print(os.path.dirname(shadebench.__file__))"],
                               capture_output=True, text=True, check=True, env=env, cwd=tmp_path).stdout.strip())
    assert site.is_relative_to(venv), site  # the installed copy, not the checkout
    before = _files(site)
    work = tmp_path / "empty"
    work.mkdir()
    run = subprocess.run([str(venv / "bin" / "shadebench"), "report", "--quick", "--no-chapters",
                          "--method", "flat", "--scene", "sphere-low"],
                         capture_output=True, text=True, cwd=work, timeout=600,
                         env={**env, "SHADEBENCH_PROGRESS": "plain",
                              "HOME": str(tmp_path / "home")})
    assert run.returncode == 0, run.stderr[-3000:]
    assert (work / "reports" / "quick" / "REPORT.md").is_file()
    assert "flat" in (work / "reports" / "quick" / "REPORT.md").read_text()
    assert _files(site) == before, sorted(map(str, _files(site) - before))[:10]
    kernels = Path(env.get("SHADEBENCH_CACHE") or tmp_path / "home" / ".cache" / "shadebench") / "numba"
    assert any(kernels.rglob("*.nbi")), f"no compiled kernel in {kernels}"
