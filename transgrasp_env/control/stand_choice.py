"""Which arm, from where: the executor's rule for a commanded grasp, and the planner's search.

`executor_choice` is how the env carries out a commanded grasp (world tool pose) knowing
only the table: from where the base stands if an arm reaches it, else from the first
standing pose, in order of travel, from which one does; arms in order of their shoulder's
distance to the grasp. `plan_with_stands` is the planner's side: the first stand and arm
with a reachable grasp clear of the obstacles, checked against `executor_choice` so that
the env, given that grasp, stands and moves as the plan says.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from transgrasp_env.control.arm_model import Obstacle
from transgrasp_env.control.base_planner import Stand, drive_path, path_length, standing_poses
from transgrasp_env.control.grasp_planner import (GraspPlan, PlanFailure, motion_clear,
                                                  executor_plan, plan_grasp)
from transgrasp_env.control.ik import ArmIK
from transgrasp_env.grasp_action import commanded_pose
from transgrasp_env.objects import Grasp
from transgrasp_env.pr2.names import Side
from transgrasp_env.scene import PlacedObject
from transgrasp_env.scene.table import Table

ARMS: tuple[Side, ...] = ("right", "left")
STANDS_PER_EDGE = 3  # standing poses tried along each edge of the table


@dataclass(frozen=True)
class Choice:
    """A base pose to grasp from (`stand` None: where the base stands now), the arm, the plan."""

    stand: Stand | None
    side: Side
    plan: GraspPlan
    path: tuple[tuple[float, float, float], ...] = ()  # base waypoints, world (x, y, yaw)


def base_xy_yaw(base_pose: np.ndarray) -> tuple[float, float, float]:
    return (float(base_pose[0, 3]), float(base_pose[1, 3]),
            float(np.arctan2(base_pose[1, 0], base_pose[0, 0])))


def arms_for(arm: str) -> tuple[Side, ...]:
    """The arms an `arm` setting may use ("right", "left", or "auto": both); ValueError for
    any other."""
    if arm == "auto":
        return ARMS
    if arm not in ARMS:
        raise ValueError(f"arm must be 'right', 'left' or 'auto', got {arm!r}")
    return (arm,)


def stands_by_travel(table: Table, base_pose: np.ndarray, target_xy: np.ndarray
                     ) -> list[tuple[Stand, tuple]]:
    """Standing poses for `target_xy` with their paths, shortest first: on every edge the
    `STANDS_PER_EDGE` straightest across from the target, so that each side's approaches
    are tried (a glass blocked from one side is often clear from another)."""
    start = base_xy_yaw(base_pose)
    found, per_edge = [], {}
    for stand in standing_poses(table, target_xy):  # each edge's straightest first
        if np.hypot(stand.x - start[0], stand.y - start[1]) < 1e-3 and \
                abs(np.angle(np.exp(1j * (stand.yaw - start[2])))) < 1e-3:
            continue  # that is where it stands: tried first as "here"
        if per_edge.get(stand.edge, 0) == STANDS_PER_EDGE:
            continue
        per_edge[stand.edge] = per_edge.get(stand.edge, 0) + 1
        path = drive_path(table, start, stand)
        found.append((path_length(path), stand, tuple(path)))
    found.sort(key=lambda item: item[0])
    return [(stand, path) for _, stand, path in found]


def _arm_order(sides: Sequence[Side], table: Table, base_pose: np.ndarray, q_robot: np.ndarray,
               point: np.ndarray) -> list[Side]:
    """`sides` by their shoulder's horizontal distance to `point`, nearest first."""
    def distance(side: Side) -> float:
        ik = ArmIK(side, table, (), base_pose=base_pose)
        shoulder = ik.shoulder_position(ik.from_robot(q_robot))
        return float(np.hypot(*(shoulder[:2] - point[:2])))
    return sorted(sides, key=distance)


def executor_choice(table: Table, base_pose: np.ndarray, q_robot: np.ndarray, target: str,
                    grasp: Grasp, grasp_pose: np.ndarray, arm: str = "right",
                    base_motion: bool = False) -> Choice | None:
    """How the env executes the commanded world `grasp_pose`: here, or (`base_motion`) from
    the nearest stand in travel from which an arm reaches it; None if none does."""
    point = grasp_pose[:3, 3]
    places: list[tuple[Stand | None, np.ndarray, tuple]] = [(None, base_pose, ())]
    if base_motion:
        places += [(s, s.pose, p) for s, p in stands_by_travel(table, base_pose, point)]
    for stand, pose, path in places:
        for side in _arm_order(arms_for(arm), table, pose, q_robot, point):
            executor = ArmIK(side, table, (), base_pose=pose)
            plan = executor_plan(executor, executor.from_robot(q_robot), target, grasp,
                                 grasp_pose)
            if plan is not None:
                return Choice(stand, side, plan, path)
    return None


def plan_with_stands(table: Table, base_pose: np.ndarray, q_robot: np.ndarray,
                     target: PlacedObject, target_pose: np.ndarray, others: list[Obstacle],
                     arm: str = "right", base_motion: bool = False,
                     table_tolerance: float = 0.0) -> Choice | PlanFailure:
    """The first reachable grasp of `target` clear of `others` (world), from here or, with
    `base_motion`, from a stand along the table; one the env's `executor_choice` carries out
    from the same place with the same arm (or, if it would pick another, one still clear).
    `table_tolerance`: how well the table's front edge is known (`plan_grasp`)."""
    places: list[tuple[Stand | None, np.ndarray, tuple]] = [(None, base_pose, ())]
    if base_motion:
        places += [(s, s.pose, p) for s, p in stands_by_travel(table, base_pose,
                                                                target_pose[:2, 3])]
    failures: list[PlanFailure] = []
    for stand, pose, path in places:
        for side in _arm_order(arms_for(arm), table, pose, q_robot, target_pose[:3, 3]):
            ik = ArmIK(side, table, others, base_pose=pose)
            executed: list[Choice] = []

            def as_planned(plan: GraspPlan, stand=stand, side=side, executed=executed) -> bool:
                """Whether the env, given this grasp as an action from here, stands and
                moves as planned (or its motion is still clear)."""
                choice = executor_choice(table, base_pose, q_robot, target.name, plan.grasp,
                                         commanded_pose(plan.grasp_pose, base_pose), arm,
                                         base_motion)
                if choice is None or not ((choice.side, choice.stand) == (side, stand)
                                          or _clear(choice, table, others, base_pose)):
                    return False
                executed.append(choice)
                return True

            plan = plan_grasp(ik, ik.from_robot(q_robot), target, target_pose, others,
                              table_tolerance, as_planned)
            if isinstance(plan, PlanFailure):
                failures.append(plan)
                continue
            if executed:
                return executed[-1]
            return Choice(stand, side, plan, path)
    blocked = [f for f in failures if f.reason == "blocked"]
    reason = "blocked" if blocked else "unreachable"
    where = f"from here and {len(places) - 1} stands" if base_motion else "from here"
    return PlanFailure(target.name, reason, f"no clear, reachable grasp {where} with "
                                            f"{' or '.join(arms_for(arm))} arm")


def _clear(choice: Choice, table: Table, others: list[Obstacle], base_pose: np.ndarray) -> bool:
    """Whether the motion of `choice` (from `base_pose` if it does not drive) keeps its
    clearances from `others`."""
    pose = choice.stand.pose if choice.stand is not None else base_pose
    ik = ArmIK(choice.side, table, others, base_pose=pose)
    return motion_clear(ik, choice.plan)


__all__ = ["ARMS", "Choice", "arms_for", "base_xy_yaw", "executor_choice", "plan_with_stands",
           "stands_by_travel"]
