"""What machine and libraries a measurement ran on: the CPU model and installed package
versions, for the report's stamp and for the keys of cached measurements."""
from __future__ import annotations

import platform
from importlib.metadata import PackageNotFoundError, version


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else ``platform.processor()``."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def package_versions(names) -> dict:
    """``{name: version}``; ``"not installed"`` for a package that is not."""
    out = {}
    for name in names:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "not installed"
    return out
