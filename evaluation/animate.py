"""Dynamic mode (the thesis's test program ran static and animated): a method on a sequence
of frames against the references of each frame.

Sequences (:func:`frame_specs`), frame ``i`` of ``N`` at angle ``theta_i = 360 i / N``:

- ``turntable``: every object turned about the world y axis through the origin,
  ``R_i = R_y(theta_i) R``, ``t_i = R_y(theta_i) t`` (camera and lights fixed: the shading
  moves over the mesh);
- ``orbit``: the camera origin turned about the vertical axis through its target (objects
  and lights fixed in the world: the view moves, the lighting does not).

Each frame is a scene spec of its own (its own name and hash), so its references come from
the same cache as every other reference. Per frame: the score record of the runner (NMSE ...,
shading and raster times, frames per second ``1000 / (time_ms + raster_ms)``). Between
frames ``f`` and ``f + 1``, over the pixels covered in both frames by both images:

    flicker      = sum (dI - dR)^2 / sum R_f^2,   dI = I_{f+1} - I_f,  dR = R_{f+1} - R_f
    flicker_rel  = sum (dI - dR)^2 / sum dR^2

(the error of the method's frame-to-frame change against the reference's: a method whose
error is a fixed pattern that slides over the image flickers even when its NMSE is constant),
and for structure-adaptive methods (thesis ``SA``) the share of triangles visible in both
frames whose per-triangle mode (full / diffuse / Gouraud / flat) changes.
"""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from shadebench.core.geometry import rotation_matrix
from shadebench.core.scenes import SceneError

MODES = ("turntable", "orbit")


def euler_xyz(r: np.ndarray) -> tuple[float, float, float]:
    """Angles (degrees) with ``R = R_z R_y R_x`` (``core/geometry.rotation_matrix``'s order)."""
    ay = -math.asin(max(-1.0, min(1.0, r[2, 0])))
    if abs(math.cos(ay)) > 1e-9:
        ax = math.atan2(r[2, 1], r[2, 2])
        az = math.atan2(r[1, 0], r[0, 0])
    else:  # gimbal lock: put everything into x
        ax, az = math.atan2(-r[1, 2], r[1, 1]), 0.0
    return tuple(math.degrees(a) for a in (ax, ay, az))


def _ry(deg: float) -> np.ndarray:
    return rotation_matrix((0.0, deg, 0.0))


def frame_specs(spec, frames: int, mode: str = "turntable") -> list:
    """The ``frames`` scene specs of the ``mode`` sequence of the module docstring, each with its own
    name and description; :class:`SceneError` for an unknown mode or fewer than two frames."""
    if mode not in MODES:
        raise SceneError(f"scene {spec.name!r}: animation mode must be one of {MODES}, got {mode!r}")
    if not isinstance(frames, int) or frames < 2:
        raise SceneError(f"scene {spec.name!r}: --frames must be an integer >= 2, got {frames!r}")
    out = []
    for i in range(frames):
        theta = 360.0 * i / frames
        ry = _ry(theta)
        if mode == "turntable":
            objs = []
            for ob in spec.objects:
                tf = dict(ob.transform)
                r = ry @ rotation_matrix(tf.get("rotate_deg", (0.0, 0.0, 0.0)))
                tf["rotate_deg"] = euler_xyz(r)
                tf["translate"] = tuple(float(v) for v in ry @ np.asarray(tf.get("translate", (0, 0, 0)), float))
                objs.append(dataclasses.replace(ob, transform=tf))
            frame = dataclasses.replace(spec, objects=tuple(objs))
        else:
            cam = spec.camera
            target = np.asarray(cam.target)
            origin = target + ry @ (np.asarray(cam.origin) - target)
            frame = dataclasses.replace(spec, camera=dataclasses.replace(cam, origin=tuple(float(v) for v in origin)))
        out.append(dataclasses.replace(frame, name=f"{spec.name}-{mode}{frames}-f{i:03d}",
                                       description=f"{spec.description}; {mode} frame {i}/{frames}"))
    return out


def _sa_modes(method, prep):
    """Per source triangle: SA's mode (-1: not drawn), or None for a method without SA."""
    if "SA" not in method.thesis_ids:
        return None
    from shadebench.renderer.shading.adaptive import sa_modes
    p = method.params
    mode = sa_modes(prep.scene, prep.raster, p.get("threshold", 2e-3), p.get("gouraud_delta", 0.05),
                    p.get("flat_delta", 0.004))
    n_src = len(prep.scene.positions)
    by_src = np.full(n_src, -1)
    np.maximum.at(by_src, prep.raster.source, mode)
    visible = np.zeros(n_src, bool)
    ids = prep.raster.ids
    visible[prep.raster.source[ids[ids >= 0]]] = True
    return np.where(visible, by_src, -1)


def animate(method, spec, frames: int, mode: str = "turntable", reference: str = "local",
            repeats: int = 3, log=print) -> dict:
    """Per-frame records, temporal metrics, and the frames (``images``, ``references``)."""
    from shadebench.evaluation.runner.frames import prepare, score
    from shadebench.references.kinds import check_kind, render_kind
    specs = frame_specs(spec, frames, mode)
    for s in specs:
        check_kind(s, reference)
    records, images, refs, decisions = [], [], [], []
    for s in specs:
        rec = score([method], [s], repeats=repeats, keep_images=True, log=log, reference=reference)
        if not rec:
            raise SceneError(f"scene {spec.name!r}: method {method.label} does not apply"
                             f" ({method.applicable(s)})")
        rec = rec[0]
        img = rec.pop("image")
        # a failed frame (the method raised, wrote NaN, ...) stays in the sequence as NaN:
        # its NMSE is NaN, its frame pairs are not compared, and the summary counts it
        images.append(np.full((s.resolution[1], s.resolution[0], 3), np.nan) if img is None else img)
        ref = render_kind(s, reference, log=log)
        refs.append(ref)
        prep = prepare(s)
        rec["fps"] = 1e3 / (rec["time_ms"] + rec["raster_ms"])
        rec["frame"] = len(records)
        records.append(rec)
        decisions.append((_sa_modes(method, prep), prep.raster.ids >= 0))
    temporal = []
    for f in range(frames):  # the sequence loops: the last frame is followed by the first
        g = (f + 1) % frames
        cov = decisions[f][1] & decisions[g][1] & (refs[f].alpha > 0.5) & (refs[g].alpha > 0.5)
        d_img = images[g] - images[f]
        d_ref = refs[g].rgb - refs[f].rgb
        err = float(((d_img - d_ref)[cov] ** 2).sum())
        den = float((refs[f].rgb[cov] ** 2).sum())
        dden = float((d_ref[cov] ** 2).sum())
        if not (np.isfinite(images[f]).all() and np.isfinite(images[g]).all()):
            cov = np.zeros_like(cov)
        row = {"from": f, "to": g, "pixels": int(cov.sum()),
               "flicker": err / den if den > 0 else math.nan,
               "flicker_rel": err / dden if dden > 0 else math.nan}
        a, b = decisions[f][0], decisions[g][0]
        if a is not None:
            both = (a >= 0) & (b >= 0)
            row["sa_flips"] = int((a[both] != b[both]).sum())
            row["sa_flip_rate"] = float((a[both] != b[both]).mean()) if both.any() else math.nan
        temporal.append(row)
    nm = np.array([r["nmse"] for r in records])
    fl = np.array([t["flicker"] for t in temporal])
    summary = {"method": method.label, "scene": spec.name, "mode": mode, "frames": frames,
               "reference_kind": reference, "resolution": list(spec.resolution),
               "failed_frames": int(sum(r.get("status") == "failed" for r in records)),
               "pairs_not_compared": int(sum(t["pixels"] == 0 for t in temporal)),
               "nmse_median": float(np.median(nm)), "nmse_max": float(nm.max()),
               "flicker_median": float(np.nanmedian(fl)), "flicker_max": float(np.nanmax(fl)),
               "flicker_rel_median": float(np.nanmedian([t["flicker_rel"] for t in temporal])),
               "fps_median": float(np.median([r["fps"] for r in records])),
               "fps_iqr": float(np.subtract(*np.percentile([r["fps"] for r in records], [75, 25])))}
    if temporal and "sa_flip_rate" in temporal[0]:
        summary["sa_flip_rate_mean"] = float(np.nanmean([t["sa_flip_rate"] for t in temporal]))
    return {"summary": summary, "frames": records, "temporal": temporal,
            "images": images, "references": [r.rgb for r in refs],
            "reference_alpha": [r.alpha for r in refs]}


def _srgb8(rgb):
    x = np.clip(rgb, 0.0, 1.0)
    x = np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)
    return (255 * x + 0.5).astype(np.uint8)


def comparison_frames(result, error_gain: float = 10.0) -> list[np.ndarray]:
    """Per frame an 8-bit sRGB strip: method | reference | |error| x ``error_gain``."""
    out = []
    for img, ref in zip(result["images"], result["references"]):
        err = np.abs(img - ref) * error_gain
        sep = np.full((img.shape[0], 2, 3), 255, np.uint8)
        out.append(np.concatenate([_srgb8(img), sep, _srgb8(ref), sep, _srgb8(err)], axis=1))
    return out


def write_sequence(result, out_dir, fps: float = 12.0) -> dict:
    """``frame_NNN.png`` for each frame, ``sequence.png`` (an animated PNG: browsers play it
    without plugins), ``metrics.json``; returns their paths."""
    from PIL import Image
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    strips = comparison_frames(result)
    paths = []
    for i, strip in enumerate(strips):
        p = out / f"frame_{i:03d}.png"
        Image.fromarray(strip).save(p)
        paths.append(str(p))
    anim = out / "sequence.png"
    first, *rest = [Image.fromarray(s) for s in strips]
    first.save(anim, save_all=True, append_images=rest, duration=int(1000 / fps), loop=0)
    metrics = out / "metrics.json"
    from shadebench.core.cache import write_json
    write_json(metrics, {k: result[k] for k in ("summary", "frames", "temporal")})
    return {"frames": paths, "animation": str(anim), "metrics": str(metrics)}


def summary_json(result) -> str:
    """The ``summary`` and ``temporal`` parts of an :func:`animate` result as indented JSON."""
    return json.dumps({k: result[k] for k in ("summary", "temporal")}, indent=1, default=str)
