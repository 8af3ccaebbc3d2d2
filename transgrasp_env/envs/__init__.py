"""Gymnasium environments: `TransGrasp/PR2GlassGrasp-v0` and `-v1` (v0 with a dense reward that
knocking glass over cannot pay), registered on `import transgrasp_env`.

Registration names the entry point by string, so importing the package stays light: the
environment module (mink, the sensor model) loads on first `gymnasium.make` or attribute use.
"""

from __future__ import annotations

import importlib
import warnings

import gymnasium

PR2_GLASS_GRASP_ID = "TransGrasp/PR2GlassGrasp-v0"
PR2_GLASS_GRASP_V1_ID = "TransGrasp/PR2GlassGrasp-v1"
MAX_EPISODE_STEPS = 250  # 10 s at the 25 Hz control rate

_LAZY = {"PR2GlassGraspEnv": "transgrasp_env.envs.pr2_glass_grasp_v0",
         "PR2GlassGraspEnvV1": "transgrasp_env.envs.pr2_glass_grasp_v1",
         "InvalidAction": "transgrasp_env.envs.pr2_glass_grasp_v0",
         "grasp_pose_action": "transgrasp_env.grasp_action",
         "grasp_pose_from_action": "transgrasp_env.grasp_action"}


def register_envs() -> None:
    """Registers the TransGrasp environments with Gymnasium (idempotent)."""
    if PR2_GLASS_GRASP_ID not in gymnasium.registry:
        gymnasium.register(id=PR2_GLASS_GRASP_ID,
                           entry_point="transgrasp_env.envs.pr2_glass_grasp_v0:PR2GlassGraspEnv",
                           max_episode_steps=MAX_EPISODE_STEPS)
    # v1 changes only the dense reward and ends episodes that knock an object over: v0 is
    # not out of date, and Gymnasium's notice on each make of it would say so
    warnings.filterwarnings("ignore", message=".*PR2GlassGrasp-v0 is out of date",
                            category=DeprecationWarning)
    if PR2_GLASS_GRASP_V1_ID not in gymnasium.registry:
        gymnasium.register(id=PR2_GLASS_GRASP_V1_ID,
                           entry_point="transgrasp_env.envs.pr2_glass_grasp_v1:PR2GlassGraspEnvV1",
                           max_episode_steps=MAX_EPISODE_STEPS)


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["InvalidAction", "MAX_EPISODE_STEPS", "PR2GlassGraspEnv", "PR2GlassGraspEnvV1",
           "PR2_GLASS_GRASP_ID", "PR2_GLASS_GRASP_V1_ID", "grasp_pose_action",
           "grasp_pose_from_action", "register_envs"]
