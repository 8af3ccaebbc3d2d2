"""TransGrasp: a simulated PR2 that sees glassware as a Kinect does, finds it and grasps it."""

from __future__ import annotations

import os

# Headless by default: the choice must be made before mujoco is first imported.
os.environ.setdefault("MUJOCO_GL", "egl")

from transgrasp_env.pr2.model import load_pr2, load_pr2_spec  # noqa: E402
from transgrasp_env.scene import PlacedObject, Scene, Table, build_scene  # noqa: E402
from transgrasp_env.envs import PR2_GLASS_GRASP_ID, PR2_GLASS_GRASP_V1_ID, register_envs  # noqa: E402

register_envs()  # gymnasium.make("TransGrasp/PR2GlassGrasp-v0") works after the import

__all__ = ["PR2_GLASS_GRASP_ID", "PR2_GLASS_GRASP_V1_ID", "PlacedObject", "Scene", "Table",
           "build_scene", "load_pr2", "load_pr2_spec"]
