"""Speed of the diffuse and the specular term alone along real spans: the classic term (a
square root and a division per pixel) against S3's "two points at once" (thesis method
``S3``, claim ``C-S3b``: "diffuse and specular terms 1.83x and 1.71x faster"; READINGS.md
row C-S3b: two parts, the diffuse term alone and the specular term alone, float64, one
thread; the whole shading pass is context).

The loops are :mod:`renderer.shading.term_kernels`' (``classic_diffuse_spans``,
``s3_diffuse_spans``, ``classic_specular_spans``, ``s3_specular_spans``), run over every
non-empty span of a scene's raster pass (:func:`evaluation.benchmarks.specular_speed.span_end_normals`,
the end normals the normals-only venue uses, perspective-correct and unit).

The vectors, one per scene, fixed (:func:`term_vectors`): the scene's centre ``C`` is the
centre of the bounding box of its triangles; ``L`` is the unit direction from ``C`` to the
first light (a directional light's own direction towards the light); ``V`` the unit
direction from ``C`` to the camera; ``H = (L + V) / |L + V|``; the exponent ``n`` is the first
object's material's. The specular term is Blinn's ``(N.H)^n`` whatever the material's model:
S3's form needs one fixed vector per span.

Timing: one job per (term, variant, scene), e.g. ``("diffuse", "classic", "sphere-med")``; a
timed call runs ``reps`` passes over the scene's spans inside compiled code (no
interpreter between passes), ``reps`` calibrated per (term, scene) in each process on the
classic job to about :data:`CALL_S` and used for both variants. The jobs are timed by the
measurement engine (:func:`evaluation.benchmarks.venue.venue_runs`: the report's timing
processes, every round a new random order) until every classic / S3 ratio per (term, scene) is
known to +-:data:`TERM_PRECISION` or the budget is spent (``attrs["converged"]``); ``rounds``
and ``processes`` are kept for the cache key, the engine sets both.
"""
from __future__ import annotations

import functools

import numba
import numpy as np
import pandas as pd

from shadebench.evaluation.benchmarks.specular_speed import _worst, span_end_normals
from shadebench.evaluation.benchmarks.venue import calibrate_reps
from shadebench.evaluation.runner.frames import scaled_budget_s
from shadebench.evaluation.stored import stored
from shadebench.evaluation.timing.engine import job_estimate, look_level
from shadebench.renderer.shading import term_kernels as K

TERM_SCENES = ("sphere-med", "bumpy", "torus")
TERMS = ("diffuse", "specular")
VARIANTS = ("classic", "s3")
TERM_ROUNDS = 15            # kept for the stored benchmark's key; the engine sets the rounds
TERM_PROCESSES = (5, 10)    # kept for the stored benchmark's key; the engine sets the processes
TERM_PRECISION = 0.03       # target half-width of every classic / S3 ratio over the processes
CALL_S = 0.004              # seconds per timed call (reps passes), calibrated per process

_jit = numba.njit(cache=True, error_model="numpy")


# ``reps`` passes of each loop in compiled code: no dispatcher call between the passes (for a
# quick scene's few thousand pixels that overhead is a tenth of a pass)
@_jit
def _classic_diffuse_passes(nl, nr, m, L, n, out, reps):
    acc = 0.0
    for _ in range(reps):
        acc += K.classic_diffuse_spans(nl, nr, m, L, out)
    return acc


@_jit
def _s3_diffuse_passes(nl, nr, m, L, n, out, reps):
    acc = 0.0
    for _ in range(reps):
        acc += K.s3_diffuse_spans(nl, nr, m, L, out)
    return acc


@_jit
def _classic_specular_passes(nl, nr, m, H, n, out, reps):
    acc = 0.0
    for _ in range(reps):
        acc += K.classic_specular_spans(nl, nr, m, H, n, out)
    return acc


@_jit
def _s3_specular_passes(nl, nr, m, H, n, out, reps):
    acc = 0.0
    for _ in range(reps):
        acc += K.s3_specular_spans(nl, nr, m, H, n, out)
    return acc


PASSES = {("diffuse", "classic"): _classic_diffuse_passes, ("diffuse", "s3"): _s3_diffuse_passes,
          ("specular", "classic"): _classic_specular_passes, ("specular", "s3"): _s3_specular_passes}


def _unit(v) -> np.ndarray:
    v = np.asarray(v, np.float64)
    return v / np.linalg.norm(v)


def term_vectors(prep) -> tuple[np.ndarray, np.ndarray, float]:
    """(L, H, n) of a prepared scene (see the module docstring): ``L`` from the centre of the
    triangles' bounding box to the first light, ``H`` halfway between it and the direction to
    the camera, ``n`` the first material's exponent."""
    sc = prep.scene
    corners = sc.positions.reshape(-1, 3)
    centre = 0.5 * (corners.min(axis=0) + corners.max(axis=0))
    from shadebench.renderer.scene_arrays import LIGHT_CODES
    if sc.light_kind[0] == LIGHT_CODES["directional"]:
        light = _unit(sc.light_vec[0])  # already the unit direction towards the light
    else:
        light = _unit(sc.light_vec[0] - centre)
    view = _unit(np.asarray(sc.eye, np.float64) - centre)
    return light, _unit(light + view), float(sc.mat_n[0])


def _term_jobs(scenes, quick: bool):
    """(jobs, reps, info): one job per (term, variant, scene), a call of ``reps[(term, scene)]``
    passes of the compiled span loop over every span of the scene; ``info[scene]`` its span
    and pixel counts and vectors."""
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import prepare
    jobs, reps, info = {}, {}, {}
    for scene in scenes:
        prep = prepare(get_scene(scene, quick))
        nl, nr, ms = span_end_normals(prep)
        nl, nr = np.ascontiguousarray(nl, np.float64), np.ascontiguousarray(nr, np.float64)
        ms = np.ascontiguousarray(ms, np.int64)
        light, half, n = term_vectors(prep)
        out = np.zeros(int(ms.max()) + 1)
        info[scene] = {"spans": int(len(ms)), "pixels": int((ms + 1).sum()), "L": light.tolist(),
                       "H": half.tolist(), "n": n}
        for term in TERMS:
            vec = light if term == "diffuse" else half
            runs = {v: (lambda r, f=PASSES[term, v], vec=vec: f(nl, nr, ms, vec, n, out, r))
                    for v in VARIANTS}
            for v in VARIANTS:
                runs[v](1)  # compile / load before calibrating
            reps[term, scene] = calibrate_reps(runs["classic"], CALL_S)
            for v in VARIANTS:
                jobs[(term, v, scene)] = (lambda run=runs[v], k=reps[term, scene]: run(k))
    return jobs, reps, info


def term_jobs(scenes: tuple, quick: bool) -> dict:
    """The term venue's builder (run in each timing process): the jobs of :func:`_term_jobs`,
    each with ``units`` = its passes per call, so the engine reports seconds per pass."""
    jobs, reps, _ = _term_jobs(tuple(scenes), quick)
    out = {}
    for key, job in jobs.items():
        out[key] = functools.partial(job)
        out[key].units = reps[key[0], key[2]]
    return out


def term_info(scenes: tuple, quick: bool) -> dict:
    """Per scene: its span and pixel counts and the vectors L, H and the exponent n."""
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import prepare
    info = {}
    for scene in scenes:
        prep = prepare(get_scene(scene, quick))
        ms = span_end_normals(prep)[2]
        light, half, n = term_vectors(prep)
        info[scene] = {"spans": int(len(ms)), "pixels": int((ms + 1).sum()), "L": light.tolist(),
                       "H": half.tolist(), "n": n}
    return info


def _pairs(scenes):
    return [((term, "classic", s), (term, "s3", s)) for term in TERMS for s in scenes]


@functools.lru_cache(maxsize=4)
@stored("term-benchmark")
def term_benchmark(scenes: tuple = TERM_SCENES, quick: bool = False, rounds: int = TERM_ROUNDS,
                   processes: tuple = TERM_PROCESSES, thresholds: tuple = ()) -> pd.DataFrame:
    """ns per pixel of the diffuse and the specular term, classic and S3, over the real spans
    of each scene (C-S3b's deciding venue), float64, one thread.

    One row per job: ``term`` ("diffuse", "specular"), ``variant`` ("classic", "s3"),
    ``scene``, ``ns`` (ns per pixel, the engine's per-job figure: the geometric mean over the
    processes of each process's median), ``ns_low`` / ``ns_high`` (its 95 % Student-t
    interval over the processes), ``runs_s`` (per process, the
    seconds per pass over the scene's spans of each round: for ratio intervals,
    :func:`term_ratio`), ``timing_noise`` (the worst calibration noise of the processes).
    ``attrs``: ``processes``, ``rounds``, ``pixels`` and ``spans`` (per scene), ``vectors``
    (per scene: L, H, n), ``converged``, ``timing`` (the engine run's description), ``seed``,
    ``failures``. ``rounds`` and ``processes`` (arguments) are kept for the cache key; the
    engine sets both."""
    from shadebench.evaluation.benchmarks.venue import venue_runs
    scenes = tuple(scenes)
    info = term_info(scenes, bool(quick))
    from shadebench.evaluation.timing.engine import Figure
    # ``thresholds``: (term, T) of the summed classic / S3 ratios verdicts read: timing stops
    # when they are decided; without, every (term, scene) ratio is timed to the precision
    figures = tuple(Figure(term, tuple(((term, "classic", s), (term, "s3", s)) for s in scenes), "sum", float(t))
                    for term, t in thresholds)
    runs, res = venue_runs("terms", "shadebench.evaluation.benchmarks.terms:term_jobs", (scenes, bool(quick)),
                           [] if figures else _pairs(scenes), TERM_PRECISION, scaled_budget_s(15.0),
                           figures=figures)
    converged = res.stopped == "decided"
    first = {"info": info}
    rows = []
    for scene in scenes:
        px = first["info"][scene]["pixels"]
        for term in TERMS:
            for variant in VARIANTS:
                key = (term, variant, scene)
                per_process = [list(r["times"][key]) for r in runs]
                med, lo, hi = job_estimate([list(np.asarray(p) / px * 1e9) for p in per_process], look_level()).as_tuple()
                rows.append({"term": term, "variant": variant, "scene": scene, "ns": med,
                             "ns_low": lo, "ns_high": hi, "runs_s": per_process,
                             "timing_noise": _worst([r["noise"] for r in runs])})
    df = pd.DataFrame(rows)
    df.attrs.update(processes=len(runs), rounds=len(rows[0]["runs_s"][0]) if rows else 0,
                    converged=bool(converged), timing=res.describe(), seed=res.seed,
                    pixels={s: first["info"][s]["pixels"] for s in scenes},
                    spans={s: first["info"][s]["spans"] for s in scenes},
                    vectors={s: {k: first["info"][s][k] for k in ("L", "H", "n")} for s in scenes},
                    failures=sorted(f"{k}: {v}" for k, v in res.failures.items()))
    return df


def term_ratio(df: pd.DataFrame, term: str, scene: str | None = None) -> tuple[float, float, float]:
    """classic / S3 time of ``term`` with its interval, the engine's estimator over the
    processes (:mod:`evaluation.timing.engine`). ``scene`` None: the times summed over the
    frame's scenes (READINGS.md R6's "average triangle": every scene's jobs share each round
    of a process, so a round's times are summed across the scenes first)."""
    from shadebench.evaluation.timing.engine import estimate_over, look_level
    scenes = [scene] if scene is not None else list(dict.fromkeys(df.scene))
    groups = []
    for s in scenes:
        sel = df[(df.term == term) & (df.scene == s)].set_index("variant")
        if sel.empty:
            raise KeyError(f"no {term} rows for scene {s!r}")
        groups.append(list(zip(sel.runs_s["classic"], sel.runs_s["s3"])))
    return estimate_over(groups, "sum", look_level()).as_tuple()
