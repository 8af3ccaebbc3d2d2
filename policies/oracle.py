"""The ground-truth oracle: a `grasp_pose` action from the privileged object poses in `info`.

It plans like the grasp controller does with ground truth — the target's taught grasps,
turned to the first reachable approach whose corridor is clear of the other objects — and
hands the chosen tool pose to the env as one `grasp_pose` action. For headless grasp
experiments and the demo; a perception-driven policy replaces `info` with estimates.
"""

from __future__ import annotations

import numpy as np

from transgrasp_env.control import ArmIK, Obstacle, PlanFailure, plan_grasp
from transgrasp_env.control.grasp_planner import side_grasp_pose
from transgrasp_env.envs import grasp_pose_action
from transgrasp_env.objects import load_object
from transgrasp_env.scene import PlacedObject, Table


class OracleGraspPolicy:
    """Maps (observation, info) of `TransGrasp/PR2GlassGrasp-v0` to a `grasp_pose` action.

    Needs `observation["joint_pos"]` and, from `info`, `object_poses`, `object_kinds`,
    `object_names`, `target_index`. `table` must be the scene's (the env's default). It
    plans in the robot's base frame, the frame of the IK and of the action.
    `last_plan` holds the latest plan, or the `PlanFailure` that says why there is none.
    """

    def __init__(self, table: Table = Table(), side: str = "right") -> None:
        self.table = table
        self.side = side
        self.last_plan = None

    def __call__(self, observation: dict, info: dict) -> np.ndarray:
        poses = np.asarray(info["object_poses"], dtype=float)  # base frame
        definitions = [load_object(kind) for kind in info["object_kinds"]]
        target = int(info["target_index"])
        others = [Obstacle(float(poses[i, 0, 3]), float(poses[i, 1, 3]), d.profile.max_radius,
                           float(poses[i, 2, 3] + d.profile.height))
                  for i, d in enumerate(definitions) if i != target]
        ik = ArmIK(self.side, self.table, others)
        placed = PlacedObject(name=info["object_names"][target],
                              kind=info["object_kinds"][target],
                              optical_class=definitions[target].optical_class,
                              pose=poses[target], distance=float(np.hypot(*poses[target, :2, 3])),
                              definition=definitions[target])
        q = ik.from_robot(observation["joint_pos"])
        plan = plan_grasp(ik, q, placed, poses[target], others)
        self.last_plan = plan
        if isinstance(plan, PlanFailure):
            # no clear, reachable grasp: aim the first taught grasp straight from the robot
            # (the env will report it unreachable or blocked)
            grasp = definitions[target].grasps[0]
            point = poses[target, :3, 3] + poses[target, :3, 2] * grasp.height
            pose = side_grasp_pose(point, float(np.arctan2(point[1], point[0])))
            return grasp_pose_action(pose, grasp.opening)
        return grasp_pose_action(plan.grasp_pose, plan.grasp.opening)
