"""The one planning API: a plan `GraspPlanner.plan` returns is carried out by the env's
`grasp_pose` executor from the same stand, with the same arm, along the same approach."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import transgrasp_env  # noqa: F401  (registers the env)
from policies import OracleGraspPolicy
from transgrasp_env import PR2_GLASS_GRASP_ID
from transgrasp_env.control import GraspPlanner, PlanFailure
from transgrasp_env.envs import grasp_pose_from_action
from transgrasp_env.objects import Grasp
from transgrasp_env.scene import Table


def _commanded(action: np.ndarray, base_pose: np.ndarray, table: Table) -> tuple[Grasp, np.ndarray]:
    """The grasp and world tool pose the env's executor is handed by a `grasp_pose` action."""
    base_from_tool, opening = grasp_pose_from_action(action)
    pose = np.asarray(base_pose, float) @ base_from_tool
    return Grasp(name="commanded", height=float(pose[2, 3] - table.height),
                 opening=min(opening, 0.09)), pose


@pytest.mark.slow
def test_the_executor_carries_out_plans_from_the_stand_and_arm_the_plan_says() -> None:
    """Plans of the oracle (which plans through `GraspPlanner.plan`) on 10 seeds, either arm:
    the executor's rule (`GraspPlanner.execution`, which the env runs on each action) takes
    the plan's stand and arm, and the approach it carries out is the plan's."""
    table = Table()
    env = gym.make(PR2_GLASS_GRASP_ID, obs_mode="state", control_mode="grasp_pose", arm="auto")
    oracle = OracleGraspPolicy(arm="auto")
    planned, sides = 0, set()
    for seed in range(10):
        observation, info = env.reset(seed=seed)
        action = oracle(observation, info)
        choice = oracle.last_choice
        if choice is None:
            assert isinstance(oracle.last_plan, PlanFailure)
            continue
        grasp, pose = _commanded(action, observation["base_pose"], table)
        executed = GraspPlanner(table, "auto").execution(observation["base_pose"],
                                                         observation["joint_pos"], grasp, pose)
        assert executed is not None, seed
        assert (executed.stand, executed.side) == (choice.stand, choice.side), seed
        np.testing.assert_allclose(executed.plan.grasp_pose, choice.plan.grasp_pose, atol=1e-6)
        planned += 1
        sides.add(choice.side)
    env.close()
    assert planned >= 8 and sides == {"left", "right"}


@pytest.mark.slow
def test_the_env_drives_to_the_planned_stand_and_grasps_with_the_planned_arm() -> None:
    """Through the env itself: a far target's plan drives to its stand along its path; a
    near one's is grasped from here with its arm."""
    for target_range, drives in (((1.0, 1.2), True), ((0.4, 0.6), False)):
        env = gym.make(PR2_GLASS_GRASP_ID, obs_mode="state", control_mode="grasp_pose",
                       arm="auto", base_motion=True, target="beaker_250ml",
                       object_ranges={"beaker_250ml": target_range})
        observation, info = env.reset(seed=1)
        oracle = OracleGraspPolicy(arm="auto", base_motion=True)
        action = oracle(observation, info)
        choice = oracle.last_choice
        assert choice is not None and (choice.stand is not None) is drives
        observation, _, _, _, info = env.step(action)
        if drives:
            assert info["grasp"]["stage"] == "drove"
            np.testing.assert_allclose(info["drive"]["path"], [list(p) for p in choice.path])
            np.testing.assert_allclose(observation["base_pose"], choice.stand.pose, atol=0.02)
        else:
            assert info["grasp"]["attempted"] and info["grasp"]["arm"] == choice.side
        env.close()
