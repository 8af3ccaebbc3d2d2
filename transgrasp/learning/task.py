"""The low-level learning task: lift the nearest glass with `ee_delta` steps.

One definition serves the expert's evaluation, its demonstrations, behaviour cloning and
RL, so that they measure the same thing. `PR2GlassGrasp-v0` as registered, with the
thesis's five glasses and three opaque distractors placed `band`'s distance from the
robot, the nearest glass the target, and episodes of `TASK_STEPS` control steps: a grasp
from the arm's tucked `home` pose at the planner's speeds takes 7–11 s of simulated time,
more than the registration's 10 s (250 steps) leaves once the arm has to wait on itself.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from transgrasp_env.envs import PR2_GLASS_GRASP_ID, PR2_GLASS_GRASP_V1_ID

TASK_STEPS = 400  # control steps (16 s at 25 Hz)
TASK_BANDS = {"near_middle": (0.45, 0.9), "near": (0.35, 0.5)}  # m from the robot
NEAR_TARGET = "beaker_250ml"  # the "near" task's target, alone in its band (as Table 6.2's)
NEAR_OTHERS = (0.45, 0.8)  # m: the others in the "near" task


def task_kwargs(band: str = "near_middle", obs_mode: str = "state",
                control_mode: str = "ee_delta", width: int = 160, height: int = 120,
                reward_type: str = "sparse") -> dict[str, Any]:
    """The env's keyword arguments for the task in `band` ("near_middle": every object
    0.45–0.9 m out and the nearest glass the target; "near": the beaker 0.35–0.5 m out, the
    others beyond it)."""
    if band not in TASK_BANDS:
        raise ValueError(f"band must be one of {tuple(TASK_BANDS)}, got {band!r}")
    placement: dict[str, Any] = {"distance_range": TASK_BANDS[band], "target": "nearest"}
    if band == "near":
        placement = {"distance_range": NEAR_OTHERS, "object_ranges": {NEAR_TARGET: TASK_BANDS[band]},
                     "target": NEAR_TARGET}
    return {**placement, "obs_mode": obs_mode, "control_mode": control_mode,
            "width": width, "height": height, "reward_type": reward_type,
            "max_episode_steps": TASK_STEPS}


TASK_VERSIONS = {"v0": PR2_GLASS_GRASP_ID, "v1": PR2_GLASS_GRASP_V1_ID}


def make_task_env(band: str = "near_middle", version: str = "v0", **kwargs) -> gym.Env:
    """`gym.make` of the task on the env `version` ("v0"; "v1": its dense reward makes
    knocking glass over a failure; see `task_kwargs` for the keywords)."""
    if version not in TASK_VERSIONS:
        raise ValueError(f"version must be one of {tuple(TASK_VERSIONS)}, got {version!r}")
    return gym.make(TASK_VERSIONS[version], **task_kwargs(band, **kwargs))
