"""Which machine made a result: CPU, cores, system, Python and the packages that decide the
numbers — written into every run's summary, so that two runs' cards say whether they may
be compared bit for bit (docs/runs.md: only on one machine and package set)."""

from __future__ import annotations

import os
import platform
from functools import cache
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

PACKAGES = ("numpy", "scipy", "mujoco", "mink", "opencv-python-headless", "trimesh", "numba",
            "mitsuba")  # mitsuba: the ray-traced Kinect (the raytrace extra)


def _cpu() -> str:
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file():
        for line in cpuinfo.read_text(errors="replace").splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def _version(package: str) -> str:
    try:
        return version(package)
    except PackageNotFoundError:
        return "not installed"


@cache
def machine() -> dict:
    """{"cpu", "cores", "system", "python", "packages": {name: version}}."""
    return {"cpu": _cpu(), "cores": os.cpu_count(), "system": platform.platform(),
            "python": platform.python_version(),
            "packages": {name: _version(name) for name in PACKAGES}}
