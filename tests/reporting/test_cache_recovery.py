"""One truncated entry of every cache kind a report reads, in one run: the report exits 0,
names each entry once on stderr, computes it again, and leaves it readable.

The entries are ones the report provably reads: a first run on a copy of the session's
cache (warm from the one quick report, tests/conftest.py) logs every entry it reads
(``$SHADEBENCH_READ_LOG``, core/cache.py). One pair of that run is missing from the copy,
so that the run also renders it: it reads the scene's mesh, the pair's compiled kernel and
its reference as well as the records, claims, sections and analyses a warm report reads.
"""
import os
import pickle
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from shadebench.reporting.digest import check

pytestmark = pytest.mark.xdist_group("quick-report")

SUBSET = ("--method", "phong", "--method", "flat", "--scene", "sphere-low")
# kind -> (cache sub-folder or None for Numba's kernel index, file suffix)
KINDS = {"result record": ("results", ".json"), "result image": ("results", ".exr"),
         "reference": ("references", ".exr"), "claim": ("claims", ".pkl"),
         "section": ("sections", ".pkl"), "analysis": ("analyses", ".pkl"),
         "mesh": ("meshes", ".npz"), "compiled kernel": (None, ".nbi")}


def _private_kernels(cache: Path) -> Path:
    """A copy of Numba's kernel cache for this test's runs alone (``NUMBA_CACHE_DIR``): the
    kernels beside the package's source are shared with the tests on the other worker, which
    could load a truncated entry first and write it again before this test's run reads it.
    Copied are the kernel entries of ``$NUMBA_CACHE_DIR`` if set, else of the ``__pycache__``
    folders of the package, of the cache copy and of ``$SHADEBENCH_KERNELS``, placed where Numba looks for them once
    ``NUMBA_CACHE_DIR`` is set (``UserProvidedCacheLocator``: folder name + sha1 of its path)."""
    from numba.core.caching import UserProvidedCacheLocator
    import shadebench
    kernels = cache.parent / "numba"
    if os.environ.get("NUMBA_CACHE_DIR"):
        shutil.copytree(os.environ["NUMBA_CACHE_DIR"], kernels, dirs_exist_ok=True)
    roots = [Path(shadebench.__file__).parent, cache]
    if os.environ.get("SHADEBENCH_KERNELS"):  # the generated kernels the session shares (conftest.py)
        roots.append(Path(os.environ["SHADEBENCH_KERNELS"]))
    for root in roots:
        for entry in root.rglob("__pycache__/*.nb[ic]"):
            source_dir = entry.parent.parent
            dest = kernels / UserProvidedCacheLocator.get_suitable_cache_subpath(str(source_dir / "x.py"))
            dest.mkdir(parents=True, exist_ok=True)
            shutil.copy2(entry, dest / entry.name)
    return kernels


def _report(out, cache, read_log=None):
    env = {**os.environ, "SHADEBENCH_PROGRESS": "plain", "SHADEBENCH_CACHE": str(cache),
           "NUMBA_CACHE_DIR": str(cache.parent / "numba")}
    if read_log:
        env["SHADEBENCH_READ_LOG"] = str(read_log)
    return subprocess.run([sys.executable, "-m", "shadebench", "report", "--quick", "--out", str(out), *SUBSET],
                          capture_output=True, text=True, timeout=1500, env=env)


def _kind(path: Path, cache: Path):
    for kind, (sub, suffix) in KINDS.items():
        if path.suffix != suffix:
            continue
        if (cache.parent / "numba" in path.parents) if sub is None else (path.parent == cache / sub):
            return kind
    return None


def _claim_seconds(path: Path) -> float:
    with open(path, "rb") as f:
        return pickle.load(f)["seconds"]


def _load(path: Path) -> None:
    """Read a cache entry as its reader does (raises if it is not whole)."""
    if path.suffix == ".json":
        import json
        json.loads(path.read_text())
    elif path.suffix == ".pkl":
        with open(path, "rb") as f:
            pickle.load(f)
    elif path.suffix == ".exr":
        from shadebench.core.image_io import read_exr
        read_exr(path)
    elif path.suffix == ".npz":
        import numpy as np
        with np.load(path) as z:
            [z[k] for k in z.files]


def _truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _read(log: Path, cache: Path) -> dict:
    """{kind: paths read}, each kind's most read first (a kernel the rendered pair needs is
    read by the report's process and its timing processes)."""
    from collections import Counter
    counts = Counter(Path(line) for line in log.read_text().splitlines())
    by_kind = {}
    for p in sorted(counts, key=lambda p: (-counts[p], str(p))):
        kind = _kind(p, cache)
        if kind is not None and p.exists():
            by_kind.setdefault(kind, []).append(p)
    return by_kind


def _recovers(picks: dict, out: Path, cache: Path) -> None:
    """Truncate ``picks`` ({kind: path}), run the report: exit 0, one warning per entry, each
    entry written whole again."""
    for path in picks.values():
        _truncate(path)
    truncated = {kind: path.read_bytes() for kind, path in picks.items()}
    run = _report(out, cache)
    assert run.returncode == 0, run.stderr[-3000:]
    stated, actual = check(out)
    assert stated is not None and stated == actual
    for kind, path in picks.items():
        warned = run.stderr.count(f"{path}: unreadable entry")
        # a kernel is loaded by the report's process and by each timing process that reads it
        # before it is written again: one line per process that found it broken
        assert (warned >= 1 if kind == "compiled kernel" else warned == 1), (kind, path, warned, run.stderr[-3000:])
        assert path.exists() and path.read_bytes() != truncated[kind], (kind, "not written again")
        _load(path)  # and whole


def test_a_report_recomputes_one_truncated_entry_of_every_kind_it_reads(quick_report, tmp_path):
    """Two runs with truncated entries, since a section is keyed by the records it shows: a
    run that computes a record again builds its sections again rather than reading them. The
    first truncates a claim, a section and an analysis, the second a record, a frame, a
    reference, a mesh and a compiled kernel (the entries of the one pair it renders again)."""
    import re
    from shadebench.core.cache import read_json
    cache = tmp_path / "cache"
    shutil.copytree(os.environ["SHADEBENCH_CACHE"], cache, symlinks=True)
    _private_kernels(cache)
    # run 0 renders one pair: phong's record on sphere-low is taken out of the copy
    def phong_on_low(paths):
        return [p for p in paths if (r := read_json(p)) and r.get("method") == "phong"
                and r.get("scene") == "sphere-low" and r.get("reference_kind", "local") == "local"]
    phong = phong_on_low((cache / "results").glob("*.json"))
    assert phong, "the quick report left no phong record on sphere-low"
    for p in phong:
        p.unlink()
        p.with_suffix(".exr").unlink(missing_ok=True)
    log0, log1 = tmp_path / "read0.log", tmp_path / "read1.log"
    for out, log in ((tmp_path / "r0", log0), (tmp_path / "r1", log1)):
        run = _report(out, cache, log)
        assert run.returncode == 0, run.stderr[-3000:]
    rendering, warm = _read(log0, cache), _read(log1, cache)  # run 1 reads what run 0 wrote
    assert set(rendering) | set(warm) == set(KINDS), f"kinds not read: {set(KINDS) - set(rendering) - set(warm)}"
    _recovers({"claim": min(warm["claim"], key=_claim_seconds), "section": warm["section"][0],
               "analysis": warm["analysis"][0]}, tmp_path / "r2", cache)
    local = [p for p in rendering["reference"] if re.fullmatch(r"sphere-low-[0-9a-f]+\.exr", p.name)]
    assert local, rendering["reference"]
    phong = phong_on_low(warm["result record"])  # the record run 0 wrote, as run 1 read it
    assert phong, "run 1 did not read phong's record on sphere-low"
    _recovers({"result record": phong[0], "reference": local[0], "mesh": rendering["mesh"][0],
               "compiled kernel": rendering["compiled kernel"][0],
               "result image": next(p for p in warm["result image"] if p.with_suffix(".json") not in phong)},
              tmp_path / "r3", cache)
