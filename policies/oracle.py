"""The ground-truth oracle: a `grasp_pose` action from the privileged object poses in `info`.

It plans like the grasp controller does with ground truth — the target's taught grasps,
turned to the first reachable approach whose corridor is clear of the other objects — and
hands the chosen tool pose to the env as one `grasp_pose` action. For headless grasp
experiments and the demo; a perception-driven policy replaces `info` with estimates.
"""

from __future__ import annotations

import numpy as np

from transgrasp_env.control import Choice, GraspPlanner, Obstacle, PlanFailure
from transgrasp_env.envs import grasp_pose_action
from transgrasp_env.objects import load_object
from transgrasp_env.scene import PlacedObject, Table


class OracleGraspPolicy:
    """Maps (observation, info) of `TransGrasp/PR2GlassGrasp-v0` to a `grasp_pose` action.

    Needs `observation["joint_pos"]` and `["base_pose"]` and, from `info`, `object_poses`,
    `object_kinds`, `object_names`, `target_index`. `table` must be the scene's (the env's
    default). `arm`: "right", "left" or "auto" (as the env's); `base_motion=True` (with the
    env's) plans from a stand along the table when nothing is reachable and clear from here.
    `last_plan` holds the latest plan, or the `PlanFailure` that says why there is none;
    `last_choice` where it grasps from and with which arm.
    """

    def __init__(self, table: Table = Table(), arm: str = "right",
                 base_motion: bool = False) -> None:
        self.planner = GraspPlanner(table, arm, base_motion)
        self.table, self.arm, self.base_motion = table, arm, base_motion
        self.last_plan = None
        self.last_choice: Choice | None = None

    def __call__(self, observation: dict, info: dict) -> np.ndarray:
        world_from_base = np.asarray(observation["base_pose"], dtype=float)
        poses = world_from_base @ np.asarray(info["object_poses"], dtype=float)  # world
        definitions = [load_object(kind) for kind in info["object_kinds"]]
        target = int(info["target_index"])
        others = [Obstacle(float(poses[i, 0, 3]), float(poses[i, 1, 3]), d.profile.max_radius,
                           float(poses[i, 2, 3] + d.profile.height))
                  for i, d in enumerate(definitions) if i != target]
        placed = PlacedObject(name=info["object_names"][target],
                              kind=info["object_kinds"][target],
                              optical_class=definitions[target].optical_class,
                              pose=poses[target], distance=float(np.hypot(*poses[target, :2, 3])),
                              definition=definitions[target])
        choice = self.planner.plan(world_from_base, observation["joint_pos"], placed, others)
        base_from_world = np.linalg.inv(world_from_base)
        if isinstance(choice, PlanFailure):
            self.last_plan, self.last_choice = choice, None
            # no clear, reachable grasp: aim the first taught grasp straight from the robot
            # (the env will report it unreachable or blocked)
            grasp = definitions[target].grasps[0]
            point = poses[target, :3, 3] + poses[target, :3, 2] * grasp.height
            local = base_from_world[:3, :3] @ point + base_from_world[:3, 3]
            pose = GraspPlanner.aim(local, float(np.arctan2(local[1], local[0])))
            return grasp_pose_action(pose, grasp.opening)
        self.last_plan, self.last_choice = choice.plan, choice
        return grasp_pose_action(base_from_world @ choice.plan.grasp_pose,
                                 choice.plan.grasp.opening)
