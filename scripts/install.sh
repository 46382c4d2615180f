#!/usr/bin/env bash
# Install what shadebench needs on a fresh Debian machine, then the Python package.
#   libllvm19          Mitsuba's fast llvm_ad_rgb variant (Dr.Jit aborts with older LLVMs;
#                      without it the references fall back to scalar_rgb, and say so)
#   chromium           the report's browser test (tests/test_report_browser.py drives it with
#                      playwright; playwright's own browser download is not used)
#   libegl1, libgl1-mesa-dri
#                      EGL + Mesa's llvmpipe for the GLSL venue (shadebench bench frame);
#                      without them that venue reports itself unavailable and its tests skip
# A package that is still missing after this is an error (exit 1: CI must not go green with
# the tests that need it skipped); SHADEBENCH_ALLOW_MISSING=1 accepts it on a machine without
# Debian's packages (the report then says what fell back, and those tests skip with the reason).
set -euo pipefail
cd "$(dirname "$0")/.."
absent() {  # the Debian packages shadebench needs that are not installed, one per line
  compgen -G "/usr/lib/*/libLLVM-19.so*" >/dev/null || compgen -G "/usr/lib/llvm-19/lib/libLLVM*.so*" >/dev/null \
    || echo libllvm19
  command -v chromium >/dev/null 2>&1 || echo chromium
  compgen -G "/usr/lib/*/libEGL.so.1" >/dev/null || echo libegl1
  compgen -G "/usr/lib/*/dri/swrast_dri.so" >/dev/null || echo libgl1-mesa-dri
}
mapfile -t need < <(absent)
if [ ${#need[@]} -gt 0 ]; then
  if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
    echo "[install] apt-get install ${need[*]}"
    apt-get update -qq || echo "[install] warning: apt-get update failed"
    for pkg in "${need[@]}"; do  # one at a time: a package the archive lacks does not block the others
      DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$pkg" >/dev/null \
        || echo "[install] warning: apt-get install $pkg failed; see the list above for what is then missing"
    done
  else
    echo "[install] warning: missing ${need[*]} and no root apt-get; see the list above for what is then missing"
  fi
fi
mapfile -t missing < <(absent)
if [ ${#missing[@]} -gt 0 ]; then
  if [ "${SHADEBENCH_ALLOW_MISSING:-0}" = 1 ]; then
    echo "[install] warning: still missing ${missing[*]} (SHADEBENCH_ALLOW_MISSING=1: their tests skip)"
  else
    echo "[install] error: still missing ${missing[*]}; install them (apt-get install ${missing[*]})" \
         "or set SHADEBENCH_ALLOW_MISSING=1 to run without them" >&2
    exit 1
  fi
fi
PY=${PYTHON:-python3}
echo "[install] pip install -e .[test,flip,gl,sweep] with $($PY --version)"
$PY -m pip install -q --disable-pip-version-check -e ".[test,flip,gl,sweep]"
