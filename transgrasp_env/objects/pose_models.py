"""Library objects as perception's `PoseModel`s: true size, surface points, outer profile."""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from pathlib import Path

from perception.pose_model import PoseModel

from .definition import ObjectDefinition
from .geometry import model_points
from .errors import ObjectDefinitionError
from .library import check_unique_names, list_objects, load_object


def pose_model(source: str | Path | ObjectDefinition) -> PoseModel:
    """The PoseModel of a library object (by name), an object file, or a definition: its
    ≈1000 model points and its outer profile (every library object is a solid of
    revolution)."""
    if isinstance(source, ObjectDefinition):
        return _pose_model(source)
    return _pose_model(load_object(source))


@cache
def _pose_model(defn: ObjectDefinition) -> PoseModel:
    return PoseModel(defn.name, model_points(defn), profile=defn.profile.array())


def glass_pose_models(names: Sequence[str | Path] | str = "all") -> tuple[PoseModel, ...]:
    """PoseModels of glass objects: the given names or files, or "all" glass in the library."""
    if isinstance(names, str):
        if names != "all":
            raise ValueError(f"names must be a sequence of objects or 'all', got {names!r}")
        names = list_objects("glass")
    definitions = [load_object(name) for name in names]
    check_unique_names(definitions)
    for definition in definitions:
        if definition.optical_class != "glass":
            raise ObjectDefinitionError(
                definition.source, "optical_class", f"{definition.name} is {definition.optical_class}, "
                "not glass: only glass objects' models may be given to perception")
    return tuple(pose_model(d) for d in definitions)
