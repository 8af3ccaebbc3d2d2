"""The one planning API for `grasp_pose` actions: the env's executor and both policies call it.

A `GraspPlanner` knows the table (true or perceived), the arm setting and whether the base
may move. `plan` gives a grasp of a target clear of the obstacles, from here or a stand
along the table, that the env's executor carries out as planned (`Choice`), or a typed
`PlanFailure` with its reason; `execution` is the executor's own rule for a commanded tool
pose — which arm, from where — so that a policy can ask what the env will do with an
action instead of re-deriving it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from transgrasp_env.control.arm_model import Obstacle
from transgrasp_env.control.grasp_planner import PlanFailure, edge_moved, side_grasp_pose
from transgrasp_env.control.stand_choice import Choice, arms_for, executor_choice, plan_with_stands
from transgrasp_env.objects import Grasp
from transgrasp_env.scene import PlacedObject
from transgrasp_env.scene.table import Table


@dataclass(frozen=True)
class GraspPlanner:
    """Plans and predicts `grasp_pose` executions on `table` (world frame) with `arm`
    ("right", "left" or "auto": whichever reaches), the base fixed or (`base_motion`)
    driving to a stand along the table; `table_tolerance` (m): how well the table's facing
    edge is known (a perceived table: plans are checked with it that much either way)."""

    table: Table
    arm: str = "right"
    base_motion: bool = False
    table_tolerance: float = 0.0

    def __post_init__(self) -> None:
        arms_for(self.arm)

    def plan(self, base_pose: np.ndarray, joint_pos: np.ndarray, target: PlacedObject,
             obstacles: Sequence[Obstacle]) -> Choice | PlanFailure:
        """The first reachable taught grasp of `target` (its `pose`, world) clear of
        `obstacles`, from where the base stands (`base_pose`, world) or, with base motion, a
        stand; the env, given it as an action, stands, picks the arm and moves as planned.
        A `PlanFailure` ("unreachable", "blocked") says why there is none."""
        return plan_with_stands(self.table, np.asarray(base_pose, float), joint_pos, target,
                                target.pose, list(obstacles), self.arm, self.base_motion,
                                self.table_tolerance)

    def execution(self, base_pose: np.ndarray, joint_pos: np.ndarray, grasp: Grasp,
                  grasp_pose: np.ndarray, target: str = "commanded") -> Choice | None:
        """How the env's executor carries out a commanded world tool pose `grasp_pose`: from
        here if an arm reaches it, else (base motion) from the nearest stand in travel that
        does, arms by their shoulder's distance; None where none reaches it."""
        return executor_choice(self.table, np.asarray(base_pose, float), joint_pos, target,
                               grasp, grasp_pose, self.arm, self.base_motion)

    def on_table(self, table: Table) -> GraspPlanner:
        """The same planner on another table (a belief about the real one)."""
        return dataclasses.replace(self, table=table)

    def facing_edge_moved(self, base_pose: np.ndarray, shift: float) -> GraspPlanner:
        """The planner on the table whose edge the base at `base_pose` faces lies `shift` (m)
        farther, the base fixed: would the env reach from here were the edge elsewhere?"""
        return dataclasses.replace(self, table=edge_moved(self.table, base_pose, shift),
                                   base_motion=False)

    @staticmethod
    def aim(point: np.ndarray, yaw: float, pitch: float = 0.0) -> np.ndarray:
        """A side-grasp tool pose (world 4×4) at `point`, approaching along `yaw`, tilted
        down by `pitch` (rad)."""
        return side_grasp_pose(np.asarray(point, float), float(yaw), float(pitch))
