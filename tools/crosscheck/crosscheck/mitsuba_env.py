"""Mitsuba 3 in its vectorised CPU variant, `llvm_ad_rgb`.

That variant JIT-compiles through LLVM, which Dr.Jit finds through `DRJIT_LIBLLVM_PATH`: Mesa's
LLVM 15 aborts on the first kernel and Debian's LLVM 19 on the first min or max (it cannot select
`fminimum` here), so `setup.sh` unpacks Debian's LLVM 22 into `.venv/llvm` and this module (or
`run`) names it. The integrator works on whole images as arrays, so the
scalar variant (a loop in Python) is not an option.
"""

from __future__ import annotations

import os
from pathlib import Path

VARIANT = "llvm_ad_rgb"

if "DRJIT_LIBLLVM_PATH" not in os.environ:
    found = sorted(Path(__file__).resolve().parents[1].glob(".venv/llvm/usr/lib/*/libLLVM.so.*"))
    if found:
        os.environ["DRJIT_LIBLLVM_PATH"] = str(found[0])

import mitsuba as mi  # noqa: E402  (after DRJIT_LIBLLVM_PATH is set)

try:
    mi.set_variant(VARIANT)
except Exception as e:  # Mitsuba raises ImportError or RuntimeError here
    raise SystemExit(
        f"error: Mitsuba's {VARIANT} variant did not load ({e}); run tools/crosscheck/setup.sh, "
        "which fetches the LLVM 19 library it needs (DRJIT_LIBLLVM_PATH)"
    ) from e

import drjit as dr  # noqa: E402
