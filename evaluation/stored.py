"""Cached claim measurements (and other analyses of the report), so that a warm report
re-measures only what its code changed.

A claim's result is stored (pickled, written atomically) under a key made of: the claim ID,
the quick flag, the source hash of every shadebench module the claim's function can run
(:func:`shadebench.core.fingerprint.source_hash` of its module, following the method
registry, since a claim may score any method), the versions of the libraries that compute
or time it, and the machine (host name, CPU, core count), because its timings are only
valid there. Any change to one of those measures the claim again. The result returned
carries ``provenance``: measured in this run, or when and in how long it was measured by the
earlier run the cache holds, which the report prints beside the claim.

:func:`memo` is the same for any other analysis the report repeats (benchmarks, the Mach
tables), stored with the time it was measured: keyed by the name, the parameters, the source hash of the module that computes it
and the same libraries and machine.
"""
from __future__ import annotations

import contextlib
import dataclasses
import datetime as dt
import functools
import hashlib
import inspect
import os
import pickle
import platform

from shadebench.core.cache import cache_dir, note_read, unreadable
from shadebench.core.fingerprint import source_hash
from shadebench.core.machine import cpu_model, package_versions

CACHE_VERSION = 1
LIBRARIES = ("numpy", "numba", "llvmlite", "mitsuba", "drjit", "scikit-image", "scipy",
             "shapely", "moderngl", "pandas", "trimesh", "flip-evaluator", "pillow",
             "matplotlib", "OpenImageIO")
FOLLOW = ("shadebench.renderer.registry",)  # a claim may run any registered method


def versions_key() -> str:
    return ",".join(f"{k}={v}" for k, v in package_versions(LIBRARIES).items())


def machine_key() -> str:
    """Host, CPU model, core count and the Mitsuba variant asked for (timings and the
    references differ between them)."""
    return (f"{platform.node()}|{cpu_model()}|{platform.machine()}|{os.cpu_count()}"
            f"|{os.environ.get('SHADEBENCH_MITSUBA_VARIANT', '')}")


def _key(parts, module: str) -> str:
    raw = "|".join([*map(str, parts), source_hash([module], FOLLOW), versions_key(), machine_key(),
                    f"v{CACHE_VERSION}"])
    return hashlib.sha256(raw.encode()).hexdigest()[:20]


def claim_key(claim, quick: bool) -> str:
    """The cache key of ``claim`` measured with ``quick``: its ID and the source hash of its module,
    the libraries and the machine."""
    return _key([claim.id, bool(quick)], claim.measure.__module__)


def _dump(path, obj) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as f:
        pickle.dump(obj, f)
    os.replace(tmp, path)


HITS: list = []  # (name, measured at) of the analyses this process took from the cache
_DISABLED = [False]  # `report --no-cache`: compute every analysis again


def disable(flag: bool = True) -> None:
    """Compute the stored analyses again (``flag`` True: ``report --no-cache``) or use the cache."""
    _DISABLED[0] = flag


@contextlib.contextmanager
def disabled_unless(use_cache: bool):
    """Within the block the analysis cache is off unless ``use_cache`` (a claim measured "now"
    measures its benchmarks now too); as it was afterwards, whatever happened inside."""
    before = disabled()
    disable(before or not use_cache)
    try:
        yield
    finally:
        disable(before)


def disabled() -> bool:
    """Whether stored analyses are computed again (``report --no-cache``, ``claim`` without
    ``--cached``)."""
    return _DISABLED[0]


def memo(name: str, module: str, params: tuple, make, log=print, use_cache: bool = True):
    """``make()``, or its stored value when ``name``, ``params`` and the code of ``module``
    (with everything it imports) are unchanged since it was stored."""
    path = cache_dir("analyses") / f"{name}-{_key([name, *params], module)}.pkl"
    if use_cache and not _DISABLED[0] and path.exists():
        note_read(path)
        try:
            with open(path, "rb") as f:
                entry = pickle.load(f)
            HITS.append((name, entry["measured_at"]))
            return entry["value"]
        except Exception as e:  # noqa: BLE001 - unreadable: computed again, never trusted
            unreadable(path, e, f"computing {name} again")
    value = make()
    _dump(path, {"value": value, "measured_at": _now()})
    return value


def _now() -> str:
    return dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def _path(claim, quick: bool):
    return cache_dir("claims") / f"{claim.id}-{claim_key(claim, quick)}.pkl"


def measure(claim, quick: bool = False, log=print, use_cache: bool = True):
    """``claim``'s :class:`ClaimResult`, from the cache when its key is unchanged (and
    ``use_cache``), else measured now and stored."""
    path = _path(claim, quick)
    if use_cache and path.exists():
        note_read(path)
        try:
            with open(path, "rb") as f:
                entry = pickle.load(f)
            res = entry["result"]
            stale = stale_records(res)
            if stale:
                raise _Stale(f"{stale} of the runner records it read were timed or"
                                  " computed again since")
            return dataclasses.replace(
                res, provenance=f"from the cache: measured {entry['measured_at']} by an earlier"
                                f" run of the same code on this machine, in {entry['seconds']:.1f} s")
        except _Stale as e:  # the records it read changed: measured again
            log(f"[claim] {claim.id}: cached result out of date ({e}); measuring")
        except Exception as e:  # noqa: BLE001 - an unreadable entry is measured again, never trusted
            unreadable(path, e, f"measuring {claim.id} again")
    from shadebench.evaluation.timing import Stopwatch
    watch = Stopwatch()  # the claim's wall time, for its provenance (not a speed figure)
    hits_before = len(HITS)
    res = claim.measure(quick=quick, log=log)
    seconds = watch.seconds()
    when = _now()
    served = sorted({f"{n} (measured {at})" for n, at in HITS[hits_before:]})
    res = dataclasses.replace(res, provenance=f"measured in this run, in {seconds:.1f} s" + (
        f"; the analyses it read came from the analysis cache: {', '.join(served)}" if served else "")
        + _timing_provenance(res))
    _dump(path, {"result": dataclasses.replace(res, provenance=""), "measured_at": when,
                 "seconds": seconds})
    return res


def _timing_provenance(res) -> str:
    """Where the timings of the runner records a claim read came from: timed in this run, or
    read from the results cache (with the dates they were timed)."""
    from shadebench.core.cache import read_json
    from shadebench.evaluation.timing import TIMED_HERE
    recs = getattr(res, "records", ()) or ()
    if not recs:
        return ""
    here = sum(run in TIMED_HERE for _, run in recs)
    dates = sorted({(read_json(cache_dir("results") / f"{key}.json") or {}).get("timed_at") or "date not recorded"
                    for key, run in recs if run not in TIMED_HERE})
    if here == len(recs):
        return f"; all {len(recs)} timings it read were timed in this run"
    return (f"; of the {len(recs)} timings it read, {here} were timed in this run and"
            f" {len(recs) - here} came from the results cache (timed {', '.join(dates[:3])}"
            + (" ..." if len(dates) > 3 else "") + ")")


class _Stale(Exception):
    """A cached claim whose runner records have changed since."""


def stale_records(res) -> int:
    """How many of the runner records a cached claim read have changed (or gone) since."""
    from shadebench.core.cache import read_json
    n = 0
    for key, run in getattr(res, "records", ()) or ():
        rec = read_json(cache_dir("results") / f"{key}.json")
        n += rec is None or rec.get("timing_run") != run
    return n


def stored(name: str):
    """Decorator: the function's value is :func:`memo`'d under ``name`` and its bound
    arguments (defaults filled in), keyed by the code of the function's module."""
    def deco(fn):
        sig = inspect.signature(fn)

        @functools.wraps(fn)
        def wrapper(*args, **kwargs):
            bound = sig.bind(*args, **kwargs)
            bound.apply_defaults()
            return memo(name, fn.__module__, tuple(bound.arguments.items()),
                        lambda: fn(*bound.args, **bound.kwargs), log=lambda *_: None)
        return wrapper
    return deco
