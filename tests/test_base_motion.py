"""Base motion and either arm: standing poses, paths, the drive's limits, the IK from a moved
base, `base_ee_delta`, and a far grasp that drives round the table."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import transgrasp_env  # noqa: F401  (registers the env)
from policies import OracleGraspPolicy
from transgrasp_env.control import ArmIK, GraspPlanner
from transgrasp_env.control.base_drive import (MAX_ACCELERATION, MAX_SPEED, MAX_TURN_RATE,
                                               BaseDrive)
from transgrasp_env.control.base_planner import (BASE_HALF_WIDTH, LEG_HALF, LEG_INSET,
                                                 RING_OFFSET, Stand, drive_path, standing_poses)
from transgrasp_env.control.grasp_planner import side_grasp_pose
from transgrasp_env.objects import Grasp
from transgrasp_env.pr2.model import bare_pr2
from transgrasp_env.scene import Table

TABLE = Table()
HOME = bare_pr2().key("home").qpos


def _legs(table: Table) -> np.ndarray:
    x0, x1 = table.front + LEG_INSET, table.front + table.depth - LEG_INSET
    y = table.width / 2 - LEG_INSET
    return np.array([[x0, y], [x0, -y], [x1, y], [x1, -y]])


def _outside_table(xy: np.ndarray, table: Table, margin: float) -> bool:
    x, y = xy
    return (x < table.front - margin or x > table.front + table.depth + margin
            or abs(y) > table.width / 2 + margin)


@pytest.mark.parametrize("target", [(1.1, 0.0), (0.9, 0.55), (1.4, -0.5), (0.5, 0.0)])
def test_stands_face_their_edge_within_reach_and_clear_of_the_legs(target) -> None:
    stands = standing_poses(TABLE, np.array(target))
    assert {s.edge for s in stands} >= {"front"} if target[0] < 0.9 else stands
    for stand in stands:
        heading = np.array([np.cos(stand.yaw), np.sin(stand.yaw)])
        # facing the table: a step ahead brings the base nearer the table's centre
        centre = TABLE.centre[:2]
        assert np.linalg.norm(np.array([stand.x, stand.y]) + 0.1 * heading - centre) < \
            np.linalg.norm(np.array([stand.x, stand.y]) - centre)
        # the base square (turned to the stand) keeps clear of every leg
        rotation = np.array([[np.cos(stand.yaw), np.sin(stand.yaw)],
                             [-np.sin(stand.yaw), np.cos(stand.yaw)]])
        for leg in _legs(TABLE):
            local = rotation @ (leg - [stand.x, stand.y])
            assert np.max(np.abs(local)) > BASE_HALF_WIDTH + LEG_HALF
        assert np.hypot(stand.x - target[0], stand.y - target[1]) <= 0.95


def test_drive_paths_stay_out_on_the_ring_between_edges() -> None:
    goal = standing_poses(TABLE, np.array([1.3, 0.2]))
    back = next(s for s in goal if s.edge == "back")
    path = drive_path(TABLE, (0.0, 0.0, 0.0), back)
    assert path[0] == (0.0, 0.0, 0.0)
    assert path[-1] == pytest.approx((back.x, back.y, back.yaw))
    for x, y, _ in path[1:-1]:  # every waypoint between start and stand is on the ring
        assert _outside_table(np.array([x, y]), TABLE, RING_OFFSET - 1e-9)
    # a straight leg between ring waypoints never cuts over the table grown by the arms' reach
    ring = np.array([p[:2] for p in path[1:-1]])
    for a, b in zip(ring, ring[1:]):
        for u in np.linspace(0, 1, 20):
            assert _outside_table(a + u * (b - a), TABLE, 0.8)
    same_edge = drive_path(TABLE, (0.0, 0.0, 0.0), Stand(0.12, 0.1, 0.0, "front"))
    assert len(same_edge) == 2


def test_the_drive_keeps_the_pr2_base_limits_and_ends_on_the_goal() -> None:
    path = [(0.0, 0.0, 0.0), (-0.5, 0.0, 0.0), (-0.5, -1.5, 1.0), (0.8, -1.5, 1.57)]
    drive = BaseDrive(path)
    dt = 0.01
    t = np.arange(0.0, drive.duration + 0.5, dt)
    poses = np.array([drive.at(x) for x in t])
    velocity = np.diff(poses, axis=0) / dt
    speed = np.hypot(velocity[:, 0], velocity[:, 1])
    assert speed.max() <= MAX_SPEED * 1.01
    assert np.abs(velocity[:, 2]).max() <= MAX_TURN_RATE * 1.01
    acceleration = np.diff(velocity[:, :2], axis=0) / dt
    assert np.linalg.norm(acceleration, axis=1).max() <= MAX_ACCELERATION * 1.05
    np.testing.assert_allclose(poses[-1], path[-1])
    np.testing.assert_allclose(drive.at(0.0), path[0])


def test_a_drive_continues_from_the_yaw_joint_across_the_half_turn() -> None:
    """A path planned from a heading of +π, with the yaw joint at −π (or a turn further
    on), is driven from where the joint is: the command never jumps a whole turn."""
    from transgrasp_env.control.base_drive import continuing

    path = [(1.68, 0.04, np.pi), (2.35, 0.04, np.pi), (2.35, 1.55, 3.95)]
    for yaw_now in (-np.pi, np.pi, np.pi + 2 * np.pi, -np.pi - 4 * np.pi):
        drive = BaseDrive(continuing(path, yaw_now))
        yaws = np.array([drive.at(t)[2] for t in np.arange(0.0, drive.duration, 0.02)])
        assert abs(yaws[0] - yaw_now) < 1e-9
        assert np.abs(np.diff(yaws)).max() <= MAX_TURN_RATE * 0.02 * 1.01
        assert abs(yaws[-1] - yaw_now - (3.95 - np.pi)) < 1e-3  # the same turn, from here


def test_the_ik_from_a_moved_base_is_the_ik_at_home_moved() -> None:
    base = Stand(1.2, -0.88, np.pi / 2, "right").pose
    local = side_grasp_pose(np.array([0.55, -0.1, 0.95]), 0.0, np.radians(20))
    moved = ArmIK("right", TABLE, (), base_pose=base)
    # the same problem at the origin, with the table where it stands relative to the base
    here = ArmIK("right", TABLE, (), base_pose=np.eye(4))
    here.set_base_pose(base)
    q = moved.from_robot(HOME)
    a = moved.solve(q, base @ local)
    b = here.solve(q, base @ local)
    assert a.reached
    np.testing.assert_allclose(a.q, b.q, atol=1e-9)
    np.testing.assert_allclose(moved.tool_pose(a.q), base @ local, atol=2e-3)
    shoulder = moved.shoulder_position(q)
    assert np.hypot(*(shoulder[:2] - base[:2, 3])) < 0.3  # the shoulder moved with the base


def test_executor_drives_only_when_no_arm_reaches_from_here() -> None:
    """The executor's rule (`GraspPlanner.execution`) from the commanded pose alone: from
    here with the arm that reaches it; a pose only a stand reaches, from that stand with base
    motion and not at all with the base fixed."""
    grasp = Grasp(name="commanded", height=0.06, opening=0.09)
    moving, fixed = GraspPlanner(TABLE, "auto", base_motion=True), GraspPlanner(TABLE, "right")
    near = GraspPlanner.aim([0.55, -0.15, 0.81], 0.0, np.radians(40))
    here = moving.execution(np.eye(4), HOME, grasp, near)
    assert here is not None and here.stand is None and here.side == "right"
    left = GraspPlanner.aim([0.55, 0.2, 0.81], 0.0, np.radians(40))
    assert moving.execution(np.eye(4), HOME, grasp, left).side == "left"
    far = GraspPlanner.aim([1.2, 0.0, 0.81], np.pi, np.radians(40))  # from the back
    assert fixed.execution(np.eye(4), HOME, grasp, far) is None
    driven = moving.execution(np.eye(4), HOME, grasp, far)
    assert driven is not None and driven.stand is not None and driven.stand.edge == "back"
    assert driven.path[0] == (0.0, 0.0, 0.0)
    assert driven.path[-1][:2] == pytest.approx((driven.stand.x, driven.stand.y))
    with pytest.raises(ValueError, match="arm"):
        GraspPlanner(TABLE, "both")


def test_base_ee_delta_passes_check_env_and_drives_in_the_base_frame() -> None:
    env = gym.make("TransGrasp/PR2GlassGrasp-v0", obs_mode="state", control_mode="base_ee_delta")
    check_env(env.unwrapped, skip_render_check=True)
    observation, _ = env.reset(seed=1)
    tool_before = observation["tool_pose"].copy()
    action = np.zeros(10, np.float32)
    action[0] = -1.0  # back away from the table at full speed
    action[2] = 0.5  # and turn left
    for _ in range(25):  # 1 s
        observation, *_ = env.step(action)
    base = observation["base_pose"]
    assert base[0, 3] < -0.2  # it drove back ...
    yaw = np.arctan2(base[1, 0], base[0, 0])
    assert 0.2 < yaw < 0.5  # ... and turned (0.5 rad/s after its ramp)
    # the tool target rides with the base: the tool stays where it was in the base frame
    np.testing.assert_allclose(observation["tool_pose"][:3, 3], tool_before[:3, 3], atol=0.03)
    site = env.unwrapped.data.site_xpos[env.unwrapped.scene.model.site("r_gripper_tool_frame").id]
    np.testing.assert_allclose(base[:3, :3] @ observation["tool_pose"][:3, 3] + base[:3, 3],
                               site, atol=1e-9)
    env.close()


def test_arm_options_are_checked_and_the_left_arm_moves() -> None:
    with pytest.raises(ValueError, match="arm"):
        gym.make("TransGrasp/PR2GlassGrasp-v0", obs_mode="state", arm="middle")
    with pytest.raises(ValueError, match="auto"):
        gym.make("TransGrasp/PR2GlassGrasp-v0", obs_mode="state", arm="auto")
    with pytest.raises(ValueError, match="base_motion"):
        gym.make("TransGrasp/PR2GlassGrasp-v0", obs_mode="state", base_motion=True)
    env = gym.make("TransGrasp/PR2GlassGrasp-v0", obs_mode="state", arm="left")
    observation, _ = env.reset(seed=0)
    left = env.unwrapped.data.site_xpos[env.unwrapped.scene.model.site("l_gripper_tool_frame").id].copy()
    np.testing.assert_allclose(observation["tool_pose"][:3, 3], left, atol=1e-9)
    action = np.zeros(7, np.float32)
    action[2] = 1.0
    for _ in range(10):
        observation, *_ = env.step(action)
    assert observation["tool_pose"][2, 3] > left[2] + 0.03
    env.close()


@pytest.mark.slow
def test_a_far_oracle_grasp_drives_round_the_table_and_lifts() -> None:
    env = gym.make("TransGrasp/PR2GlassGrasp-v0", obs_mode="state", control_mode="grasp_pose",
                   arm="auto", base_motion=True, target="beaker_250ml",
                   object_ranges={"beaker_250ml": (1.15, 1.25)})
    observation, info = env.reset(seed=6)
    policy = OracleGraspPolicy(arm="auto", base_motion=True)
    drives = 0
    for _ in range(3):
        observation, _, terminated, _, info = env.step(policy(observation, info))
        if info["grasp"]["stage"] != "drove":
            break
        drives += 1
        assert info["drive"]["table_contact_steps"] == 0
    assert drives >= 1
    assert info["is_success"], info["grasp"]
    assert np.hypot(*observation["base_pose"][:2, 3]) > 0.1  # it grasped from elsewhere
    env.close()
