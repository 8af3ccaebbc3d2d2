"""The PR2 model: compiles, matches the URDF's kinematics, holds its home pose, and its camera's K."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import transgrasp_env
from transgrasp_env.asset_paths import pr2_dir
from transgrasp_env.camera import camera_intrinsics, camera_pose_optical, project_points
from transgrasp_env.pr2 import derive
from transgrasp_env.pr2.description import pr2_urdf_path
from transgrasp_env.pr2.names import (HEAD_CAMERA, HOME_KEYFRAME, arm_joints, gripper_actuator,
                                      tool_frame)
from tests.urdf_kinematics import UrdfKinematics


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return transgrasp_env.load_pr2()


@pytest.fixture(scope="module")
def urdf() -> UrdfKinematics:
    return UrdfKinematics(pr2_urdf_path())


def _home_data(model: mujoco.MjModel) -> mujoco.MjData:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(HOME_KEYFRAME).id)
    mujoco.mj_forward(model, data)
    return data


def test_committed_robot_file_is_what_derive_writes() -> None:
    committed = (pr2_dir() / "pr2.xml").read_text()
    assert committed == derive.derive_pr2_xml(), "rerun python -m transgrasp_env.pr2.derive"


def test_actuated_like_a_pr2(model: mujoco.MjModel) -> None:
    actuated = {model.joint(model.actuator_trnid[a, 0]).name for a in range(model.nu)}
    for side in ("right", "left"):
        assert set(arm_joints(side)) <= actuated
        assert model.actuator(gripper_actuator(side)).ctrlrange[1] == pytest.approx(0.548)
    assert {"base_x_joint", "base_y_joint", "base_yaw_joint", "torso_lift_joint",
            "head_pan_joint", "head_tilt_joint"} <= actuated
    assert np.all(model.actuator_ctrllimited == 1), "every actuator needs a control range"
    assert np.all(model.body_gravcomp[1:] == 1)


def test_joint_ranges_equal_the_urdf(model: mujoco.MjModel, urdf: UrdfKinematics) -> None:
    movable = {n: j for n, j in urdf.joints.items() if j.kind != "fixed"}
    in_model = {model.joint(i).name for i in range(model.njnt)}
    # the parallel links are welded (derive.PARALLEL_LINK_NOTE); the base joints are ours
    assert set(movable) - in_model == {f"{s}_gripper_{f}_parallel_root_joint"
                                       for s in "rl" for f in "lr"}
    assert in_model - set(movable) == {"base_x_joint", "base_y_joint", "base_yaw_joint"}
    for name in in_model & set(movable):
        joint = movable[name]
        if joint.lower is None:
            assert model.joint(name).limited[0] == 0, name
        else:
            np.testing.assert_allclose(model.joint(name).range, [joint.lower, joint.upper],
                                       atol=1e-9, err_msg=name)


def test_forward_kinematics_match_the_urdf(model: mujoco.MjModel, urdf: UrdfKinematics) -> None:
    rng = np.random.default_rng(7)
    data = mujoco.MjData(model)
    mount = np.eye(4)
    mount[:3, 3] = [float(v) for v in derive.KINECT_MOUNT_POS.split()]
    mount[0, 3] += 0.001  # camera sits on the housing's front face
    for _ in range(20):
        q: dict[str, float] = {}
        for i in range(model.njnt):
            joint = model.joint(i)
            if joint.name.startswith("base_"):
                continue
            low, high = joint.range if joint.limited[0] else (-np.pi, np.pi)
            q[joint.name] = float(rng.uniform(low, high))
            data.qpos[joint.qposadr[0]] = q[joint.name]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_camlight(model, data)
        for side in ("right", "left"):
            frame = tool_frame(side)
            expected = urdf.link_pose(frame, q)
            np.testing.assert_allclose(data.site(frame).xpos, expected[:3, 3], atol=1e-3)
            np.testing.assert_allclose(data.site(frame).xmat.reshape(3, 3), expected[:3, :3],
                                       atol=1e-3)
        camera = urdf.link_pose("head_plate_frame", q) @ mount
        np.testing.assert_allclose(data.camera(HEAD_CAMERA).xpos, camera[:3, 3], atol=1e-3)
        optical = camera_pose_optical(model, data, HEAD_CAMERA)
        # optical z (ahead) is the link's x; optical x (right) is the link's −y
        np.testing.assert_allclose(optical[:3, 2], camera[:3, 0], atol=1e-3)
        np.testing.assert_allclose(optical[:3, 0], -camera[:3, 1], atol=1e-3)


def test_holds_home_under_gravity(model: mujoco.MjModel) -> None:
    data = _home_data(model)
    start = {side: data.site(tool_frame(side)).xpos.copy() for side in ("right", "left")}
    for _ in range(round(5.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    for side, position in start.items():
        assert np.linalg.norm(data.site(tool_frame(side)).xpos - position) < 0.01


def test_home_keeps_the_arms_out_of_the_head_cameras_view(model: mujoco.MjModel) -> None:
    data = _home_data(model)
    K = camera_intrinsics(model, HEAD_CAMERA, 640, 480)
    for side in ("right", "left"):
        (u, v), depth = (x[0] for x in project_points(data.site(tool_frame(side)).xpos, K,
                                                      camera_pose_optical(model, data,
                                                                          HEAD_CAMERA)))
        assert depth < 0 or not (0 <= u < 640 and 0 <= v < 480)


def test_kinect_intrinsics_follow_its_field_of_view(model: mujoco.MjModel) -> None:
    K = camera_intrinsics(model, HEAD_CAMERA, 640, 480)
    assert 2 * np.degrees(np.arctan(320 / K[0, 0])) == pytest.approx(57.0, abs=0.01)
    assert 2 * np.degrees(np.arctan(240 / K[1, 1])) == pytest.approx(43.0, abs=0.01)
    np.testing.assert_allclose(camera_intrinsics(model, HEAD_CAMERA, 320, 240)[:2, :2],
                               K[:2, :2] / 2)


@pytest.mark.parametrize("size", [(640, 480), (320, 240)])
def test_projection_with_K_lands_where_the_renderer_draws(size: tuple[int, int]) -> None:
    width, height = size
    spec = transgrasp_env.load_pr2_spec()
    spec.add_material(name="marker", emission=1.0, rgba=[1, 0, 0, 1])
    points = np.array([[1.0, 0.2, 0.8], [1.4, -0.3, 0.6], [0.8, 0.1, 1.0]])
    for point in points:
        spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01, 0, 0], pos=point,
                                material="marker", contype=0, conaffinity=0)
    model = spec.compile()
    data = _home_data(model)
    with mujoco.Renderer(model, height, width) as renderer:
        renderer.update_scene(data, HEAD_CAMERA)
        image = renderer.render().astype(int)
    K = camera_intrinsics(model, HEAD_CAMERA, width, height)
    pixels, _ = project_points(points, K, camera_pose_optical(model, data, HEAD_CAMERA))
    red = (image[..., 0] > 200) & (image[..., 1] < 50) & (image[..., 2] < 50)
    half = width // 64  # the markers are ~10 px across at 640x480
    for u, v in pixels:
        window = red[int(v) - half:int(v) + half + 1, int(u) - half:int(u) + half + 1]
        rows, cols = np.nonzero(window)
        assert len(rows) > 3
        assert abs(cols.mean() + int(u) - half - u) < 1.0
        assert abs(rows.mean() + int(v) - half - v) < 1.0


def test_camera_errors_name_what_was_wrong(model: mujoco.MjModel) -> None:
    with pytest.raises(ValueError, match="does not exist"):
        camera_intrinsics(model, "kinect_typo", 640, 480)
    with pytest.raises(ValueError, match="aspect ratio"):
        camera_intrinsics(model, HEAD_CAMERA, 640, 640)
    with pytest.raises(ValueError, match="positive"):
        camera_intrinsics(model, HEAD_CAMERA, 0, 480)


def test_servos_at_the_scene_timestep_move_as_at_half_of_it(model: mujoco.MjModel) -> None:
    """The timestep is chosen for speed (10 ms): a step command to the torso and to each
    right-arm joint gives the same motion as with a 5 ms step, settles, and rings no more."""
    assert model.opt.timestep == pytest.approx(0.01)
    fine = transgrasp_env.load_pr2()
    fine.opt.timestep = model.opt.timestep / 2
    for name in ("torso_lift_joint", *arm_joints("right")):
        step = 0.05 if name == "torso_lift_joint" else 0.3
        paths = []
        for m in (model, fine):
            data = _home_data(m)
            actuator = next(a for a in range(m.nu) if m.actuator_trnid[a, 0] == m.joint(name).id)
            qadr = m.joint(name).qposadr[0]
            start = data.qpos[qadr]
            data.ctrl[actuator] = start + step
            samples = []
            for k in range(round(3.0 / m.opt.timestep)):
                mujoco.mj_step(m, data)
                if (k + 1) % round(0.04 / m.opt.timestep) == 0:  # every control step
                    samples.append((data.qpos[qadr] - start) / step)
            paths.append(np.array(samples))
        coarse, reference = paths
        assert np.max(np.abs(coarse - reference)) < 0.06, name  # the same motion
        assert abs(coarse[-1] - 1.0) < 0.01, name  # settled on the command
        assert np.max(coarse) <= np.max(reference) + 0.02, name  # no extra overshoot
