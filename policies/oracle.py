"""The ground-truth oracle: a `grasp_pose` action from the privileged object poses in `info`.

It plans like the grasp controller does with ground truth — the target's taught grasps,
turned to the first reachable approach whose corridor is clear of the other objects — and
hands the chosen tool pose to the env as one `grasp_pose` action. For headless grasp
experiments and the demo; a perception-driven policy replaces `info` with estimates.
"""

from __future__ import annotations

import numpy as np

from transgrasp_env.control import ArmIK, PlanFailure, plan_grasp
from transgrasp_env.envs import grasp_pose_action
from transgrasp_env.objects import load_object
from transgrasp_env.scene import PlacedObject, Table

BASE_BODY = "base_footprint"


class OracleGraspPolicy:
    """Maps (observation, info) of `TransGrasp/PR2GlassGrasp-v0` to a `grasp_pose` action.

    Needs `observation["joint_pos"]` and, from `info`, `object_poses`, `object_kinds`,
    `object_names`, `target_index`. `table` must be the scene's (the env's default).
    `last_plan` holds the latest plan, or the `PlanFailure` that says why there is none.
    """

    def __init__(self, table: Table = Table(), side: str = "right") -> None:
        self.table = table
        self.side = side
        self.last_plan = None

    def __call__(self, observation: dict, info: dict) -> np.ndarray:
        robot_q = np.asarray(observation["joint_pos"], dtype=float)
        poses = np.asarray(info["object_poses"], dtype=float)
        definitions = [load_object(kind) for kind in info["object_kinds"]]
        target = int(info["target_index"])
        # plan in the IK model's world, which the robot's base joints place the base in
        probe = ArmIK(self.table, self.side)
        probe.tool_pose(robot_q)
        world_from_base = probe.configuration.get_transform_frame_to_world(
            BASE_BODY, "body").as_matrix()
        world = world_from_base @ poses
        others = [(world[i, :2, 3].copy(), d.profile.max_radius,
                   float(world[i, 2, 3] + d.profile.height))
                  for i, d in enumerate(definitions) if i != target]
        ik = ArmIK(self.table, self.side,
                   obstacles=tuple((xy[0], xy[1], r, top) for xy, r, top in others))
        placed = PlacedObject(name=info["object_names"][target],
                              kind=info["object_kinds"][target],
                              optical_class=definitions[target].optical_class,
                              pose=world[target], distance=float(np.linalg.norm(
                                  world[target, :2, 3] - world_from_base[:2, 3])),
                              definition=definitions[target])
        plan = plan_grasp(ik, robot_q, placed, world[target], others)
        self.last_plan = plan
        if isinstance(plan, PlanFailure):
            # no clear, reachable grasp: aim the first taught grasp straight from the robot
            # (the env will report it unreachable or blocked)
            from transgrasp_env.control.grasp_planner import side_grasp_pose

            grasp = definitions[target].grasps[0]
            point = world[target, :3, 3] + world[target, :3, 2] * grasp.height
            yaw = float(np.arctan2(point[1] - world_from_base[1, 3],
                                   point[0] - world_from_base[0, 3]))
            pose, opening = side_grasp_pose(point, yaw), grasp.opening
        else:
            pose, opening = plan.grasp_pose, plan.grasp.opening
        base_from_world = np.linalg.inv(world_from_base)
        return grasp_pose_action(base_from_world @ pose, opening)
