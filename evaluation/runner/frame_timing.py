"""The main table's timing: on each scene, the shading pass of every method being scored and
of the baseline ``phong``, and the scene's raster pass, timed by the measurement engine
(:mod:`evaluation.timing.engine`) in the report's timing processes, in random order, until
each ratio ``t(phong) / t(method)`` is decided against the threshold a claim reads it with
(READINGS.md R3), or is known to :data:`TABLE_PRECISION` when only a table reads it.

A comparison is the pairs the scored methods name: scoring one new method times it against
``phong`` (and the calibration job) alone, and leaves every other record as it is. Each
record keeps its own run's rounds and those of its baseline in the same run
(``baseline_times_ms``), so a ratio is always of one run (:func:`runner.records.speedup`).

Record fields (``time_ms`` is the engine's per-job figure: the geometric mean over the
processes of each process's median, with its Student-t interval over the processes):
``time_ms``, ``time_ms_low``, ``time_ms_high``, ``times_ms`` (per process, the rounds the
estimates rest on, ms), ``baseline``, ``baseline_times_ms``, ``speedup`` / ``speedup_low`` /
``speedup_high`` (against ``baseline``, the engine's estimate at its look level), ``rounds``
(per process), ``timing_processes``, ``timing_run``, ``timed_at``, ``timing_seed``,
``timing_stopped`` (``decided`` / ``budget`` / ``last look``), ``timing_target``
(``{"threshold": T}`` or ``{"precision": p}``: what the pair was timed to), ``timing_noise``
(the worst process's calibration IQR / median), ``timing_disturbed``, ``timing_dropped``
(rounds left out as disturbed) and ``first_call_ms`` (compile or cache load and one call,
untimed).
"""
from __future__ import annotations

import functools
import time
import uuid

import numpy as np


BASELINE = "phong"
GL_BASELINE = "glsl-phong"  # a GLSL method's baseline: the suite's GLSL Phong on the same device
NUMBA_VENUE = "shadebench (Numba, 1 thread)"
RASTER = "raster pass"
TABLE_PRECISION = 0.05  # half-width of a table's ratio interval, relative (+-5 %)

NAN = float("nan")


def method_ref(m) -> tuple:
    """What a timing process needs to load method ``m``: its name (registered, ``module:fn``
    or ``file.py:fn``), its parameters, and the method itself by value (cloudpickle) for one
    the timing process cannot find by name (defined in a notebook's ``__main__``, or
    registered while this process ran)."""
    import cloudpickle
    try:
        blob = cloudpickle.dumps(m)
    except Exception:  # noqa: BLE001 - then only its name reaches the timing processes
        blob = None
    return m.name, tuple(sorted(m.params.items())), blob


def load_method(ref: tuple):
    """The method of :func:`method_ref` in a timing process: by name, else by value."""
    import pickle
    from shadebench.renderer.registry import RegistryError, get_method
    name, params, blob = ref
    try:
        m = get_method(name)
    except RegistryError:
        if blob is None:
            raise
        m = pickle.loads(blob)
    return m.with_params(**dict(params))


def frame_jobs(spec, refs: tuple) -> dict:
    """The builder run in each timing process: the scene's raster pass and, per method
    ``(label, (name, params))``, one shading pass of the prepared scene into one frame buffer
    shared by all of them. A method the process cannot load is reported by the engine as a
    failed job."""
    from shadebench.evaluation.runner.prepared import prepare
    from shadebench.renderer.scene_arrays import prepare_raster
    prep = prepare(spec)
    out = np.zeros((prep.raster.height, prep.raster.width, 3))
    jobs = {RASTER: functools.partial(prepare_raster, prep.scene)}
    for label, ref in refs:
        try:
            m = load_method(ref)
        except Exception as e:  # noqa: BLE001 - the engine records it as this job's failure
            jobs[label] = functools.partial(unloadable, f"the timing process cannot load {ref[0]!r}: {e}")
            continue
        if is_gl(m):  # its draw and GLSL Phong's on one GL context of this process
            jobs.update(m.shade.gl_jobs(prep.scene, label, GL_BASELINE))
            continue
        jobs[label] = functools.partial(m.shade, prep.scene, prep.raster, out, **m.params)
    return jobs


def is_gl(m) -> bool:
    """Whether method ``m`` runs on a GL device (a GLSL method, :mod:`renderer.glsl_method`):
    timed against :data:`GL_BASELINE` there, not against ``phong``."""
    return callable(getattr(m.shade, "gl_jobs", None))


def unloadable(why: str):
    """A job standing in for a method a timing process cannot load: it raises ``why``."""
    raise RuntimeError(why)


def time_frames(methods, prep, first_call_ms: dict, targets: dict | None = None, budget_s: float = 12.0,
                log=None) -> dict:
    """Per method label the :data:`TIME_FIELDS` of one engine run on ``prep``'s scene (the
    methods, ``phong`` and the raster pass), or ``{"failure": reason}`` for a job the timing
    processes could not run; ``"raster pass"``: the raster pass's ``time_ms``. ``targets``:
    ``{label: T}`` of the ratios a claim decides (timed until decided against T and 1); every
    other ratio against ``phong`` is timed to :data:`TABLE_PRECISION`."""
    from shadebench.evaluation.timing.engine import CALIBRATION, Comparison, Pair, run, seed_of
    from shadebench.evaluation.timing.pool import shared_pool
    from shadebench.renderer.registry import get_method
    targets = targets or {}
    methods = list(methods)
    if BASELINE not in {m.label for m in methods}:
        methods.append(get_method(BASELINE))
    refs = tuple((m.label, method_ref(m)) for m in methods)
    gl = {m.label: m for m in methods if is_gl(m)}
    pairs = tuple(Pair(GL_BASELINE if m.label in gl else BASELINE, m.label, threshold=targets.get(m.label),
                       precision=None if m.label in targets else TABLE_PRECISION)
                  for m in methods if m.label != BASELINE)
    if not pairs:  # phong alone: its own time to the table's precision
        pairs = (Pair(RASTER, BASELINE, precision=TABLE_PRECISION),)
    name = f"frames {prep.spec.name} {prep.spec.hash[:8]}"
    comp = Comparison(name, "shadebench.evaluation.runner.frame_timing:frame_jobs",
                      (prep.spec, refs), pairs, warmup=1, budget_s=budget_s)
    from shadebench.core.progress import progress
    from shadebench.evaluation.timing.engine import LOOKS
    pool = shared_pool()
    seed = seed_of(name, tuple(label for label, _ in refs))
    fresh = [m.label for m in methods if m.label != BASELINE or len(methods) == 1]
    if log:
        what = ", ".join(fresh) if len(fresh) <= 4 else f"{len(fresh)} methods"
        against = " and ".join(sorted({pair.baseline for pair in pairs if pair.method in fresh} or {BASELINE}))
        log(f"[timing] {prep.spec.name}: {what} against {against}, {pool.size} processes,"
            f" {LOOKS[0]}-{LOOKS[-1]} rounds each in random order, until "
            + ("decided" if targets else f"known to ±{100 * TABLE_PRECISION:.0f} %")
            + f" (budget {budget_s:g} s)")
    with progress(total=LOOKS[-1] * pool.size, desc=f"timing {len(fresh)} method(s) on {prep.spec.name}",
                  unit="rounds") as bar:
        try:
            res = run(comp, pool, seed=seed, on_round=bar.update)
        finally:
            pool.drop(comp)
    common, kept_ms, level = run_fields(res, prep.spec.hash, seed)
    stats = {}
    for label, _ in refs + ((RASTER, None),):
        if label in res.failures:
            stats[label] = {"failure": f"the timing processes could not run it: {res.failures[label]}"}
            continue
        base = GL_BASELINE if label in gl else BASELINE
        est = res.estimates.get((base, label))
        target = ({"threshold": targets[label]} if label in targets else
                  {"precision": TABLE_PRECISION} if label not in (BASELINE, RASTER) else None)
        stats[label] = {**job_fields([kept_ms[p][label] for p in range(len(kept_ms))], level),
                        **common, "baseline": base,
                        "baseline_times_ms": [kept_ms[p].get(base, []) for p in range(len(kept_ms))],
                        "timing_venue": gl[label].shade.venue(prep.scene) if label in gl else NUMBA_VENUE,
                        "speedup": est.value if est else (1.0 if label == BASELINE else NAN),
                        "speedup_low": est.low if est else NAN, "speedup_high": est.high if est else NAN,
                        "timing_target": target, "first_call_ms": first_call_ms.get(label, NAN)}
    stats.pop(CALIBRATION, None)
    stats.pop(GL_BASELINE, None)
    return stats


def run_fields(res, scene_hash: str, seed: int, looks: tuple | None = None) -> tuple[dict, list, float]:
    """What every record timed in the engine's run ``res`` shares (``timing_processes``,
    ``timing_run`` (a new id, registered in :data:`evaluation.timing.TIMED_HERE`), ``timed_at``,
    ``timing_seed``, ``timing_stopped``, ``timing_noise``: the worst process's calibration
    spread, ``timing_disturbed``, ``timing_dropped``), per process each job's kept rounds in
    ms, and the confidence level of the run's looks (``looks``: the engine's by default)."""
    from shadebench.evaluation.timing import TIMED_HERE
    from shadebench.evaluation.timing.engine import LOOKS, look_level
    run_id = f"{scene_hash[:8]}-{uuid.uuid4().hex[:8]}"
    TIMED_HERE.add(run_id)
    kept_ms = [{n: [1e3 * float(x) for x in v] for n, v in res.kept_times(p).items()} for p in range(len(res.times))]
    common = {"timing_processes": len(res.times), "timing_run": run_id,
              "timed_at": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "timing_seed": seed,
              "timing_stopped": res.stopped, "timing_noise": max((x for x in res.noise if x == x), default=NAN),
              "timing_disturbed": res.disturbed, "timing_dropped": int(sum(res.dropped))}
    return common, kept_ms, look_level(looks or LOOKS)


def job_fields(ms: list, level: float) -> dict:
    """A job's time fields from its kept rounds per process ``ms``: ``time_ms`` with its interval
    (:func:`evaluation.timing.engine.job_estimate` at ``level``), ``times_ms``, ``rounds``."""
    from shadebench.evaluation.timing.engine import job_estimate
    t = job_estimate(ms, level)
    return {"time_ms": t.value, "time_ms_low": t.low, "time_ms_high": t.high, "times_ms": ms,
            "rounds": min((len(v) for v in ms), default=0)}
