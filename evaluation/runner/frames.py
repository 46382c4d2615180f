"""Render methods on scenes, score them against the references, time them.

Timing (DESIGN.md): only the method's shading pass is timed, by the measurement engine
(:mod:`evaluation.runner.frame_timing`): compiled code, warmed up, single-threaded, in the
report's timing processes, in random order, each ratio against ``phong`` until its verdict is
decided or it is known to the table's precision. The first call (Numba compile or on-disk
cache load) is recorded apart, untimed. The shared raster pass (projection, clipping, span
walking, z-buffer) is a job of the same run, ``raster_ms``.

Each (method fingerprint, scene hash, reference key, repeats) record is cached as JSON with
its image as EXR, so an unchanged pair is never recomputed; a scene's fresh pairs are timed
with ``phong`` in one run, and the cached records keep their own runs' times.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import traceback
from collections import deque
from contextlib import contextmanager, nullcontext
from pathlib import Path

import numpy as np

from shadebench.references.kinds import check_kind, reference_fields, render_kind
from shadebench.references.render import Reference

from shadebench.core.cache import cache_dir, note_read, read_json, unreadable, write_json
from shadebench.core.geometry import scene_meshes
from shadebench.core.image_io import read_exr, write_exr
from shadebench.core.progress import progress
from shadebench.evaluation.metrics import score_image
from shadebench.evaluation.runner.frame_checks import check_and_clear, fill_covered
from shadebench.evaluation.runner.frame_timing import RASTER
from shadebench.evaluation.runner.records import FAILED, NO_TIMES, OK, TIME_FIELDS
from shadebench.evaluation.runner.prepared import Prepared, forget, prepare  # noqa: F401 - re-exported
from shadebench.evaluation.watchdog import failed_keys, guard, method_timeout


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
    from shadebench.evaluation.timing import Stopwatch
    with guard if guard is not None else nullcontext():
        watch = Stopwatch()
        m.shade(prep.scene, prep.raster, out, **m.params)
        seconds = watch.seconds()
    if seconds > method_timeout():
        raise TimeoutError(f"one call took {seconds:.1f} s, over the {method_timeout():g} s"
                           " limit ($SHADEBENCH_METHOD_TIMEOUT)")
    return 1e3 * seconds


def render_checked(method, prep: Prepared, guard=None, shared=None) -> tuple[np.ndarray | None, str | None]:
    """``(image, failure)``: the frame with the background set to 0, and why it is not a valid
    frame (None if it is): the method raised or overran its time limit, wrote to the arrays it
    shares with the other methods (``shared``: an :class:`evaluation.runner.isolation.Guarded`
    of ``prep``, which restores them; one is made when not given), wrote non-zero pixels
    outside its triangles' coverage, or left covered pixels unwritten. NaN/inf are caught by
    :func:`shadebench.evaluation.metrics.comparison_failure`."""
    from shadebench.evaluation.runner.isolation import Guarded, wrote_failure
    shared = shared if shared is not None else Guarded(prep)
    out = np.zeros((prep.raster.height, prep.raster.width, 3))
    fill_covered(out, prep.raster.ids, SENTINEL)  # the background stays 0 (a method may scale the whole buffer)
    try:
        _call(method, prep, out, guard)
    except Exception as e:
        return None, _raised(e)
    finally:
        wrote = shared.written()
        if wrote:
            shared.restore()
    if wrote:
        return None, wrote_failure(wrote)
    outside, unshaded = check_and_clear(out, prep.raster.ids, SENTINEL)  # the background set to 0
    if outside:
        return out, f"wrote {outside} pixels outside the covered pixels (background)"
    if unshaded:
        return out, f"left {unshaded} of {int(np.count_nonzero(prep.raster.ids >= 0))} covered pixels unwritten"
    return out, None


def _raised(e: Exception) -> str:
    if isinstance(e, TimeoutError):
        return f"timed out: {e}"
    return f"raised {type(e).__name__}: {e}{_where(e)}"


NOMINAL_BUDGET_S = 12.0  # the timing budget every venue's budget constant is stated at
DEFAULT_BUDGET_S = 8.0  # the default timing budget: every budget at 8/12 of its constant


def timing_budget_s() -> float:
    """The timing budget ($SHADEBENCH_TIMING_BUDGET, default :data:`DEFAULT_BUDGET_S`); every
    comparison's budget scales with it (:func:`scaled_budget_s`)."""
    import os
    raw = os.environ.get("SHADEBENCH_TIMING_BUDGET", str(DEFAULT_BUDGET_S))
    try:
        v = float(raw)
    except ValueError:
        v = -1.0
    if not v > 0:
        raise ValueError(f"SHADEBENCH_TIMING_BUDGET: expected seconds > 0, got {raw!r}")
    return v


def scaled_budget_s(seconds: float) -> float:
    """A comparison's time budget: ``seconds`` (its constant, stated at
    :data:`NOMINAL_BUDGET_S`) in proportion to :func:`timing_budget_s` (the default 8 gives
    two thirds of every constant; the test suite's 0.5 s gives 1/24: its benchmarks check
    what is measured, not how precisely)."""
    return seconds * timing_budget_s() / NOMINAL_BUDGET_S


# timed seconds of a scene's comparison at the default budget (scaled_budget_s): with a pair a
# claim decides, and with table figures only
CLAIM_BUDGET_S = 8.0
TABLE_BUDGET_S = 3.0


def scene_budget_s(decided: bool) -> float:
    """A scene's timing budget: :data:`CLAIM_BUDGET_S` when a claim decides one of its fresh
    pairs, else :data:`TABLE_BUDGET_S`, scaled by :func:`scaled_budget_s`."""
    return scaled_budget_s(CLAIM_BUDGET_S if decided else TABLE_BUDGET_S)


def time_methods(methods, prep: Prepared, guards=None, targets: dict | None = None, log=None) -> dict:
    """Per method label: the first call here (compile or cache load, under the watchdog's
    ``guards[label]()``, the shared arrays checked after it:
    :mod:`evaluation.runner.isolation`), then the engine's run of the methods that passed it,
    with ``phong`` (:func:`evaluation.runner.frame_timing.time_frames`; its fields), budget
    :data:`CLAIM_BUDGET_S` when a claim decides one of the pairs and :data:`TABLE_BUDGET_S`
    otherwise, both scaled by :func:`scaled_budget_s`. A method whose first call raises,
    overruns or writes to a shared array gets ``{"failure": reason}`` and is not timed."""
    from shadebench.evaluation.runner.frame_timing import time_frames
    from shadebench.evaluation.runner.isolation import Guarded, wrote_failure
    out = np.zeros((prep.raster.height, prep.raster.width, 3))
    first, failed, live = {}, {}, []
    shared = Guarded(prep)
    with progress(total=len(methods), desc=f"kernels for {prep.spec.name} (compile or load)",
                  unit="methods") as bar:
        for m in methods:
            bar.update(0, note=m.label)
            g = guards.get(m.label) if guards else None
            try:
                first[m.label] = _call(m, prep, out, g() if g else None)
                live.append(m)
            except Exception as e:
                failed[m.label] = {"failure": _raised(e)}
            wrote = shared.written()
            if wrote:  # the method is out, and the arrays are as they were for the next one
                shared.restore()
                failed[m.label] = {"failure": wrote_failure(wrote)}
                live = [x for x in live if x is not m]
            bar.update()
    if not live:
        return failed
    stats = time_frames(live, prep, first, targets, scene_budget_s(bool(targets)), log=log)
    return {**stats, **failed}


_REPEATS_OF_RUN: list[int] = []  # set by repeats_of_run for one report


def default_repeats(quick: bool) -> int:
    """The records' repeats per (method, scene), part of their cache key (0: untimed; the
    measurement engine decides the rounds): one number everywhere, so cached records are shared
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


RECORD_VERSION = 4  # 2: failures recorded (status, failure); NaN, never 0, over no pixels;
#                     3: one timing estimator (rounds, interval, run id);
#                     4: timed by the measurement engine (per-process rounds, own baseline)


def record_cache_key(method, spec, ref: Reference, repeats: int) -> str:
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


_SCORES = ("nmse", "nmse_interior", "nmse_silhouette", "max_abs", "psnr", "ssim", "flip",
           "nmse_same_triangle")


def score(methods, specs, *, repeats: int = 7, spp: int | None = None, use_cache: bool = True,
          with_flip: bool = False, keep_images: bool = False, log=print, with_ssim: bool = True,
          reference: str = "local", on_image=None, also: tuple = (), targets=None) -> list[dict]:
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
    the other records of the run are unaffected.

    ``targets``: ``{(method label, scene name): T}`` of the ratios against ``phong`` that a
    claim decides (READINGS.md): those pairs are timed until their interval clears T and 1
    (:mod:`evaluation.runner.frame_timing`); the others to the table's precision. Only the
    fresh pairs of a scene are timed (with ``phong``); cached records keep their own runs."""
    targets = targets or {}
    records = []
    total = len(methods) * len(specs)
    done = 0
    all_methods = methods
    timed_out = failed_keys()  # recorded by the supervisor after a hang or crash
    for spec in specs:  # bad kind / spp for any scene: fail before any work
        check_kind(spec, reference, spp)
    plan = _plan(all_methods, specs, reference, spp, repeats, use_cache, timed_out, targets,
                 (with_flip, with_ssim), log)
    total = sum(len(entries) for _, entries in plan)
    if repeats > 0 and any(rec is None for _, entries in plan for *_, rec in entries.values()):
        from shadebench.evaluation.timing.pool import shared_pool
        shared_pool()  # started now: its processes load shadebench while this one prepares
    for spec, entries in progress(plan, desc=f"scoring {len(all_methods)} methods", unit="scenes"):
        methods = [m for m in all_methods if m.label in entries]
        cached, todo = {}, []
        for m in methods:
            key, rec_path, img_path, rec = entries[m.label]
            complete = rec is not None
            img = None
            if complete and rec.get("status") != "failed" and (
                    keep_images or (on_image is not None and on_image.wants(spec, m.label, key))):
                img = _cached_image(img_path, log)  # an unreadable image: the pair is computed again
                complete = img is not None
            if complete:
                cached[m.label] = (rec, img, key)
            else:
                todo.append((m, rec_path, img_path, key))
        # the fresh pairs' reference (the plan rendered or found it: read from the cache)
        ref = render_kind(spec, reference, spp, log=log) if todo else None
        if todo and hasattr(on_image, "drain"):
            on_image.drain()  # the raster pass below is timed: nothing else runs
        prep = prepare(spec) if todo else None  # cached records need no raster pass
        seen = {}  # the scene's two visible-triangle maps, made once for all its methods
        extra_refs = _also_references(spec, also(spec) if callable(also) else also, reference,
                                      spp, log) if todo else {}
        base = {}
        for m, rec_path, _, _ in todo:
            base[m.label] = {"scene": spec.name, "scene_hash": spec.hash, "method": m.label,
                             "method_name": m.name, "params": dict(sorted(m.params.items())),
                             "thesis_ids": list(m.thesis_ids), "family": m.family,
                             "nmse_bound": m.nmse_bound, "resolution": list(spec.resolution),
                             "triangles": prep.triangles, "normals": prep.normals, "repeats": repeats,
                             "raster_ms": prep.raster_ms, "pixels_per_span": _pixels_per_span(prep.raster),
                             "reference": ref.path.name,
                             "reference_variant": ref.meta.get("variant"),
                             "spp": int(ref.meta.get("spp", spp or 1)), **reference_fields(ref)}
        guards = {m.label: (lambda p=rec_path, b=base[m.label]: guard(p, {**b, **_NO_METRICS, **NO_TIMES}))
                  for m, rec_path, _, _ in todo}
        if todo and repeats > 0:
            timing = time_methods([m for m, *_ in todo], prep, guards,
                                  {m.label: t for (m_label, scene), t in targets.items()
                                   for m, *_ in todo if m.label == m_label and scene == spec.name}, log)
            raster_ms = timing.get(RASTER, {}).get("time_ms", float("nan"))
            for b in base.values():
                b["raster_ms"] = raster_ms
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

        shared = None
        for m in methods:
            if m.label in cached:
                rec, img, key = cached[m.label]
                pending.append((m, (rec, "cached"), key, True, img))
            else:
                _, rec_path, img_path, key = next(t for t in todo if t[0] is m)
                t = timing[m.label]
                if shared is None:  # one copy of the shared arrays for the scene's renders
                    from shadebench.evaluation.runner.isolation import Guarded
                    shared = Guarded(prep)
                img, failure = (None, t["failure"]) if "failure" in t else \
                    render_checked(m, prep, guards[m.label](), shared)
                # the scoring threads read the pristine coverage ids, not the live ones a
                # method being rendered meanwhile could write to (it fails, and they are restored)
                result = scoring_pool().submit(
                    _scored_record, m, spec, t, img, failure, ref, prep, reference, base[m.label],
                    (with_flip, with_ssim), extra_refs, rec_path, img_path, seen, repeats, log,
                    shared.copies["raster.ids"][1])
                pending.append((m, result, key, False, img))
            hand_on(in_flight(prep.raster.width * prep.raster.height) if prep is not None else 0)
        hand_on(0)
    return records


def _plan(all_methods, specs, reference, spp, repeats, use_cache, timed_out, targets, extras,
          log) -> list:
    """What :func:`score` will do, before it does any of it: per scene (every input checked,
    its reference rendered or found in the cache) ``{label: (key, record path, image path,
    cached record or None)}`` of the methods that apply to it; logs one line per scene (the
    pairs to time, against what, within which budget) and the total, so that the user knows
    what will be timed and for how long at most."""
    from shadebench.evaluation.runner.frame_timing import BASELINE, TABLE_PRECISION
    plan = []
    for spec in specs:
        methods = [m for m in all_methods if m.applicable(spec) is None]
        for m in all_methods:
            if m not in methods:
                log(f"[score] skip {m.label} on {spec.name}: {m.applicable(spec)}")
        if not methods:
            continue
        scene_meshes(spec)  # bad input is an error even when every result is cached
        ref = render_kind(spec, reference, spp, log=log)
        entries = {}
        for m in methods:
            key = record_cache_key(m, spec, ref, repeats)
            rec_path = cache_dir("results") / f"{key}.json"
            img_path = rec_path.with_suffix(".exr")
            rec = read_json(rec_path) if (use_cache or key in timed_out) else None
            if rec is not None and not (img_path.exists() or rec.get("status") == "failed"):
                rec = None
            lacks = [k for k, wanted in zip(("flip", "ssim"), extras) if wanted and k not in rec] if rec else []
            if lacks and rec.get("status") != "failed":
                rec = None  # asked for FLIP or SSIM, which it lacks
            entries[m.label] = (key, rec_path, img_path, rec)
        plan.append((spec, entries))
    timed_s = 0.0
    for spec, entries in plan:
        fresh = [label for label, (*_, rec) in entries.items() if rec is None]
        if not fresh:
            log(f"[score] {spec.name}: {len(entries)} cached")
            continue
        what = ", ".join(fresh) if len(fresh) <= 4 else f"{len(fresh)} methods"
        if repeats > 0:
            decided = any((label, spec.name) in targets for label in fresh)
            budget = scene_budget_s(decided)  # what time_methods gives the scene
            timed_s += budget
            how = (f"render and time {what} against {BASELINE}, "
                   + ("until decided" if decided else f"to about ±{100 * TABLE_PRECISION:.0f} %")
                   + f", at most {budget:.3g} s timed")
        else:
            how = f"render {what} (untimed)"
        rest = len(entries) - len(fresh)
        log(f"[score] {spec.name}: {how}" + (f"; {rest} cached" if rest else ""))
    fresh_n = sum(rec is None for _, e in plan for *_, rec in e.values())
    log(f"[score] {fresh_n} of {sum(len(e) for _, e in plan)} (method, scene) results to compute"
        + (f"; timing at most {timed_s:.0f} s (the scenes' budgets), plus rendering and scoring" if timed_s else ""))
    return plan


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


def _scored_record(m, spec, t, img, failure, ref, prep, reference, base, extras, extra_refs,
                   rec_path, img_path, seen, repeats, log, ids) -> tuple[dict, str]:
    """The record of a fresh frame (metrics, its times ``t``, status) and the log's note;
    writes the frame, the record and the ``also`` kinds' records (on a scoring thread).
    ``extras``: (with FLIP, with SSIM)."""
    with_flip, with_ssim = extras
    metrics = _NO_METRICS if img is None else \
        {**score_image(img, ref.rgb, ref.alpha, ids, with_flip, with_ssim),
         **_visibility(img, ref, prep, reference, log, seen)}
    failure = failure or (metrics.get("failure") if img is not None else None)
    rec = {**base, **{k: v for k, v in metrics.items() if k != "failure"},
           **{k: t.get(k, NO_TIMES[k]) for k in TIME_FIELDS},
           "status": FAILED if failure else OK, "failure": failure}
    if failure:  # a failed record's numbers are not scores
        rec.update({k: float("nan") for k in _SCORES if k in rec})
    if img is not None:
        write_exr(img_path, np.nan_to_num(img, nan=0.0, posinf=0.0, neginf=0.0).astype(np.float32))
    write_json(rec_path, rec)
    if img is not None and not failure:
        for kind, (ref_k, seen_k) in extra_refs.items():
            _write_also(m, spec, kind, ref_k, img, img_path, ids, base, with_flip, log, seen_k)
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


def _write_also(m, spec, kind, ref, img, img_path, ids, base, with_flip, log, seen) -> None:
    """The untimed record of frame ``img`` against reference ``ref`` of ``kind``, unless the
    cache has it: the record and image ``score(..., reference=kind, repeats=0)`` would write
    (the image a hard link to the frame already written, or a copy), without SSIM, which no
    table reads for another kind (a later ``score --reference KIND`` computes it then)."""
    key = record_cache_key(m, spec, ref, 0)
    rec_path = cache_dir("results") / f"{key}.json"
    exr = rec_path.with_suffix(".exr")
    if rec_path.exists() and exr.exists():
        return
    metrics = {**score_image(img, ref.rgb, ref.alpha, ids, with_flip, with_ssim=False),
               **_visibility(img, ref, None, kind, log, seen)}
    failure = metrics.pop("failure", None)
    base = {k: v for k, v in base.items() if not k.startswith("reference_")}  # the main kind's
    rec = {**base, "repeats": 0, "reference": ref.path.name,
           "reference_variant": ref.meta.get("variant"), "spp": int(ref.meta.get("spp", 1)),
           **reference_fields(ref), **metrics, **NO_TIMES,
           "status": FAILED if failure else OK, "failure": failure}
    if failure:
        rec.update({k: float("nan") for k in _SCORES if k in rec})
    tmp = exr.with_name(f".{exr.name}.{os.getpid()}.tmp")
    try:
        os.link(img_path, tmp)
    except OSError:
        shutil.copyfile(img_path, tmp)
    os.replace(tmp, exr)
    write_json(rec_path, rec)


def _cached_image(path, log):
    """A cached frame, or None (logged) when its file is missing, truncated or not an RGB
    image: the caller computes the pair again instead of failing the run."""
    note_read(path)
    try:
        return read_exr(path)[0]
    except (OSError, ValueError, RuntimeError) as e:
        unreadable(path, e, "computing the pair again")
        return None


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


def needs_rendering(methods, specs, refs: dict, repeats: int, use_cache: bool = True) -> list:
    """The methods :func:`score` will call on ``specs`` (``refs``: scene name -> its
    reference): on each scene the methods whose record is missing from the results cache,
    and ``phong`` when any is (the fresh pairs are timed against it); none on a scene whose
    every record is cached (a warm report compiles and loads no kernel for it)."""
    from shadebench.evaluation.runner.frame_timing import BASELINE
    need = []
    for spec in specs:
        ms = [m for m in methods if m.applicable(spec) is None]
        ref = refs.get(spec.name)
        missing = [m for m in ms if not use_cache or ref is None
                   or not (cache_dir("results") / f"{record_cache_key(m, spec, ref, repeats)}.json").exists()]
        if missing and repeats > 0:
            missing += [m for m in methods if m.label == BASELINE and m not in missing]
        need += [m for m in missing if m not in need]
    return need


