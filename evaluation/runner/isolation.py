"""Isolation between methods: a frame method may write its frame buffer ``out`` and nothing
else, a primitive method nothing at all (it returns its fragments). Every array it receives in ``scene`` and ``raster`` (and the arrays of the objects
they hold: the camera ``view``, the texture table) is digested before a call and checked
after it; a method that wrote to one is a failure naming the arrays (``wrote to the shared
raster (normals)``), and the arrays are restored from a copy taken before the call, so every
later method reads what it would read in a run without it.

The digest is BLAKE2b over each array's bytes (with its shape and dtype), and the attribute
set itself (a method that replaced an attribute by another object is caught too).
"""
from __future__ import annotations

import dataclasses
import hashlib

import numpy as np


def _arrays(obj, prefix: str, depth: int = 2) -> dict:
    """``{dotted name: array}`` of the arrays in ``obj``'s attributes, nested ``depth`` deep."""
    out = {}
    fields = vars(obj) if hasattr(obj, "__dict__") else {}
    for name, value in fields.items():
        key = f"{prefix}.{name}" if prefix else name
        if isinstance(value, np.ndarray):
            out[key] = value
        elif depth > 0 and (dataclasses.is_dataclass(value) or hasattr(value, "__dict__")) \
                and not callable(value):
            out.update(_arrays(value, key, depth - 1))
    return out


def shared_arrays(prep) -> dict:
    """Every array a method receives apart from ``out``: ``{"scene.mat_kd": ..., "raster.normals": ...}``
    (``prep``: a prepared scene, or a :class:`Roots` of other objects)."""
    if isinstance(prep, Roots):
        return {k: v for name, obj in prep.objects.items() for k, v in _arrays(obj, name).items()}
    return {**_arrays(prep.scene, "scene"), **_arrays(prep.raster, "raster")}


class Roots:
    """The objects a method receives, by the name a failure gives them (``Roots(prims=p)``:
    a primitive method's built primitive set)."""

    def __init__(self, **objects):
        self.objects = objects

    def __getattr__(self, name):
        try:
            return self.__dict__["objects"][name]
        except KeyError:
            raise AttributeError(name) from None


def digest(prep) -> dict:
    """``{name: digest}`` of :func:`shared_arrays` (the set of names is part of it)."""
    out = {}
    for name, a in shared_arrays(prep).items():
        h = hashlib.blake2b(repr((a.shape, a.dtype.str, id(a))).encode(), digest_size=16)
        h.update(np.ascontiguousarray(a).view(np.uint8).reshape(-1).data)
        out[name] = h.hexdigest()
    return out


class Guarded:
    """The shared arrays of ``prep`` as they are now: :meth:`written` names those a call
    changed since, :meth:`restore` puts them back."""

    def __init__(self, prep):
        self.prep = prep
        self.before = digest(prep)
        self.copies = {name: (a, a.copy()) for name, a in shared_arrays(prep).items()}

    def written(self) -> list[str]:
        now = digest(self.prep)
        return sorted(n for n in set(self.before) | set(now) if self.before.get(n) != now.get(n))

    def restore(self) -> None:
        for name, (original, copy) in self.copies.items():
            owner = self.prep
            *path, attr = name.split(".")
            for p in path:
                owner = getattr(owner, p)
            if getattr(owner, attr, None) is not original:  # the attribute itself was replaced
                object.__setattr__(owner, attr, original)
            if not original.flags.writeable:
                original.flags.writeable = True
            np.copyto(original, copy)


def wrote_failure(names: list[str]) -> str:
    """The failure of a method that wrote to shared arrays, e.g. ``wrote to the shared
    raster (normals) and scene (mat_kd)``."""
    by: dict = {}
    for n in names:
        owner, _, rest = n.partition(".")
        by.setdefault(owner, []).append(rest)
    return "wrote to the shared " + " and ".join(f"{o} ({', '.join(v)})" for o, v in by.items())
