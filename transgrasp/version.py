"""Which code made a result: the package's version, and its git commit in a source checkout."""

from __future__ import annotations

import subprocess
from functools import cache
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path


@cache
def code_version() -> str:
    """'transgrasp 0.1.0', with ' (git abc1234)' (and '+dirty' for uncommitted changes) where
    the package runs from a git checkout, so that a log says which code wrote it."""
    try:
        text = f"transgrasp {version('transgrasp')}"
    except PackageNotFoundError:
        text = "transgrasp (not installed)"
    here = Path(__file__).resolve().parent.parent
    if not (here / ".git").exists():
        return text
    try:
        commit = subprocess.run(["git", "-C", str(here), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True, timeout=5, check=True).stdout
        dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain",
                                "--untracked-files=no"],
                               capture_output=True, text=True, timeout=5, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return text
    return f"{text} (git {commit.strip()}{'+dirty' if dirty.strip() else ''})"
