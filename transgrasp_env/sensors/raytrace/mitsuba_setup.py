"""Loads Mitsuba 3 (the `raytrace` extra) and picks its variant: LLVM where Dr.Jit finds a
libLLVM it accepts, which the ray-traced Kinect needs (it traces every pixel's and every
projector dot's ray at once)."""

from __future__ import annotations

import glob
import os
from functools import cache
from types import ModuleType

from transgrasp_env.errors import TransGraspError

VARIANT = "llvm_ad_rgb"  # RGB for the colour image; the IR image uses one channel of it
# Debian 12's LLVM 14 / 15 fail Dr.Jit's JIT ("Cannot select ... fminimum"); 16 and newer work
_LIBLLVM_GLOBS = ("/usr/lib/x86_64-linux-gnu/libLLVM.so.{v}*", "/usr/lib/x86_64-linux-gnu/libLLVM-{v}.so*",
                  "/usr/lib/aarch64-linux-gnu/libLLVM.so.{v}*", "/usr/lib/aarch64-linux-gnu/libLLVM-{v}.so*",
                  "/usr/lib/llvm-{v}/lib/libLLVM*.so*", "/opt/homebrew/opt/llvm@{v}/lib/libLLVM.dylib",
                  "/usr/local/opt/llvm@{v}/lib/libLLVM.dylib")
INSTALL_HINT = ("pip install 'transgrasp[raytrace]' installs Mitsuba 3; its LLVM variant needs "
                "libLLVM 16 or newer (Debian / Ubuntu: `apt-get install libllvm19`), found by "
                "itself in the usual places or named by DRJIT_LIBLLVM_PATH")


class RaytraceUnavailable(TransGraspError, RuntimeError):
    """The ray-traced Kinect cannot run here: Mitsuba 3 or a usable libLLVM is missing."""


def find_libllvm() -> str | None:
    """DRJIT_LIBLLVM_PATH if set, else the newest libLLVM ≥ 16 in the usual places."""
    if os.environ.get("DRJIT_LIBLLVM_PATH"):
        return os.environ["DRJIT_LIBLLVM_PATH"]
    for version in range(25, 15, -1):
        for pattern in _LIBLLVM_GLOBS:
            found = sorted(glob.glob(pattern.format(v=version)))
            if found:
                return found[0]
    return None


@cache
def mitsuba() -> ModuleType:
    """The `mitsuba` module with `VARIANT` set, or RaytraceUnavailable saying what to install."""
    library = find_libllvm()
    if library is not None:
        os.environ["DRJIT_LIBLLVM_PATH"] = library  # read when Dr.Jit first starts the JIT
    try:
        import mitsuba as mi
    except ImportError:
        raise RaytraceUnavailable(f"the ray-traced Kinect needs Mitsuba 3: {INSTALL_HINT}") from None
    try:
        mi.set_variant(VARIANT)
        mi.Float([0.0, 1.0]) + 1.0  # the JIT's first kernel: fails here with a bad libLLVM
    except (ImportError, AttributeError, RuntimeError) as exc:
        raise RaytraceUnavailable(f"Mitsuba's {VARIANT} variant does not start "
                                  f"(libLLVM: {library or 'none found'}; {exc}): {INSTALL_HINT}"
                                  ) from None
    return mi
