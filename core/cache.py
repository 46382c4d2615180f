"""Where caches live (``$SHADEBENCH_CACHE``, default ``~/.cache/shadebench``) and atomic
JSON files: a cache entry is either absent or complete, so an interrupted run resumes."""
from __future__ import annotations

import hashlib
import json
import os
import threading
from contextlib import contextmanager
from pathlib import Path


def cache_dir(sub: str = "") -> Path:
    """``$SHADEBENCH_CACHE/sub``; the generated kernels (``kernels``, named by the hash of
    their source, so any code version may share them) go to ``$SHADEBENCH_KERNELS`` when it
    is set (the tests keep one across sessions, their results cache is fresh each time)."""
    root = Path(os.environ.get("SHADEBENCH_CACHE", Path.home() / ".cache" / "shadebench"))
    if sub == "kernels" and os.environ.get("SHADEBENCH_KERNELS"):
        path = Path(os.environ["SHADEBENCH_KERNELS"])
    else:
        path = root / sub if sub else root
    path.mkdir(parents=True, exist_ok=True)
    return path


@contextmanager
def atomic(path: Path, keep_suffix: bool = False):
    """A temporary path beside ``path`` (named by process and thread, ending in ``.tmp``, or
    in ``.tmp`` plus ``path``'s suffix with ``keep_suffix``, for writers that choose the format
    by it) to write to; moved onto ``path`` by ``os.replace`` when the block ends without
    error, so readers and concurrent writers see the old file or the new one, never half."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tail = f".tmp{path.suffix}" if keep_suffix else ".tmp"
    tmp = path.with_name(f".{path.stem if keep_suffix else path.name}.{os.getpid()}.{threading.get_ident()}{tail}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_json(path: Path, data) -> None:
    """Write ``data`` as JSON to ``path`` atomically (:func:`atomic`), creating the parent
    directory; values JSON cannot encode are written as ``str``."""
    with atomic(path) as tmp:
        tmp.write_text(json.dumps(data, indent=1, sort_keys=True, default=str))


def read_json(path: Path):
    """The JSON content, or None when absent or unreadable (then it is recomputed)."""
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None


def source_hash(*dirs: Path) -> str:
    """Hash of the names and bytes of every ``*.py`` file under ``dirs`` (sorted), 16 hex
    digits."""
    h = hashlib.sha256()
    for d in dirs:
        for p in sorted(Path(d).rglob("*.py")):
            h.update(p.name.encode())
            h.update(p.read_bytes())
    return h.hexdigest()[:16]
