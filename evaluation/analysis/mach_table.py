"""The Mach-band table (thesis chapter 6, ``C-MACH``): visibility of each colour's bands for
every registered method and several tessellation densities of the ``colours`` scene.

``ppd`` is given for the 512-pixel corpus images and scaled with the resolution (a quick
128-pixel run is the same picture seen from 4 times further away).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from shadebench.core.corpus import COLOURS, CORPUS, DEFAULT_RESOLUTION, QUICK_RESOLUTION
from shadebench.evaluation.analysis.mach_bands import band_map, region_score
from shadebench.evaluation.stored import stored

SUBDIVISIONS = (0, 1, 2, 3)  # icospheres of 20, 80, 320, 1280 triangles
THRESHOLD_JND = 1.0


def colours_scene(subdivisions: int, quick: bool):
    """The ``colours`` scene with its spheres at icosphere level ``subdivisions``
    (``20 * 4**subdivisions`` triangles each), at the quick resolution when ``quick``."""
    base = CORPUS["colours"]
    objs = tuple(dataclasses.replace(o, geometry={**o.geometry, "subdivisions": subdivisions})
                 for o in base.objects)
    spec = dataclasses.replace(base, name=f"colours-s{subdivisions}", objects=objs,
                               description=base.description.replace("80-triangle",
                                                                    f"{20 * 4 ** subdivisions}-triangle"))
    return spec.with_resolution(QUICK_RESOLUTION) if quick else spec


MACH_CHUNK = 8  # methods whose frames mach_table holds at once


def pixels_per_degree(ppd: float, spec) -> float:
    return ppd * spec.resolution[0] / DEFAULT_RESOLUTION


def mach_images(quick: bool, methods: tuple | None = None, reference: str = "local"):
    """Per density, one at a time: (spec, reference, prepared raster, {method: image}).
    ``reference``: the kind the bands are measured against (``surface``: the smooth spheres,
    so Phong's own slope breaks at the mesh edges count; ``local``: the same model on the
    same mesh, the original definition, under which Phong scores ~0 by construction). A
    generator: one density's frames are in memory at a time (they come from the results
    cache)."""
    from shadebench.references.kinds import render_kind

    from shadebench.renderer.registry import get_method
    from shadebench.renderer.registry import methods as all_methods
    from shadebench.evaluation.runner.frames import prepare, score
    names = methods or tuple(all_methods())
    for s in SUBDIVISIONS:
        spec = colours_scene(s, quick)
        ref = render_kind(spec, reference, log=lambda *_: None)
        # untimed (repeats=0): the tables need the frames only; timing them (and, chunk by
        # chunk, every cached method of the density again) took most of chapter 6's 207 s
        recs = score([get_method(n) for n in names], [spec], repeats=0,
                     keep_images=True, log=lambda *_: None)
        # a failed (method, scene) has no image: it is left out here and listed, with its
        # reason, in the report's reliability section
        yield (spec, ref, prepare(spec), {r["method"]: r["image"].astype(np.float32)
                                          for r in recs if r.get("image") is not None})


@stored("mach-table")
def mach_table(quick: bool = False, ppd: float = 60.0, space: str = "lab",
               methods: tuple | None = None, reference: str = "local") -> pd.DataFrame:
    """Rows: colour, triangles (per sphere), method, score (JND). Stored by the code that
    computes it (``evaluation/claim_cache.memo``): the report, its claims and sections ask for
    the same tables, and a warm report computes them again only when that code changed."""
    from shadebench.renderer.registry import methods as all_methods
    from shadebench.evaluation.runner.frames import scoring_pool
    names = tuple(methods or all_methods())
    rows = []
    for i in range(0, len(names), MACH_CHUNK):  # a few methods' frames in memory at a time
        for spec, ref, prep, images in mach_images(quick, names[i:i + MACH_CHUNK], reference):
            ids = prep.raster.ids
            covered = (ids >= 0) & (ref.alpha > 0.5)
            mat = np.where(ids >= 0, prep.raster.material[np.maximum(ids, 0)], -1)
            tris = prep.triangles // len(spec.objects)
            p = pixels_per_degree(ppd, spec)
            def scores(img, ref=ref, ids=ids, covered=covered, mat=mat, p=p):
                bmap = band_map(img.astype(np.float64), ref.rgb, p, space)
                return [region_score(bmap, ids, covered, p, select=mat == ci) for ci in range(len(COLOURS))]
            # the methods' band maps on all cores (NumPy, SciPy and scikit-image release the
            # GIL), the rows in the methods' order
            for method, per_colour in zip(images, scoring_pool().map(scores, images.values())):
                for colour, score in zip(COLOURS, per_colour):
                    rows.append({"colour": colour, "triangles": tris, "method": method, "score": score})
    return pd.DataFrame(rows).sort_values(["method", "triangles", "colour"], kind="stable",
                                          ignore_index=True)


def ranking(table: pd.DataFrame, method: str = "gouraud", triangles: int | None = 80) -> list:
    """Colours by decreasing visibility for ``method`` at one density (None: mean over all)."""
    sel = table[table.method == method]
    if triangles is not None:
        sel = sel[sel.triangles == triangles]
    return list(sel.groupby("colour").score.mean().sort_values(ascending=False).index)


def density_threshold(table: pd.DataFrame, method: str = "gouraud") -> dict:
    """Per colour, the smallest tested density whose score is below one JND (None: none)."""
    out = {}
    for colour, grp in table[table.method == method].groupby("colour"):
        ok = grp[grp.score < THRESHOLD_JND].triangles
        out[colour] = int(ok.min()) if len(ok) else None
    return out


@stored("mach-flip")
def flip_agreement(quick: bool = False, methods=("flat", "gouraud", "phong")) -> dict:
    """Spearman correlation between the Mach score and the mean FLIP error (LDR) of each
    (colour, density, method) sphere region (stored like :func:`mach_table`)."""
    from scipy.stats import spearmanr
    try:
        import flip_evaluator
    except ImportError:
        return {"spearman": None, "points": 0, "note": "flip-evaluator not installed"}
    table = mach_table(quick)
    mach, flipv = [], []
    for spec, ref, prep, images in mach_images(quick, tuple(methods)):
        ids = prep.raster.ids
        mat = np.where(ids >= 0, prep.raster.material[np.maximum(ids, 0)], -1)
        tris = prep.triangles // len(spec.objects)
        for method in methods:
            fmap, _, _ = flip_evaluator.evaluate(np.clip(ref.rgb, 0, 1).astype(np.float32),
                                                 np.clip(images[method], 0, 1).astype(np.float32),
                                                 "LDR", applyMagma=False)
            fmap = np.asarray(fmap)
            for ci, colour in enumerate(COLOURS):
                sel = mat == ci
                row = table[(table.colour == colour) & (table.triangles == tris) & (table.method == method)]
                mach.append(float(row.score.iloc[0]))
                flipv.append(float(fmap[sel].mean()))
    rho = spearmanr(mach, flipv).statistic
    return {"spearman": round(float(rho), 3), "points": len(mach),
            "note": "per (colour, density, method) sphere: Mach score vs mean FLIP"}
