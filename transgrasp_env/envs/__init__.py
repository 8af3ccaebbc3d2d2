"""Gymnasium environments: `TransGrasp/PR2GlassGrasp-v0`, registered on `import transgrasp_env`.

Registration names the entry point by string, so importing the package stays light: the
environment module (mink, the sensor model) loads on first `gymnasium.make` or attribute use.
"""

from __future__ import annotations

import importlib

import gymnasium

PR2_GLASS_GRASP_ID = "TransGrasp/PR2GlassGrasp-v0"
MAX_EPISODE_STEPS = 250  # 10 s at the 25 Hz control rate

_LAZY = {"PR2GlassGraspEnv": "transgrasp_env.envs.pr2_glass_grasp_v0",
         "InvalidAction": "transgrasp_env.envs.pr2_glass_grasp_v0",
         "grasp_pose_action": "transgrasp_env.grasp_action",
         "grasp_pose_from_action": "transgrasp_env.grasp_action"}


def register_envs() -> None:
    """Registers the TransGrasp environments with Gymnasium (idempotent)."""
    if PR2_GLASS_GRASP_ID not in gymnasium.registry:
        gymnasium.register(id=PR2_GLASS_GRASP_ID,
                           entry_point="transgrasp_env.envs.pr2_glass_grasp_v0:PR2GlassGraspEnv",
                           max_episode_steps=MAX_EPISODE_STEPS)


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["InvalidAction", "MAX_EPISODE_STEPS", "PR2GlassGraspEnv", "PR2_GLASS_GRASP_ID",
           "grasp_pose_action", "grasp_pose_from_action", "register_envs"]
