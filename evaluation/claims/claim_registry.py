"""The claim registry: the report and the CLI iterate it.

A claim is a function returning a :class:`ClaimResult`, registered with its thesis ID and
figure; every module of :mod:`shadebench.evaluation.claims` registers its claims when
imported, and :func:`claims` imports them all.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable

import functools

from shadebench.core.modules import import_submodules
from shadebench.evaluation.claims.verdicts import HOLDS, Reading
from shadebench.renderer.registry import RegistryError

_CLAIMS: dict[str, "ClaimInfo"] = {}
_loaded = False


@dataclass(frozen=True)
class ClaimResult:
    """What a claim's measurement returns: the measured value(s) with their spread and unit,
    the definition used, the verdict (``holds``, ``fails``, ``depends``) and its detail, and
    the one-line form (``headline`` and ``summary``, filled by
    :func:`shadebench.evaluation.claims.headline.headline`)."""
    measured: object
    spread: object
    unit: str
    definition: str
    verdict: str  # holds | depends | undecided | short | fails (evaluation/claims/verdicts.py)
    detail: str = ""
    # the claim's one-line form (report, `claim ID --json`): the one number that decides it,
    # its unit and spread, the thesis's figure, and the verdict in words
    headline: float | None = None
    headline_unit: str = ""
    headline_spread: float | None = None
    thesis_figure: str = ""
    summary: str = ""  # e.g. "max relative error 3.16 % (thesis <= 3.14 %): fails; holds for n <= 275"
    provenance: str = ""  # measured in this run, or from the claim cache (evaluation/stored.py)
    headline_interval: tuple | None = None  # speed figures: the headline's 95 % interval
    # (result key, timing run) of every runner record the claim read: a cached claim is
    # measured again when any of them has been re-timed or recomputed since
    records: tuple = ()
    # the verdict rules the claim applied (evaluation/claims/verdicts.py Rule.as_record()):
    # the thesis's words, the threshold, the rule in words; the report's threshold table
    rules: tuple = ()
    # R5: an arithmetic claim true by the method's design ("holds (by construction)")
    by_construction: bool = False
    # the verdict of each deciding part (Reading.parts), and the context lines: figures of
    # other venues, dtypes or definitions printed under the claim, never deciding it
    parts: dict = dataclasses.field(default_factory=dict)
    context: tuple = ()
    # the claim it answers (set by whoever measured it through the registry: api.claim, cli)
    claim_id: str = ""
    thesis: str = ""

    def to_dict(self) -> dict:
        """The JSON form of the result (``shadebench claim ID --json``): ``id``, ``thesis``,
        ``summary``, ``headline`` with unit, spread and interval, ``thesis_figure``,
        ``measured``, ``spread``, ``unit``, ``definition``, ``verdict``, ``detail``,
        ``provenance``, ``by_construction``, ``parts``, ``rules``, ``context``."""
        return {"id": self.claim_id, "thesis": self.thesis, "summary": self.summary,
                "headline": self.headline, "headline_unit": self.headline_unit,
                "headline_spread": self.headline_spread, "thesis_figure": self.thesis_figure,
                "measured": self.measured, "spread": self.spread, "unit": self.unit,
                "definition": self.definition, "verdict": self.verdict, "detail": self.detail,
                "provenance": self.provenance, "headline_interval": self.headline_interval,
                "by_construction": self.by_construction, "parts": dict(self.parts),
                "rules": list(self.rules), "context": list(self.context)}

    def of(self, info: "ClaimInfo") -> "ClaimResult":
        """This result labelled with the claim ``info`` it answers."""
        return dataclasses.replace(self, claim_id=info.id, thesis=info.thesis)


@dataclass(frozen=True)
class ClaimInfo:
    """A registered claim: its thesis ID, the thesis's words, a description, the chapter
    whose section of the report shows it, and the function that measures it."""
    id: str
    thesis: str
    description: str
    measure: Callable  # (context) -> ClaimResult
    chapter: int = 0
    reading: Reading | None = None  # how the claim is read, fixed before measuring


    def as_record(self) -> dict:
        """The JSON form ``shadebench list claims --json`` prints."""
        return {"id": self.id, "thesis": self.thesis, "description": self.description,
                "chapter": self.chapter,
                "reading": None if self.reading is None else {
                    "parts": list(self.reading.records()), "secondary": self.reading.secondary,
                    "context": self.reading.context, "by_construction": self.reading.by_construction}}


def register_claim(claim_id: str, *, thesis: str, description: str, chapter: int,
                   reading: Reading):
    """Decorator: register ``measure(quick=...) -> ClaimResult`` as claim ``claim_id``.

    ``chapter`` is the thesis chapter (2-6) whose report section lists the claim; claims are
    listed by chapter, then in the order they are defined in their modules. ``reading`` is
    how the claim is read (``../shared/READINGS.md``), declared before anything is measured:
    the result's ``rules`` are its parts, and its definition starts with its scope.
    """
    if not isinstance(reading, Reading):
        raise RegistryError(f"claim {claim_id!r}: reading must be a verdicts.Reading, got {reading!r}")
    if not isinstance(chapter, int) or not 1 <= chapter <= 9:
        raise RegistryError(f"claim {claim_id!r}: chapter must be an integer 1-9, got {chapter!r}")

    def deco(fn):
        @functools.wraps(fn)
        def measure(*args, **kwargs):
            return with_reading(fn(*args, **kwargs), reading)
        _CLAIMS[claim_id] = ClaimInfo(claim_id, thesis, description, measure, chapter, reading)
        return fn
    return deco


def with_reading(res: ClaimResult, reading: Reading) -> ClaimResult:
    """``res`` with its declared reading: the parts as its rules (the report's rules table),
    the scope at the head of its definition, the by-construction flag (R5)."""
    scope = reading.describe()
    definition = res.definition if res.definition.startswith(scope) else f"{scope}. {res.definition}"
    return dataclasses.replace(res, rules=reading.records(), definition=definition,
                               by_construction=reading.by_construction and res.verdict == HOLDS)


def _load_all():
    global _loaded
    if _loaded:
        return
    _loaded = True
    from shadebench.evaluation import claims as pkg
    import_submodules(pkg)


def _claim_key(info: ClaimInfo):
    """Chapter, then the module and line where the claim is defined (thesis order)."""
    code = getattr(getattr(info.measure, "__wrapped__", info.measure), "__code__", None)
    return info.chapter, info.measure.__module__, code.co_firstlineno if code else 0, info.id


def claims(chapter: int | None = None) -> dict[str, ClaimInfo]:
    """The registered claims in report order; ``chapter``: only that chapter's."""
    _load_all()
    return {k: _CLAIMS[k] for k in sorted(_CLAIMS, key=lambda k: _claim_key(_CLAIMS[k]))
            if chapter is None or _CLAIMS[k].chapter == chapter}


def get_claim(claim_id: str) -> ClaimInfo:
    """The registered claim ``claim_id`` (:class:`RegistryError` naming the known ones if none)."""
    _load_all()
    if claim_id not in _CLAIMS:
        raise RegistryError(f"unknown claim {claim_id!r}; registered: {', '.join(sorted(_CLAIMS)) or 'none'}")
    return _CLAIMS[claim_id]
