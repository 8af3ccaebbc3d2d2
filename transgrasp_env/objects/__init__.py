"""Glassware and distractor objects: definition files, their meshes and collision pieces."""

from .definition import (
    OPTICAL_CLASSES,
    Grasp,
    ObjectDefinition,
    Profile,
    load_definition,
    parse_definition,
)
from .errors import ObjectDefinitionError
from .geometry import (
    MassProperties,
    collision_piece_count,
    collision_pieces,
    mass,
    mass_properties,
    model_points,
    outer_shell,
    render_mesh,
)
from .library import THESIS_OBJECTS, check_unique_names, list_objects, load_object
from .pose_models import glass_pose_models, pose_model

__all__ = [
    "OPTICAL_CLASSES",
    "THESIS_OBJECTS",
    "Grasp",
    "MassProperties",
    "check_unique_names",
    "ObjectDefinition",
    "ObjectDefinitionError",
    "Profile",
    "collision_piece_count",
    "collision_pieces",
    "list_objects",
    "load_definition",
    "load_object",
    "mass",
    "mass_properties",
    "model_points",
    "glass_pose_models",
    "outer_shell",
    "parse_definition",
    "pose_model",
    "render_mesh",
]
