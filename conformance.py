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
(at least one fragment) and ``deterministic``.

:func:`check` raises :class:`ConformanceError` listing every failed check (or returns the
table of findings with ``raise_on_failure=False``); ``tests/test_conformance.py`` runs the
same checks on every registered method and scene.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shadebench.evaluation.runner.frames import SENTINEL  # a value no method writes

__all__ = ["Finding", "ConformanceError", "check", "check_frame", "check_primitive"]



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


def check_frame(method, prep, reference=None, quick: bool | None = None) -> list[Finding]:
    """The checks of a ``frame`` method on one prepared scene
    (:func:`shadebench.evaluation.runner.frames.prepare`); ``reference``: its ``local``
    reference (rendered, or read from the cache, when None and a bound applies); ``quick``:
    the corpus of the measured bounds (None: the quick one if the scene is 128 pixels wide)."""
    from shadebench.renderer.bounds import measured_bound
    name, scene = method.label, prep.spec.name
    skip = method.applicable(prep.spec)
    missing = set(method.needs) - set(prep.spec.provides)
    if skip and missing:  # it cannot run here at all
        return [Finding(name, scene, "applicable", None, skip)]
    if quick is None:
        quick = prep.spec.resolution[0] <= 128

    def finding(check, ok, message):
        return Finding(name, scene, check, bool(ok), "" if ok else message)

    from shadebench.evaluation.runner.isolation import Guarded, wrote_failure
    shared = Guarded(prep)
    try:
        a = _shade(method, prep)
        b = _shade(method, prep)
    except Exception as e:  # noqa: BLE001 - a raising method fails its checks, named
        return [Finding(name, scene, "runs", False, f"raised {type(e).__name__}: {e}")]
    finally:
        wrote = shared.written()
        if wrote:
            shared.restore()  # the next check, and the next method, read the scene as it was
    covered = prep.raster.ids >= 0
    out = [finding("writes-only-out", not wrote, wrote_failure(wrote) if wrote else ""),
           finding("covered-only", (a[~covered] == SENTINEL).all(), "wrote outside the covered pixels"),
           finding("all-covered", (a[covered] != SENTINEL).all(axis=-1).all(),
                   f"left {int((a[covered] == SENTINEL).all(axis=-1).sum())} covered pixels unshaded")]
    a[~covered] = 0
    written = a[covered & (a != SENTINEL).any(axis=-1)]  # unwritten pixels: all-covered's finding
    out.append(finding("finite", np.isfinite(a).all(),
                       f"{int((~np.isfinite(a)).any(axis=-1).sum())} pixels NaN or infinite"))
    out.append(finding("non-negative", (np.nan_to_num(written) >= 0).all(), "negative radiance"))
    out.append(finding("deterministic", np.array_equal(a[covered], b[covered], equal_nan=True),
                       "two calls gave different images"))
    if skip:  # runs, but its error here is not its own (a textured scene it does not texture)
        return out + [Finding(name, scene, c, None, skip) for c in ("within-bound", "within-measured-bound")]
    measured = measured_bound(name, scene, quick)
    nmse = None
    if method.nmse_bound is not None or measured is not None:
        from shadebench.evaluation.metrics import score_image
        from shadebench.references.render import render_reference
        ref = reference if reference is not None else render_reference(prep.spec)
        nmse = score_image(a, ref.rgb, ref.alpha, prep.raster.ids, with_ssim=False)["nmse"]
    if method.nmse_bound is None:
        out.append(Finding(name, scene, "within-bound", None, "no declared nmse_bound"))
    else:
        out.append(finding("within-bound", nmse <= method.nmse_bound,
                           f"NMSE {nmse:.3g} > declared bound {method.nmse_bound:.3g}"))
    if measured is None:
        out.append(Finding(name, scene, "within-measured-bound", None,
                           "no measured bound for this pair (python scripts/generate_bounds.py)"))
    else:
        out.append(finding("within-measured-bound", nmse <= measured["bound"],
                           f"NMSE {nmse:.3g} > measured bound {measured['bound']:.3g}"
                           f" (1.5 x the {measured['measured']:.3g} measured)"))
    return out


def check_primitive(method, prims, scene: str) -> list[Finding]:
    """The checks of a ``primitive`` method on one built primitive set."""
    name = method.label

    def finding(check, ok, message):
        return Finding(name, scene, check, bool(ok), "" if ok else message)

    try:
        f1 = method.shade(prims, **method.params)
        f2 = method.shade(prims, **method.params)
    except Exception as e:  # noqa: BLE001
        return [Finding(name, scene, "runs", False, f"raised {type(e).__name__}: {e}")]
    W, H = prims.resolution
    inside = (f1.x >= 0) & (f1.x < W) & (f1.y >= 0) & (f1.y < H)
    return [finding("drew", len(f1.v) > 0, "no fragments"),
            finding("finite", np.isfinite(f1.v).all(), f"{int((~np.isfinite(f1.v)).sum())} non-finite values"),
            finding("in-range", ((f1.v >= -1e-9) & (f1.v <= 1 + 1e-9)).all(), "values outside [0, 1]"),
            finding("in-image", inside.all(), f"{int((~inside).sum())} fragments outside the image"),
            finding("deterministic", all(np.array_equal(getattr(f1, k), getattr(f2, k), equal_nan=True)
                                         for k in ("pid", "x", "y", "v")), "two calls differ")]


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
        from shadebench.core.primitives import get_primitive_set, primitive_set_names
        for n in scenes or primitive_set_names():
            spec = get_primitive_set(n, quick)
            why = m.applicable(spec)
            findings += ([Finding(m.label, n, "applicable", None, why)] if why
                         else check_primitive(m, spec.build(), n))
    else:
        from shadebench.core.corpus import get_scene, scene_names
        from shadebench.evaluation.runner.frames import prepare
        for n in scenes or scene_names():
            findings += check_frame(m, prepare(get_scene(n, quick)), quick=quick)
    if raise_on_failure and any(f.passed is False for f in findings):
        raise ConformanceError(findings)
    return pd.DataFrame([f.__dict__ for f in findings])
