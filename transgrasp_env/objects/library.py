"""The shipped object library (``assets/objects/*.toml``), by name, or a user's file by path."""

from __future__ import annotations

from collections.abc import Iterable
from functools import cache
from pathlib import Path

from ..asset_paths import objects_dir
from .definition import OPTICAL_CLASSES, ObjectDefinition, load_definition
from .errors import ObjectDefinitionError

THESIS_OBJECTS = ("goblet_a", "goblet_b", "beaker_250ml", "graduated_cylinder_100ml", "test_tube_16x150")
"""The five transparent objects of the thesis's experiments (§6, Fig. 6.2)."""


def list_objects(optical_class: str | None = None) -> list[str]:
    """Sorted names of the shipped objects, optionally only those of one optical class."""
    if optical_class is not None and optical_class not in OPTICAL_CLASSES:
        raise ValueError(f"optical_class must be one of {', '.join(OPTICAL_CLASSES)} (got {optical_class!r})")
    names = _shipped_names()
    if optical_class is None:
        return list(names)
    return [name for name in names if _shipped(name).optical_class == optical_class]


@cache
def _shipped_names() -> tuple[str, ...]:
    """The library's files, read once: a scene draw lists them at every reset."""
    return tuple(sorted(path.stem for path in objects_dir().glob("*.toml")))


def load_object(name_or_path: str | Path) -> ObjectDefinition:
    """A shipped object by name (``"beaker_250ml"``), or any definition file by path."""
    text = str(name_or_path)
    if isinstance(name_or_path, Path) or text.endswith(".toml") or "/" in text or "\\" in text:
        return load_definition(Path(name_or_path))
    if not (objects_dir() / f"{text}.toml").is_file():
        raise ObjectDefinitionError(
            text, "name", f"no shipped object of that name; available: {', '.join(list_objects())} "
            "(or pass the path of a .toml file)"
        )
    return _shipped(text)


@cache
def _shipped(name: str) -> ObjectDefinition:
    return load_definition(objects_dir() / f"{name}.toml")


def check_unique_names(definitions: Iterable[ObjectDefinition]) -> None:
    """Raises ObjectDefinitionError where two different definitions share a name (a scene
    names its meshes and bodies by it: one would be drawn and collided as the other); the
    same definition given twice (two beakers) is fine."""
    seen: dict[str, ObjectDefinition] = {}
    for definition in definitions:
        earlier = seen.setdefault(definition.name, definition)
        if earlier != definition:
            raise ObjectDefinitionError(
                definition.source, "name", f"{definition.name!r} is also the name of "
                f"{earlier.source}, a different object: give each object file its own name")
