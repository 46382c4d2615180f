"""The claim registry: the report and the CLI iterate it.

A claim is a function returning a :class:`ClaimResult`, registered with its thesis ID and
figure; every module of :mod:`shadebench.evaluation.claims` registers its claims when
imported, and :func:`claims` imports them all.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from shadebench.core.modules import import_submodules
from shadebench.renderer.registry import RegistryError

_CLAIMS: dict[str, "ClaimInfo"] = {}
_loaded = False


@dataclass(frozen=True)
class ClaimResult:
    measured: object
    spread: object
    unit: str
    definition: str
    verdict: str  # holds | fails | depends
    detail: str = ""
    # the claim's one-line form (report, `claim ID --json`): the one number that decides it,
    # its unit and spread, the thesis's figure, and the verdict in words
    headline: float | None = None
    headline_unit: str = ""
    headline_spread: float | None = None
    thesis_figure: str = ""
    summary: str = ""  # e.g. "max relative error 3.16 % (thesis <= 3.14 %): fails; holds for n <= 275"
    provenance: str = ""  # measured in this run, or from the claim cache (evaluation/stored.py)


@dataclass(frozen=True)
class ClaimInfo:
    id: str
    thesis: str
    description: str
    measure: Callable  # (context) -> ClaimResult

    def as_record(self) -> dict:
        return {"id": self.id, "thesis": self.thesis, "description": self.description}


def register_claim(claim_id: str, *, thesis: str, description: str):
    def deco(fn):
        _CLAIMS[claim_id] = ClaimInfo(claim_id, thesis, description, fn)
        return fn
    return deco


def _load_all():
    global _loaded
    if _loaded:
        return
    _loaded = True
    from shadebench.evaluation import claims as pkg
    import_submodules(pkg)


# (prefix, rank), longest prefixes first so that C-SA is not taken for C-S
_CLAIM_ORDER = (("C-G1", 0), ("C-B", 1), ("C-V", 2), ("C-SA", 4), ("C-S", 3), ("C-COMB", 5),
                ("C-P", 6), ("C-L", 7), ("C-MACH", 8))


def _claim_key(claim_id: str):
    """Thesis order: Gouraud, specular terms, normals, accelerated, adaptive, combination,
    chapters 4-5, Mach bands; unknown prefixes last."""
    rank = next((r for p, r in _CLAIM_ORDER if claim_id.startswith(p)), len(_CLAIM_ORDER))
    return rank, claim_id


def claims() -> dict[str, ClaimInfo]:
    _load_all()
    return {k: _CLAIMS[k] for k in sorted(_CLAIMS, key=_claim_key)}


def get_claim(claim_id: str) -> ClaimInfo:
    _load_all()
    if claim_id not in _CLAIMS:
        raise RegistryError(f"unknown claim {claim_id!r}; registered: {', '.join(sorted(_CLAIMS)) or 'none'}")
    return _CLAIMS[claim_id]
