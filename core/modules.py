"""Import every module of a package: how the registries (methods, claims, primitive methods)
find what registers itself when imported."""
from __future__ import annotations

import importlib
import pkgutil
from types import ModuleType


def import_submodules(package: ModuleType) -> list[ModuleType]:
    """Import each module directly inside ``package`` (alphabetical order); return them."""
    return [importlib.import_module(f"{package.__name__}.{info.name}")
            for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda i: i.name)]
