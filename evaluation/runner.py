"""Render methods on scenes, score them against the references, time them.

Timing rule (DESIGN.md): compiled code, warmed up, single-threaded, repeats interleaved
across the methods of a batch (A B C A B C ...) in one process; the median and the
inter-quartile range are reported, and the first call (Numba compile or on-disk cache load)
separately. Only the method's shading pass is timed; the shared raster pass (projection,
clipping, span walking, z-buffer) is timed once per scene as ``raster_ms``.

Each (method fingerprint, scene hash, reference key, repeats) record is cached as JSON with
its image as EXR, so an unchanged pair is never recomputed.
"""
from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass

import numpy as np

from shadebench.references.kinds import check_kind, reference_fields, render_kind
from shadebench.references.render import Reference

from shadebench.core.cache import cache_dir, read_json, write_json
from shadebench.core.geometry import scene_meshes
from shadebench.core.image_io import read_exr, write_exr
from shadebench.evaluation.metrics import score_image
from shadebench.renderer.scene_arrays import SceneArrays, prepare_raster


@dataclass
class Prepared:
    spec: object
    scene: SceneArrays
    raster: object
    raster_ms: float
    triangles: int


_PREPARED: dict = {}


def prepare(spec) -> Prepared:
    """Meshes, scene arrays and the raster pass of ``spec`` (memoised per process)."""
    key = spec.hash
    if key not in _PREPARED:
        meshes = scene_meshes(spec)
        scene = SceneArrays.from_spec(spec, meshes)
        prepare_raster(scene)  # compile / load the raster kernels before timing
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            raster = prepare_raster(scene)
            times.append(time.perf_counter() - t0)
        _PREPARED[key] = Prepared(spec, scene, raster, 1e3 * float(np.median(times)),
                                  sum(m.triangle_count for m in meshes))
    return _PREPARED[key]


def render(method, prep: Prepared) -> np.ndarray:
    out = np.zeros((prep.raster.height, prep.raster.width, 3))
    method.shade(prep.scene, prep.raster, out, **method.params)
    return out


def time_interleaved(methods, prep: Prepared, repeats: int) -> dict:
    """Per method label: first-call ms, median ms and IQR of ``repeats`` interleaved runs."""
    outs = {m.label: np.zeros((prep.raster.height, prep.raster.width, 3)) for m in methods}
    stats = {m.label: {"times": []} for m in methods}
    for m in methods:  # first call: compile or cache load
        t0 = time.perf_counter()
        m.shade(prep.scene, prep.raster, outs[m.label], **m.params)
        stats[m.label]["first_call_ms"] = 1e3 * (time.perf_counter() - t0)
    for m in methods:  # warm-up
        m.shade(prep.scene, prep.raster, outs[m.label], **m.params)
    for _ in range(repeats):
        for m in methods:
            t0 = time.perf_counter()
            m.shade(prep.scene, prep.raster, outs[m.label], **m.params)
            stats[m.label]["times"].append(1e3 * (time.perf_counter() - t0))
    for s in stats.values():
        t = np.array(s["times"])
        s["time_ms"] = float(np.median(t))
        s["time_ms_spread"] = float(np.percentile(t, 75) - np.percentile(t, 25))
    return stats


def default_repeats(quick: bool) -> int:
    """Timed repeats per (method, scene): one number everywhere, so cached records are shared."""
    return 5 if quick else 9


def _record_key(method, spec, ref: Reference, repeats: int) -> str:
    raw = f"{method.fingerprint()}|{spec.hash}|{ref.path.name}|{repeats}"
    return hashlib.sha256(raw.encode()).hexdigest()[:20]


def score(methods, specs, *, repeats: int = 7, spp: int | None = None, use_cache: bool = True,
          with_flip: bool = False, keep_images: bool = False, log=print,
          reference: str = "local") -> list[dict]:
    """One record per (method, scene). ``keep_images`` adds ``image`` (the rendered frame).
    ``reference``: the reference kind (``references/kinds.py``; ``spp`` None: its default)."""
    records = []
    total = len(methods) * len(specs)
    done = 0
    all_methods = methods
    for spec in specs:  # bad kind / spp for any scene: fail before any work
        check_kind(spec, reference, spp)
    for spec in specs:
        methods = [m for m in all_methods if m.applicable(spec) is None]
        for m in all_methods:
            if m not in methods:
                log(f"[score] skip {m.label} on {spec.name}: {m.applicable(spec)}")
        total -= len(all_methods) - len(methods)
        if not methods:
            continue
        ref = render_kind(spec, reference, spp, log=log)
        cached, todo = {}, []
        for m in methods:
            key = _record_key(m, spec, ref, repeats)
            rec_path = cache_dir("results") / f"{key}.json"
            img_path = rec_path.with_suffix(".exr")
            rec = read_json(rec_path) if use_cache else None
            if rec is not None and (not with_flip or "flip" in rec) and img_path.exists():
                cached[m.label] = (rec, img_path)
            else:
                todo.append((m, rec_path, img_path))
        prep = prepare(spec) if todo or keep_images else None
        timing = time_interleaved([m for m, _, _ in todo], prep, repeats) if todo else {}
        for m in methods:
            done += 1
            if m.label in cached:
                rec, img_path = cached[m.label]
                img = read_exr(img_path)[0] if keep_images else None
                note = "cached"
            else:
                _, rec_path, img_path = next(t for t in todo if t[0] is m)
                img = render(m, prep)
                t = timing[m.label]
                rec = {"scene": spec.name, "scene_hash": spec.hash, "method": m.label,
                       "method_name": m.name, "params": dict(m.params),
                       "thesis_ids": list(m.thesis_ids), "family": m.family,
                       "nmse_bound": m.nmse_bound,
                       "resolution": list(spec.resolution), "triangles": prep.triangles,
                       **score_image(img, ref.rgb, ref.alpha, prep.raster.ids, with_flip),
                       "time_ms": t["time_ms"], "time_ms_spread": t["time_ms_spread"],
                       "first_call_ms": t["first_call_ms"], "repeats": repeats,
                       "raster_ms": prep.raster_ms, "reference": ref.path.name,
                       "reference_variant": ref.meta.get("variant"),
                       "spp": int(ref.meta.get("spp", spp or 1)), **reference_fields(ref)}
                write_exr(img_path, img.astype(np.float32))
                write_json(rec_path, rec)
                note = f"{rec['time_ms']:.2f} ms"
            log(f"[{done}/{total}] {m.label:>10} on {spec.name:<12} nmse={rec['nmse']:.3e}"
                f"  mismatch={rec['coverage_mismatch']}  ({note})")
            rec = dict(rec, cached=m.label in cached)
            if keep_images:
                rec["image"] = img
            records.append(rec)
    return records
