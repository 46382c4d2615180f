"""Score 2-D primitive methods against the exact coverage, and time them.

For every (method, primitive set) the method's fragments are merged per (primitive, pixel)
(repeats keep the larger value and are counted) and compared with the exact coverage
(:mod:`shadebench.references.coverage`) over the union of the two pixel sets:

- ``rms_coverage_error``, ``max_abs_coverage_error``: over those pixels;
- ``nmse``: ``sum (v - c)^2 / sum c^2`` (the suite's metric, on coverage);
- ``intensity_error``: the integrated intensity along each primitive,
  ``|sum v - sum c| / sum c`` per primitive, averaged (mean) and its maximum;
- ``endpoint_error`` (lines): ``sum |v - c|`` over the pixels within 1.5 px of an end
  point, per end point (mean), in pixel areas;
- ``coverage_mismatch``: pixels one of the two has and the other lacks;
- triangle sets: ``rms_intensity_error`` and ``max_abs_intensity_error`` of a method that
  also shades (L9's ``intensity``) against the exact box-filtered Gouraud intensity;
  coverage of the union (all triangles' fragments by ``max``), and for
  fragment sets with one primitive per triangle (L10) ``missed_pixels`` (centre inside the
  union of the rasterised, vertex-rounded triangles, filled by none, with filled pixels on
  both sides in its row: a crack between polygons) and ``doubled_pixels`` (filled by two or
  more).

A method that yields no pixel, a non-finite value, a value outside [0, 1] beyond rounding,
or raises, gets ``status`` ``failed: ...`` and NaN metrics (shown as failures, never as 0).
Timing (DESIGN.md): the draw call of every method of a batch, timed by the measurement
engine (:mod:`evaluation.timing.engine`) in the report's fresh timing processes, in rounds of
random order (:func:`time_primitives`), the first call separately (untimed); ``ns_per_pixel``
(per fragment written) and ``ns_per_primitive``.
"""
from __future__ import annotations

import functools
import hashlib
import math

import numpy as np

from shadebench.core.cache import cache_dir, read_json, write_json
from shadebench.core.primitive_sets import Fragments
from shadebench.references.coverage import coverage_key, reference_coverage
from shadebench.evaluation.runner.records import (NO_TIMES, PRIMITIVE_TIMES, TIME_FIELDS, failed_status, is_failed,
                                                   ok_status)
from shadebench.evaluation.runner.frames import scaled_budget_s

NAN = float("nan")


def _nan_metrics() -> dict:
    return {k: NAN for k in ("rms_coverage_error", "max_abs_coverage_error", "nmse", "intensity_error",
                             "intensity_error_max", "endpoint_error", "coverage_mismatch", "pixels")}


def compare(frags: Fragments, ref: Fragments, prims, unsupported=()) -> dict:
    """The coverage metrics of one method's fragments against the exact coverage."""
    res = prims.resolution
    out = {"repeats_written": 0, "unsupported": len(unsupported), **ok_status()}
    if prims.kind == "triangles":
        if len(frags.pid):
            out.update(triangle_counts(frags, prims))
        frags = Fragments(np.zeros(len(frags.pid), np.int64), frags.x, frags.y, frags.v)
    if len(unsupported):
        keep = ~np.isin(frags.pid, unsupported)
        frags = Fragments(frags.pid[keep], frags.x[keep], frags.y[keep], frags.v[keep])
        keep = ~np.isin(ref.pid, unsupported)
        ref = Fragments(ref.pid[keep], ref.x[keep], ref.y[keep], ref.v[keep])
    if not np.all(np.isfinite(frags.v)):
        return {**out, **_nan_metrics(), **failed_status(f"{int((~np.isfinite(frags.v)).sum())} non-finite values")}
    bad = (frags.v < -1e-9) | (frags.v > 1 + 1e-9)
    if bad.any():
        return {**out, **_nan_metrics(), **failed_status(f"{int(bad.sum())} values outside [0, 1]")}
    m, rep = frags.merged(res)
    out["repeats_written"] = rep
    W, H = res
    km, kr = m.keys(res), ref.keys(res)
    keys = np.union1d(km, kr)
    if len(keys) == 0 or len(m.v) == 0:
        return {**out, **_nan_metrics(), **failed_status("no pixels drawn" if len(m.v) == 0 else "no pixels")}
    v = np.zeros(len(keys))
    c = np.zeros(len(keys))
    v[np.searchsorted(keys, km)] = m.v
    c[np.searchsorted(keys, kr)] = ref.v
    err = v - c
    pid = keys // (W * H)
    n_prim = int(pid.max()) + 1
    sv = np.bincount(pid, v, n_prim)
    sc = np.bincount(pid, c, n_prim)
    has = sc > 0
    ierr = np.abs(sv[has] - sc[has]) / sc[has]
    out.update({
        "pixels": int(len(keys)),
        "rms_coverage_error": float(np.sqrt(np.mean(err ** 2))),
        "max_abs_coverage_error": float(np.abs(err).max()),
        "nmse": float(np.sum(err ** 2) / np.sum(c ** 2)) if np.sum(c ** 2) > 0 else NAN,
        "intensity_error": float(ierr.mean()) if len(ierr) else NAN,
        "intensity_error_max": float(ierr.max()) if len(ierr) else NAN,
        "coverage_mismatch": int(((v > 0) != (c > 0)).sum()),
        "endpoint_error": endpoint_error(keys, err, prims) if prims.kind == "line" else None,
    })
    return out


def endpoint_error(keys, err, prims) -> float:
    """Mean over the lines' end points of ``sum |v - c|`` over the pixels within 1.5 px of the end
    point (``keys``: merged (primitive, pixel) keys, ``err``: their coverage errors)."""
    W, H = prims.resolution
    pid, rest = np.divmod(keys, W * H)
    y, x = np.divmod(rest, W)
    total, count = 0.0, 0
    for end in (0, 2):
        ex, ey = prims.lines[pid, end], prims.lines[pid, end + 1]
        near = np.hypot(x - ex, y - ey) <= 1.5
        total += float(np.abs(err[near]).sum())
        count += len(prims.lines)
    return total / count if count else NAN


def _fill_counts(frags: Fragments, prims):
    """(per-pixel count of triangles filling it, mask of pixel centres inside the union of
    the vertex-rounded triangles)."""
    import shapely
    W, H = prims.resolution
    per_tri, _ = frags.merged(prims.resolution)  # unique (triangle, pixel)
    cnt = np.zeros((H, W), np.int64)
    np.add.at(cnt, (per_tri.y, per_tri.x), 1)
    union = shapely.union_all(shapely.polygons(np.floor(prims.triangles + 0.5)))
    shapely.prepare(union)
    yy, xx = np.mgrid[0:H, 0:W]
    inside = shapely.contains_xy(union, xx.ravel(), yy.ravel()).reshape(H, W)
    return cnt, inside


def crack_mask(cnt, inside):
    """Missed pixels between polygons: centre inside the union, filled by no triangle, with
    filled pixels on both sides in its row (a hole in the row, not a pixel lost at the
    silhouette, which the coverage error already counts)."""
    filled = cnt > 0
    left = np.maximum.accumulate(filled, axis=1)
    right = np.maximum.accumulate(filled[:, ::-1], axis=1)[:, ::-1]
    return inside & ~filled & left & right


def triangle_counts(frags: Fragments, prims) -> dict:
    """Missed (see :func:`crack_mask`) and doubled (filled by two or more) pixels."""
    cnt, inside = _fill_counts(frags, prims)
    return {"missed_pixels": int(crack_mask(cnt, inside).sum()), "doubled_pixels": int((cnt >= 2).sum())}


def crack_map(frags: Fragments, prims) -> np.ndarray:
    """(H, W) image: 0 empty, 1 filled once, 2 doubled, 3 missed (for the report)."""
    cnt, inside = _fill_counts(frags, prims)
    out = np.minimum(cnt, 2)
    out[crack_mask(cnt, inside)] = 3
    return out


def intensity_metrics(image, prims) -> dict:
    """RMS and max abs error of a shaded triangle-set image against the exact box-filtered
    Gouraud intensity (:func:`references.coverage.gouraud_intensity`), over the pixels either
    has."""
    from shadebench.references.coverage import gouraud_intensity
    ref = gouraud_intensity(prims)
    m = (ref > 0) | (image > 0)
    if not m.any() or not np.all(np.isfinite(image)):
        return {"rms_intensity_error": NAN, "max_abs_intensity_error": NAN}
    e = image[m] - ref[m]
    return {"rms_intensity_error": float(np.sqrt(np.mean(e ** 2))), "max_abs_intensity_error": float(np.abs(e).max())}


class WroteInput(RuntimeError):
    """A primitive method wrote to the primitive set it was given (restored before raising)."""


def draw(method, prims, guard: bool = False) -> Fragments:
    """``method``'s fragments for ``prims``, drawn with its parameters; TypeError if it returns
    anything but :class:`Fragments`. ``guard``: the set's arrays are checked after the call
    (:mod:`evaluation.runner.isolation`); a method that wrote to one raises
    :class:`WroteInput` naming them, the arrays restored, so the next method draws what it
    would draw in a run without it."""
    if guard:
        from shadebench.evaluation.runner.isolation import Guarded, Roots, wrote_failure
        shared = Guarded(Roots(prims=prims))
        try:
            f = draw(method, prims)
        finally:
            wrote = shared.written()
            if wrote:
                shared.restore()
        if wrote:
            raise WroteInput(wrote_failure(wrote))
        return f
    f = method.shade(prims, **method.params)
    if not isinstance(f, Fragments):
        raise TypeError(f"primitive method {method.name!r} returned {type(f).__name__}, not Fragments")
    return f


def primitive_jobs(spec, refs: tuple) -> dict:
    """The builder run in each timing process: ``spec``'s primitives built here and, per
    method ``(label, ref)`` (:func:`evaluation.runner.frame_timing.method_ref`), one draw call
    of the whole set (:func:`draw`). A method the process cannot load is reported by the
    engine as a failed job."""
    from shadebench.evaluation.runner.frame_timing import load_method, unloadable
    from shadebench.renderer.registry import PRIMITIVE
    prims = spec.build()
    jobs = {}
    for label, ref in refs:
        try:
            m = load_method(ref)
            if m.kind != PRIMITIVE:
                raise TypeError(f"{ref[0]!r} is a {m.kind} method")
        except Exception as e:  # noqa: BLE001 - the engine records it as this job's failure
            jobs[label] = functools.partial(unloadable, f"the timing process cannot load {ref[0]!r}: {e}")
            continue
        jobs[label] = functools.partial(draw, m, prims)
    return jobs


def time_primitives(methods, spec, prims, budget_s: float | None = None) -> dict:
    """Per method label: the first call here (untimed: compile or cache load and one draw),
    then one run of the measurement engine over the methods that passed it
    (:func:`primitive_jobs` in the report's timing processes, rounds in random order). No
    ratio is read from these records, so no pair decides when to stop: every method is timed
    in the engine's first look (:data:`evaluation.timing.engine.LOOKS`: its first number of
    rounds per process), its interval at that look's level. Fields: ``time_ms``, ``time_ms_low`` /
    ``time_ms_high`` (:func:`evaluation.timing.engine.job_estimate`: the geometric mean over the
    processes of each process's median, a Student-t interval over the processes), ``times_ms``
    (per process, the rounds the estimate rests on, ms), ``rounds`` (per process),
    ``timing_processes``, ``timing_stopped``, ``timing_run``, ``timing_seed``, ``timing_noise``,
    ``first_call_ms``. A crashed method is ``{"failure"}``."""
    from shadebench.evaluation.runner.frame_timing import job_fields, method_ref, run_fields
    from shadebench.evaluation.timing import Stopwatch
    from shadebench.evaluation.timing.engine import LOOKS, Comparison, run, seed_of
    from shadebench.evaluation.timing.pool import shared_pool
    stats = {}
    for m in methods:
        watch = Stopwatch()
        try:
            draw(m, prims, guard=True)
            stats[m.label] = {"first_call_ms": watch.ms()}
        except WroteInput as e:  # restored: the other methods draw from the set as built
            stats[m.label] = {"failure": str(e)}
        except ValueError:  # a bad parameter or primitive: the user's input, exit status 2
            raise
        except Exception as e:  # a crashed method is a failure, shown
            stats[m.label] = {"failure": f"{type(e).__name__}: {e}"}
    live = [m for m in methods if "failure" not in stats[m.label]]
    if not live:
        return stats
    refs = tuple((m.label, method_ref(m)) for m in live)
    name = f"primitives {spec.name} {spec.hash[:8]}"
    comp = Comparison(name, "shadebench.evaluation.runner.primitive_scores:primitive_jobs", (spec, refs), (),
                      warmup=1, budget_s=scaled_budget_s(2.0) if budget_s is None else budget_s)
    seed = seed_of(name, tuple(label for label, _ in refs))
    looks = LOOKS[:1]
    pool = shared_pool()
    try:
        res = run(comp, pool, looks=looks, seed=seed)
    finally:
        pool.drop(comp)
    common, kept_ms, level = run_fields(res, spec.hash, seed, looks)
    for label, _ in refs:
        if label in res.failures:
            stats[label] = {"failure": f"the timing processes could not run it: {res.failures[label]}"}
            continue
        stats[label].update({**job_fields([kept_ms[p][label] for p in range(len(kept_ms))], level), **common})
    return stats


def _key(method, spec, repeats) -> str:
    from pathlib import Path
    metrics_code = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:12]
    raw = f"{method.fingerprint()}|{spec.hash}|{coverage_key(spec)}|{repeats}|{metrics_code}"
    return hashlib.sha256(raw.encode()).hexdigest()[:20]


def default_primitive_repeats(quick: bool) -> int:
    """The ``repeats`` of a primitive record when none are asked for (part of its cache key;
    how many rounds are timed is the engine's: :func:`time_primitives`)."""
    return 3 if quick else 7


def score_primitives(methods, specs, *, repeats: int = 5, use_cache: bool = True,
                     keep_fragments: bool = False, log=print) -> list[dict]:
    """One record per applicable (method, primitive set); pairs whose ``needs`` the set
    lacks are skipped and logged. ``keep_fragments`` adds ``fragments_data``: for a cached
    record the method draws its fragments again (a draw is deterministic and untimed; the
    record's scores and times stay those of the cache)."""
    records = []
    for spec in specs:
        todo = []
        for m in methods:
            why = m.applicable(spec)
            if why:
                log(f"[score] skip {m.label} on {spec.name}: {why}")
            else:
                todo.append(m)
        if not todo:
            continue
        prims = spec.build()
        ref = reference_coverage(spec, log=log)
        cached, fresh = {}, []
        for m in todo:
            path = cache_dir("primitive-results") / f"{_key(m, spec, repeats)}.json"
            rec = read_json(path) if use_cache else None
            if rec is not None:
                cached[m.label] = rec
            else:
                fresh.append((m, path))
        timing = time_primitives([m for m, _ in fresh], spec, prims) if fresh else {}
        for m in todo:
            if m.label in cached:
                rec = dict(cached[m.label], cached=True)
                if keep_fragments:
                    failed = is_failed(rec)
                    try:
                        rec["fragments_data"] = None if failed else draw(m, prims, guard=True)
                    except Exception as e:  # noqa: BLE001 - the cached scores stand; no crops
                        log(f"[score] {m.label} on {spec.name}: drawing again raised"
                            f" {type(e).__name__}: {e}; no fragments for the figures")
                        rec["fragments_data"] = None
                records.append(rec)
                log(f"[score] {m.label:>18} on {spec.name:<12} rms={rec['rms_coverage_error']}  (cached)")
                continue
            path = next(p for mm, p in fresh if mm is m)
            t = timing[m.label]
            base = {"scene": spec.name, "scene_hash": spec.hash, "scene_kind": spec.kind,
                    "method": m.label, "method_name": m.name, "params": dict(m.params),
                    "thesis_ids": list(m.thesis_ids), "family": m.family,
                    "nmse_bound": m.nmse_bound, "resolution": list(spec.resolution),
                    "primitives": prims.count, "dropped_primitives": prims.dropped,
                    "repeats": repeats, "reference": f"exact-coverage:{coverage_key(spec)}"}
            frags = None
            if "failure" not in t:
                try:
                    frags = draw(m, prims, guard=True)
                except WroteInput as e:  # restored; this method's record is the failure
                    t = {"failure": str(e)}
            if "failure" in t:
                rec = {**base, **_nan_metrics(), **failed_status(t["failure"]), **NO_TIMES, **PRIMITIVE_TIMES,
                       "fragments": 0}
            else:
                unsup = list(getattr(frags, "unsupported", []))
                metrics = compare(frags, ref, prims, unsup)
                if getattr(frags, "intensity", None) is not None:  # L9: shading + edge AA
                    metrics.update(intensity_metrics(frags.intensity, prims))
                n = len(frags.v)
                rec = {**base, **metrics, **{k: t.get(k, NO_TIMES[k]) for k in TIME_FIELDS}, "fragments": n,
                       "ns_per_pixel": 1e6 * t["time_ms"] / n if n else NAN,
                       "ns_per_primitive": 1e6 * t["time_ms"] / max(prims.count - len(unsup), 1)}
            write_json(path, _clean(rec))
            rec = dict(_clean(rec), cached=False)
            if keep_fragments:
                rec["fragments_data"] = frags
            records.append(rec)
            t_ms = rec["time_ms"]
            log(f"[score] {m.label:>18} on {spec.name:<12} rms={rec['rms_coverage_error']}"
                f"  {rec['status']}  ({'-' if t_ms is None else f'{t_ms:.3f}'} ms)")
    return records


def _clean(rec: dict) -> dict:
    """JSON-safe: NaN stays NaN in memory but the cache stores it as None."""
    return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in rec.items()}


def score_command(method_spec: str, scenes, quick: bool, params: dict, repeats, use_cache: bool,
                  log=print) -> list[dict]:
    """What ``shadebench score`` runs for a primitive method or a primitive set: the method
    on the named sets (default: every corpus set it applies to)."""
    from shadebench.core.primitive_sets import get_primitive_set, primitive_set_names
    from shadebench.renderer.registry import PRIMITIVE, get_method
    from shadebench.renderer.registry import RegistryError
    method = get_method(method_spec, PRIMITIVE).with_params(**params)
    specs = [get_primitive_set(s, quick) for s in (scenes or primitive_set_names())]
    if scenes:
        for s in specs:
            why = method.applicable(s)
            if why:
                raise RegistryError(f"method {method.name!r} cannot draw {s.name!r}: {why}")
    else:
        specs = [s for s in specs if method.applicable(s) is None]
    from shadebench.evaluation.runner import score
    return score([method], specs, repeats=repeats or default_primitive_repeats(quick), use_cache=use_cache, log=log)
