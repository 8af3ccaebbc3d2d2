"""Seeded scenes of the PR2 before a table of glassware and distractors."""

from transgrasp_env.scene.builder import PlacedObject, Scene, build_scene, draw_layout
from transgrasp_env.scene.pool import PoolError, ScenePool
from transgrasp_env.scene.table import Table

__all__ = ["PlacedObject", "PoolError", "Scene", "ScenePool", "Table", "build_scene",
           "draw_layout"]
