"""TransGrasp, the application: the `transgrasp` command, the demo and the experiments.

It sits on top of the layers below it (`perception` ← `transgrasp_env` ← `policies`);
names load on first use, so `transgrasp --help` starts without the simulator.
"""

from __future__ import annotations

import importlib
import os

# Headless by default, as `transgrasp_env` chooses it: before anything here imports mujoco.
os.environ.setdefault("MUJOCO_GL", "egl")

_LAZY = {"main": "transgrasp.cli", "run_demo": "transgrasp.demo"}


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["main", "run_demo"]
