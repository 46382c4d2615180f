"""Reference images: render a scene spec with Mitsuba 3, cached as linear float32 EXR
(RGB + alpha) under a key of the scene's hash, the reference code, the Mitsuba and Dr.Jit
versions, the variant and ``spp``. Written atomically; a present entry is complete."""
from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shadebench.core.cache import cache_dir, note_read, source_hash, unreadable
from shadebench.core.geometry import scene_digest, scene_meshes
from shadebench.core.image_io import read_exr, write_exr

from shadebench.references.mitsuba_setup import load_mitsuba, release_jit_memory, variant_info
from shadebench.references.translate import scene_dict


@dataclass
class Reference:
    """A reference image: linear ``rgb`` (H, W, 3), ``alpha`` (H, W) where a ray hit geometry,
    ``meta`` (scene, code hash, versions, variant, spp, ...), its cache ``path`` and whether it
    was ``cached``."""
    rgb: np.ndarray    # (H, W, 3) linear radiance
    alpha: np.ndarray  # (H, W), 1 where a ray hit geometry
    meta: dict
    path: Path
    cached: bool


def reference_key(spec, spp: int = 1, log=print) -> tuple[str, dict]:
    """``(key, meta)`` of the reference of ``spec`` at ``spp``: the key hashes the scene
    hash, the meshes it is rendered from (:func:`core.geometry.mesh_digest`: a change of the
    geometry code or of a mesh file's content), the reference code (this package's sources),
    the Mitsuba and Dr.Jit versions, the variant and ``spp`` (without importing Mitsuba)."""
    info = variant_info(log)
    code = source_hash(Path(__file__).parent)
    raw = (f"{spec.hash}|{scene_digest(spec)}|{code}|{info['mitsuba']}|{info['drjit']}"
           f"|{info['variant']}|{spp}")
    meta = {"scene": spec.name, "scene_hash": spec.hash, "reference_code": code, "spp": spp,
            **{k: info[k] for k in ("mitsuba", "drjit", "variant")}}
    return hashlib.sha256(raw.encode()).hexdigest()[:20], meta


def render_reference(spec, spp: int = 1, log=print, use_cache: bool = True) -> Reference:
    """The Mitsuba reference of ``spec`` at ``spp`` samples per pixel, read from the cache or
    rendered and cached; raises FloatingPointError if Mitsuba produces NaN or infinite pixels."""
    key, meta = reference_key(spec, spp, log)
    path = cache_dir("references") / f"{spec.name}-{key}.exr"
    if use_cache and path.exists():
        note_read(path)
        try:
            rgb, alpha, stored = read_exr(path)
            return Reference(rgb, alpha, {**meta, **stored}, path, True)
        except (OSError, ValueError, RuntimeError) as e:
            unreadable(path, e, "rendering it again")
    mi = load_mitsuba(log)
    t0 = time.perf_counter()
    scene = mi.load_dict(scene_dict(mi, spec, scene_meshes(spec), spp))
    img = np.array(mi.render(scene, spp=spp), dtype=np.float64)
    seconds = time.perf_counter() - t0
    del scene
    release_jit_memory()
    meta["render_seconds"] = round(seconds, 3)
    rgb, alpha = img[..., :3], img[..., 3]
    if not np.all(np.isfinite(rgb)):
        raise FloatingPointError(f"reference for {spec.name}: Mitsuba produced NaN/inf pixels")
    write_exr(path, rgb, alpha, meta)
    log(f"[reference] {spec.name} {spec.resolution[0]}x{spec.resolution[1]} spp={spp}"
        f" ({meta['variant']}): {seconds:.2f} s")
    return Reference(rgb, alpha, meta, path, False)
