"""Seeded scenes of the PR2 before a table of glassware and distractors."""

from transgrasp_env.scene.builder import PlacedObject, Scene, build_scene
from transgrasp_env.scene.table import Table

__all__ = ["PlacedObject", "Scene", "Table", "build_scene"]
