"""A truncated compiled-kernel cache entry (Numba's .nbi / .nbc) is compiled again, with one
line naming it, instead of failing the method on every later run."""
import os
import subprocess
import sys
import textwrap

import pytest

KERNEL = textwrap.dedent("""
    import numba

    @numba.njit(cache=True)
    def twice(x):
        return 2.0 * x
""")
RUN = "import shadebench.renderer, kmod; print(kmod.twice(21.0))"


def _run(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]),
               NUMBA_CACHE_DIR=str(tmp_path / "nbcache"))
    return subprocess.run([sys.executable, "-c", RUN], env=env, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("suffix", [".nbc", ".nbi"])
def test_a_truncated_kernel_cache_entry_is_compiled_again(tmp_path, suffix):
    (tmp_path / "kmod.py").write_text(KERNEL)
    first = _run(tmp_path)
    assert first.returncode == 0 and first.stdout.strip() == "42.0", first.stderr
    files = sorted((tmp_path / "nbcache").rglob(f"*{suffix}"))
    assert files, "Numba wrote no cache entry"
    for f in files:
        f.write_bytes(f.read_bytes()[: f.stat().st_size // 2])
    second = _run(tmp_path)
    assert second.returncode == 0 and second.stdout.strip() == "42.0", second.stderr
    assert second.stderr.count("unreadable entry") == 1, second.stderr
    third = _run(tmp_path)  # the entry was written again: read without a warning
    assert third.returncode == 0 and "unreadable" not in third.stderr, third.stderr
