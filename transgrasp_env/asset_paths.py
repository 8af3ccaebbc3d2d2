"""Where the shipped assets live, for an installed wheel and for a source checkout alike."""

from __future__ import annotations

from functools import cache
from pathlib import Path


@cache
def assets_root() -> Path:
    """The `assets/` folder: inside the installed package, else the repository's top level."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "assets", here.parent / "assets"):
        if (candidate / "pr2").is_dir():
            return candidate
    raise FileNotFoundError(
        f"TransGrasp assets not found next to {here} (looked for assets/pr2 in the package "
        "and in the repository); reinstall the package with `pip install .`"
    )


def pr2_dir() -> Path:
    """Folder holding the PR2 MJCF (robot file and scene file)."""
    return assets_root() / "pr2"


def objects_dir() -> Path:
    """Folder holding the glassware and distractor definition files."""
    return assets_root() / "objects"
