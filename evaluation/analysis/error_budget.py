"""The error budget: what separates a method's image from the real object.

For a method ``M`` on a scene, with the reference kinds of ``references/kinds.py``:

    method error      NMSE(M, local)         the method's approximation of the local model
    mesh error        NMSE(Phong, surface)   the mesh's own error (Phong is exact on the mesh)
    total vs object   NMSE(M, surface)       what a viewer of the smooth object sees
    omission          NMSE(local, gi)        what the local model leaves out: shadows and
                                             interreflection (with the gi noise beside it)
    edge sampling     NMSE_silhouette(M, aa) one sample per pixel against the 16x16 box filter

NMSE (``evaluation/metrics.py``) over the pixels covered in both images; the pixels
covered in only one of them (silhouettes of the mesh vs the smooth object) are counted in
``*_mismatch`` columns, never dropped silently. Also here: the energy check of the ``gi``
lobes for the corpus materials, the dense-mesh convergence series of the ``surface`` kind,
and the reference render times per kind.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from shadebench.core.corpus import CORPUS
from shadebench.evaluation.metrics import score_image
from shadebench.references.kinds import KINDS, check_kind, render_kind


def compare_references(a, b) -> dict:
    """Metric record of reference ``a`` against reference ``b`` (``a``'s coverage plays the
    method's)."""
    ids = np.where(a.alpha > 0.5, 0, -1)
    return score_image(a.rgb, b.rgb, b.alpha, ids)


def energy_table(cos_views=(1.0, 0.7, 0.4, 0.1), res: int = 96) -> pd.DataFrame:
    """Per corpus scene and material: the largest directional albedo ``a(V)`` of the ``gi``
    lobes over the viewing angles and channels; ``conserves`` = ``max_albedo <= 1``."""
    from pathlib import Path

    from shadebench.core.cache import cache_dir, read_json, source_hash, write_json
    from shadebench.references import gi_plugins
    from shadebench.references.gi_plugins import directional_albedo
    from shadebench.references.kinds import load
    mi = load(lambda *_: None)
    key = f"{source_hash(Path(gi_plugins.__file__).parent)}-{res}-{'-'.join(map(str, cos_views))}"
    path = cache_dir("budget") / f"energy-{key}.json"
    stored = read_json(path)
    if stored is not None:
        return pd.DataFrame(stored)
    rows, seen = [], {}
    for spec in CORPUS.values():
        if "texture" in spec.provides:  # textured scenes have no gi reference
            continue
        for ob in spec.objects:
            m = ob.material
            key = (m.model, m.ka, tuple(m.kd), m.ks, m.n)
            if key not in seen:
                seen[key] = max(float(directional_albedo(mi, m.model, m.ka, m.kd, m.ks, m.n, c, res)[0].max())
                                for c in cos_views)
            rows.append({"scene": spec.name, "model": m.model, "kd": "/".join(f"{v:g}" for v in m.kd),
                         "ks": m.ks, "n": m.n, "max_albedo": seen[key]})
    df = pd.DataFrame(rows).drop_duplicates()
    df["conserves"] = df.max_albedo <= 1.0
    df = df.reset_index(drop=True)
    write_json(path, df.to_dict(orient="records"))
    return df


def convergence_series(scene: str, quick: bool, log=print) -> pd.DataFrame:
    """The dense-mesh ``surface`` of ``scene`` at each level of its series against the finest:
    NMSE and coverage mismatch; the finest level's own error is estimated by extrapolating
    the last ratio (``e_last ~ e_prev * e_prev / e_prevprev``). ``phong_nmse``: the scene's
    Phong image scored against each level, so the digits of the reported mesh error can be
    watched converge (``phong_change`` = its relative change from the previous level)."""
    from shadebench.evaluation.metrics import nmse
    from shadebench.evaluation.runner.frames import prepare, render
    from shadebench.renderer.registry import get_method
    from shadebench.core.corpus import get_scene
    from shadebench.references.analytic import SERIES, dense_triangles, is_analytic
    spec = get_scene(scene, quick)
    dense = [ob for ob in spec.objects if not is_analytic(ob)]
    if not dense:
        raise ValueError(f"scene {scene!r}: every object is analytic; no convergence series")
    levels = SERIES[dense[0].geometry["kind"]]
    finest = render_kind(spec, "surface", log=log)
    prep = prepare(spec)
    phong = render(get_method("phong"), prep)
    drawn = prep.raster.ids >= 0

    def phong_nmse(ref):
        return nmse(phong, ref.rgb, drawn & (ref.alpha > 0.5))
    rows = []
    for lv in levels[:-1]:
        ref = render_kind(spec, "surface", log=log, level=lv)
        rec = compare_references(ref, finest)
        rows.append({"scene": scene, "level": lv,
                     "triangles": sum(dense_triangles(ob, lv) for ob in dense),
                     "nmse_vs_finest": rec["nmse"], "mismatch_vs_finest": rec["coverage_mismatch"],
                     "phong_nmse": phong_nmse(ref)})
    e = [r["nmse_vs_finest"] for r in rows]
    est = e[-1] * e[-1] / e[-2] if len(e) >= 2 and e[-2] > 0 else math.nan
    rows.append({"scene": scene, "level": levels[-1],
                 "triangles": sum(dense_triangles(ob) for ob in dense),
                 "nmse_vs_finest": est, "mismatch_vs_finest": 0, "estimated": True,
                 "phong_nmse": phong_nmse(finest)})
    df = pd.DataFrame(rows)
    df["phong_change"] = df.phong_nmse.pct_change().abs()
    df["estimated"] = df.get("estimated", False)
    df["estimated"] = df["estimated"].fillna(False).astype(bool)
    return df


def reference_records(specs, kinds=KINDS, log=print) -> pd.DataFrame:
    """Per scene and kind: render seconds (of the run that made the cache entry), threads,
    spp, the gi noise; kinds a scene cannot have are listed with the reason."""
    rows = []
    for spec in specs:
        for kind in kinds:
            try:
                check_kind(spec, kind)
            except ValueError as e:
                rows.append({"scene": spec.name, "kind": kind, "unavailable": str(e)})
                continue
            ref = render_kind(spec, kind, log=log)
            meta = ref.meta
            rows.append({"scene": spec.name, "kind": kind, "spp": int(meta.get("spp_used", meta.get("spp", 1))),
                         "render_s": float(meta["render_seconds"]) if "render_seconds" in meta else math.nan,
                         "threads": int(meta["threads"]) if "threads" in meta else math.nan,
                         "noise_nmse": float(meta["noise_nmse"]) if "noise_nmse" in meta else math.nan,
                         "cached": ref.cached})
    return pd.DataFrame(rows)


def error_budget(methods, specs, repeats: int, log=print) -> pd.DataFrame:
    """One row per (scene, method): the columns of the module docstring. The ``local``
    scores are the report's own records (give the report's ``repeats``, so that they come
    from its cache); the scores against ``surface`` and ``aa`` are not timed
    (their timings would not be reported) and have no SSIM (the records the main table wrote
    for those kinds, which the budget reads)."""
    from shadebench.evaluation.runner.frames import score
    local = {(r["scene"], r["method"]): r for r in score(methods, specs, repeats=repeats, log=log)}
    by_kind = {}
    for kind in ("surface", "aa"):
        ok = [s for s in specs if _has(s, kind)]
        by_kind[kind] = {(r["scene"], r["method"]): r
                         for r in score(methods, ok, repeats=0, log=log, reference=kind,
                                        with_ssim=False)}  # the budget reads NMSE: the report's own records
    per_scene = {}
    for spec in specs:
        row = {}
        if _has(spec, "gi"):
            loc, gi = render_kind(spec, "local", log=log), render_kind(spec, "gi", log=log)
            rec = compare_references(loc, gi)
            row.update(omission=rec["nmse"], omission_interior=rec["nmse_interior"],
                       gi_noise=float(gi.meta.get("noise_nmse", math.nan)),
                       gi_mismatch=rec["coverage_mismatch"])
        phong = by_kind["surface"].get((spec.name, "phong"))
        if phong is not None:
            row.update(mesh_error=phong["nmse"], mesh_error_interior=phong["nmse_interior"],
                       mesh_mismatch=phong["coverage_mismatch"])
        per_scene[spec.name] = row
    rows = []
    for (scene, method), rec in local.items():
        s = by_kind["surface"].get((scene, method), {})
        a = by_kind["aa"].get((scene, method), {})
        rows.append({"scene": scene, "method": method, "method_error": rec["nmse"],
                     "vs_surface": s.get("nmse", math.nan),
                     "vs_surface_interior": s.get("nmse_interior", math.nan),
                     "surface_mismatch": s.get("coverage_mismatch", math.nan),
                     **per_scene.get(scene, {}),
                     "vs_aa_silhouette": a.get("nmse_silhouette", math.nan),
                     "aa_mismatch": a.get("coverage_mismatch", math.nan)})
    return pd.DataFrame(rows)


def _has(spec, kind) -> bool:
    try:
        check_kind(spec, kind)
        return True
    except ValueError:
        return False
