#!/usr/bin/env bash
# Install what shadebench needs on a fresh Debian machine: LLVM 19 for Mitsuba's fast
# llvm_ad_rgb variant (Dr.Jit aborts with older LLVMs; without it the suite falls back to
# scalar_rgb), then the Python package with its test and FLIP extras.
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
# Chromium for the report's browser test (tests/test_report_browser.py drives it with
# playwright; playwright's own browser download is not used)
if ! command -v chromium >/dev/null 2>&1; then
  if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
    echo "[install] apt-get install chromium (for the report's browser test)"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null \
      || echo "[install] warning: chromium not installed; the browser test will be skipped"
  else
    echo "[install] warning: no chromium and no root apt-get; the browser test will be skipped"
  fi
fi
PY=${PYTHON:-python3}
echo "[install] pip install -e .[test,flip] with $($PY --version)"
$PY -m pip install -q --disable-pip-version-check -e ".[test,flip]"
