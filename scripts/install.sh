#!/usr/bin/env bash
# Install what shadebench needs on a fresh Debian machine: LLVM 19 for Mitsuba's fast
# llvm_ad_rgb variant (Dr.Jit aborts with older LLVMs; without it the suite falls back to
# scalar_rgb), EGL + llvmpipe for the GLSL venue, then the Python package with its test,
# FLIP, GL (moderngl) and sweep (dask.distributed) extras.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! compgen -G "/usr/lib/*/libLLVM-19.so*" >/dev/null && ! compgen -G "/usr/lib/llvm-19/lib/libLLVM*.so*" >/dev/null; then
  if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
    echo "[install] apt-get install libllvm19 (for Mitsuba's llvm_ad_rgb variant)"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libllvm19 >/dev/null \
      || echo "[install] warning: libllvm19 not installed; references will use scalar_rgb (slower)"
  else
    echo "[install] warning: no libLLVM-19 and no root apt-get; references will use scalar_rgb (slower)"
  fi
fi
# EGL + Mesa's llvmpipe for the GLSL venue (shadebench bench frame); optional: without them
# that venue reports itself unavailable and its tests skip
if ! compgen -G "/usr/lib/*/libEGL.so.1" >/dev/null || ! compgen -G "/usr/lib/*/dri/swrast_dri.so" >/dev/null; then
  if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
    echo "[install] apt-get install libegl1 libgl1-mesa-dri (llvmpipe for the GLSL venue)"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libegl1 libgl1-mesa-dri >/dev/null \
      || echo "[install] warning: libegl1/libgl1-mesa-dri not installed; the llvmpipe venue is unavailable"
  else
    echo "[install] warning: no EGL/llvmpipe and no root apt-get; the llvmpipe venue is unavailable"
  fi
fi
PY=${PYTHON:-python3}
echo "[install] pip install -e .[test,flip,gl,sweep] with $($PY --version)"
$PY -m pip install -q --disable-pip-version-check -e ".[test,flip,gl,sweep]"
