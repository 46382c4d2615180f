"""The conformance suite as a public function (scikit-learn's ``check_estimator`` model): the
checks every registered method passes, for a plug-in author to run on their own method.

A ``frame`` method, on every corpus scene it applies to (``needs``):

- ``writes-only-out``: it writes nothing but its frame buffer: every array of ``scene`` and
  ``raster`` is as it was (:mod:`shadebench.evaluation.runner.isolation`; restored after);
- ``covered-only``: it writes no pixel outside its triangles' coverage;
- ``all-covered``: it leaves no covered pixel unwritten;
- ``finite``: no NaN or infinity reaches a pixel;
- ``non-negative``: no negative radiance;
- ``deterministic``: two calls give the same image, bit for bit;
- ``within-bound``: its NMSE against the ``local`` reference is at most its declared
  ``nmse_bound``, the bound it is designed to meet (skipped when it declares none);
- ``within-measured-bound``: its NMSE on this scene is at most the regression bound measured
  for it (:mod:`shadebench.renderer.bounds`: 1.5 times a measured run's NMSE, floored at
  float rounding), so that doubling its error on any one scene fails (skipped, saying so,
  for a method or scene the bounds file does not cover, e.g. a plug-in).

On a textured scene a method that ignores textures runs every check but the two bounds (its
NMSE there is the texture it does not draw, not its own error).

A ``primitive`` method, on every primitive set it can draw: ``finite``, ``in-range`` (every
value in [0, 1]), ``in-image`` (every fragment inside the set's resolution), ``drew``
(at least one fragment), ``deterministic`` and ``within-measured-bound`` (its RMS coverage
error against the exact coverage at most its measured regression bound).

Each check is one function of a trial (the method run twice on one scene, once for all the
checks), named in :data:`FRAME_CHECKS` and :data:`PRIMITIVE_CHECKS`. :func:`check` raises
:class:`ConformanceError` listing every failed check (or returns the table of findings with
``raise_on_failure=False``). For a test suite, :func:`parametrize_with_checks` makes one
pytest item per (method, check), with ``expected_failed_checks`` marked as strict expected
failures, and :func:`assert_check` runs one; ``tests/test_conformance.py`` runs them on every
registered method, frame and primitive.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shadebench.evaluation.runner.frames import SENTINEL  # a value no method writes

__all__ = ["Finding", "ConformanceError", "FRAME_CHECKS", "PRIMITIVE_CHECKS", "check", "check_frame",
           "check_primitive", "run_check", "assert_check", "parametrize_with_checks"]



@dataclass(frozen=True)
class Finding:
    """One check of one method on one scene: ``passed`` is True, False, or None (skipped)."""
    method: str
    scene: str
    check: str
    passed: bool | None
    message: str = ""


class ConformanceError(AssertionError):
    """A method failed one or more conformance checks (``.findings`` has them all)."""

    def __init__(self, findings):
        self.findings = list(findings)
        failed = [f for f in self.findings if f.passed is False]
        super().__init__(f"{len(failed)} conformance check(s) failed:\n" + "\n".join(
            f"  {f.method} on {f.scene}: {f.check}: {f.message}" for f in failed))


def _shade(method, prep) -> np.ndarray:
    out = np.full((prep.raster.height, prep.raster.width, 3), SENTINEL)
    method.shade(prep.scene, prep.raster, out, **method.params)
    return out


@dataclass
class FrameTrial:
    """What the frame checks read of one method on one prepared scene: two calls' images
    (``a``, ``b``; ``a``'s background set to 0), the shared arrays a call wrote, the reason
    the method does not apply there (``skip``), and its NMSE against the ``local`` reference
    (computed on first use)."""
    method: object
    prep: object
    quick: bool
    reference: object = None
    a: np.ndarray | None = None
    b: np.ndarray | None = None
    wrote: list = None
    raised: str | None = None
    skip: str | None = None
    unwritten: int = 0
    outside: bool = False
    _nmse: float | None = None

    @property
    def covered(self):
        return self.prep.raster.ids >= 0

    def nmse(self) -> float:
        if self._nmse is None:
            from shadebench.evaluation.metrics import score_image
            from shadebench.references.render import render_reference
            ref = self.reference if self.reference is not None else render_reference(self.prep.spec)
            self._nmse = score_image(self.a, ref.rgb, ref.alpha, self.prep.raster.ids, with_ssim=False)["nmse"]
        return self._nmse


def frame_trial(method, prep, reference=None, quick: bool | None = None) -> FrameTrial:
    """Call ``method`` twice on ``prep`` under the isolation guard (the shared arrays
    restored if it wrote them): the :class:`FrameTrial` every frame check reads."""
    from shadebench.evaluation.runner.isolation import Guarded
    if quick is None:
        quick = prep.spec.resolution[0] <= 128
    t = FrameTrial(method, prep, quick, reference, skip=method.applicable(prep.spec))
    shared = Guarded(prep)
    try:
        t.a = _shade(method, prep)
        t.b = _shade(method, prep)
    except Exception as e:  # noqa: BLE001 - a raising method fails its checks, named
        t.raised = f"raised {type(e).__name__}: {e}"
    finally:
        t.wrote = shared.written()
        if t.wrote:
            shared.restore()  # the next check, and the next method, read the scene as it was
    if t.a is not None:
        t.unwritten = int((t.a[t.covered] == SENTINEL).all(axis=-1).sum())
        t.outside = bool((t.a[~t.covered] != SENTINEL).any())
        t.a[~t.covered] = 0
    return t


# One function per frame check: (passed, message) or (None, why it is skipped).
def writes_only_out(t):
    """It writes nothing but its frame buffer: every array of ``scene`` and ``raster`` is as
    it was (:mod:`shadebench.evaluation.runner.isolation`; restored after)."""
    from shadebench.evaluation.runner.isolation import wrote_failure
    return not t.wrote, wrote_failure(t.wrote) if t.wrote else ""


def covered_only(t):
    """It writes no pixel outside its triangles' coverage."""
    return not t.outside, "wrote outside the covered pixels"


def all_covered(t):
    """It leaves no covered pixel unwritten."""
    return t.unwritten == 0, f"left {t.unwritten} covered pixels unshaded"


def finite(t):
    """No NaN or infinity reaches a pixel."""
    return bool(np.isfinite(t.a).all()), f"{int((~np.isfinite(t.a)).any(axis=-1).sum())} pixels NaN or infinite"


def non_negative(t):
    """No negative radiance (over the pixels it wrote)."""
    written = t.a[t.covered & (t.a != SENTINEL).any(axis=-1)]
    return bool((np.nan_to_num(written) >= 0).all()), "negative radiance"


def deterministic(t):
    """Two calls give the same image, bit for bit."""
    return np.array_equal(t.a[t.covered], t.b[t.covered], equal_nan=True), "two calls gave different images"


def within_bound(t):
    """Its NMSE against the ``local`` reference is at most its declared ``nmse_bound``, the
    bound it is designed to meet (skipped when it declares none, or where its error is not
    its own: a textured scene it does not texture)."""
    if t.skip:
        return None, t.skip
    if t.method.nmse_bound is None:
        return None, "no declared nmse_bound"
    e = t.nmse()
    return e <= t.method.nmse_bound, f"NMSE {e:.3g} > declared bound {t.method.nmse_bound:.3g}"


def within_measured_bound(t):
    """Its NMSE on this scene is at most the regression bound measured for it
    (:mod:`shadebench.renderer.bounds`: 1.5 times a measured run's NMSE, floored at float
    rounding), so that doubling its error on any one scene fails (skipped, saying so, for a
    pair the bounds file does not cover, e.g. a plug-in)."""
    from shadebench.renderer.bounds import measured_bound
    if t.skip:
        return None, t.skip
    measured = measured_bound(t.method.label, t.prep.spec.name, t.quick)
    if measured is None:
        return None, "no measured bound for this pair (python scripts/generate_bounds.py)"
    e = t.nmse()
    return e <= measured["bound"], (f"NMSE {e:.3g} > measured bound {measured['bound']:.3g}"
                                    f" (1.5 x the {measured['measured']:.3g} measured)")


FRAME_CHECKS = {"writes-only-out": writes_only_out, "covered-only": covered_only, "all-covered": all_covered,
                "finite": finite, "non-negative": non_negative, "deterministic": deterministic,
                "within-bound": within_bound, "within-measured-bound": within_measured_bound}


@dataclass
class PrimitiveTrial:
    """What the primitive checks read of one method on one primitive set: two calls'
    fragments and the set."""
    method: object
    spec: object
    prims: object
    quick: bool
    f1: object = None
    f2: object = None
    raised: str | None = None
    skip: str | None = None


def primitive_trial(method, spec, quick: bool = True) -> PrimitiveTrial:
    """Call ``method`` twice on the built set ``spec``: the :class:`PrimitiveTrial`."""
    prims = spec.build()
    t = PrimitiveTrial(method, spec, prims, quick, skip=method.applicable(spec))
    try:
        t.f1 = method.shade(prims, **method.params)
        t.f2 = method.shade(prims, **method.params)
    except Exception as e:  # noqa: BLE001
        t.raised = f"raised {type(e).__name__}: {e}"
    return t


def drew(t):
    """At least one fragment."""
    return len(t.f1.v) > 0, "no fragments"


def primitive_finite(t):
    """No NaN or infinite coverage value."""
    return bool(np.isfinite(t.f1.v).all()), f"{int((~np.isfinite(t.f1.v)).sum())} non-finite values"


def in_range(t):
    """Every coverage value in [0, 1]."""
    return bool(((t.f1.v >= -1e-9) & (t.f1.v <= 1 + 1e-9)).all()), "values outside [0, 1]"


def in_image(t):
    """Every fragment inside the set's resolution."""
    W, H = t.prims.resolution
    inside = (t.f1.x >= 0) & (t.f1.x < W) & (t.f1.y >= 0) & (t.f1.y < H)
    return bool(inside.all()), f"{int((~inside).sum())} fragments outside the image"


def primitive_deterministic(t):
    """Two calls give the same fragments, bit for bit."""
    return all(np.array_equal(getattr(t.f1, k), getattr(t.f2, k), equal_nan=True)
               for k in ("pid", "x", "y", "v")), "two calls differ"


def primitive_within_measured_bound(t):
    """Scored against the set's exact coverage (:mod:`shadebench.references.coverage`) its
    record is ``ok`` and its RMS coverage error at most the regression bound measured for it
    (skipped for a pair the bounds file does not cover)."""
    from shadebench.evaluation.runner.primitive_scores import compare
    from shadebench.references.coverage import reference_coverage
    from shadebench.renderer.bounds import measured_bound
    measured = measured_bound(t.method.label, t.spec.name, t.quick)
    if measured is None:
        return None, "no measured bound for this pair (python scripts/generate_bounds.py)"
    rec = compare(t.f1, reference_coverage(t.spec, log=lambda *_: None), t.prims,
                  list(getattr(t.f1, "unsupported", [])))
    if rec["status"] != "ok":
        return False, f"scored {rec['status']}: {rec.get('failure')}"
    e = rec["rms_coverage_error"]
    return e <= measured["bound"], f"RMS coverage error {e:.3g} > measured bound {measured['bound']:.3g}"


PRIMITIVE_CHECKS = {"drew": drew, "finite": primitive_finite, "in-range": in_range, "in-image": in_image,
                    "deterministic": primitive_deterministic, "within-measured-bound": primitive_within_measured_bound}


def _findings(trial, checks: dict, name: str, scene: str, only=None) -> list[Finding]:
    if trial.raised is not None:
        return [Finding(name, scene, "runs", False, trial.raised)]
    out = []
    for check, fn in checks.items():
        if only is not None and check not in only:
            continue
        ok, message = fn(trial)
        out.append(Finding(name, scene, check, None if ok is None else bool(ok),
                           message if not ok else ""))
    return out


def check_frame(method, prep, reference=None, quick: bool | None = None, only=None) -> list[Finding]:
    """The checks of a ``frame`` method on one prepared scene
    (:func:`shadebench.evaluation.runner.frames.prepare`), one :class:`Finding` per check of
    :data:`FRAME_CHECKS` (``only``: those named); ``reference``: its ``local`` reference
    (rendered, or read from the cache, when None and a bound applies); ``quick``: the corpus
    of the measured bounds (None: the quick one if the scene is 128 pixels wide)."""
    missing = set(method.needs) - set(prep.spec.provides)
    skip = method.applicable(prep.spec)
    if skip and missing:  # it cannot run here at all
        return [Finding(method.label, prep.spec.name, "applicable", None, skip)]
    return _findings(frame_trial(method, prep, reference, quick), FRAME_CHECKS, method.label,
                     prep.spec.name, only)


def check_primitive(method, prims_spec, scene: str | None = None, quick: bool = True, only=None) -> list[Finding]:
    """The checks of a ``primitive`` method on one primitive set (its spec), one
    :class:`Finding` per check of :data:`PRIMITIVE_CHECKS` (``only``: those named)."""
    name = scene or prims_spec.name
    why = method.applicable(prims_spec)
    if why:
        return [Finding(method.label, name, "applicable", None, why)]
    return _findings(primitive_trial(method, prims_spec, quick), PRIMITIVE_CHECKS, method.label, name, only)


def checks_of(method) -> tuple:
    """The names of the checks a method of its kind goes through."""
    from shadebench.renderer.registry import PRIMITIVE
    return tuple(PRIMITIVE_CHECKS if method.kind == PRIMITIVE else FRAME_CHECKS)


def _scenes_of(method, quick: bool) -> list:
    from shadebench.renderer.registry import PRIMITIVE
    if method.kind == PRIMITIVE:
        from shadebench.core.primitive_sets import primitive_set_names
        return list(primitive_set_names())
    from shadebench.core.corpus import scene_names
    return list(scene_names())


_TRIALS: dict = {}  # (method label, quick) -> {scene: findings}: the latest method's, for its checks


def run_check(method, check: str, *, quick: bool = True, scenes=None, prepared=None) -> list[Finding]:
    """One named check of ``method`` (a registered name or a MethodInfo) on every scene (or
    primitive set) of the corpus, or ``scenes``: its :class:`Finding` per scene (``applicable``
    where the method does not run there, ``runs`` where it raised). The method is run once per
    scene for all its checks (the latest method's findings are kept); ``prepared``: ``{scene:
    Prepared}`` already made (a test session's), else each scene is prepared here."""
    from shadebench.renderer.registry import PRIMITIVE, MethodInfo, get_method
    m = method if isinstance(method, MethodInfo) else get_method(method)
    if check not in checks_of(m):
        raise ValueError(f"unknown check {check!r} for a {m.kind} method; known: {', '.join(checks_of(m))}")
    key = (m.label, id(m.shade), bool(quick), tuple(scenes or ()))
    if key not in _TRIALS:
        _TRIALS.clear()
        found = {}
        for n in scenes or _scenes_of(m, quick):
            if m.kind == PRIMITIVE:
                from shadebench.core.primitive_sets import get_primitive_set
                found[n] = check_primitive(m, get_primitive_set(n, quick), n, quick)
            else:
                from shadebench.core.corpus import get_scene
                from shadebench.evaluation.runner.frames import prepare
                prep = prepared[n] if prepared and n in prepared else prepare(get_scene(n, quick))
                found[n] = check_frame(m, prep, quick=quick)
        _TRIALS[key] = found
    out = []
    for n, findings in _TRIALS[key].items():
        hit = [f for f in findings if f.check in (check, "applicable", "runs")]
        out += hit[:1]
    return out


def parametrize_with_checks(methods, *, expected_failed_checks=None):
    """A ``pytest.mark.parametrize`` over ``("method", "check")``: one test item per check of
    each method (frame or primitive; scikit-learn's model). ``expected_failed_checks``:
    ``{method: {check: reason}}`` (or a callable of the method name giving that dict), items
    marked ``xfail(strict=True)`` with the reason, so that a check that starts passing is
    reported too. Each method's items share one xdist group, so that it runs once per scene
    for all its checks. Use with :func:`assert_check`."""
    import pytest

    from shadebench.renderer.registry import MethodInfo, get_method
    params = []
    for method in methods:
        m = method if isinstance(method, MethodInfo) else get_method(method)
        expected = (expected_failed_checks(m.label) if callable(expected_failed_checks)
                    else (expected_failed_checks or {}).get(m.label, {})) or {}
        for check in checks_of(m):
            marks = [pytest.mark.xdist_group(f"conformance-{m.label}")]
            if check in expected:
                marks.append(pytest.mark.xfail(reason=expected[check], strict=True))
            params.append(pytest.param(m.label, check, id=f"{m.label}-{check}", marks=marks))
    return pytest.mark.parametrize("method,check", params)


def assert_check(method, check: str, *, quick: bool = True, scenes=None, prepared=None) -> list[Finding]:
    """:func:`run_check`, raising :class:`ConformanceError` when it fails on any scene
    (``runs``: the method raised there); returns the findings."""
    found = run_check(method, check, quick=quick, scenes=scenes, prepared=prepared)
    if any(f.passed is False for f in found):
        raise ConformanceError(found)
    return found


def check(method, scenes=None, *, quick: bool = True, raise_on_failure: bool = True):
    """Run the conformance suite on one method.

    Parameters
    ----------
    method : str or MethodInfo
        A registered name, ``module:function``, ``path/file.py:function``, or a
        :class:`~shadebench.renderer.registry.MethodInfo`.
    scenes : list of str, optional
        Scenes (or primitive sets) to check on (default: the whole corpus of its kind).
    quick : bool
        The quick 128x128 corpus (default), as the test suite.
    raise_on_failure : bool
        Raise :class:`ConformanceError` when any check fails.

    Returns
    -------
    pandas.DataFrame
        One row per (scene, check): ``method, scene, check, passed`` (True, False or None
        for skipped) and ``message``.

    Examples
    --------
    >>> import shadebench
    >>> df = shadebench.conformance.check("phong", scenes=["sphere-low"])
    >>> sorted(df.check)[:3], bool(df.passed.all())
    (['all-covered', 'covered-only', 'deterministic'], True)
    """
    import pandas as pd

    from shadebench.renderer.registry import PRIMITIVE, MethodInfo, get_method
    m = method if isinstance(method, MethodInfo) else get_method(method)
    findings = []
    if m.kind == PRIMITIVE:
        from shadebench.core.primitive_sets import get_primitive_set, primitive_set_names
        for n in scenes or primitive_set_names():
            findings += check_primitive(m, get_primitive_set(n, quick), n, quick)
    else:
        from shadebench.core.corpus import get_scene, scene_names
        from shadebench.evaluation.runner.frames import prepare
        for n in scenes or scene_names():
            findings += check_frame(m, prepare(get_scene(n, quick)), quick=quick)
    if raise_on_failure and any(f.passed is False for f in findings):
        raise ConformanceError(findings)
    return pd.DataFrame([f.__dict__ for f in findings])
