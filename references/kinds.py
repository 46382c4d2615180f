"""Reference kinds: which question a reference image answers.

- ``local`` (default): the same local model on the same mesh, one sample at each pixel
  centre (``references/render.py``; its cache key is unchanged). Scores against it are the
  method's own approximation error.
- ``surface``: the smooth object the mesh approximates (``references/analytic.py``: analytic
  sphere / cylinder, or a dense mesh for the torus and the bumpy sphere), same camera, model,
  lights and pixel-centre samples. Phong against it is the mesh's own error.
- ``gi``: a path tracer (``shadebench_path`` in ``references/gi_plugins.py``: Mitsuba's ray
  queries, sampler and BSDF interface; shadows, interreflection; ``max_depth``
  :data:`GI_MAX_DEPTH`, Russian roulette from depth :data:`GI_RR_DEPTH`; next-event
  estimation to every light, where Mitsuba's ``path`` picks one at random; tested to converge
  to Mitsuba's ``path``) on the same mesh with the physically based, importance-sampled lobes
  (model / pi, light intensities x pi, so that the direct term without visibility is
  ``local`` exactly). Ambient: the local model's ``ka kd A`` is kept as it is, added
  unoccluded at the first hit (a constant environment of radiance ``ka A`` would give the
  same term unoccluded, but with Mitsuba's one-light-per-vertex sampling it was two orders of
  magnitude noisier (sphere-low, 128 px, 16 spp: noise NMSE 2.4e-2 against 8.7e-5) and it
  would count indirect light twice: ambient *is* the local model's stand-in for it), so
  ``gi - local`` is exactly the shadows and the interreflection of the lights. The camera ray
  of every sample goes through the pixel centre (the rasteriser's sampling point), so
  ``local`` vs ``gi`` differs only by what a local model omits. Two independent renders of
  ``spp`` samples each (seeds 1 and 2) are averaged; their difference measures the noise:
  ``noise_nmse = sum (a - b)^2 / 4 / sum ref^2`` is the expected NMSE of the average against
  the converged image (``E (a - b)^2 = 2 var`` of one render, ``var / 2`` of the mean),
  stored in the record.
- ``aa``: the local model averaged over a ``k x k`` stratified sub-pixel grid (offsets
  ``(i + 1/2) / k``) with a box filter, default 16 x 16 (``spp = 256``): the reference for
  edge antialiasing and silhouettes; alpha is the covered fraction.

Every kind is cached under its own key (kind, scene hash, reference code, versions, variant,
``spp``) with its metadata (render time, threads, noise) in a JSON file beside the EXR.
References use Mitsuba's own thread pool (all cores: ``drjit.thread_count()``, in the record).
"""
from __future__ import annotations

import hashlib
import math
import time
from pathlib import Path

import numpy as np

from shadebench.core.cache import cache_dir, note_read, read_json, source_hash, unreadable, write_json
from shadebench.core.geometry import scene_meshes
from shadebench.core.image_io import read_exr, write_exr

from shadebench.references import gi_plugins
from shadebench.references.analytic import SurfaceUnavailable, check_surface, surface_scene_dict
from shadebench.references.mitsuba_setup import load_mitsuba, release_jit_memory, variant_info
from shadebench.references.render import Reference, render_reference
from shadebench.references.translate import scene_dict

KINDS = ("local", "surface", "gi", "aa")
DEFAULT_SPP = {"local": 1, "surface": 1, "gi": 64, "aa": 256}
GI_MAX_DEPTH = 8
GI_RR_DEPTH = 5
GI_SEEDS = (1, 2)
CHUNK_LANES = 1 << 19  # samples per Mitsuba wavefront (memory bound)


def load(log=print):
    """Mitsuba with the local and the physically based (``gi``) plugins registered."""
    mi = load_mitsuba(log)
    gi_plugins.register(mi)
    return mi


class ReferenceKindError(ValueError):
    """An unknown kind, a kind the scene cannot have, or a bad ``spp``; names scene and kind."""


def check_kind(spec, kind: str, spp: int | None = None) -> int:
    """Validate ``kind`` for ``spec``; return the sample count to use."""
    where = f"scene {spec.name!r}, reference kind {kind!r}"
    if kind not in KINDS:
        raise ReferenceKindError(f"{where}: unknown reference kind; known: {', '.join(KINDS)}")
    spp = DEFAULT_SPP[kind] if spp is None else spp
    k = math.isqrt(spp) if isinstance(spp, int) and spp > 0 else 0
    if kind in ("local", "surface", "aa") and (k < 1 or k * k != spp):
        raise ReferenceKindError(f"{where}: spp must be a square (1, 4, 9, ..., 256), got {spp!r}")
    if kind == "gi" and not (isinstance(spp, int) and spp >= 1):
        raise ReferenceKindError(f"{where}: spp must be a positive integer, got {spp!r}")
    if kind in ("surface", "gi") and "texture" in spec.provides:
        raise ReferenceKindError(f"{where}: not available for a textured scene (the analytic"
                                 " shapes have no texture parametrisation of the mesh, the gi"
                                 " lobes no texture); use local or aa")
    if kind == "surface":
        try:
            check_surface(spec)
        except SurfaceUnavailable as e:
            raise ReferenceKindError(str(e)) from None
    if kind == "gi":
        kas = {ob.material.ka for ob in spec.objects}
        if len(kas) > 1:
            raise ReferenceKindError(f"{where}: the ambient term maps to one environment of"
                                     f" radiance ka A, but the materials have ka = {sorted(kas)}")
    return spp


def _key(spec, kind, spp, extra="") -> tuple[str, dict]:
    info = variant_info()
    code = source_hash(Path(__file__).parent)
    from shadebench.core.geometry import scene_digest
    raw = (f"{kind}|{spec.hash}|{scene_digest(spec)}|{code}|{info['mitsuba']}"
           f"|{info['drjit']}|{info['variant']}|{spp}|{extra}")
    meta = {"scene": spec.name, "scene_hash": spec.hash, "reference_kind": kind,
            "reference_code": code, "spp": spp,
            **{k: info[k] for k in ("mitsuba", "drjit", "variant")}}
    if kind == "gi":
        meta.update(max_depth=GI_MAX_DEPTH, seeds=list(GI_SEEDS))
    return hashlib.sha256(raw.encode()).hexdigest()[:20], meta


def render_points(mi, scene, spec, offsets, seed: int = 0, first: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Average of the scene integrator's estimate over camera rays through
    ``pixel + offset`` for each sub-pixel offset (box filter): (rgb (H, W, 3), alpha).
    ``first``: the index of the first offset in a longer sequence rendered in parts (its
    random numbers are those the whole sequence would give it)."""
    import drjit as dr
    width, height = spec.resolution
    npix = width * height
    offsets = np.asarray(offsets, dtype=np.float64).reshape(-1, 2)
    sensor, integrator = scene.sensors()[0], scene.integrator()
    acc = np.zeros((npix, 3))
    alpha = np.zeros(npix)
    per_pass = max(1, CHUNK_LANES // npix)
    for start in range(0, len(offsets), per_pass):
        offs = offsets[start:start + per_pass]
        m = len(offs)
        idx = dr.arange(mi.UInt32, npix * m)
        pix, which = idx % npix, idx // npix
        ox = dr.gather(mi.Float, mi.Float(offs[:, 0].astype(np.float32)), which)
        oy = dr.gather(mi.Float, mi.Float(offs[:, 1].astype(np.float32)), which)
        pos = mi.Vector2f((mi.Float(pix % width) + ox) / width, (mi.Float(pix // width) + oy) / height)
        sampler = mi.load_dict({"type": "independent"})
        sampler.seed(seed * 1_000_003 + first + start, npix * m)
        ray, _ = sensor.sample_ray(0.0, 0.5, pos, mi.Point2f(0.5, 0.5))
        radiance, valid, _ = integrator.sample(scene, sampler, ray)
        rgb = np.stack([np.array(radiance.x), np.array(radiance.y), np.array(radiance.z)], -1)
        acc += rgb.reshape(m, npix, 3).sum(0)
        alpha += np.array(valid, dtype=np.float64).reshape(m, npix).sum(0)
    n = len(offsets)
    return (acc / n).reshape(height, width, 3), (alpha / n).reshape(height, width)


def _grid(k: int) -> np.ndarray:
    c = (np.arange(k) + 0.5) / k
    return np.stack(np.meshgrid(c, c, indexing="ij"), -1).reshape(-1, 2)


def _gi_dict(mi, spec, visibility: bool = True) -> dict:
    d = scene_dict(mi, spec, scene_meshes(spec), 1, bsdf_suffix="_pb")
    d["integrator"] = {**d["integrator"], "type": "shadebench_path", "max_depth": GI_MAX_DEPTH,
                       "rr_depth": GI_RR_DEPTH, "visibility": visibility}
    for i, lt in enumerate(spec.lights):
        entry = d[f"light_{i}"]
        field = "intensity" if lt.kind == "point" else "irradiance"
        entry[field] = {"type": "rgb", "value": [math.pi * v for v in lt.intensity]}
    return d


def gi_direct_dict(mi, spec) -> dict:
    """The ``gi`` scene (``_pb`` BSDFs, lights x pi) reduced to its direct term without
    visibility (``max_depth = 1``): must reproduce ``local`` (tested)."""
    d = _gi_dict(mi, spec, visibility=False)
    d["integrator"]["max_depth"] = 1
    return d


def _render(mi, spec, kind, spp, level=None) -> tuple[np.ndarray, np.ndarray, dict]:
    import drjit as dr
    jit = dr.is_jit_v(mi.Float)
    extra = {}
    if kind == "surface":
        base = scene_dict(mi, spec, scene_meshes(spec), spp)
        scene = mi.load_dict(surface_scene_dict(mi, spec, base, level))
        img = np.array(mi.render(scene, spp=spp), dtype=np.float64)
        return img[..., :3], img[..., 3], extra
    if kind == "aa":
        k = math.isqrt(spp)
        d = scene_dict(mi, spec, scene_meshes(spec), spp)
        if jit:
            return (*render_points(mi, mi.load_dict(d), spec, _grid(k)), extra)
        img = np.array(mi.render(mi.load_dict(d), spp=spp), dtype=np.float64)  # same grid
        return img[..., :3], img[..., 3], extra
    # gi
    d = _gi_dict(mi, spec)
    runs = []
    if jit:
        scene = mi.load_dict(d)
        runs = _gi_runs(mi, scene, spec, spp, extra)
    else:  # scalar fallback: Mitsuba's own loop, samples spread over the pixel
        d["sensor"]["sampler"] = {"type": "independent", "sample_count": spp}
        scene = mi.load_dict(d)
        for seed in GI_SEEDS:
            img = np.array(mi.render(scene, spp=spp, seed=seed), dtype=np.float64)
            runs.append((img[..., :3], img[..., 3]))
        extra["pixel_samples"] = "pixel area (scalar fallback)"
    (a, alpha_a), (b, _) = runs
    rgb = 0.5 * (a + b)
    covered = alpha_a > 0.5
    den = float((rgb[covered] ** 2).sum())
    diff2 = float(((a - b)[covered] ** 2).sum())
    extra.update(noise_nmse=diff2 / 4 / den if den > 0 else math.nan,
                 noise_nmse_single=diff2 / 2 / den if den > 0 else math.nan,
                 noise_rms=math.sqrt(diff2 / 4 / max(covered.sum() * 3, 1)))
    return rgb, alpha_a, extra


GI_PILOT_SPP = 4  # samples per seed first: a scene whose two renders then agree is done


def _gi_runs(mi, scene, spec, spp, extra) -> list:
    """The two independent ``gi`` renders (seeds :data:`GI_SEEDS`), ``spp`` samples each at
    the pixel centre, drawn in two parts: the first :data:`GI_PILOT_SPP`, then the rest only
    if the two renders differ there. When they agree bit for bit the estimator has no
    variance on the scene (the lights sampled deterministically at the first hit, every bounce
    escaping or absorbed: the single convex objects) and more samples give the same image;
    otherwise the rest is drawn, seeded past the pilot's samples, and averaged with it: ``spp``
    samples in all (where a wavefront holds two samples per pixel, 512² here, exactly the
    random numbers of a one-shot ``spp``-sample render). ``extra["spp_used"]`` says how many
    were drawn."""
    pilot = min(GI_PILOT_SPP, spp)
    runs = [render_points(mi, scene, spec, np.full((pilot, 2), 0.5), seed) for seed in GI_SEEDS]
    (a, alpha_a), (b, _) = runs
    if spp == pilot or np.array_equal(a, b):
        extra["spp_used"] = pilot
        if spp > pilot:
            extra["stopped"] = (f"after {pilot} samples per seed: the two renders are identical"
                                " (no variance)")
        return runs
    out = []
    for seed, (rgb, alpha) in zip(GI_SEEDS, runs):
        rest, alpha_r = render_points(mi, scene, spec, np.full((spp - pilot, 2), 0.5), seed, pilot)
        out.append(((rgb * pilot + rest * (spp - pilot)) / spp,
                    (alpha * pilot + alpha_r * (spp - pilot)) / spp))
    extra["spp_used"] = spp
    return out


def _cache_entry(spec, kind: str, spp: int, level) -> tuple[Path, dict, str]:
    """(cache file, metadata, tag) of the reference of ``kind`` (not ``local``) for ``spec``."""
    key, meta = _key(spec, kind, spp, "" if level is None else f"level={level}")
    tag = kind if level is None else f"{kind}-L{level}"
    return cache_dir("references") / f"{spec.name}-{tag}-{key}.exr", meta, tag


def in_cache(spec, kind: str, spp: int | None = None, level=None) -> bool:
    """Whether :func:`render_kind` would find this reference (not ``local``) in its cache, without
    reading it (a file it cannot read it renders again)."""
    return _cache_entry(spec, kind, check_kind(spec, kind, spp), level)[0].exists()


def render_kind(spec, kind: str = "local", spp: int | None = None, log=print,
                use_cache: bool = True, level=None) -> Reference:
    """The reference of ``kind`` for ``spec`` (from its cache when present).
    ``level``: for ``surface``, a level of the dense-mesh convergence series (None: finest)."""
    spp = check_kind(spec, kind, spp)
    if kind == "local":
        return render_reference(spec, spp=spp, log=log, use_cache=use_cache)
    mi = load(log)
    path, meta, tag = _cache_entry(spec, kind, spp, level)
    meta_path = path.with_suffix(".json")
    if use_cache and path.exists():
        note_read(path)
        try:
            rgb, alpha, stored = read_exr(path)
            return Reference(rgb, alpha, {**meta, **stored, **(read_json(meta_path) or {})}, path, True)
        except (OSError, ValueError, RuntimeError) as e:
            unreadable(path, e, "rendering it again")
    import drjit as dr
    t0 = time.perf_counter()
    rgb, alpha, extra = _render(mi, spec, kind, spp, level)
    seconds = time.perf_counter() - t0
    release_jit_memory()
    meta.update(extra, render_seconds=round(seconds, 3), threads=int(dr.thread_count()))
    if level is not None:
        meta["dense_level"] = level
    if not np.all(np.isfinite(rgb)):
        raise FloatingPointError(f"scene {spec.name!r}, reference kind {kind!r}: NaN/inf pixels")
    write_json(meta_path, meta)
    write_exr(path, rgb, alpha, meta)
    # what the cache holds (float32): the run that renders a reference scores against the
    # same values as every run that reads it (the aa average differed by up to 1e-8)
    rgb = np.asarray(rgb, np.float32).astype(np.float64)
    alpha = np.asarray(alpha, np.float32).astype(np.float64)
    noise = f", noise NMSE {meta['noise_nmse']:.2e}" if "noise_nmse" in meta else ""
    log(f"[reference] {spec.name} {tag} {spec.resolution[0]}x{spec.resolution[1]} spp={spp}"
        f" ({meta['variant']}, {meta['threads']} threads): {seconds:.2f} s{noise}")
    return Reference(rgb, alpha, meta, path, False)


def reference_fields(ref: Reference) -> dict:
    """What a score record says about its reference: the kind and, for ``gi``, its noise."""
    out = {"reference_kind": ref.meta.get("reference_kind", "local")}
    if "noise_nmse" in ref.meta:
        out["reference_noise_nmse"] = float(ref.meta["noise_nmse"])
    return out
