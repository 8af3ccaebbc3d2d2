"""Locates the PR2 description (URDF and STL meshes) inside the installed example-robot-data."""

from __future__ import annotations

from functools import cache
from importlib import metadata
from pathlib import Path

URDF_PACKAGE_PREFIX = "package://example-robot-data/robots/pr2_description/"


@cache
def pr2_description_dir() -> Path:
    """The installed `pr2_description` folder (holds `urdf/pr2.urdf` and `meshes/`)."""
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError as exc:
        raise FileNotFoundError(
            "the PR2 model needs the `example-robot-data` package: pip install example-robot-data"
        ) from exc
    for file in dist.files or ():
        if file.as_posix().endswith("robots/pr2_description/urdf/pr2.urdf"):
            return Path(dist.locate_file(file)).resolve().parent.parent
    raise FileNotFoundError(
        f"example-robot-data {dist.version} is installed but ships no pr2_description/urdf/pr2.urdf"
    )


def pr2_urdf_path() -> Path:
    """Path of the PR2 URDF the TransGrasp model is derived from."""
    return pr2_description_dir() / "urdf" / "pr2.urdf"
