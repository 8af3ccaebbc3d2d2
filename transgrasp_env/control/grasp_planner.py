"""Choosing a grasp: the object's taught grasps, turned to a reachable, clear approach.

Every grasp is a side grasp (the objects are solids of revolution): the fingers close
horizontally across the axis, so the free choices are the approach direction around the
axis and how far the approach tilts down from horizontal. Candidates start level and
straight from the arm's shoulder and fan out; the first whose corridor — fingers, wrist
and forearm behind the grasp point, a strip that rises with a tilted approach and so
passes over shorter neighbours — is clear of the other objects and whose pre-grasp, grasp
and lift the IK reaches within tolerance, every configuration clear, is chosen.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from transgrasp_env.control.arm_model import Obstacle
from transgrasp_env.control.ik import ORIENTATION_TOLERANCE, POSITION_TOLERANCE, ArmIK
from transgrasp_env.objects import Grasp
from transgrasp_env.poses import interpolate_poses, pose_error
from transgrasp_env.scene import PlacedObject

PRE_GRASP_BACKOFF = 0.10  # m back along the approach
LIFT_HEIGHT = 0.15  # m
CORRIDOR_LENGTH = 0.45  # m from the fingertips back past the wrist to the forearm
FINGERTIP_REACH = 0.03  # m the fingertips reach beyond the grasp point
FINGER_WIDTH = 0.04  # m from a pad's inner face to the outside of its fingertip, plus margin
ARM_CLEARANCE_BELOW = 0.04  # m: objects this far below the grasp height pass under the arm
YAW_OFFSETS = np.radians([0, 15, -15, 30, -30, 45, -45, 60, -60, 75, -75, 90, -90])
PITCHES = np.radians([0, 20, 40, 60, 80])  # approach tilted down: keeps the forearm off the table


SAFE_ABOVE_OBJECTS = 0.08  # m: the arm comes in this far above the tallest object ...
ABOVE_STEP = 0.05  # m: ... or, out of reach there, this much lower at a time
TRANSIT_ABOVE_TABLE = 0.25  # m: for a commanded grasp, which knows nothing of the objects,
# the tallest is taken this tall (the library's tallest glass, the graduated cylinder)
TRANSIT_SPEED = 0.12  # m/s of the tool frame between waypoints
APPROACH_SPEED = 0.04  # m/s into the grasp and up with the object: the arm lags its command,
# and the slower it goes the less it cuts the corner (a pad can clip a thin test tube)
SETTLE_STEPS = 60  # extra IK steps allowed at a path's end to converge onto its last pose
CLEARANCE_SLACK = 0.8  # a planned motion may use up to this share of each clearance, no more


@dataclass(frozen=True)
class GraspPlan:
    """A chosen grasp of one object: tool-frame waypoints (world 4×4) — above the
    pre-grasp, pre-grasp, grasp, lift — and the IK's joint paths through them."""

    target: str
    grasp: Grasp
    yaw: float  # rad, approach direction in the world's xy plane
    pitch: float  # rad, approach tilted down from horizontal
    above: np.ndarray
    pre_grasp: np.ndarray
    grasp_pose: np.ndarray
    lift: np.ndarray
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
                       others: list[Obstacle], pitch: float = 0.0) -> list[int]:
    """Indices of `others` the open gripper and forearm would touch, coming in along `yaw`
    tilted down by `pitch`: a rectangle as wide as the open fingers, from the fingertips
    back along the approach, that an object's circle must not cut. The strip rises with the
    approach, so it passes over an object wherever its underside is more than
    `ARM_CLEARANCE_BELOW` above the object's top."""
    approach = np.array([np.cos(yaw), np.sin(yaw)])
    across = np.array([-approach[1], approach[0]])
    tips = grasp_point[:2] + approach * FINGERTIP_REACH * np.cos(pitch)
    half_width = opening / 2 + FINGER_WIDTH
    rise = np.sin(pitch)
    conflicts = []
    for i, other in enumerate(others):
        headroom = other.top - (grasp_point[2] - ARM_CLEARANCE_BELOW)
        if headroom < 0:
            continue  # the whole strip passes over it
        length = CORRIDOR_LENGTH + FINGERTIP_REACH  # along the approach, from the fingertips
        if rise > 0:  # the strip is low enough to touch it only this far back
            length = min(length, FINGERTIP_REACH + headroom / rise)
        offset = np.array([other.x, other.y]) - tips
        behind = -(offset @ approach)  # horizontal distance back from the fingertips
        outside_along = max(0.0, -behind, behind - length * np.cos(pitch))
        outside_across = max(0.0, abs(offset @ across) - half_width)
        if np.hypot(outside_along, outside_across) < other.radius:
            conflicts.append(i)
    return conflicts


def track_path(ik: ArmIK, q_start: np.ndarray, poses: list[np.ndarray], speed: float,
               move_torso: bool, keep_clear: bool = True) -> tuple[np.ndarray, ...] | None:
    """The IK's configurations, one per control step, walking the tool through `poses` at
    `speed` and settling on the last within 1 mm / 1°; None if it does not get there, or
    (`keep_clear`) if it passes closer to the table or an obstacle than the plan allows."""
    trajectory, q = [], np.array(q_start, dtype=float)
    for a, b in zip(poses, poses[1:]):
        steps = max(1, int(np.ceil(np.linalg.norm(b[:3, 3] - a[:3, 3]) / (speed * ik.dt))))
        for pose in interpolate_poses(a, b, np.arange(1, steps + 1) / steps):
            q = ik.step(q, pose, move_torso)
            trajectory.append(q)
    for _ in range(SETTLE_STEPS):
        position, orientation = pose_error(ik.tool_pose(q), poses[-1])
        if position <= POSITION_TOLERANCE and orientation <= ORIENTATION_TOLERANCE:
            return tuple(trajectory) if not keep_clear or keeps_clear(ik, trajectory) else None
        q = ik.step(q, poses[-1], move_torso)
        trajectory.append(q)
    return None


def keeps_clear(ik: ArmIK, trajectory: list[np.ndarray]) -> bool:
    """Whether every other configuration (and the last) keeps at least half of each of the
    IK's clearances."""
    checked = trajectory[::2] + trajectory[-1:]
    return all(ik.clearance_used(q) <= CLEARANCE_SLACK for q in checked)


def plan_waypoints(ik: ArmIK, q_start: np.ndarray, target: str, grasp: Grasp,
                   grasp_pose: np.ndarray, tallest: float, keep_clear: bool = True
                   ) -> GraspPlan | None:
    """Above → pre-grasp → grasp → lift for one tool pose, or None if the IK misses any.

    The arm comes in `SAFE_ABOVE_OBJECTS` over `tallest`, or, where it cannot go on from
    that high over the pre-grasp to the grasp, lower (in `ABOVE_STEP` steps): first at the
    highest whose waypoints the IK reaches each from the last one's solution, then, where
    that path is not walked through, at each height from the top — the path is what
    counts, and solving waypoint after waypoint is only the quick test (the arm ends its
    transit in another posture; a centimetre of table edge more or less changes which
    heights a walk gets through). A planner keeps every path clear (`keep_clear`); an executor of a commanded
    grasp only tracks it (what it touches, it touches)."""
    pre_grasp = grasp_pose.copy()
    pre_grasp[:3, 3] -= PRE_GRASP_BACKOFF * grasp_pose[:3, 0]
    lift = grasp_pose.copy()
    lift[2, 3] += LIFT_HEIGHT
    if not ik.solve(q_start, grasp_pose, True).reached:
        return None  # the grasp itself is out of reach: no way in will help
    highest = max(pre_grasp[2, 3], tallest + SAFE_ABOVE_OBJECTS)
    aboves = []
    for height in np.arange(highest, pre_grasp[2, 3] - 1e-9, -ABOVE_STEP):
        above = pre_grasp.copy()
        above[2, 3] = height
        aboves.append(above)
    first = next((a for a in aboves if _solves_chain(
        ik, q_start, ((a, True), (pre_grasp, False), (grasp_pose, False), (lift, False)))),
        None)
    for above in ([first] if first is not None else []) + [a for a in aboves if a is not first]:
        plan = _tracked_plan(ik, q_start, target, grasp, (above, pre_grasp, grasp_pose, lift),
                             keep_clear)
        if plan is not None:
            return plan
    return None


def _tracked_plan(ik: ArmIK, q_start: np.ndarray, target: str, grasp: Grasp,
                  waypoints: tuple[np.ndarray, ...], keep_clear: bool) -> GraspPlan | None:
    """The plan walking the tool through above, pre-grasp, grasp and lift, or None where
    the IK does not get there (or, `keep_clear`, comes too close)."""
    above, pre_grasp, grasp_pose, lift = waypoints
    start = ik.tool_pose(q_start)
    transit = track_path(ik, q_start, [start, above, pre_grasp], TRANSIT_SPEED, True,
                         keep_clear)
    if transit is None:
        return None
    approach_path = track_path(ik, transit[-1], [pre_grasp, grasp_pose], APPROACH_SPEED, False,
                               keep_clear)
    if approach_path is None:
        return None
    lift_path = track_path(ik, approach_path[-1], [grasp_pose, lift], APPROACH_SPEED, False,
                           keep_clear)
    if lift_path is None:
        return None
    approach = grasp_pose[:3, 0]
    return GraspPlan(target=target, grasp=grasp, yaw=float(np.arctan2(approach[1], approach[0])),
                     pitch=float(-np.arcsin(np.clip(approach[2], -1, 1))), above=above,
                     pre_grasp=pre_grasp, grasp_pose=grasp_pose, lift=lift, transit=transit,
                     approach=approach_path, lift_path=lift_path)


def _solves_chain(ik: ArmIK, q: np.ndarray, poses) -> bool:
    """Whether the IK reaches each (pose, move_torso) in turn, each from the last solution."""
    for pose, move_torso in poses:
        solution = ik.solve(q, pose, move_torso)
        if not solution.reached:
            return False
        q = solution.q
    return True


def executor_plan(executor: ArmIK, q_start: np.ndarray, target: str, grasp: Grasp,
                  grasp_pose: np.ndarray) -> GraspPlan | None:
    """The motion the env's `grasp_pose` execution makes for a commanded grasp: planned
    with an IK that knows the table and nothing else, in as high as the library's tallest
    object allows, every path only tracked. None if the IK misses a waypoint."""
    return plan_waypoints(executor, q_start, target, grasp, grasp_pose,
                          executor.table.height + TRANSIT_ABOVE_TABLE, keep_clear=False)


def plan_grasp(ik: ArmIK, q_start: np.ndarray, target: PlacedObject, target_pose: np.ndarray,
               others: list[Obstacle]) -> GraspPlan | PlanFailure:
    """The first reachable, clear grasp of `target` (at `target_pose`) from IK
    configuration `q_start`, or why there is none.

    Each candidate's motion is the one a commanded grasp is executed with
    (`executor_plan`); it is taken when every configuration of it keeps half of `ik`'s
    clearances from the table and from `others` (`ik`'s obstacles)."""
    shoulder = ik.shoulder_position(q_start)
    position = target_pose[:3, 3]
    facing = np.arctan2(position[1] - shoulder[1], position[0] - shoulder[0])
    executor = ArmIK(ik.side, ik.table, (), ik.dt, ik.base_pose)
    corridor_blocked, motion_blocked, unreachable = 0, 0, 0
    candidates = [(grasp, pitch, offset) for grasp in target.definition.grasps
                  for pitch in PITCHES for offset in YAW_OFFSETS]
    for grasp, pitch, offset in candidates:
        point = position + target_pose[:3, 2] * grasp.height
        yaw = float(facing + offset)
        if corridor_conflicts(point, yaw, grasp.opening, others, float(pitch)):
            corridor_blocked += 1
            continue
        plan = executor_plan(executor, q_start, target.name, grasp,
                             side_grasp_pose(point, yaw, float(pitch)))
        if plan is None:
            unreachable += 1
        elif all(keeps_clear(ik, list(path)) for path in (plan.transit, plan.approach,
                                                            plan.lift_path)):
            return plan
        else:
            motion_blocked += 1
    if unreachable and not motion_blocked:
        return PlanFailure(target.name, "unreachable",
                           f"IK misses 1 mm / 1° for all {unreachable} clear approaches")
    return PlanFailure(target.name, "blocked",
                       f"{corridor_blocked} approaches pass through other objects, the arm "
                       f"would touch them on {motion_blocked}, {unreachable} out of reach")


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
