#!/usr/bin/env bash
# Sets up the cross-check's environment in tools/crosscheck/.venv: a Python virtual environment
# with the pinned packages (requirements.txt) and Debian's LLVM 22 library unpacked beside it
# (not installed), which Mitsuba's llvm_ad_rgb variant JIT-compiles through. Idempotent: a
# second run checks and returns. Needs python3 (3.11+, for tomllib), python3-venv, apt-get and
# dpkg-deb; about 150 MB of downloads.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
venv="$here/.venv"
llvm_package=libllvm22   # Debian 12's libllvm19 aborts on drjit's min/max (LLVM cannot select
                         # fminimum on this x86-64); 22 compiles them

if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv" || {
        echo "error: python3 -m venv failed (install python3-venv)" >&2; exit 1; }
fi
if ! "$venv/bin/python" -c "import mitsuba, drjit, numpy, pygltflib" 2>/dev/null; then
    "$venv/bin/pip" install --quiet --disable-pip-version-check -r "$here/requirements.txt"
fi
if ! ls "$venv"/llvm/usr/lib/*/libLLVM.so.* >/dev/null 2>&1; then
    tmp="$(mktemp -d)"
    trap 'rm -rf "$tmp"' EXIT
    (cd "$tmp" && apt-get download "$llvm_package" 2>&1 | grep -v "^W: Download is performed unsandboxed" || true)
    deb="$(ls "$tmp"/${llvm_package}_*.deb 2>/dev/null | head -1)"
    if [ -z "$deb" ]; then
        echo "error: apt-get download $llvm_package fetched nothing (run apt-get update first)" >&2; exit 1
    fi
    rm -rf "$venv/llvm.partial" && dpkg-deb -x "$deb" "$venv/llvm.partial" && mv "$venv/llvm.partial" "$venv/llvm"
fi
"$here/run" -c "from crosscheck import mitsuba_env; print('crosscheck: Mitsuba', mitsuba_env.mi.__version__, mitsuba_env.VARIANT)"
