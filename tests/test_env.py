"""The Gymnasium env `TransGrasp/PR2GlassGrasp-v0`: API conformance, determinism, control modes."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import transgrasp_env  # noqa: F401  (registers the env)
from transgrasp_env import PR2_GLASS_GRASP_ID
from transgrasp_env.envs import InvalidAction, PR2GlassGraspEnv, grasp_pose_action
from transgrasp_env.grasp_action import grasp_pose_from_action

SMALL = dict(width=80, height=60, render_width=80, render_height=60)


def make(**kwargs) -> gym.Env:
    return gym.make(PR2_GLASS_GRASP_ID, **{**SMALL, **kwargs})


@pytest.mark.slow
def test_make_without_prior_import_and_registration_defaults() -> None:
    code = ("import gymnasium, sys; env = gymnasium.make('transgrasp_env:TransGrasp/"
            "PR2GlassGrasp-v0', obs_mode='state'); print(env.spec.max_episode_steps, "
            "type(env.unwrapped).__name__, 'mink' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["250", "PR2GlassGraspEnv", "True"]
    # importing the package registers the id but loads the env module only when made
    light = subprocess.run([sys.executable, "-c", "import sys, gymnasium, transgrasp_env; "
                            f"print('{PR2_GLASS_GRASP_ID}' in gymnasium.registry, "
                            "'transgrasp_env.envs.pr2_glass_grasp_v0' in sys.modules)"],
                           capture_output=True, text=True, check=True)
    assert light.stdout.split() == ["True", "False"]


@pytest.mark.parametrize("obs_mode", ["state", "rgbd"])
def test_check_env_passes_on_the_unwrapped_env(obs_mode) -> None:
    env = make(obs_mode=obs_mode, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*infinity.*")  # unbounded poses, as in MuJoCo envs
        warnings.filterwarnings("ignore", message=".*needs a display.*")  # "human", headless
        check_env(env.unwrapped)
    env.close()


def test_rgbd_observation_holds_the_sensor_and_nothing_privileged() -> None:
    env = make()
    observation, info = env.reset(seed=5)
    assert set(observation) == {"rgb", "depth", "joint_pos", "joint_vel", "gripper_opening",
                                "tool_pose", "camera_K", "camera_pose", "base_pose"}
    assert observation["rgb"].dtype == np.uint8 and observation["rgb"].shape == (60, 80, 3)
    depth = observation["depth"]
    assert depth.dtype == np.float32 and not np.isnan(depth).any()
    assert 0.0 < (depth == 0).mean() < 0.9  # glass and dark things leave holes: 0 = no reading
    assert np.allclose(observation["camera_pose"][3], [0, 0, 0, 1])
    assert np.allclose(observation["camera_pose"][:3, :3] @ observation["camera_pose"][:3, :3].T,
                       np.eye(3))
    assert observation["camera_K"][0, 0] > 0 and observation["camera_K"][2, 2] == 1
    # privileged truth: in info only
    assert info["object_ids"].shape == (60, 80) and info["object_ids"].max() >= 0
    assert info["optical_classes"][info["target_index"]] == "glass"
    assert len(info["object_names"]) == len(info["object_poses"]) == 8
    assert not info["is_success"] and not info["broken"]
    env.close()


def _render_threads() -> set:
    import threading  # the Kinect's render threads live as long as its renderers

    return {t for t in threading.enumerate() if t.name.startswith("transgrasp-")}


def test_state_observation_adds_object_poses_and_renders_nothing() -> None:
    before = _render_threads()
    env = make(obs_mode="state")
    observation, info = env.reset(seed=5)
    env.step(env.action_space.sample())
    assert "rgb" not in observation and "depth" not in observation
    assert observation["object_poses"].shape == (8, 4, 4)
    assert np.allclose(observation["target_pose"], info["object_poses"][info["target_index"]])
    assert _render_threads() == before  # no Kinect was made
    env.close()


def test_episodes_start_with_the_objects_at_rest() -> None:
    """reset lets the placed objects settle: they sleep, and holding still moves nothing."""
    env = make(obs_mode="state")
    observation, _ = env.reset(seed=3)
    unwrapped = env.unwrapped
    bodies = [unwrapped.scene.model.body(o.name).id for o in unwrapped.scene.objects]
    assert not unwrapped.data.body_awake[bodies].any()
    # they start at the depth the soft contact holds them at: asleep after MuJoCo's fewest
    # awake steps and a few more, where build_scene placed them to a tenth of a millimetre
    assert 0 < unwrapped.data.time <= 0.15
    placed = np.array([o.pose[:3, 3] for o in unwrapped.scene.objects])
    np.testing.assert_allclose(unwrapped.data.xpos[bodies], placed, atol=1e-4)
    hold = np.zeros(7, np.float32)
    hold[6] = 1.0  # the gripper stays open, as reset left it
    for _ in range(10):
        later, *_ = env.step(hold)
    np.testing.assert_allclose(later["object_poses"], observation["object_poses"], atol=1e-6)
    env.close()


def test_thousand_random_ee_delta_steps_never_crash_or_produce_nan() -> None:
    env = make(obs_mode="state", reward_type="dense")
    env.reset(seed=11)
    env.action_space.seed(11)
    for _ in range(1000):
        observation, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert np.isfinite(reward)
        assert all(np.all(np.isfinite(v)) for v in observation.values())
        assert env.observation_space.contains(observation)
        if terminated or truncated:
            env.reset()
    env.close()


def _rollout(env: gym.Env, seed: int, steps: int) -> list[dict]:
    observation, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = [observation]
    for _ in range(steps):
        out.append(env.step(env.action_space.sample())[0])
    return out


def test_two_envs_with_the_same_seed_give_identical_observations() -> None:
    a, b = make(), make()
    for first, second in zip(_rollout(a, 7, 5), _rollout(b, 7, 5)):
        for key in first:
            np.testing.assert_array_equal(first[key], second[key], err_msg=key)
    other = make()
    assert not np.array_equal(_rollout(other, 8, 0)[0]["rgb"], _rollout(a, 7, 0)[0]["rgb"])
    for env in (a, b, other):
        env.close()


def test_bad_actions_raise_or_are_clipped() -> None:
    env = make(obs_mode="state")
    env.reset(seed=3)
    with pytest.raises(InvalidAction, match="shape"):
        env.step(np.zeros(6))
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([0, 0, np.nan, 0, 0, 0, 0]))
    clipped = make(obs_mode="state")
    clipped.reset(seed=3)
    far = np.array([5.0, -5.0, 3.0, 0.0, 9.0, 0.0, -4.0])
    np.testing.assert_array_equal(env.step(far)[0]["joint_pos"],
                                  clipped.step(np.clip(far, -1, 1))[0]["joint_pos"])
    env.close()
    clipped.close()


def test_ee_delta_moves_the_tool_frame_and_the_gripper() -> None:
    env = make(obs_mode="state")
    observation, _ = env.reset(seed=3)
    start = observation["tool_pose"][:3, 3].copy()
    for _ in range(10):
        observation, *_ = env.step(np.array([0, 0, 1.0, 0, 0, 0, -1.0], np.float32))
    assert observation["tool_pose"][2, 3] - start[2] > 0.05  # 10 steps of up to 1 cm
    assert abs(observation["tool_pose"][0, 3] - start[0]) < 0.02
    assert observation["gripper_opening"][0] < 0.02  # −1 closes
    env.close()


def test_joint_pos_mode_drives_the_joints_to_their_targets() -> None:
    env = make(obs_mode="state", control_mode="joint_pos")
    observation, _ = env.reset(seed=3)
    assert env.action_space.shape == (9,)
    torso = env.unwrapped.robot_joint_names.index("torso_lift_joint")
    target = np.concatenate([[0.1], observation["joint_pos"][7:14], [0.05]]).astype(np.float32)
    for _ in range(50):
        observation, *_ = env.step(target)
    assert abs(observation["joint_pos"][torso] - 0.1) < 0.01
    assert abs(observation["gripper_opening"][0] - 0.05) < 0.01
    env.close()


def test_oracle_episode_through_grasp_pose_succeeds() -> None:
    from policies import OracleGraspPolicy

    env = make(obs_mode="state", control_mode="grasp_pose")
    observation, info = env.reset(seed=1)
    action = OracleGraspPolicy()(observation, info)
    assert env.action_space.contains(action)
    observation, reward, terminated, truncated, info = env.step(action)
    assert info["grasp"]["attempted"], info["grasp"]
    assert info["is_success"] and reward == 1.0 and terminated and not truncated
    assert not info["broken"] and info["lift_height"] >= 0.10
    assert np.all(info["pad_forces"] > 0.1)
    env.close()


def test_grasp_pose_action_round_trips() -> None:
    pose = np.eye(4)
    pose[:3, :3] = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    pose[:3, 3] = [0.7, -0.1, 0.85]
    back, opening = grasp_pose_from_action(grasp_pose_action(pose, 0.06))
    np.testing.assert_allclose(back, pose, atol=1e-6)
    assert opening == pytest.approx(0.06)


def test_the_commanded_pose_is_the_one_the_env_executes() -> None:
    """A planner checks the world pose the env will execute for a grasp it commands from
    where the base stands: the action's float32 rounding included."""
    from transgrasp_env.grasp_action import commanded_pose

    base = np.eye(4)
    base[:3, :3] = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]])  # facing +y
    base[:3, 3] = [0.81234567, -0.9, 0.0]
    pose = np.eye(4)
    pose[:3, 3] = [0.7123456789, -0.1, 0.8512345678]
    commanded = commanded_pose(pose, base)
    local, _ = grasp_pose_from_action(grasp_pose_action(np.linalg.inv(base) @ pose, 0.0))
    np.testing.assert_array_equal(commanded, base @ local)
    assert 0 < np.abs(commanded - pose).max() < 1e-6  # rounded, by a hair


def test_render_modes_and_close_free_the_renderers() -> None:
    before = _render_threads()
    env = make(render_mode="rgb_array")
    env.reset(seed=2)
    picture = env.render()
    assert picture.shape == (60, 80, 3) and picture.dtype == np.uint8 and picture.std() > 5
    env.step(env.action_space.sample())
    assert len(_render_threads() - before) >= 2  # the Kinect's two render passes
    env.close()
    assert _render_threads() == before
    depth_env = make(obs_mode="state", render_mode="depth_array")
    depth_env.reset(seed=2)
    depth = depth_env.render()
    assert depth.shape == (60, 80) and depth.dtype == np.float32 and 0.3 < np.median(depth) < 10
    depth_env.close()


def test_unknown_kwargs_and_options_are_refused() -> None:
    with pytest.raises(ValueError, match="obs_mode"):
        PR2GlassGraspEnv(obs_mode="pixels")
    with pytest.raises(ValueError, match="control_mode"):
        PR2GlassGraspEnv(control_mode="torque")
    env = make(obs_mode="state")
    with pytest.raises(ValueError, match="target"):
        env.reset(seed=0, options={"target": "teapot"})
    with pytest.raises(ValueError, match="record_frames"):
        env.reset(seed=0, options={"record_frames": True})  # needs render_mode="rgb_array"
    env.close()


def test_an_unplaceable_drawn_scene_is_drawn_again() -> None:
    """With a crowded table about half the scene seeds cannot place every object: a drawn
    one is passed over, one asked for by name raises, and too crowded options say so."""
    from transgrasp_env.errors import PlacementError

    env = make(obs_mode="state", n_distractors=3, distance_range=(0.5, 0.62))
    seeds = {env.reset(seed=seed)[1]["scene_seed"] for seed in range(4)}
    assert len(seeds) == 4
    with pytest.raises(PlacementError, match="could not place"):
        env.reset(options={"scene_seed": 0})  # seed 0 cannot place them (1, 3, 4 can)
    env.close()
    crowded = make(obs_mode="state", n_distractors=4, distance_range=(0.5, 0.53))
    with pytest.raises(PlacementError, match="drawn scene seeds"):
        crowded.reset(seed=0)
    crowded.close()


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_make_vec(mode) -> None:
    kwargs = {"context": "spawn"} if mode == "async" else {}
    envs = gym.make_vec(PR2_GLASS_GRASP_ID, num_envs=2, vectorization_mode=mode,
                        vector_kwargs=kwargs, obs_mode="state")
    observations, infos = envs.reset(seed=[1, 2])
    assert observations["joint_pos"].shape == (2, 29)
    assert not np.array_equal(observations["object_poses"][0], observations["object_poses"][1])
    observations, rewards, terminated, truncated, infos = envs.step(envs.action_space.sample())
    assert rewards.shape == (2,) and np.all(np.isfinite(observations["tool_pose"]))
    envs.close()


@pytest.mark.slow
def test_demo_command_writes_video_and_summary(tmp_path, capsys) -> None:
    from transgrasp.cli import main

    out = tmp_path / "demo"
    assert main(["demo", "--seed", "1", "--out", str(out), "--width", "80", "--height", "60"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] is True and summary["broken"] is False and summary["seed"] == 1
    assert {"object", "reason", "duration"} <= set(summary)
    assert (out / "demo.mp4").stat().st_size > 1000 and (out / "demo.gif").stat().st_size > 1000
    assert "success" in capsys.readouterr().out
