"""Render methods on scenes, score them against the references, time them.

Timing rule (DESIGN.md): compiled code, warmed up, single-threaded, repeats interleaved
across the methods of a batch (A B C A B C ...) in one process; the median and the
inter-quartile range are reported, and the first call (Numba compile or on-disk cache load)
separately. Only the method's shading pass is timed; the shared raster pass (projection,
clipping, span walking, z-buffer) is timed once per scene as ``raster_ms``.

Each (method fingerprint, scene hash, reference key, repeats) record is cached as JSON with
its image as EXR, so an unchanged pair is never recomputed; when any pair of a scene is
computed, the scene's cached pairs are timed again in the same interleaved run (their scores
stay), so the times of one scene's records come from one run.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import time
import traceback
from collections import deque
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shadebench.references.kinds import check_kind, reference_fields, render_kind
from shadebench.references.render import Reference

from shadebench.core.cache import cache_dir, read_json, write_json
from shadebench.core.geometry import normals_sources, scene_meshes
from shadebench.core.image_io import read_exr, write_exr
from shadebench.core.lru import BoundedMemo
from shadebench.core.progress import progress
from shadebench.evaluation.metrics import score_image
from shadebench.evaluation.watchdog import failed_keys, guard, method_timeout
from shadebench.renderer.scene_arrays import SceneArrays, prepare_raster


@dataclass
class Prepared:
    """A scene ready for any method: its ``spec``, the kernels' arrays (``scene``:
    :class:`~shadebench.renderer.scene_arrays.SceneArrays`), the shared ``raster`` pass
    (:class:`~shadebench.renderer.raster.spans.Raster`), the raster pass's time and the
    triangle count. :func:`prepare` memoises it per scene."""
    spec: object
    scene: SceneArrays
    raster: object
    raster_ms: float
    triangles: int
    normals: str = "recipe"  # where the meshes' normals came from (core.geometry.normals_sources)


_PREPARED = BoundedMemo(max_items=6, max_bytes=200 * 2**20)


def prepare(spec) -> Prepared:
    """Meshes, scene arrays and the raster pass of ``spec`` (memoised per process: the most
    recent scenes, up to about 200 MB)."""
    key = spec.hash
    hit = _PREPARED.get(key)
    if hit is not None:
        return hit
    meshes = scene_meshes(spec)
    scene = SceneArrays.from_spec(spec, meshes)
    prepare_raster(scene)  # compile / load the raster kernels before timing
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        raster = prepare_raster(scene)
        times.append(time.perf_counter() - t0)
    prep = Prepared(spec, scene, raster, 1e3 * float(np.median(times)),
                    sum(m.triangle_count for m in meshes), normals_sources(meshes))
    _PREPARED.put(key, prep)
    return prep


def forget(spec) -> None:
    """Drop ``spec``'s meshes and raster pass from the memos (a very large scene used once)."""
    from shadebench.core import geometry
    _PREPARED.pop(spec.hash)
    geometry._MESH_CACHE.pop(spec.hash)


def render(method, prep: Prepared) -> np.ndarray:
    """``method``'s frame on a prepared scene, unchecked: ``(H, W, 3)``, 0 where no triangle
    is visible (:func:`render_checked` also checks coverage and finiteness)."""
    out = np.zeros((prep.raster.height, prep.raster.width, 3))
    method.shade(prep.scene, prep.raster, out, **method.params)
    return out


# -- isolation: a method that raises, hangs, writes NaN/inf or writes outside its pixels is
#    a recorded failure with its reason; the other results of the run are kept -------------

SENTINEL = -1.0  # what covered pixels hold before a checked render; no method writes it


def _where(exc: BaseException) -> str:
    tb = traceback.extract_tb(exc.__traceback__)
    return f" at {Path(tb[-1].filename).name}:{tb[-1].lineno}" if tb else ""


def _call(m, prep: Prepared, out: np.ndarray, guard=None) -> float:
    """One call of method ``m``; its time in ms. Under the watchdog's ``guard`` (a context
    manager from :func:`shadebench.evaluation.watchdog.guard`) when given; an overrun of the
    time limit is a ``TimeoutError`` once the call returns."""
    with guard if guard is not None else nullcontext():
        t0 = time.perf_counter()
        m.shade(prep.scene, prep.raster, out, **m.params)
        seconds = time.perf_counter() - t0
    if seconds > method_timeout():
        raise TimeoutError(f"one call took {seconds:.1f} s, over the {method_timeout():g} s"
                           " limit ($SHADEBENCH_METHOD_TIMEOUT)")
    return 1e3 * seconds


def render_checked(method, prep: Prepared, guard=None) -> tuple[np.ndarray | None, str | None]:
    """``(image, failure)``: the frame with the background set to 0, and why it is not a valid
    frame (None if it is): the method raised or overran its time limit, wrote non-zero pixels
    outside its triangles' coverage, or left covered pixels unwritten. NaN/inf are caught by
    :func:`shadebench.evaluation.metrics.comparison_failure`."""
    covered = prep.raster.ids >= 0
    out = np.zeros((prep.raster.height, prep.raster.width, 3))
    out[covered] = SENTINEL  # the background stays 0 (a method may scale the whole buffer)
    try:
        _call(method, prep, out, guard)
    except Exception as e:
        return None, _raised(e)
    outside = int((out[~covered] != 0).any(axis=-1).sum())
    unshaded = int((out[covered] == SENTINEL).all(axis=-1).sum())
    out[~covered] = 0.0
    if outside:
        return out, f"wrote {outside} pixels outside the covered pixels (background)"
    if unshaded:
        return out, f"left {unshaded} of {int(covered.sum())} covered pixels unwritten"
    return out, None


def _raised(e: Exception) -> str:
    if isinstance(e, TimeoutError):
        return f"timed out: {e}"
    return f"raised {type(e).__name__}: {e}{_where(e)}"


def timing_budget_s() -> float:
    """Seconds of timed rounds per scene at most ($SHADEBENCH_TIMING_BUDGET, default 12)."""
    import os
    raw = os.environ.get("SHADEBENCH_TIMING_BUDGET", "12")
    try:
        v = float(raw)
    except ValueError:
        v = -1.0
    if not v > 0:
        raise ValueError(f"SHADEBENCH_TIMING_BUDGET: expected seconds > 0, got {raw!r}")
    return v


def scaled_budget_s(seconds: float) -> float:
    """A benchmark's time budget, ``seconds`` at the default :func:`timing_budget_s` (12 s)
    and in proportion to it otherwise (the test suite's 0.5 s gives 1/24 of every budget: its
    benchmarks check what is measured, not how precisely)."""
    return seconds * timing_budget_s() / 12.0


PRECISION = 0.03  # target half-width of each ratio's 95 % interval against phong (+-3 %)
BASELINE = "phong"  # the ratios whose precision decides the number of rounds


def time_interleaved(methods, prep: Prepared, repeats: int, guards=None) -> dict:
    """Per method label: first-call ms, and the rounds of one interleaved run
    (:func:`shadebench.evaluation.timing.interleaved`: rotated order, at least ``repeats``
    rounds, more until every ratio against ``phong`` (or, without it, every median) is
    known to +-3 % at 95 %, within :func:`timing_budget_s`). The fields: ``time_ms`` (the
    median), ``time_ms_low`` / ``time_ms_high`` (its 95 % interval), ``times_ms`` (the
    rounds, for ratios between records), ``rounds``, ``timing_run`` (the run's id: only
    records of one run are compared), ``timing_noise`` (the calibration job's IQR / median)
    and ``timing_converged``. A method that raises or overruns gets ``{"failure": reason}``
    and leaves the rotation; the others are timed as before. ``guards[label]()`` makes the
    watchdog's guard."""
    import uuid
    from shadebench.evaluation.timing import TIMED_HERE, bootstrap_interval, calibration_job, interleaved
    # one frame buffer for every timed call (the image is rendered apart, by render_checked):
    # the same destination for every method, and one buffer's memory, not one per method
    out = np.zeros((prep.raster.height, prep.raster.width, 3))
    stats = {m.label: {} for m in methods}
    live = []

    def job(m):
        g = guards.get(m.label) if guards else None
        return lambda: _call(m, prep, out, g() if g else None)

    with progress(total=len(methods), desc=f"kernels for {prep.spec.name} (compile or load)",
                  unit="methods") as bar:
        for m in methods:  # first call: compile or cache load
            bar.update(0, note=m.label)
            try:
                stats[m.label]["first_call_ms"] = job(m)()
                live.append(m)
            except Exception as e:
                stats[m.label] = {"failure": _raised(e)}
            bar.update()
    labels = [m.label for m in live]
    pairs = [(BASELINE, n) for n in labels if n != BASELINE] if BASELINE in labels else []
    max_rounds = max(repeats, 8 * repeats + 1)
    with progress(total=max_rounds, desc=f"timing {len(live)} methods on {prep.spec.name}",
                  unit="rounds") as bar:
        t = interleaved({m.label: job(m) for m in live}, pairs, min_rounds=max(repeats, 1),
                        max_rounds=max_rounds, precision=PRECISION, budget_s=timing_budget_s(),
                        warmup=1, calibration=calibration_job(), on_round=lambda k: bar.update())
    run_id = f"{prep.spec.hash[:8]}-{uuid.uuid4().hex[:8]}"
    TIMED_HERE.add(run_id)
    timed_at = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    for label, e in t.failures.items():
        stats[label] = {"failure": _raised(e)}
    for label in labels:
        if label in t.failures:
            continue
        ms = [1e3 * x for x in t.times[label]]
        med, lo, hi = bootstrap_interval(ms)
        stats[label].update({"time_ms": med, "time_ms_low": lo, "time_ms_high": hi,
                             "times_ms": ms, "rounds": len(ms), "timing_run": run_id,
                             "timed_at": timed_at,
                             "timing_noise": t.noise, "timing_converged": t.converged})
    return stats


TIME_FIELDS = ("time_ms", "time_ms_low", "time_ms_high", "times_ms", "rounds", "timing_run", "timed_at",
               "timing_noise", "timing_converged", "first_call_ms")


_REPEATS_OF_RUN: list[int] = []  # set by repeats_of_run for one report


def default_repeats(quick: bool) -> int:
    """Timed repeats per (method, scene): one number everywhere, so cached records are shared
    (inside :func:`repeats_of_run`, that run's number: claims then read the tables' records)."""
    if _REPEATS_OF_RUN:
        return _REPEATS_OF_RUN[-1]
    return 5 if quick else 9


@contextmanager
def repeats_of_run(repeats: int | None):
    """Within the block every :func:`default_repeats` is ``repeats`` (``report --repeats K``:
    the claims time their pairs in the same records as the main table); None: unchanged."""
    if repeats is None:
        yield
        return
    _REPEATS_OF_RUN.append(int(repeats))
    try:
        yield
    finally:
        _REPEATS_OF_RUN.pop()


RECORD_VERSION = 3  # 2: failures recorded (status, failure); NaN, never 0, over no pixels;
#                     3: one timing estimator (rounds, interval, run id)


def _record_key(method, spec, ref: Reference, repeats: int) -> str:
    """The method's fingerprint, the scene, the reference, the repeats, and the code that
    checks, times and scores a frame (this module and what it imports: the render checks,
    the timing estimator, the metrics)."""
    from shadebench.core.fingerprint import source_hash
    metrics_src = source_hash([__name__, score_image.__module__], dynamic=False)[:12]
    raw = (f"{method.fingerprint()}|{spec.hash}|{ref.path.name}|{repeats}|v{RECORD_VERSION}"
           f"|{metrics_src}")
    return hashlib.sha256(raw.encode()).hexdigest()[:20]


_NO_METRICS = {"nmse": float("nan"), "nmse_interior": float("nan"),
               "nmse_silhouette": float("nan"), "coverage_mismatch": -1, "pixels": 0,
               "max_abs": float("nan"), "psnr": float("nan"), "ssim": float("nan"),
               "finite": False, "nonfinite_pixels": -1, "visibility_mismatch": -1,
               "same_triangle_pixels": 0, "nmse_same_triangle": float("nan")}


_NO_TIMES = {"time_ms": float("nan"), "time_ms_low": float("nan"), "time_ms_high": float("nan"),
             "times_ms": [], "rounds": 0, "timing_run": None, "timed_at": None, "timing_noise": float("nan"),
             "timing_converged": False, "first_call_ms": float("nan")}
_SCORES = ("nmse", "nmse_interior", "nmse_silhouette", "max_abs", "psnr", "ssim", "flip",
           "nmse_same_triangle")


def score(methods, specs, *, repeats: int = 7, spp: int | None = None, use_cache: bool = True,
          with_flip: bool = False, keep_images: bool = False, log=print,
          reference: str = "local", on_image=None, also: tuple = ()) -> list[dict]:
    """One record per (method, scene). ``keep_images`` adds ``image`` (the rendered frame,
    None for a method that produced none). ``reference``: the reference kind
    (``references/kinds.py``; ``spp`` None: its default). ``also``: other reference kinds
    each frame rendered now is scored against too, untimed, their records written as
    ``score(..., reference=kind, repeats=0)`` writes them (a frame does not depend on the
    reference: the error budget then reads them instead of rendering every frame again);
    a kind that does not apply to a scene is skipped there. ``repeats=0`` scores without
    timing (the time fields are NaN). ``on_image(spec, label, image,
    key)`` is handed each frame instead (the report's gallery, so that frames are not kept);
    its ``wants(spec, label, key)`` says whether a cached frame must be read for it, and its
    ``drain()`` is called before a scene is timed, so the timed work runs alone.

    Every record has ``status`` (``ok`` or ``failed``) and ``failure`` (the reason, or None):
    a method that raises, overruns its time limit, writes NaN/inf or pixels outside its
    coverage, or a comparison over no common pixel, is a failed record with NaN metrics;
    the other records of the run are unaffected."""
    records = []
    total = len(methods) * len(specs)
    done = 0
    all_methods = methods
    timed_out = failed_keys()  # recorded by the supervisor after a hang or crash
    for spec in specs:  # bad kind / spp for any scene: fail before any work
        check_kind(spec, reference, spp)
    for spec in progress(specs, desc=f"scoring {len(all_methods)} methods", unit="scenes"):
        methods = [m for m in all_methods if m.applicable(spec) is None]
        for m in all_methods:
            if m not in methods:
                log(f"[score] skip {m.label} on {spec.name}: {m.applicable(spec)}")
        total -= len(all_methods) - len(methods)
        if not methods:
            continue
        scene_meshes(spec)  # bad input is an error even when every result is cached
        ref = render_kind(spec, reference, spp, log=log)
        cached, todo = {}, []
        for m in methods:
            key = _record_key(m, spec, ref, repeats)
            rec_path = cache_dir("results") / f"{key}.json"
            img_path = rec_path.with_suffix(".exr")
            rec = read_json(rec_path) if (use_cache or key in timed_out) else None
            complete = rec is not None and (img_path.exists() or rec.get("status") == "failed")
            if complete and (not with_flip or "flip" in rec or rec.get("status") == "failed"):
                cached[m.label] = (rec, img_path, key)
            else:
                todo.append((m, rec_path, img_path, key))
        if todo and hasattr(on_image, "drain"):
            on_image.drain()  # the raster pass below is timed: nothing else runs
        prep = prepare(spec) if todo else None  # cached records need no raster pass
        seen = {}  # the scene's two visible-triangle maps, made once for all its methods
        extra_refs = _also_references(spec, also(spec) if callable(also) else also, reference,
                                      spp, log) if todo else {}
        base = {}
        for m, rec_path, _, _ in todo:
            base[m.label] = {"scene": spec.name, "scene_hash": spec.hash, "method": m.label,
                             "method_name": m.name, "params": dict(m.params),
                             "thesis_ids": list(m.thesis_ids), "family": m.family,
                             "nmse_bound": m.nmse_bound, "resolution": list(spec.resolution),
                             "triangles": prep.triangles, "normals": prep.normals, "repeats": repeats,
                             "raster_ms": prep.raster_ms, "pixels_per_span": _pixels_per_span(prep.raster),
                             "reference": ref.path.name,
                             "reference_variant": ref.meta.get("variant"),
                             "spp": int(ref.meta.get("spp", spp or 1)), **reference_fields(ref)}
        guards = {m.label: (lambda p=rec_path, b=base[m.label]: guard(p, {**b, **_NO_METRICS, **_NO_TIMES}))
                  for m, rec_path, _, _ in todo}
        # a scene's times always come from one interleaved run: when any of its pairs is
        # computed now, every cached pair of the scene (of this call, and of every registered
        # method with a record for this reference) is timed again with it; scores stay cached
        retime = []
        if todo and repeats > 0:
            retime = [m for m in methods if m.label in cached
                      and cached[m.label][0].get("status") != "failed"]
            others = _other_cached(spec, ref, repeats, {m.label for m in methods}, use_cache)
            retime += [m for m, _ in others]
            extra_cached = {m.label: (rec, key) for m, (rec, key) in others}
        else:
            extra_cached = {}
        if todo and repeats > 0:
            timing = time_interleaved([m for m, *_ in todo] + retime, prep, repeats, guards)
        else:  # repeats=0: scored, not timed (times NaN), e.g. against a second reference kind
            timing = {m.label: {} for m, *_ in todo}
        # the untimed work of each fresh frame (metrics, files, the ``also`` records) runs on the
        # scoring threads while this thread renders the next frame; records are handed on in
        # the methods' order, at most SCORING_IN_FLIGHT frames behind, and all of the scene's
        # before the next scene is timed (the timed work runs alone)
        if todo and reference != "surface":
            _visibility_maps(prep, log, seen)
        for kind, (_, seen_k) in extra_refs.items():
            if kind != "surface":
                _visibility_maps(prep, log, seen_k)
        pending = deque()

        def hand_on(limit):
            nonlocal done
            while len(pending) > limit:
                m, result, key, was_cached, img = pending.popleft()
                rec, note = result.result() if hasattr(result, "result") else result
                done += 1
                if rec.get("status") == "failed":
                    log(f"[{done}/{total}] {m.label:>10} on {spec.name:<12} FAILED: {rec['failure']}")
                else:
                    log(f"[{done}/{total}] {m.label:>10} on {spec.name:<12} nmse={rec['nmse']:.3e}"
                        f"  mismatch={rec['coverage_mismatch']}  ({note})")
                rec = dict(rec, cached=was_cached, key=key)
                if on_image is not None and img is not None:
                    on_image(spec, m.label, img, key)
                if keep_images:
                    rec["image"] = img
                records.append(rec)

        for m in methods:
            if m.label in cached:
                rec, img_path, key = cached[m.label]
                wanted = keep_images or (on_image is not None and on_image.wants(spec, m.label, key))
                img = read_exr(img_path)[0] if wanted and img_path.exists() else None
                note = "cached"
                t = timing.get(m.label) if m in retime else None
                if t is not None:  # timed again with the fresh pairs
                    rec = _retimed(rec, t, prep)
                    write_json(cache_dir("results") / f"{key}.json", rec)
                    note = (f"scores cached, timed again: {rec['time_ms']:.2f} ms"
                            if rec.get("status") != "failed" else "timed again: failed")
                pending.append((m, (rec, note), key, True, img))
            else:
                _, rec_path, img_path, key = next(t for t in todo if t[0] is m)
                t = timing[m.label]
                img, failure = (None, t["failure"]) if "failure" in t else \
                    render_checked(m, prep, guards[m.label]())
                result = scoring_pool().submit(
                    _scored_record, m, spec, t, img, failure, ref, prep, reference, base[m.label],
                    with_flip, extra_refs, rec_path, img_path, seen, repeats, log)
                pending.append((m, result, key, False, img))
            hand_on(in_flight(prep.raster.width * prep.raster.height) if prep is not None else 0)
        hand_on(0)
        for label, (rec, key) in extra_cached.items():  # not asked for: their times only
            if label in timing:
                write_json(cache_dir("results") / f"{key}.json", _retimed(rec, timing[label], prep))
    return records


SCORING_IN_FLIGHT = 2  # frames rendered ahead of their scoring (each holds its image)
IN_FLIGHT_PIXELS = 2 * 1024 * 1024  # at most this many pixels of frames being scored at once


def in_flight(pixels: int) -> int:
    """How many frames of ``pixels`` pixels may wait for or be in their scoring while the
    next renders: :data:`SCORING_IN_FLIGHT`, fewer for big frames (a 2048² frame's metrics
    hold about 0.5 GB of temporaries: one at a time), at least 0 (scored before the next
    frame renders)."""
    return max(0, min(SCORING_IN_FLIGHT, IN_FLIGHT_PIXELS // max(int(pixels), 1) - 1))


_POOL: list = []


def scoring_pool():
    """The process's threads for untimed scoring (fresh frames here, the Mach tables' band
    maps): NumPy, SciPy and scikit-image release the GIL in their loops, so two threads score
    two frames at once on two cores. Never used while a timing loop runs."""
    if not _POOL:
        from concurrent.futures import ThreadPoolExecutor
        _POOL.append(ThreadPoolExecutor(max_workers=max(1, min(4, os.cpu_count() or 1)),
                                        thread_name_prefix="scoring"))
    return _POOL[0]


def _scored_record(m, spec, t, img, failure, ref, prep, reference, base, with_flip, extra_refs,
                   rec_path, img_path, seen, repeats, log) -> tuple[dict, str]:
    """The record of a fresh frame (metrics, its times ``t``, status) and the log's note;
    writes the frame, the record and the ``also`` kinds' records (on a scoring thread)."""
    metrics = _NO_METRICS if img is None else \
        {**score_image(img, ref.rgb, ref.alpha, prep.raster.ids, with_flip),
         **_visibility(img, ref, prep, reference, log, seen)}
    failure = failure or (metrics.get("failure") if img is not None else None)
    rec = {**base, **{k: v for k, v in metrics.items() if k != "failure"},
           **{k: t.get(k, _NO_TIMES[k]) for k in TIME_FIELDS},
           "status": "failed" if failure else "ok", "failure": failure}
    if failure:  # a failed record's numbers are not scores
        rec.update({k: float("nan") for k in _SCORES if k in rec})
    if img is not None:
        write_exr(img_path, np.nan_to_num(img, nan=0.0, posinf=0.0, neginf=0.0).astype(np.float32))
    write_json(rec_path, rec)
    if img is not None and not failure:
        for kind, (ref_k, seen_k) in extra_refs.items():
            _write_also(m, spec, kind, ref_k, img, img_path, prep, base, with_flip, log, seen_k)
    return rec, (f"{rec['time_ms']:.2f} ms" if repeats > 0 else "untimed")


def _also_references(spec, kinds, reference, spp, log) -> dict:
    """``{kind: (reference, visibility maps seen)}`` of the ``also`` kinds that apply to
    ``spec`` (not ``reference``)."""
    out = {}
    for kind in kinds:
        if kind == reference:
            continue
        try:
            check_kind(spec, kind, None)
        except ValueError:
            continue
        out[kind] = (render_kind(spec, kind, None, log=log), {})
    return out


def _write_also(m, spec, kind, ref, img, img_path, prep, base, with_flip, log, seen) -> None:
    """The untimed record of frame ``img`` against reference ``ref`` of ``kind``, unless the
    cache has it: the record and image ``score(..., reference=kind, repeats=0)`` would write
    (the image a hard link to the frame already written, or a copy)."""
    key = _record_key(m, spec, ref, 0)
    rec_path = cache_dir("results") / f"{key}.json"
    exr = rec_path.with_suffix(".exr")
    if rec_path.exists() and exr.exists():
        return
    metrics = {**score_image(img, ref.rgb, ref.alpha, prep.raster.ids, with_flip),
               **_visibility(img, ref, prep, kind, log, seen)}
    failure = metrics.pop("failure", None)
    base = {k: v for k, v in base.items() if not k.startswith("reference_")}  # the main kind's
    rec = {**base, "repeats": 0, "reference": ref.path.name,
           "reference_variant": ref.meta.get("variant"), "spp": int(ref.meta.get("spp", 1)),
           **reference_fields(ref), **metrics, **_NO_TIMES,
           "status": "failed" if failure else "ok", "failure": failure}
    if failure:
        rec.update({k: float("nan") for k in _SCORES if k in rec})
    tmp = exr.with_name(f".{exr.name}.{os.getpid()}.tmp")
    try:
        os.link(img_path, tmp)
    except OSError:
        shutil.copyfile(img_path, tmp)
    os.replace(tmp, exr)
    write_json(rec_path, rec)


def _pixels_per_span(raster) -> float:
    """The mean length of the scene's non-empty spans, in pixels (the thesis's "average
    triangle" size as the span methods see it)."""
    n = raster.span_x1 - raster.span_x0 + 1
    n = n[n > 0]
    return float(n.mean()) if n.size else float("nan")


_NO_VISIBILITY = {"visibility_mismatch": -1, "same_triangle_pixels": 0, "nmse_same_triangle": float("nan")}


def _visibility(img, ref, prep: Prepared, kind: str, log, seen: dict) -> dict:
    """:func:`~evaluation.metrics.visibility_scores` against Mitsuba's visible triangle per
    pixel centre (:func:`references.visibility.visible_triangles`, rendered once per scene;
    ``seen`` keeps both maps for the scene's other methods); the ``surface`` reference has no
    triangles: not applicable (-1 and NaN, never 0)."""
    if kind == "surface":
        return dict(_NO_VISIBILITY)
    from shadebench.evaluation.metrics import visibility_scores
    _visibility_maps(prep, log, seen)
    return visibility_scores(img, ref.rgb, ref.alpha, seen["ours"], seen["theirs"])


def _visibility_maps(prep: Prepared, log, seen: dict) -> None:
    """Fill ``seen`` with the scene's two visible-triangle maps unless it has them (the
    rasteriser's input triangle per pixel; Mitsuba's, which renders: call it on the thread
    that renders, before the scoring threads read ``seen``)."""
    if seen:
        return
    from shadebench.references.visibility import visible_triangles
    r = prep.raster
    ours = np.full(r.ids.shape, -1, dtype=np.int64)
    hit = r.ids >= 0
    ours[hit] = r.source[r.ids[hit]]  # the input triangle (none seen: all -1)
    seen.update(ours=ours, theirs=visible_triangles(prep.spec, log))


def _retimed(rec: dict, t: dict, prep: Prepared) -> dict:
    """A cached record with the times of this run (a failure in this run is the record's)."""
    if "failure" in t:
        return {**rec, **_NO_TIMES, "status": "failed", "failure": t["failure"], "retimed": True,
                **{k: float("nan") for k in _SCORES if k in rec}}
    return {**rec, **{k: t[k] for k in TIME_FIELDS}, "raster_ms": prep.raster_ms, "retimed": True}


def _other_cached(spec, ref: Reference, repeats: int, asked: set, use_cache: bool) -> list:
    """(method, (record, key)) of every registered frame method not in ``asked`` that has a
    cached, scored record of ``spec`` against ``ref`` (they are timed again with the scene)."""
    if not use_cache:
        return []
    from shadebench.renderer.registry import FRAME, methods as registered
    out = []
    for m in registered(kind=FRAME).values():
        if m.label in asked or m.applicable(spec) is not None:
            continue
        key = _record_key(m, spec, ref, repeats)
        rec = read_json(cache_dir("results") / f"{key}.json")
        if rec is not None and rec.get("status") == "ok":
            out.append((m, (rec, key)))
    return out


def needs_rendering(methods, specs, refs: dict, repeats: int, use_cache: bool = True) -> list:
    """The methods :func:`score` will call on ``specs`` (``refs``: scene name -> its
    reference): on a scene with any record missing from the results cache, every method that
    applies (the scene's cached pairs are timed again with the fresh ones); none on a scene
    whose every record is cached (a warm report compiles and loads no kernel for it)."""
    need = []
    for spec in specs:
        ms = [m for m in methods if m.applicable(spec) is None]
        ref = refs.get(spec.name)
        missing = not use_cache or ref is None or any(
            not (cache_dir("results") / f"{_record_key(m, spec, ref, repeats)}.json").exists()
            for m in ms)
        if missing:
            need += [m for m in ms if m not in need]
    return need


def failures(records) -> list[dict]:
    """The failed records of a run (``status == 'failed'``)."""
    return [r for r in records if r.get("status") == "failed"]
