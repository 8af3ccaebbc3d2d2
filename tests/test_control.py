"""The grasp controller: IK that reaches or says it cannot, a force-limited gripper,
taught grasps, glass that breaks when squeezed too hard, and a grasp that lifts."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

import mink

from transgrasp_env import Table, build_scene
from transgrasp_env.camera import camera_intrinsics, camera_pose_optical, project_points
from transgrasp_env.control import (MAX_OBSTACLES, ArmIK, Gripper, GraspSequence, Obstacle,
                                    look_at, run_grasp)
from transgrasp_env.control.arm_model import arm_model, home_configuration, obstacle_geom
from transgrasp_env.control.grasp_planner import side_grasp_pose
from transgrasp_env.control.planner_config import PLANNER
from transgrasp_env.control.grasp_sequence import OPEN_SLACK, Stage
from transgrasp_env.control.ik import ORIENTATION_TOLERANCE, POSITION_TOLERANCE
from transgrasp_env.objects import ObjectDefinitionError, load_object
from transgrasp_env.poses import pose_error, site_pose
from transgrasp_env.pr2.model import bare_pr2, joint_max_velocity
from transgrasp_env.pr2.names import HEAD_CAMERA, arm_joints


@pytest.fixture(scope="module")
def ik() -> ArmIK:
    return ArmIK()


@pytest.fixture(scope="module")
def robot() -> mujoco.MjModel:
    return bare_pr2()


@pytest.mark.parametrize("side, position, yaw", [
    ("right", (0.55, -0.2, 0.85), -0.3), ("right", (0.7, 0.0, 0.9), 0.0),
    ("right", (0.5, -0.35, 1.0), -0.6), ("left", (0.55, 0.25, 0.85), 0.3)])
def test_ik_reaches_reachable_targets_within_1mm_and_1deg(side, position, yaw) -> None:
    ik = ArmIK(side)
    target = side_grasp_pose(np.array(position), yaw)
    solution = ik.solve(home_configuration(side), target)
    assert solution.reached
    position_error, orientation_error = pose_error(ik.tool_pose(solution.q), target)
    assert position_error <= POSITION_TOLERANCE and orientation_error <= ORIENTATION_TOLERANCE


def test_an_unreachable_target_is_reported_not_approximated(ik) -> None:
    solution = ik.solve(home_configuration(), side_grasp_pose(np.array([1.6, 0.0, 0.85]), 0.0))
    assert not solution.reached
    assert solution.position_error > 0.3


def test_the_arm_model_moves_the_tool_as_the_whole_robot_does(ik, robot) -> None:
    """The IK's model is the PR2 cut down to torso + arm: at any configuration of those
    joints its tool frame is where the full robot's is."""
    assert ik.joints == ("torso_lift_joint", *arm_joints("right")) and ik.model.nv == 8
    data = mujoco.MjData(robot)
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = home_configuration() + rng.uniform(-0.5, 0.5, 8) * [0.2, 1, 1, 1, 1, 1, 1, 1]
        q = np.clip(q, ik.model.jnt_range[:, 0], np.where(ik.model.jnt_limited,
                                                          ik.model.jnt_range[:, 1], np.inf))
        data.qpos[:] = robot.key("home").qpos
        data.qpos[ik.robot_qpos_addresses] = q
        mujoco.mj_kinematics(robot, data)
        np.testing.assert_allclose(ik.tool_pose(q), site_pose(data, "r_gripper_tool_frame"),
                                   atol=1e-9)
    np.testing.assert_array_equal(ik.from_robot(data.qpos), q)


def test_holding_the_torso_moves_the_arm_only(ik) -> None:
    start = home_configuration()
    target = side_grasp_pose(np.array([0.6, -0.2, 0.8]), -0.3)
    held = ik.solve(start, target, move_torso=False)
    free = ik.solve(start, target, move_torso=True)
    assert held.q[0] == pytest.approx(start[0], abs=1e-9)
    assert abs(free.q[0] - start[0]) > 1e-4  # the torso does take part when let


def test_each_ik_keeps_clear_of_its_own_obstacles() -> None:
    """Obstacles are placed in each IK's own copy of the one compiled arm model: an IK
    planned around an object measures its clearance from it; another IK, and the shared
    model, are untouched."""
    target = side_grasp_pose(np.array([0.62, -0.2, 0.95]), 0.0)
    free = ArmIK()
    reached = free.solve(home_configuration(), target)
    assert reached.reached
    # a cylinder right where the free solution puts the wrist
    wrist = free.configuration.data.body("r_wrist_roll_link").xpos
    blocked = ArmIK(obstacles=[Obstacle(float(wrist[0]), float(wrist[1]), 0.03, 1.2)])
    assert blocked.clearance_used(reached.q) > free.clearance_used(reached.q) + 0.5
    assert not blocked.solve(home_configuration(), target).reached
    parked = arm_model("right").geom_pos[arm_model("right").geom(obstacle_geom(0)).id]
    assert parked[2] < -5  # the shared model's obstacles stay parked
    with pytest.raises(ValueError, match="at most"):
        ArmIK(obstacles=[Obstacle(0.8, 0.0, 0.02, 0.9)] * (MAX_OBSTACLES + 1))


def test_a_grasp_inside_the_table_is_not_planned(ik) -> None:
    """The IK's linearised clearances can let a link slip into the table; the planner
    measures every configuration and refuses the path."""
    from transgrasp_env.control.grasp_planner import plan_waypoints
    from transgrasp_env.objects import Grasp

    table = Table()
    inside = side_grasp_pose(np.array([0.6, -0.2, table.height - 0.01]), -0.3, np.radians(40))
    solution = ik.solve(home_configuration(), inside)
    assert ik.clearance_used(solution.q) > 2  # the wrist is in the table top
    grasp = Grasp(name="low", height=0.0, opening=0.08)
    assert plan_waypoints(ik, home_configuration(), "x", grasp, inside, table.height + 0.2) is None
    above = side_grasp_pose(np.array([0.6, -0.2, table.height + 0.12]), 0.0, np.radians(40))
    plan = plan_waypoints(ik, home_configuration(), "x", grasp, above, table.height + 0.2)
    assert plan is not None and len(plan.approach) > 10


def test_a_way_in_the_waypoint_chain_misses_is_still_walked(ik, monkeypatch) -> None:
    """Solving above, pre-grasp, grasp and lift each from the last solution is a stricter
    test than the tracked motion: where it fails at every height, the path from the
    highest is walked all the same, and kept only if the IK gets there."""
    from transgrasp_env.control import grasp_planner
    from transgrasp_env.objects import Grasp

    table = Table()
    grasp = Grasp(name="body", height=0.1, opening=0.08)
    pose = side_grasp_pose(np.array([0.6, -0.2, table.height + 0.12]), 0.0, np.radians(40))
    chained = grasp_planner.plan_waypoints(ik, home_configuration(), "x", grasp, pose,
                                           table.height + 0.2)
    monkeypatch.setattr(grasp_planner, "_solves_chain", lambda *args: False)
    walked = grasp_planner.plan_waypoints(ik, home_configuration(), "x", grasp, pose,
                                          table.height + 0.2)
    assert chained is not None and walked is not None
    assert walked.above[2, 3] == pytest.approx(table.height + 0.2 + PLANNER.safe_above_objects)
    position_error, orientation_error = pose_error(ik.tool_pose(walked.lift_path[-1]), walked.lift)
    assert position_error <= POSITION_TOLERANCE and orientation_error <= ORIENTATION_TOLERANCE
    far = side_grasp_pose(np.array([1.5, -0.2, table.height + 0.12]), 0.0)
    assert grasp_planner.plan_waypoints(ik, home_configuration(), "x", grasp, far,
                                        table.height + 0.2) is None


def test_where_the_walks_get_stuck_the_plan_moves_the_torso_or_swings_in(ik, monkeypatch) -> None:
    """Fallbacks of the way in, each a whole plan that ends where the grasp says: the slow
    stages move the torso where the arm alone falls short, and the transit swings in joint
    space into the grasp's posture where every walked one ends in another."""
    from transgrasp_env.control import grasp_planner
    from transgrasp_env.objects import Grasp

    table = Table()
    grasp = Grasp(name="body", height=0.1, opening=0.08)
    pose = side_grasp_pose(np.array([0.6, -0.2, table.height + 0.12]), 0.0, np.radians(20))
    walk = grasp_planner.track_path

    def held_torso_stuck(ik_, q, poses, speed, move_torso, *args, **kwargs):
        if speed == PLANNER.approach_speed and not move_torso:
            return None
        return walk(ik_, q, poses, speed, move_torso, *args, **kwargs)

    def check(plan) -> None:
        assert plan is not None
        for path, goal in ((plan.transit, plan.pre_grasp), (plan.approach, plan.grasp_pose),
                           (plan.lift_path, plan.lift)):
            position, orientation = pose_error(ik.tool_pose(path[-1]), goal)
            assert position <= POSITION_TOLERANCE and orientation <= ORIENTATION_TOLERANCE
        assert ik.clearance_used(plan.transit[0]) <= 1  # starts out where the arm stands
        steps = np.abs(np.diff(np.array(plan.transit), axis=0)).max()
        assert steps < 0.1  # rad a control step: a motion, not a jump

    with monkeypatch.context() as patch:
        patch.setattr(grasp_planner, "track_path", held_torso_stuck)
        check(grasp_planner.plan_waypoints(ik, home_configuration(), "x", grasp, pose,
                                           table.height + 0.2))
    with monkeypatch.context() as patch:
        patch.setattr(grasp_planner, "_transit", lambda *args: None)
        swung = grasp_planner.plan_waypoints(ik, home_configuration(), "x", grasp, pose,
                                             table.height + 0.2)
        check(swung)
        np.testing.assert_allclose(swung.transit[0], home_configuration(), atol=0.1)


def test_a_way_over_that_sags_below_its_line_near_the_glass_is_refused(ik) -> None:
    """Sagging far off the line matters where it passes the glass (the grasp point, the
    backoff beyond `above`), not on the way there."""
    from transgrasp_env.control.grasp_planner import dips_near_glass

    table = Table()
    a, b = np.array([0.55, -0.3, table.height + 0.35]), np.array([0.6, 0.0, table.height + 0.3])
    start = ik.solve(home_configuration(), side_grasp_pose(a, 0.0)).q
    above = side_grasp_pose(b, 0.0)  # the glass stands at (0.7, 0.0)
    steps = int(np.ceil(np.linalg.norm(b - ik.tool_pose(start)[:3, 3])
                        / (PLANNER.transit_speed * ik.dt)))

    def walk(sag: float, where: float) -> tuple[np.ndarray, ...]:
        q, path = start, []
        for s in np.arange(1, steps + 1) / steps:
            point = a + (b - a) * s - [0, 0, sag * np.exp(-((s - where) / 0.08) ** 2)]
            q = ik.solve(q, side_grasp_pose(point, 0.0)).q
            path.append(q)
        return tuple(path)

    assert not dips_near_glass(ik, start, walk(0.0, 0.9), above)
    assert not dips_near_glass(ik, start, walk(PLANNER.transit_dip / 2, 0.9), above)
    assert not dips_near_glass(ik, start, walk(2 * PLANNER.transit_dip, 0.3), above)  # 25 cm
    assert dips_near_glass(ik, start, walk(2 * PLANNER.transit_dip, 0.9), above)  # 11 cm


def test_the_way_over_keeps_a_wider_clearance_from_the_other_objects() -> None:
    """The arm lags its command on the way over: a path that skims an object's top by the
    gripper's tight clearance (kept clear by `keeps_clear`) is refused all the same, and
    taken once the object is a little shorter."""
    from transgrasp_env.control.grasp_planner import (keeps_clear, motion_clear,
                                                      plan_waypoints)
    from transgrasp_env.objects import Grasp

    table = Table()
    grasp = Grasp(name="body", height=0.1, opening=0.08)
    pose = side_grasp_pose(np.array([0.6, -0.2, table.height + 0.12]), 0.0, np.radians(20))
    plan = plan_waypoints(ArmIK(), home_configuration(), "x", grasp, pose, table.height + 0.2)
    over = plan.transit[:len(plan.transit) - plan.descent]
    x, y, _ = ArmIK().tool_pose(over[len(over) // 2])[:3, 3]

    def standing_under(gap: float) -> ArmIK:
        """An IK with a thin cylinder under the way over, as tall as leaves `gap` (m)
        between it and the arm where the arm passes it closest (bisected on its top)."""
        low, high = table.height + 0.01, table.height + 0.6
        for _ in range(20):
            top = (low + high) / 2
            ik = ArmIK(obstacles=[Obstacle(float(x), float(y), 0.01, top)])
            low, high = (top, high) if min(ik.obstacle_gap(q) for q in over) > gap else (low, top)
        return ArmIK(obstacles=[Obstacle(float(x), float(y), 0.01, low)])

    skimming = standing_under(PLANNER.over_clearance / 2)
    assert all(keeps_clear(skimming, list(path)) for path in
               (plan.transit, plan.approach, plan.lift_path))
    assert not motion_clear(skimming, plan)
    assert motion_clear(standing_under(2 * PLANNER.over_clearance), plan)


@pytest.mark.slow
def test_a_grasp_is_taken_only_if_the_executor_reaches_it_on_a_table_off_by_the_tolerance(
        monkeypatch) -> None:
    """A perceived table's front edge is known to a centimetre: the plan must be one the
    env's IK carries out with the edge that much either way; and the caller's `accept`
    test passes over a candidate to the next."""
    from transgrasp_env.control import grasp_planner
    from transgrasp_env.scene import PlacedObject

    monkeypatch.setattr(grasp_planner, "PLANNER", dataclasses.replace(
        PLANNER, yaw_offsets_deg=(0, 15, -15), pitches_deg=(0, 20)))
    table = Table()
    beaker = load_object("beaker_250ml")
    pose = np.eye(4)
    pose[:3, 3] = [0.6, -0.2, table.height]
    target = PlacedObject(name="b", kind=beaker.name, optical_class=beaker.optical_class,
                          pose=pose, distance=0.6, definition=beaker)
    ik = ArmIK("right", table)
    plan = grasp_planner.plan_grasp(ik, home_configuration(), target, pose, [])
    assert isinstance(plan, grasp_planner.GraspPlan)
    first = (plan.yaw, plan.pitch)
    later = grasp_planner.plan_grasp(ik, home_configuration(), target, pose, [],
                                     accept=lambda p: (p.yaw, p.pitch) != first)
    assert isinstance(later, grasp_planner.GraspPlan) and (later.yaw, later.pitch) != first
    refused = grasp_planner.plan_grasp(ik, home_configuration(), target, pose, [],
                                       accept=lambda p: False)
    assert isinstance(refused, grasp_planner.PlanFailure) and refused.reason == "blocked"

    executor_plan = grasp_planner.executor_plan
    fronts = []

    def only_the_true_table(executor, *args):
        fronts.append(executor.table.front)
        return executor_plan(executor, *args) if executor.table.front == table.front else None

    monkeypatch.setattr(grasp_planner, "executor_plan", only_the_true_table)
    assert isinstance(grasp_planner.plan_grasp(ik, home_configuration(), target, pose, []),
                      grasp_planner.GraspPlan)
    edge = grasp_planner.plan_grasp(ik, home_configuration(), target, pose, [],
                                    table_tolerance=0.01)
    assert isinstance(edge, grasp_planner.PlanFailure) and edge.reason == "unreachable"
    assert {0.29, 0.30} <= {round(f, 3) for f in fronts}  # the edge nearer is tried


def test_a_perceived_table_is_checked_with_the_edge_the_base_faces_moved_and_its_height() -> None:
    """Planned on a perceived table, a grasp must be reached with the edge the base faces
    (front, back, or the sides from a side stand) a tolerance either way (a front edge no
    nearer than a table may be) and the top a fraction of a millimetre higher and lower;
    on a table known exactly, on it alone."""
    from transgrasp_env.control.grasp_planner import edge_moved, tables_within

    table = Table()

    def facing(yaw: float) -> np.ndarray:
        pose = np.eye(4)
        pose[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
        return pose

    front = edge_moved(table, facing(0.0), 0.01)
    assert (front.front, front.front + front.depth) == pytest.approx((0.31, 1.5))
    back = edge_moved(table, facing(np.pi), 0.01)
    assert (back.front, back.depth, back.width) == pytest.approx((0.3, 1.19, 1.4))
    side = edge_moved(table, facing(-np.pi / 2), -0.01)  # at the left edge, facing -y
    assert (side.front, side.depth, side.width) == pytest.approx((0.3, 1.2, 1.42))
    nearest = edge_moved(Table(front=0.2, depth=1.3), facing(0.0), -0.01)
    assert (nearest.front, nearest.front + nearest.depth) == pytest.approx((0.2, 1.5))
    assert tables_within(table, facing(0.0), 0.0) == []
    variants = tables_within(table, facing(np.pi / 2), 0.01)
    assert sorted(t.width for t in variants) == pytest.approx([1.38, 1.4, 1.4, 1.42])
    assert sorted(t.height for t in variants) == pytest.approx(
        [0.75 - PLANNER.height_tolerance, 0.75, 0.75, 0.75 + PLANNER.height_tolerance])


@pytest.mark.slow
def test_where_the_arm_does_not_reach_the_full_lift_it_lifts_less(ik, monkeypatch) -> None:
    """The lift rises `PLANNER.lift_height`, or, where the arm does not get that high, a lower
    `PLANNER.low_lift_height` that still counts as lifted; a grasp that cannot be lifted that far
    either is not planned."""
    from transgrasp_env.control import grasp_planner
    from transgrasp_env.control.grasp_success import LIFTED
    from transgrasp_env.objects import Grasp

    table = Table()
    grasp = Grasp(name="body", height=0.1, opening=0.08)
    pose = side_grasp_pose(np.array([0.6, -0.2, table.height + 0.12]), 0.0, np.radians(40))
    full = grasp_planner.plan_waypoints(ik, home_configuration(), "x", grasp, pose,
                                        table.height + 0.2)
    assert full.lift[2, 3] - pose[2, 3] == pytest.approx(PLANNER.lift_height)
    monkeypatch.setattr(grasp_planner, "PLANNER",
                        dataclasses.replace(PLANNER, lift_height=2.0))  # out of any reach
    low = grasp_planner.plan_waypoints(ik, home_configuration(), "x", grasp, pose,
                                       table.height + 0.2)
    assert low.lift[2, 3] - pose[2, 3] == pytest.approx(PLANNER.low_lift_height)
    assert PLANNER.low_lift_height > LIFTED
    position_error, orientation_error = pose_error(ik.tool_pose(low.lift_path[-1]), low.lift)
    assert position_error <= POSITION_TOLERANCE and orientation_error <= ORIENTATION_TOLERANCE
    monkeypatch.setattr(grasp_planner, "PLANNER", dataclasses.replace(
        PLANNER, lift_height=2.0, low_lift_height=2.0))
    assert grasp_planner.plan_waypoints(ik, home_configuration(), "x", grasp, pose,
                                        table.height + 0.2) is None


def test_poses_between_two_poses_run_straight_and_slerp() -> None:
    from scipy.spatial.transform import Rotation, Slerp

    from transgrasp_env.poses import interpolate_poses, pose_matrix

    a = pose_matrix([0.1, -0.2, 0.8], Rotation.from_euler("xyz", [0.1, 0.2, 0.3]).as_matrix())
    b = pose_matrix([0.5, 0.3, 1.0], Rotation.from_euler("xyz", [1.0, -0.5, 2.0]).as_matrix())
    fractions = np.array([0.0, 0.25, 0.5, 1.0])
    poses = interpolate_poses(a, b, fractions)
    slerp = Slerp([0, 1], Rotation.from_matrix([a[:3, :3], b[:3, :3]]))
    for pose, s in zip(poses, fractions):
        np.testing.assert_allclose(pose[:3, 3], (1 - s) * a[:3, 3] + s * b[:3, 3], atol=1e-12)
        np.testing.assert_allclose(pose[:3, :3], slerp(s).as_matrix(), atol=1e-12)
        np.testing.assert_array_equal(pose[3], [0, 0, 0, 1])


def test_the_corridor_rises_with_the_approach_and_ends_at_the_fingertips() -> None:
    from transgrasp_env.control.grasp_planner import corridor_conflicts

    grasp = np.array([0.6, 0.0, 0.80])  # coming in along +x: the arm reaches back towards −x
    short = Obstacle(0.45, 0.0, 0.035, 0.85)  # 5 cm above the grasp, 15 cm back along it
    tall = Obstacle(0.45, 0.0, 0.035, 1.10)
    assert corridor_conflicts(grasp, 0.0, 0.08, [short, tall]) == [0, 1]  # level: both
    steep = np.radians(60)
    assert corridor_conflicts(grasp, 0.0, 0.08, [short, tall], steep) == [1]  # passes over
    beyond = Obstacle(0.72, 0.0, 0.035, 1.10)  # just past the fingertips, not in their way
    beside = Obstacle(0.6, 0.11, 0.035, 1.10)  # against the open finger
    assert corridor_conflicts(grasp, 0.0, 0.08, [beyond, beside]) == [1]


def test_the_palm_box_bounds_the_pr2_palm() -> None:
    """The planner's palm box is the palm mesh's extent in the tool frame."""
    from transgrasp_env.pr2.names import tool_frame

    model = arm_model("right")
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    site = model.site(tool_frame("right")).id
    palm = next(g for g in range(model.ngeom) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH
                and model.mesh(model.geom_dataid[g]).name == "gripper_palm"
                and model.body(model.geom_bodyid[g]).name == "r_wrist_roll_link")
    mesh = model.geom_dataid[palm]
    vertices = model.mesh_vert[model.mesh_vertadr[mesh]:model.mesh_vertadr[mesh]
                               + model.mesh_vertnum[mesh]]
    world = vertices @ data.geom_xmat[palm].reshape(3, 3).T + data.geom_xpos[palm]
    local = (world - data.site_xpos[site]) @ data.site_xmat[site].reshape(3, 3)
    np.testing.assert_allclose(local.min(0), [low for low, _ in PLANNER.palm_box], atol=1e-3)
    np.testing.assert_allclose(local.max(0), [high for _, high in PLANNER.palm_box], atol=1e-3)


def test_a_steep_approach_low_on_a_short_glass_puts_the_palm_on_its_rim() -> None:
    from transgrasp_env.control.grasp_planner import palm_clear

    beaker = load_object("beaker_250ml").profile  # Ø 70 × 95 mm
    foot = np.array([0.6, 0.0, 0.75])
    def clear(height: float, pitch_deg: float) -> bool:
        return palm_clear(side_grasp_pose(foot + [0, 0, height], 0.0, np.radians(pitch_deg)),
                          foot, beaker)
    assert clear(0.05, 0) and clear(0.05, 20)  # the palm stops outside the wall
    assert not clear(0.05, 60)  # comes down on the rim
    assert clear(0.065, 60) and clear(0.065, 80)  # higher up, it passes over it


def test_a_path_the_ik_slides_off_is_not_tracked(ik) -> None:
    """Held off by a clearance, the IK can stray sideways from the straight line and settle
    onto the end pose after it: with a `deviation` bound that path is refused."""
    from transgrasp_env.control.grasp_planner import track_path

    table = Table()
    start = ik.solve(home_configuration(), side_grasp_pose(
        np.array([0.55, -0.2, table.height + 0.1]), 0.0)).q
    a = ik.tool_pose(start)
    b = a.copy()
    b[0, 3] += 0.08

    class Straying:  # the IK, aiming 1 cm to the side of each pose on the way
        dt = ik.dt

        def __init__(self) -> None:
            self.steps = 0

        def step(self, q, pose, move_torso):
            self.steps += 1
            aside = pose.copy()
            aside[1, 3] += 0.01 if self.steps < 40 else 0.0
            return ik.step(q, aside, move_torso)

        def tool_pose(self, q=None):
            return ik.tool_pose(q)

    straight = track_path(ik, start, [a, b], 0.04, False, keep_clear=False, deviation=0.004)
    assert straight is not None
    assert track_path(Straying(), start, [a, b], 0.04, False, keep_clear=False) is not None
    assert track_path(Straying(), start, [a, b], 0.04, False, keep_clear=False,
                      deviation=0.004) is None


def test_joint_velocity_limits_are_the_urdfs(ik) -> None:
    from transgrasp_env.pr2.derive import urdf_joint_velocities

    urdf = urdf_joint_velocities()
    velocity = next(limit for limit in ik.limits if isinstance(limit, mink.VelocityLimit))
    for joint in ik.joints:
        assert joint_max_velocity(ik.model, joint) == pytest.approx(urdf[joint])
    np.testing.assert_allclose(velocity.limit, [urdf[j] for j in ik.joints])


_PAD_UNDER = """
<mujoco>
  <option timestep="0.002"/>
  <worldbody>
    <geom name="pad" type="box" size="0.02 0.003 0.01" euler="90 0 0"/>
    <body name="load" pos="0 0 {z}">
      <freejoint/>
      {geoms}
    </body>
  </worldbody>
</mujoco>"""
_ROOF = ('<geom type="box" size="0.03 0.02 0.002" pos="0 0.0141 -0.0141" euler="-45 0 0" '
         'mass="0.1"/><geom type="box" size="0.03 0.02 0.002" pos="0 -0.0141 -0.0141" '
         'euler="45 0 0" mass="0.1"/>')
_SLAB = '<geom type="box" size="0.03 0.03 0.002" mass="0.2"/>'


@pytest.mark.parametrize("geoms, z, normals_over_weight", [(_SLAB, 0.006, 1.0),
                                                           (_ROOF, 0.02, np.sqrt(2))])
def test_pad_squeeze_counts_what_the_pad_presses(geoms, z, normals_over_weight) -> None:
    """A 0.2 kg load resting on a pad (its face normal up) is squeezed by its weight, whether
    it lies flat or straddles the pad's edges on two pieces at ±45° — where the contacts'
    normal forces add up to √2 times the weight (a glass stem's convex pieces do this)."""
    from transgrasp_env.control.pad_squeeze import PadSqueeze

    model = mujoco.MjModel.from_xml_string(_PAD_UNDER.format(z=z, geoms=geoms))
    data = mujoco.MjData(model)
    for _ in range(1500):
        mujoco.mj_step(model, data)
    assert np.abs(data.qvel).max() < 1e-6  # at rest
    owner = np.where(model.geom_bodyid == model.body("load").id, 0, -1)
    squeeze = PadSqueeze(model, np.array([model.geom("pad").id]), owner, 1).at(model, data)
    weight = 0.2 * 9.81
    assert squeeze.shape == (1, 1) and squeeze[0, 0] == pytest.approx(weight, rel=1e-3)
    wrench, normals = np.zeros(6), 0.0
    for i in range(data.ncon):
        mujoco.mj_contactForce(model, data, i, wrench)
        normals += wrench[0]
    assert normals == pytest.approx(normals_over_weight * weight, rel=1e-2)


def test_gripper_opening_spans_the_pr2s_and_inverts(robot) -> None:
    gripper = Gripper(robot)
    assert 0.085 <= gripper.max_opening <= 0.095
    for opening in (0.01, 0.04, 0.08):
        data = mujoco.MjData(robot)
        data.qpos[gripper.finger_qpos] = gripper.angle_for(opening)
        assert gripper.opening(data) == pytest.approx(opening, abs=1e-4)
    with pytest.raises(ValueError, match="opening"):
        gripper.angle_for(0.2)


def test_head_look_at_centres_the_point(robot) -> None:
    model = robot
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    target = np.array([0.8, -0.3, 0.75])
    pan, tilt = look_at(model, data, target)
    data.qpos[model.joint("head_pan_joint").qposadr[0]] = pan
    data.qpos[model.joint("head_tilt_joint").qposadr[0]] = tilt
    mujoco.mj_forward(model, data)
    K = camera_intrinsics(model, HEAD_CAMERA, 640, 480)
    (u, v), _ = (x[0] for x in project_points(target, K, camera_pose_optical(model, data,
                                                                              HEAD_CAMERA)))
    assert abs(u - K[0, 2]) < 1.0 and abs(v - K[1, 2]) < 1.0


def test_taught_grasps_come_from_the_object_file(tmp_path) -> None:
    assert [g.name for g in load_object("goblet_a").grasps] == ["bowl", "stem"]
    text = open(load_object("beaker_250ml").source).read()
    (tmp_path / "mine.toml").write_text(text.replace('name = "beaker_250ml"', 'name = "mine"')
                                        .replace("height = 0.05", "height = 0.5"))
    with pytest.raises(ObjectDefinitionError, match=r"grasps\[0\]\.height"):
        load_object(tmp_path / "mine.toml")


def _grasp(seed: int, target: str, **kwargs):
    scene = build_scene(seed, n_distractors=1, distance_range=(0.5, 0.8))
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    start = {o.name: data.body(o.name).xpos.copy() for o in scene.objects}
    return scene, data, start, kwargs


@pytest.mark.parametrize("seed, target", [(301, "goblet_a"), (302, "graduated_cylinder_100ml"),
                                          (303, "test_tube_16x150")])
def test_grasp_sequence_lifts_glass_without_breaking_or_knocking(seed, target) -> None:
    """... with the gripper closed on the way over (as the IK's clearances see it) and open
    before it goes in."""
    scene, data, start, _ = _grasp(seed, target)
    gripper = Gripper(scene.model)
    sequence = GraspSequence(scene, target)
    substeps = round(sequence.control_dt / scene.model.opt.timestep)
    openings: list[tuple[Stage, float]] = []
    while not sequence.done:
        sequence.update(data)
        for _ in range(substeps):
            mujoco.mj_step(scene.model, data)
            sequence.monitor(data)
        openings.append((sequence.outcome.stage, gripper.opening(data)))
    outcome = sequence.outcome
    assert outcome.attempted, outcome.detail
    plan = sequence.plan
    over = len(plan.transit) - plan.descent
    assert plan.descent > 0 and over > 20
    assert max(o for _, o in openings[over // 2:over - 1]) < 0.005  # opens on the way down
    first_in = next(o for stage, o in openings if stage is Stage.APPROACH)
    assert first_in >= plan.grasp.opening - OPEN_SLACK
    assert outcome.success, f"{outcome.reason}: {outcome.detail}"
    assert not outcome.broken and outcome.peak_squeeze < scene.object(target).definition.break_force
    assert data.body(target).xpos[2] - scene.table.height >= 0.10
    for name, position in start.items():
        if name != target:
            assert np.linalg.norm(data.body(name).xpos - position) < 0.01, name


def test_squeezing_past_the_break_force_breaks_the_glass(tmp_path) -> None:
    text = open(load_object("graduated_cylinder_100ml").source).read()
    path = tmp_path / "fragile.toml"
    path.write_text(text.replace('name = "graduated_cylinder_100ml"', 'name = "fragile"')
                    .replace("break_force = 60.0", "break_force = 4.0"))
    scene = build_scene(302, objects=[path], n_distractors=0, distance_range=(0.5, 0.7))
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    sequence = GraspSequence(scene, "fragile")
    sequence.squeeze = 15.0  # a careless grasp: the controller would cap it at half the limit
    substeps = round(sequence.control_dt / scene.model.opt.timestep)
    while not sequence.done:
        sequence.update(data)
        for _ in range(substeps):
            mujoco.mj_step(scene.model, data)
            sequence.monitor(data)
    assert sequence.outcome.broken and sequence.outcome.reason == "broke"
    assert sequence.outcome.peak_squeeze > 4.0
