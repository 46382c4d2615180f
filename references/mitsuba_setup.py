"""Choose and load a Mitsuba 3 variant, once per process.

``llvm_ad_rgb`` is fast but aborts the whole process (SIGABRT in LLVM) when Dr.Jit picks
up an LLVM older than it needs, so it is probed first in a subprocess that renders a tiny
scene with a Python BSDF; on failure the process falls back to ``scalar_rgb`` and says so.
``SHADEBENCH_MITSUBA_VARIANT`` forces a variant.
"""
from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

PREFERRED = "llvm_ad_rgb"
FALLBACK = "scalar_rgb"
_LLVM_CANDIDATES = ("/usr/lib/x86_64-linux-gnu/libLLVM-19.so", "/usr/lib/llvm-19/lib/libLLVM.so",
                    "/usr/lib/x86_64-linux-gnu/libLLVM-18.so")

_PROBE = textwrap.dedent("""
    import mitsuba as mi, drjit as dr
    mi.set_variant({variant!r})
    class B(mi.BSDF):
        def __init__(self, props):
            mi.BSDF.__init__(self, props)
            self.m_flags = mi.BSDFFlags.DiffuseReflection | mi.BSDFFlags.FrontSide
            self.m_components = [self.m_flags]
        def eval(self, ctx, si, wo, active=True):
            return mi.Color3f(dr.maximum(mi.Frame3f.cos_theta(wo), 0.0))
        def sample(self, ctx, si, s1, s2, active=True):
            return dr.zeros(mi.BSDFSample3f), mi.Color3f(0)
        def pdf(self, ctx, si, wo, active=True):
            return mi.Float(0)
    mi.register_bsdf("probe_bsdf", lambda p: B(p))
    scene = mi.load_dict({{"type": "scene", "integrator": {{"type": "direct"}}, "s": {{"type": "sphere", "bsdf": {{"type": "probe_bsdf"}}}},
        "l": {{"type": "point", "position": [0, 0, 3]}},
        "sensor": {{"type": "perspective", "film": {{"type": "hdrfilm", "width": 4, "height": 4}},
                   "to_world": mi.ScalarTransform4f().look_at(origin=[0, 0, 4], target=[0, 0, 0], up=[0, 1, 0])}}}})
    img = mi.render(scene, spp=1)
    assert dr.all(dr.isfinite(dr.sum(img.array)))
    print("probe-ok")
""")

_state: dict = {}


def _llvm_env() -> dict:
    env = dict(os.environ)
    if "DRJIT_LIBLLVM_PATH" not in env:
        for cand in _LLVM_CANDIDATES:
            if Path(cand).exists():
                env["DRJIT_LIBLLVM_PATH"] = cand
                break
    return env


def probe_variant(variant: str = PREFERRED, timeout: float = 180.0) -> tuple[bool, str]:
    """Render a 4x4 scene in ``variant`` in a subprocess: (works, reason)."""
    try:
        proc = subprocess.run([sys.executable, "-c", _PROBE.format(variant=variant)],
                              capture_output=True, text=True, timeout=timeout, env=_llvm_env())
    except subprocess.TimeoutExpired:
        return False, f"{variant} probe timed out after {timeout:.0f} s"
    if proc.returncode == 0 and "probe-ok" in proc.stdout:
        return True, f"{variant} probe rendered"
    tail = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
    return False, f"{variant} probe failed (exit {proc.returncode}): {tail[:200]}"


def _cached_probe() -> tuple[bool, str]:
    """The probe's verdict, remembered per (Mitsuba, Dr.Jit, Python, LLVM path)."""
    from importlib.metadata import version

    from shadebench.core.cache import cache_dir, read_json, write_json
    key = [version("mitsuba"), version("drjit"), sys.executable,
           _llvm_env().get("DRJIT_LIBLLVM_PATH", "")]
    path = cache_dir() / "mitsuba-variant-probe.json"
    cached = read_json(path)
    if cached and cached.get("key") == key:
        return cached["ok"], cached["reason"] + " (cached probe)"
    ok, reason = probe_variant(PREFERRED)
    write_json(path, {"key": key, "ok": ok, "reason": reason})
    return ok, reason


def choose_variant(log=print) -> str:
    """The variant this process uses (forced, or the probe's verdict, cached), chosen once,
    without importing Mitsuba: what a cache key needs (:func:`variant_info`)."""
    if "variant" in _state:
        return _state["variant"]
    os.environ.update({k: v for k, v in _llvm_env().items() if k == "DRJIT_LIBLLVM_PATH"})
    forced = os.environ.get("SHADEBENCH_MITSUBA_VARIANT")
    if forced:
        variant, reason = forced, "forced by SHADEBENCH_MITSUBA_VARIANT"
    else:
        ok, reason = _cached_probe()
        variant = PREFERRED if ok else FALLBACK
        if not ok:
            log(f"[mitsuba] {reason}; falling back to {FALLBACK} (slower)")
    _state.update(variant=variant, reason=reason)
    return variant


def load_mitsuba(log=print):
    """Import Mitsuba with the chosen variant (:func:`choose_variant`) and the shadebench
    plugins registered. Returns the module ``mi``; ``variant_info()`` tells which variant
    and why."""
    if "mi" in _state:
        return _state["mi"]
    variant = choose_variant(log)
    import mitsuba as mi
    mi.set_variant(variant)
    from shadebench.references import plugins
    plugins.register(mi)
    _state.update(mi=mi)
    return mi


def release_jit_memory() -> None:
    """Hand Dr.Jit's cached allocations back to the system (``drjit.flush_malloc_cache``): a
    render's wavefront (its size grows with pixels x samples) stays in Dr.Jit's cache otherwise,
    on top of what the process does next. Called after each reference render, once its image is
    a NumPy copy; a no-op before Mitsuba is loaded."""
    if "mi" in _state:
        import drjit as dr
        dr.flush_malloc_cache()


def variant_info(log=print) -> dict:
    """The Mitsuba variant in use (:func:`choose_variant`), the reason it was chosen, and the
    installed Mitsuba and Dr.Jit versions, as a dict (Mitsuba itself is not imported)."""
    from importlib.metadata import version
    choose_variant(log)
    return {"variant": _state.get("variant"), "reason": _state.get("reason"),
            "mitsuba": version("mitsuba"), "drjit": version("drjit")}
