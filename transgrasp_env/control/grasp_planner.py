"""Choosing a grasp: the object's taught grasps, turned to a reachable, clear approach.

Every grasp is a side grasp (the objects are solids of revolution): the fingers close
horizontally across the axis, so the free choices are the approach direction around the
axis and how far the approach tilts down from horizontal. Candidates start level and
straight from the arm's shoulder and fan out; the first whose corridor — fingers, wrist
and forearm behind the grasp point — is clear of the other objects and whose pre-grasp,
grasp and lift poses the IK reaches within tolerance is chosen.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from transgrasp_env.control.arm_model import Obstacle
from transgrasp_env.control.ik import ORIENTATION_TOLERANCE, POSITION_TOLERANCE, ArmIK, IKSolution
from transgrasp_env.objects import Grasp
from transgrasp_env.poses import interpolate_pose, pose_error
from transgrasp_env.scene import PlacedObject

PRE_GRASP_BACKOFF = 0.10  # m back along the approach
LIFT_HEIGHT = 0.15  # m
CORRIDOR_LENGTH = 0.45  # m from the fingertips back past the wrist to the forearm
FINGERTIP_REACH = 0.03  # m the fingertips reach beyond the grasp point
FINGER_WIDTH = 0.04  # m from a pad's inner face to the outside of its fingertip, plus margin
ARM_CLEARANCE_BELOW = 0.04  # m: objects this far below the grasp height pass under the arm
YAW_OFFSETS = np.radians([0, 15, -15, 30, -30, 45, -45, 60, -60, 75, -75, 90, -90])
PITCHES = np.radians([0, 20, 40])  # approach tilted down: keeps the forearm off the table


SAFE_ABOVE_OBJECTS = 0.08  # m: the arm comes in this far above the tallest object
TRANSIT_SPEED = 0.12  # m/s of the tool frame between waypoints
APPROACH_SPEED = 0.04  # m/s into the grasp and up with the object: the arm lags its command,
# and the slower it goes the less it cuts the corner (a pad can clip a thin test tube)
SETTLE_STEPS = 60  # extra IK steps allowed at a path's end to converge onto its last pose
CLEARANCE_SLACK = 0.5  # a planned trajectory may use up to half of each clearance, no more


@dataclass(frozen=True)
class GraspPlan:
    """A chosen grasp of one object: tool-frame waypoints (world 4×4) and the IK
    configurations (torso + arm) that reach each within 1 mm / 1° — above the pre-grasp,
    pre-grasp, grasp, lift."""

    target: str
    grasp: Grasp
    yaw: float  # rad, approach direction in the world's xy plane
    pitch: float  # rad, approach tilted down from horizontal
    above: np.ndarray
    pre_grasp: np.ndarray
    grasp_pose: np.ndarray
    lift: np.ndarray
    solutions: tuple[IKSolution, ...]  # one per waypoint, in order
    # joint trajectories (IK configuration per control step) of the three moving stages, made by
    # tracking the Cartesian paths with the IK — every step within its clearance limits
    transit: tuple[np.ndarray, ...] = ()
    approach: tuple[np.ndarray, ...] = ()
    lift_path: tuple[np.ndarray, ...] = ()

    @property
    def waypoints(self) -> tuple[np.ndarray, ...]:
        return self.above, self.pre_grasp, self.grasp_pose, self.lift


@dataclass(frozen=True)
class PlanFailure:
    """Why no grasp could be chosen: 'unreachable' or 'blocked', with details."""

    target: str
    reason: str
    detail: str


def side_grasp_pose(position: np.ndarray, yaw: float, pitch: float = 0.0) -> np.ndarray:
    """Tool-frame pose closing at `position`: approach (tool x) along `yaw`, tilted down by
    `pitch`; the fingers (tool y) close horizontally."""
    approach = np.array([np.cos(yaw) * np.cos(pitch), np.sin(yaw) * np.cos(pitch), -np.sin(pitch)])
    across = np.array([-np.sin(yaw), np.cos(yaw), 0.0])
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([approach, across, np.cross(approach, across)])
    pose[:3, 3] = position
    return pose


def corridor_conflicts(grasp_point: np.ndarray, yaw: float, opening: float,
                       others: list[Obstacle]) -> list[int]:
    """Indices of `others` the open gripper and forearm would touch, coming in along `yaw`:
    a strip as wide as the open fingers, from the fingertips back."""
    back = -np.array([np.cos(yaw), np.sin(yaw)])
    start = grasp_point[:2] - back * FINGERTIP_REACH
    half_width = opening / 2 + FINGER_WIDTH
    conflicts = []
    for i, other in enumerate(others):
        if other.top < grasp_point[2] - ARM_CLEARANCE_BELOW:
            continue
        xy = np.array([other.x, other.y])
        along = np.clip((xy - start) @ back, 0.0, CORRIDOR_LENGTH + FINGERTIP_REACH)
        gap = np.linalg.norm(xy - (start + along * back))
        if gap < other.radius + half_width:
            conflicts.append(i)
    return conflicts


def track_path(ik: ArmIK, q_start: np.ndarray, poses: list[np.ndarray], speed: float,
               move_torso: bool) -> tuple[np.ndarray, ...] | None:
    """The IK's configurations, one per control step, walking the tool through `poses` at
    `speed` and settling on the last within 1 mm / 1°; None if it does not get there."""
    trajectory, q = [], np.array(q_start, dtype=float)
    for a, b in zip(poses, poses[1:]):
        steps = max(1, int(np.ceil(np.linalg.norm(b[:3, 3] - a[:3, 3]) / (speed * ik.dt))))
        for k in range(1, steps + 1):
            q = ik.step(q, interpolate_pose(a, b, k / steps), move_torso)
            trajectory.append(q)
    for _ in range(SETTLE_STEPS):
        position, orientation = pose_error(ik.tool_pose(q), poses[-1])
        if position <= POSITION_TOLERANCE and orientation <= ORIENTATION_TOLERANCE:
            return tuple(trajectory) if _keeps_clear(ik, trajectory) else None
        q = ik.step(q, poses[-1], move_torso)
        trajectory.append(q)
    return None


def _keeps_clear(ik: ArmIK, trajectory: list[np.ndarray]) -> bool:
    """Whether every other configuration (and the last) keeps half the IK's clearances."""
    checked = trajectory[::2] + trajectory[-1:]
    return all(ik.clearance_violation(q) <= _allowed_violation(ik) for q in checked)


def _allowed_violation(ik: ArmIK) -> float:
    return CLEARANCE_SLACK * min(limit.minimum_distance_from_collisions
                                 for limit in ik.clearance_limits)


def plan_waypoints(ik: ArmIK, q_start: np.ndarray, target: str, grasp: Grasp,
                   grasp_pose: np.ndarray, tallest: float) -> GraspPlan | None:
    """Above → pre-grasp → grasp → lift for one tool pose, or None if the IK misses any."""
    pre_grasp = grasp_pose.copy()
    pre_grasp[:3, 3] -= PRE_GRASP_BACKOFF * grasp_pose[:3, 0]
    lift = grasp_pose.copy()
    lift[2, 3] += LIFT_HEIGHT
    above = pre_grasp.copy()
    above[2, 3] = max(above[2, 3], tallest + SAFE_ABOVE_OBJECTS)
    solutions = []
    q = q_start
    for pose, move_torso in ((above, True), (pre_grasp, False), (grasp_pose, False),
                             (lift, False)):
        solution = ik.solve(q, pose, move_torso)
        if not solution.reached:
            return None
        solutions.append(solution)
        q = solution.q
    start = ik.tool_pose(q_start)
    transit = track_path(ik, q_start, [start, above, pre_grasp], TRANSIT_SPEED, True)
    if transit is None:
        return None
    approach_path = track_path(ik, transit[-1], [pre_grasp, grasp_pose], APPROACH_SPEED, False)
    if approach_path is None:
        return None
    lift_path = track_path(ik, approach_path[-1], [grasp_pose, lift], APPROACH_SPEED, False)
    if lift_path is None:
        return None
    approach = grasp_pose[:3, 0]
    return GraspPlan(target=target, grasp=grasp, yaw=float(np.arctan2(approach[1], approach[0])),
                     pitch=float(-np.arcsin(np.clip(approach[2], -1, 1))), above=above,
                     pre_grasp=pre_grasp, grasp_pose=grasp_pose, lift=lift,
                     solutions=tuple(solutions), transit=transit, approach=approach_path,
                     lift_path=lift_path)


def plan_grasp(ik: ArmIK, q_start: np.ndarray, target: PlacedObject, target_pose: np.ndarray,
               others: list[Obstacle]) -> GraspPlan | PlanFailure:
    """The first reachable, clear grasp of `target` (at `target_pose`) from IK
    configuration `q_start`, or why there is none."""
    shoulder = ik.shoulder_position(q_start)
    position = target_pose[:3, 3]
    facing = np.arctan2(position[1] - shoulder[1], position[0] - shoulder[0])
    tallest = tallest_top(target, target_pose, others)
    blocked, unreachable = 0, []
    candidates = [(grasp, pitch, offset) for grasp in target.definition.grasps
                  for pitch in PITCHES for offset in YAW_OFFSETS]
    for grasp, pitch, offset in candidates:
        point = position + target_pose[:3, 2] * grasp.height
        yaw = float(facing + offset)
        if corridor_conflicts(point, yaw, grasp.opening, others):
            blocked += 1
            continue
        grasp_pose = side_grasp_pose(point, yaw, float(pitch))
        plan = plan_waypoints(ik, q_start, target.name, grasp, grasp_pose, tallest)
        if plan is not None:
            return plan
        unreachable.append(f"{grasp.name}@{np.degrees(yaw):.0f}°/{np.degrees(pitch):.0f}°")
    if unreachable:
        return PlanFailure(target.name, "unreachable",
                           f"IK misses 1 mm / 1° for all {len(unreachable)} clear approaches")
    return PlanFailure(target.name, "blocked",
                       f"all {blocked} approaches pass through other objects")


def tallest_top(target: PlacedObject, target_pose: np.ndarray, others: list[Obstacle]) -> float:
    """Height (z, m) of the highest object top, the target's included."""
    return max([o.top for o in others] + [target_pose[2, 3] + target.definition.profile.height])


def other_objects(data: mujoco.MjData, objects: tuple[PlacedObject, ...], target: str
                  ) -> list[Obstacle]:
    """Every object but `target`, where it stands now, as an upright cylinder."""
    out = []
    for placed in objects:
        if placed.name == target:
            continue
        position = data.body(placed.name).xpos
        out.append(Obstacle(float(position[0]), float(position[1]),
                            placed.definition.profile.max_radius,
                            float(position[2] + placed.definition.profile.height)))
    return out
