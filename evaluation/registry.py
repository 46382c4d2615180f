"""Method and claim registries: the report, the CLI and the conformance tests iterate these.

A method is a function ``shade(scene, raster, out, **params)`` that writes RGB radiance into
``out[y, x]`` for every pixel whose visible triangle (``raster.ids``) it shades, registered
with its name, thesis IDs, family, description, declared NMSE bound and parameters. A claim
is a function returning a :class:`ClaimResult`, registered with its thesis ID and figure.
"""
from __future__ import annotations

import hashlib
import importlib
import inspect
import pkgutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable


class RegistryError(LookupError):
    pass


@dataclass(frozen=True)
class MethodInfo:
    name: str
    shade: Callable
    thesis_ids: tuple
    family: str
    description: str
    nmse_bound: float | None  # declared max NMSE vs the reference on every corpus scene
    params: dict = field(default_factory=dict)

    def with_params(self, **params) -> "MethodInfo":
        unknown = set(params) - set(self.params)
        if unknown:
            raise RegistryError(f"method {self.name!r}: unknown parameter(s) {sorted(unknown)};"
                                f" it takes {sorted(self.params) or 'none'}")
        return MethodInfo(self.name, self.shade, self.thesis_ids, self.family, self.description,
                          self.nmse_bound, {**self.params, **params})

    @property
    def label(self) -> str:
        extra = ",".join(f"{k}={v}" for k, v in sorted(self.params.items())
                         if v != _defaults(self.shade).get(k))
        return f"{self.name}[{extra}]" if extra else self.name

    def fingerprint(self) -> str:
        """Changes whenever the method's parameters or any renderer source changes."""
        h = hashlib.sha256(repr((self.name, sorted(self.params.items()))).encode())
        h.update(_renderer_source_hash().encode())
        try:
            h.update(inspect.getsource(self.shade).encode())
        except (OSError, TypeError):
            pass
        return h.hexdigest()[:16]

    def as_record(self) -> dict:
        return {"name": self.name, "thesis_ids": list(self.thesis_ids), "family": self.family,
                "description": self.description, "nmse_bound": self.nmse_bound,
                "params": dict(self.params)}


def _defaults(fn) -> dict:
    sig = inspect.signature(fn)
    return {k: p.default for k, p in list(sig.parameters.items())[3:]
            if p.default is not inspect.Parameter.empty}


_METHODS: dict[str, MethodInfo] = {}
_CLAIMS: dict[str, "ClaimInfo"] = {}
_loaded = False


def register_method(name: str, *, thesis_ids=(), family: str, description: str,
                    nmse_bound: float | None):
    """Decorator: register ``shade(scene, raster, out, **params)`` under ``name``.
    ``nmse_bound``: the NMSE the method promises on every corpus scene (None: no promise,
    as for flat and Gouraud shading, which are not approximations of Phong shading)."""
    def deco(fn):
        if name in _METHODS and _METHODS[name].shade.__qualname__ != fn.__qualname__:
            raise RegistryError(f"method {name!r} registered twice")
        _METHODS[name] = MethodInfo(name, fn, tuple(thesis_ids), family, description,
                                    None if nmse_bound is None else float(nmse_bound),
                                    _defaults(fn))
        return fn
    return deco


@dataclass(frozen=True)
class ClaimResult:
    measured: object
    spread: object
    unit: str
    definition: str
    verdict: str  # holds | fails | depends
    detail: str = ""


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
    for pkg_name in ("renderer.methods", "evaluation.claims"):
        pkg = importlib.import_module(pkg_name)
        for mod in pkgutil.iter_modules(pkg.__path__):
            importlib.import_module(f"{pkg_name}.{mod.name}")


def methods() -> dict[str, MethodInfo]:
    _load_all()
    return dict(_METHODS)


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


def get_method(spec: str) -> MethodInfo:
    """A registered name, or ``module:object`` naming a registered or plain shade function."""
    _load_all()
    if spec in _METHODS:
        return _METHODS[spec]
    if ":" in spec:
        mod_name, _, obj_name = spec.partition(":")
        try:
            mod = importlib.import_module(mod_name)
        except ImportError as e:
            raise RegistryError(f"method {spec!r}: cannot import module {mod_name!r} ({e})") from None
        obj = getattr(mod, obj_name, None)
        if obj is None:
            raise RegistryError(f"method {spec!r}: module {mod_name!r} has no {obj_name!r}")
        for info in _METHODS.values():
            if info.shade is obj:
                return info
        if isinstance(obj, MethodInfo):
            return obj
        if callable(obj):
            return MethodInfo(spec, obj, (), "external", (obj.__doc__ or "").strip().split("\n")[0],
                              None, _defaults(obj))
        raise RegistryError(f"method {spec!r}: {obj_name!r} is not callable")
    raise RegistryError(f"unknown method {spec!r}; registered: {', '.join(sorted(_METHODS))}"
                        " (or give module:function)")


def get_claim(claim_id: str) -> ClaimInfo:
    _load_all()
    if claim_id not in _CLAIMS:
        raise RegistryError(f"unknown claim {claim_id!r}; registered: {', '.join(sorted(_CLAIMS)) or 'none'}")
    return _CLAIMS[claim_id]


_SRC_HASH: str | None = None


def _renderer_source_hash() -> str:
    global _SRC_HASH
    if _SRC_HASH is None:
        root = Path(__file__).resolve().parent.parent / "renderer"
        h = hashlib.sha256()
        for p in sorted(root.rglob("*.py")):
            h.update(p.read_bytes())
        _SRC_HASH = h.hexdigest()[:16]
    return _SRC_HASH
