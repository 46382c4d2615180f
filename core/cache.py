"""Where caches live (``$SHADEBENCH_CACHE``, default ``~/.cache/shadebench``) and atomic
JSON files: a cache entry is either absent or complete, so an interrupted run resumes.

Every reader of a cache entry calls :func:`note_read` (with ``$SHADEBENCH_READ_LOG`` set, the
entry's path is appended to that file: which entries a run read, in every process of it), and
an entry it cannot read is computed again after :func:`unreadable` has named it on stderr, one
line per entry and process."""
from __future__ import annotations

import hashlib
import json
import os
import sys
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


def note_read(path) -> None:
    """Record that this run reads cache entry ``path`` (``$SHADEBENCH_READ_LOG``: a file the
    path is appended to, one line per read, by every process; nothing when it is unset)."""
    log = os.environ.get("SHADEBENCH_READ_LOG")
    if log:
        fd = os.open(log, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, f"{os.fspath(path)}\n".encode())  # one append: lines never interleave
        finally:
            os.close(fd)


_WARNED: set = set()


def unreadable(path, error, then: str = "computing it again") -> None:
    """One line on stderr naming a cache entry that cannot be read and what is done instead
    (once per entry and process)."""
    if os.fspath(path) in _WARNED:
        return
    _WARNED.add(os.fspath(path))
    print(f"[cache] {os.fspath(path)}: unreadable entry ({type(error).__name__}: {error}); {then}",
          file=sys.stderr, flush=True)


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
    """The JSON content, or None when absent or unreadable (then it is recomputed; a file
    that exists but cannot be read is named by :func:`unreadable`)."""
    path = Path(path)
    if not path.exists():
        return None
    note_read(path)
    try:
        return json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        unreadable(path, e)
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
