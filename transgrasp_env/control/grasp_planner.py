"""Choosing a grasp: the object's taught grasps, turned to a reachable, clear approach.

Every grasp is a side grasp (the objects are solids of revolution): the fingers close
horizontally across the axis, so the free choices are the approach direction around the
axis and how far the approach tilts down from horizontal. Candidates start level and
straight from the arm's shoulder and fan out; the first whose corridor — fingers, wrist
and forearm behind the grasp point, a strip that rises with a tilted approach and so
passes over shorter neighbours — is clear of the other objects, whose palm stays off the
glass itself, and whose pre-grasp, grasp and lift the IK reaches within tolerance on the
straight line in, every configuration clear, is chosen.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from transgrasp_env.control.arm_model import Obstacle
from transgrasp_env.control.ik import ORIENTATION_TOLERANCE, POSITION_TOLERANCE, ArmIK
from transgrasp_env.control.planner_config import PLANNER
from transgrasp_env.objects import Grasp, Profile
from transgrasp_env.poses import interpolate_poses, pose_error
from transgrasp_env.scene import PlacedObject, Table
from transgrasp_env.scene.table import NEAREST_FRONT

Transit = tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]  # (way over, way down)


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
    # the last `descent` steps of `transit` are the way down onto the pre-grasp: the gripper
    # opens there, over the corridor the grasp is checked clear in, and stays closed before —
    # the clearances are kept by a closed gripper (the IK's), open fingers reach past them
    descent: int = 0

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
    `PLANNER.arm_clearance_below` above the object's top."""
    approach = np.array([np.cos(yaw), np.sin(yaw)])
    across = np.array([-approach[1], approach[0]])
    tips = grasp_point[:2] + approach * PLANNER.fingertip_reach * np.cos(pitch)
    half_width = opening / 2 + PLANNER.finger_width
    rise = np.sin(pitch)
    conflicts = []
    for i, other in enumerate(others):
        headroom = other.top - (grasp_point[2] - PLANNER.arm_clearance_below)
        if headroom < 0:
            continue  # the whole strip passes over it
        # along the approach, from the fingertips
        length = PLANNER.corridor_length + PLANNER.fingertip_reach
        if rise > 0:  # the strip is low enough to touch it only this far back
            length = min(length, PLANNER.fingertip_reach + headroom / rise)
        offset = np.array([other.x, other.y]) - tips
        behind = -(offset @ approach)  # horizontal distance back from the fingertips
        outside_along = max(0.0, -behind, behind - length * np.cos(pitch))
        outside_across = max(0.0, abs(offset @ across) - half_width)
        if np.hypot(outside_along, outside_across) < other.radius:
            conflicts.append(i)
    return conflicts


def palm_clear(grasp_pose: np.ndarray, foot: np.ndarray, profile: Profile) -> bool:
    """Whether the palm, with the tool at `grasp_pose`, stays `PLANNER.target_clearance` outside the
    upright target standing at `foot` (world) with `profile` (the fingers straddle the glass;
    the palm must not touch it)."""
    local = np.stack(np.meshgrid(*(np.linspace(low, high, 5) for low, high in PLANNER.palm_box),
                                 indexing="ij"), -1).reshape(-1, 3)
    points = local @ grasp_pose[:3, :3].T + grasp_pose[:3, 3]
    rz = profile.array()
    height = points[:, 2] - foot[2]
    radius = np.interp(height, rz[:, 1], rz[:, 0])
    inside = ((np.hypot(points[:, 0] - foot[0], points[:, 1] - foot[1])
               < radius + PLANNER.target_clearance)
              & (height < profile.height + PLANNER.target_clearance))
    return not inside.any()


def track_path(ik: ArmIK, q_start: np.ndarray, poses: list[np.ndarray], speed: float,
               move_torso: bool, keep_clear: bool = True, deviation: float = np.inf
               ) -> tuple[np.ndarray, ...] | None:
    """The IK's configurations, one per control step, walking the tool through `poses` at
    `speed` and settling on the last within 1 mm / 1°; None if it does not get there, if
    the tool strays more than `deviation` (m) from the path on the way, or (`keep_clear`)
    if it passes closer to the table or an obstacle than the plan allows."""
    trajectory, q = [], np.array(q_start, dtype=float)
    for a, b in zip(poses, poses[1:]):
        steps = max(1, int(np.ceil(np.linalg.norm(b[:3, 3] - a[:3, 3]) / (speed * ik.dt))))
        for pose in interpolate_poses(a, b, np.arange(1, steps + 1) / steps):
            q = ik.step(q, pose, move_torso)
            if np.isfinite(deviation) and \
                    np.linalg.norm(ik.tool_pose(q)[:3, 3] - pose[:3, 3]) > deviation:
                return None
            trajectory.append(q)
    for _ in range(PLANNER.settle_steps):
        position, orientation = pose_error(ik.tool_pose(q), poses[-1])
        if position <= POSITION_TOLERANCE and orientation <= ORIENTATION_TOLERANCE:
            return tuple(trajectory) if not keep_clear or keeps_clear(ik, trajectory) else None
        q = ik.step(q, poses[-1], move_torso)
        trajectory.append(q)
    return None


def motion_clear(ik: ArmIK, plan: GraspPlan) -> bool:
    """Whether `plan`'s motion keeps the clearances of `ik` (its obstacles, its table) —
    and, on the way over, `PLANNER.over_clearance` from every obstacle."""
    over = plan.transit[:len(plan.transit) - plan.descent]
    return (all(keeps_clear(ik, list(path)) for path in (plan.transit, plan.approach,
                                                         plan.lift_path))
            and all(ik.obstacle_gap(q) >= PLANNER.over_clearance for q in over[::2] + over[-1:]))


def keeps_clear(ik: ArmIK, trajectory: list[np.ndarray]) -> bool:
    """Whether every other configuration (and the last) keeps at least half of each of the
    IK's clearances."""
    checked = trajectory[::2] + trajectory[-1:]
    return all(ik.clearance_used(q) <= PLANNER.clearance_slack for q in checked)


def plan_waypoints(ik: ArmIK, q_start: np.ndarray, target: str, grasp: Grasp,
                   grasp_pose: np.ndarray, tallest: float, keep_clear: bool = True
                   ) -> GraspPlan | None:
    """Above → pre-grasp → grasp → lift for one tool pose, or None if the IK misses any.

    The arm comes in `PLANNER.safe_above_objects` over `tallest`, or, where it cannot go on from
    that high over the pre-grasp to the grasp, lower (in `PLANNER.above_step` steps): first at the
    highest whose waypoints the IK reaches each from the last one's solution, then, where
    that path is not walked through, at each height from the top — the path is what
    counts, and solving waypoint after waypoint is only the quick test (a centimetre of
    table edge more or less changes which heights a walk gets through). Where every walk
    ends in a posture the arm cannot go on from, the transit swings in joint space into the
    posture the grasp is solved in. The slow stages hold the torso, or move it where the
    arm alone falls short. A planner keeps every path clear (`keep_clear`); an executor of
    a commanded grasp only tracks it (what it touches, it touches)."""
    pre_grasp = grasp_pose.copy()
    pre_grasp[:3, 3] -= PLANNER.pre_grasp_backoff * grasp_pose[:3, 0]
    lift = grasp_pose.copy()
    lift[2, 3] += PLANNER.lift_height
    reached = ik.solve(q_start, grasp_pose, True)
    if not reached.reached:
        return None  # the grasp itself is out of reach: no way in will help
    highest = max(pre_grasp[2, 3], tallest + PLANNER.safe_above_objects)
    aboves = []
    for height in np.arange(highest, pre_grasp[2, 3] - 1e-9, -PLANNER.above_step):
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
    # every walk ended in a posture the arm cannot go on from: swing into the grasp's, high
    transit = _transit_to_posture(ik, q_start, reached.q, aboves[0], pre_grasp)
    if transit is not None:
        return _tracked_plan(ik, q_start, target, grasp, (aboves[0], pre_grasp, grasp_pose, lift),
                             keep_clear, transit)
    return None


def _transit(ik: ArmIK, q_start: np.ndarray, above: np.ndarray, pre_grasp: np.ndarray,
             keep_clear: bool) -> Transit | None:
    """Over to above the pre-grasp, settling there, then down onto it, on the line: the way
    down ends beside the glass, and a corner cut there sweeps the fingers over its top."""
    over = track_path(ik, q_start, [ik.tool_pose(q_start), above], PLANNER.transit_speed, True,
                      keep_clear)
    if over is None or dips_near_glass(ik, q_start, over, above):
        return None
    down = track_path(ik, over[-1], [above, pre_grasp], PLANNER.transit_speed, True, keep_clear,
                      PLANNER.descent_deviation)
    return None if down is None else (over, down)


def dips_near_glass(ik: ArmIK, q_start: np.ndarray, path: tuple[np.ndarray, ...], above: np.ndarray
          ) -> bool:
    """Whether the tool, on its way over from `q_start` to `above` (at `PLANNER.transit_speed`,
    then settling), drops more than `PLANNER.transit_dip` below the straight line between them
    within `PLANNER.near_the_glass` of the glass (its axis is the grasp point,
    `PLANNER.pre_grasp_backoff`
    beyond `above` along the approach): the IK's way over can sag far off the line, and
    there it passes through the glass it goes for. Elsewhere a sag is the arm's business."""
    start = ik.tool_pose(q_start)[:3, 3]
    steps = max(1, int(np.ceil(np.linalg.norm(above[:3, 3] - start)
                               / (PLANNER.transit_speed * ik.dt))))
    share = np.minimum(np.arange(1, len(path) + 1) / steps, 1.0)
    tool = np.array([ik.tool_pose(q)[:3, 3] for q in path])
    glass = above[:2, 3] + PLANNER.pre_grasp_backoff * above[:2, 0]
    near = np.hypot(*(tool[:, :2] - glass).T) < PLANNER.near_the_glass
    line = start[2] + (above[2, 3] - start[2]) * share
    return bool(np.any(near & (tool[:, 2] < line - PLANNER.transit_dip)))


def _transit_to_posture(ik: ArmIK, q_start: np.ndarray, q_grasp: np.ndarray,
                        above: np.ndarray, pre_grasp: np.ndarray) -> Transit | None:
    """A transit that ends in the posture the grasp is reached in: straight in joint space
    to above the pre-grasp as solved from the grasp's solution, then down to the
    pre-grasp; None where the IK misses either, or the swing passes too close to the table
    or an obstacle (in joint space nothing holds the arm off them) or dips (`dips_near_glass`)."""
    pre = ik.solve(q_grasp, pre_grasp, False)
    if not pre.reached:
        return None
    over = ik.solve(pre.q, above, False)
    if not over.reached:
        return None
    swing = _joint_space_path(ik, q_start, above, True, over.q, PLANNER.transit_speed)
    if swing is None or dips_near_glass(ik, q_start, swing, above):
        return None
    down = track_path(ik, swing[-1], [above, pre_grasp], PLANNER.transit_speed, False, False,
                      PLANNER.descent_deviation)
    return None if down is None else (swing, down)


def _tracked_plan(ik: ArmIK, q_start: np.ndarray, target: str, grasp: Grasp,
                  waypoints: tuple[np.ndarray, ...], keep_clear: bool,
                  transit: Transit | None = None) -> GraspPlan | None:
    """The plan walking the tool through above, pre-grasp, grasp and lift (or from the end
    of `transit`, made another way), or None where the IK does not get there (or,
    `keep_clear`, comes too close)."""
    above, pre_grasp, grasp_pose, lift = waypoints
    if transit is None:
        transit = _transit(ik, q_start, above, pre_grasp, keep_clear)
    if transit is None:
        return None
    over, down = transit
    approach_path = _held_or_moving_torso(ik, down[-1], [pre_grasp, grasp_pose], keep_clear,
                                          PLANNER.approach_deviation)
    if approach_path is None:
        return None
    lifted = _lift(ik, approach_path[-1], grasp_pose, lift, keep_clear)
    if lifted is None:
        return None
    lift, lift_path = lifted
    approach = grasp_pose[:3, 0]
    return GraspPlan(target=target, grasp=grasp, yaw=float(np.arctan2(approach[1], approach[0])),
                     pitch=float(-np.arcsin(np.clip(approach[2], -1, 1))), above=above,
                     pre_grasp=pre_grasp, grasp_pose=grasp_pose, lift=lift, transit=over + down,
                     approach=approach_path, lift_path=lift_path, descent=len(down))


def _lift(ik: ArmIK, q_start: np.ndarray, grasp_pose: np.ndarray, lift: np.ndarray,
          keep_clear: bool) -> tuple[np.ndarray, tuple[np.ndarray, ...]] | None:
    """Up with the glass to `lift`, or, where the arm does not get that high (at the edge
    of its reach the IK's last centimetres up hang on a hair), `PLANNER.low_lift_height` over the
    grasp: the lift pose and the path there."""
    low = grasp_pose.copy()
    low[2, 3] += PLANNER.low_lift_height
    for pose in (lift, low):
        path = _held_or_moving_torso(ik, q_start, [grasp_pose, pose], keep_clear) \
            or _joint_space_path(ik, q_start, pose, keep_clear)
        if path is not None:
            return pose, path
    return None


def _held_or_moving_torso(ik: ArmIK, q_start: np.ndarray, poses: list[np.ndarray],
                          keep_clear: bool, deviation: float = np.inf
                          ) -> tuple[np.ndarray, ...] | None:
    """A slow stage (into the grasp, up with the glass) with the torso held, or, where the
    arm alone does not get there from the height the transit left the torso at, with it."""
    for move_torso in (False, True):
        path = track_path(ik, q_start, poses, PLANNER.approach_speed, move_torso, keep_clear,
                          deviation)
        if path is not None:
            return path
    return None


def _joint_space_path(ik: ArmIK, q_start: np.ndarray, goal: np.ndarray, keep_clear: bool,
                      q_goal: np.ndarray | None = None, speed: float = PLANNER.approach_speed
                      ) -> tuple[np.ndarray, ...] | None:
    """Straight in joint space to `q_goal` (default: the IK's solution for `goal`), timed
    by the tool's straight-line travel at `speed`: up with the glass where tracking the
    line up gets stuck short of it. None where it is not reached or (`keep_clear`) passes
    too close."""
    if q_goal is None:
        solution = ik.solve(q_start, goal, True)
        if not solution.reached:
            return None
        q_goal = solution.q
    travel = np.linalg.norm(goal[:3, 3] - ik.tool_pose(q_start)[:3, 3])
    steps = max(1, int(np.ceil(travel / (speed * ik.dt))))
    path = [q_start + (q_goal - q_start) * k / steps for k in range(1, steps + 1)]
    return tuple(path) if not keep_clear or keeps_clear(ik, path) else None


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
                          executor.table.height + PLANNER.transit_above_table, keep_clear=False)


def plan_grasp(ik: ArmIK, q_start: np.ndarray, target: PlacedObject, target_pose: np.ndarray,
               others: list[Obstacle], table_tolerance: float = 0.0,
               accept: Callable[[GraspPlan], bool] | None = None) -> GraspPlan | PlanFailure:
    """The first reachable, clear grasp of `target` (at `target_pose`) from IK
    configuration `q_start`, or why there is none.

    Each candidate's motion is the one a commanded grasp is executed with
    (`executor_plan`); it is taken when every configuration of it keeps half of `ik`'s
    clearances from the table and from `others` (`ik`'s obstacles), and — for a table
    known to `table_tolerance` (m) — the executor reaches it too on each of
    `tables_within` it (near the edge of reach, a centimetre of edge or a fraction of a
    millimetre of height changes which motions the executor's IK gets through), and
    `accept` takes it (the caller's test that the env would carry it out as planned)."""
    shoulder = ik.shoulder_position(q_start)
    position = target_pose[:3, 3]
    facing = np.arctan2(position[1] - shoulder[1], position[0] - shoulder[0])
    executor = ArmIK(ik.side, ik.table, (), ik.dt, ik.base_pose)
    edges = [ArmIK(ik.side, table, (), ik.dt, ik.base_pose)
             for table in tables_within(ik.table, ik.base_pose, table_tolerance)]
    profile = target.definition.profile
    corridor_blocked, palm_blocked, motion_blocked, unreachable = 0, 0, 0, 0
    candidates = [(grasp, pitch, offset) for grasp in target.definition.grasps
                  for pitch in PLANNER.pitches for offset in PLANNER.yaw_offsets]
    for grasp, pitch, offset in candidates:
        point = position + target_pose[:3, 2] * grasp.height
        yaw = float(facing + offset)
        if corridor_conflicts(point, yaw, grasp.opening, others, float(pitch)):
            corridor_blocked += 1
            continue
        pose = side_grasp_pose(point, yaw, float(pitch))
        if not palm_clear(pose, position, profile):
            palm_blocked += 1
            continue
        plan = executor_plan(executor, q_start, target.name, grasp, pose)
        if plan is None:
            unreachable += 1
        elif not motion_clear(ik, plan):
            motion_blocked += 1
        elif not all(executor_plan(edge, q_start, target.name, grasp, pose) is not None
                     for edge in edges):
            unreachable += 1
        elif accept is None or accept(plan):
            return plan
        else:
            motion_blocked += 1
    if unreachable and not motion_blocked:
        return PlanFailure(target.name, "unreachable",
                           f"IK misses 1 mm / 1° for all {unreachable} clear approaches")
    return PlanFailure(target.name, "blocked",
                       f"{corridor_blocked} approaches pass through other objects, the palm "
                       f"would come down on the glass itself on {palm_blocked}, the arm "
                       f"would touch them on {motion_blocked}, {unreachable} out of reach")


def front_moved(table: Table, shift: float) -> Table:
    """`table` with its front edge `shift` (m) farther from the robot (no nearer than a
    table may be), its back edge kept."""
    front = max(table.front + shift, NEAREST_FRONT)
    return dataclasses.replace(table, front=front, depth=table.front + table.depth - front)


def edge_moved(table: Table, base_pose: np.ndarray, shift: float) -> Table:
    """`table` with the edge a base at `base_pose` (world 4×4) faces `shift` (m) farther
    from it: the front or the back edge, or both sides (the table is symmetric about y)."""
    heading = np.arctan2(base_pose[1, 0], base_pose[0, 0])
    if abs(np.cos(heading)) >= abs(np.sin(heading)):
        if np.cos(heading) > 0:
            return front_moved(table, shift)
        return dataclasses.replace(table, depth=table.depth - shift)
    return dataclasses.replace(table, width=table.width - 2 * shift)


def tables_within(table: Table, base_pose: np.ndarray, tolerance: float) -> list[Table]:
    """The tables a perceived `table` may be, for a base at `base_pose`: the edge it faces
    `tolerance` (m) nearer and farther, the top `PLANNER.height_tolerance` higher and lower; none
    for a table known exactly (`tolerance` 0)."""
    if tolerance <= 0:
        return []
    return [*(edge_moved(table, base_pose, shift) for shift in (-tolerance, tolerance)),
            *(dataclasses.replace(table, height=table.height + dz)
              for dz in (-PLANNER.height_tolerance, PLANNER.height_tolerance))]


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
