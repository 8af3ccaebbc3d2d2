"""The grasp controller: IK that reaches or says it cannot, a force-limited gripper,
taught grasps, glass that breaks when squeezed too hard, and a grasp that lifts."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from transgrasp_env import build_scene
from transgrasp_env.camera import camera_intrinsics, camera_pose_optical, project_points
from transgrasp_env.control import ArmIK, Gripper, GraspSequence, look_at, run_grasp
from transgrasp_env.control.grasp_planner import side_grasp_pose
from transgrasp_env.control.ik import ORIENTATION_TOLERANCE, POSITION_TOLERANCE, pose_error
from transgrasp_env.objects import ObjectDefinitionError, load_object
from transgrasp_env.pr2.names import HEAD_CAMERA


@pytest.fixture(scope="module")
def ik() -> ArmIK:
    return ArmIK()


def _home(model: mujoco.MjModel) -> np.ndarray:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    return data.qpos.copy()


@pytest.mark.parametrize("position, yaw", [((0.55, -0.2, 0.85), -0.3), ((0.7, 0.0, 0.9), 0.0),
                                           ((0.5, -0.35, 1.0), -0.6)])
def test_ik_reaches_reachable_targets_within_1mm_and_1deg(ik, position, yaw) -> None:
    target = side_grasp_pose(np.array(position), yaw)
    solution = ik.solve(_home(ik.model), target)
    assert solution.reached
    position_error, orientation_error = pose_error(ik.tool_pose(solution.qpos), target)
    assert position_error <= POSITION_TOLERANCE and orientation_error <= ORIENTATION_TOLERANCE


def test_an_unreachable_target_is_reported_not_approximated(ik) -> None:
    solution = ik.solve(_home(ik.model), side_grasp_pose(np.array([1.6, 0.0, 0.85]), 0.0))
    assert not solution.reached
    assert solution.position_error > 0.3


def test_ik_moves_only_the_torso_and_the_chosen_arm(ik) -> None:
    home = _home(ik.model)
    moved = ik.solve(home, side_grasp_pose(np.array([0.6, -0.2, 0.9]), -0.3)).qpos
    changed = np.flatnonzero(np.abs(moved - home) > 1e-9)
    assert set(changed) <= set(ik.joint_qpos_addresses) and len(changed) >= 4


def _random_configurations(ik: ArmIK, count: int, seed: int = 0):
    """Configurations of the IK's joints drawn over their ranges, the rest at home."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = ik.model.key("home").qpos.copy()
        for dof in ik.bounds.dofs:
            joint = ik.model.joint(int(ik.model.dof_jntid[dof]))
            low, high = joint.range if joint.limited[0] else (-3.0, 3.0)
            q[joint.qposadr[0]] = rng.uniform(low, high)
        yield q


def test_joint_bounds_are_minks_joint_and_velocity_limits(ik) -> None:
    """The box bounds give each moving joint exactly the tightest of mink's limit rows."""
    import mink

    rows = [mink.ConfigurationLimit(ik.model), mink.VelocityLimit(ik.model, ik.bounds.velocities)]
    dofs = ik.bounds.dofs
    for q in _random_configurations(ik, 20):
        ik.configuration.update(q)
        upper, lower = np.full(ik.model.nv, np.inf), np.full(ik.model.nv, -np.inf)
        for limit in rows:
            G, h = limit.compute_qp_inequalities(ik.configuration, ik.dt)
            for g, bound in zip(G, h):
                dof = int(np.flatnonzero(g)[0])
                if g[dof] > 0:
                    upper[dof] = min(upper[dof], bound)
                else:
                    lower[dof] = max(lower[dof], -bound)
        box_lower, box_upper = ik.bounds.at(q, ik.dt)
        np.testing.assert_allclose(box_upper, upper[dofs], atol=1e-12)
        np.testing.assert_allclose(box_lower, lower[dofs], atol=1e-12)


def _target_near(pose: np.ndarray, rng: np.random.Generator, scale: float) -> np.ndarray:
    """`pose` moved by a random twist of about `scale` (m and rad)."""
    import mink

    twist = rng.normal(size=6) * scale
    return (mink.SE3.from_matrix(pose) @ mink.SE3.exp(twist)).as_matrix()


def test_qp_objective_is_minks_over_the_moving_joints(ik) -> None:
    """The compiled objective equals mink's QP over the moving joints: far targets, and
    targets near the tool frame (an ee_delta step's), down to mink's small-angle branch."""
    import mink

    rng = np.random.default_rng(3)
    far = side_grasp_pose(np.array([0.6, -0.2, 0.85]), -0.3)
    cases = 0
    for q in _random_configurations(ik, 10):
        ik.configuration.update(q)
        tool = ik.tool_pose()
        for target in (far, *(_target_near(tool, rng, s) for s in (0.05, 1e-3, 1e-6, 1e-9))):
            for move_torso in (True, False):
                columns = ik._active[move_torso]
                ik.frame_task.set_target(mink.SE3.from_matrix(target))
                problem = mink.build_ik(ik.configuration, [ik.frame_task, ik.posture_task],
                                        ik.dt, limits=[])
                H, c = ik.objective.at(ik.model, ik.configuration.data, target, columns)
                P = problem.P[np.ix_(columns, columns)]
                # mink's closed forms cancel at small angles (≈ 1e-14 here): scale-relative
                np.testing.assert_allclose(H, P, rtol=1e-10, atol=1e-12 * np.abs(P).max())
                # c carries the pose error, known to ~1e-16 m at ~1 m from the origin
                np.testing.assert_allclose(c, problem.q[columns], rtol=1e-9, atol=1e-14)
                cases += 1
    assert cases == 100


def test_box_qp_solves_the_bounded_qp_daqp_solves() -> None:
    """The compiled box solver (the IK's QP when no clearance row is in reach): bounds hold
    exactly, the KKT conditions hold, and it agrees with daqp within daqp's tolerance."""
    from transgrasp_env.control.ik_problem import box_qp, solve_with_daqp

    rng = np.random.default_rng(0)
    held_bounds = 0
    for _ in range(500):
        n = int(rng.integers(1, 9))
        A = rng.normal(size=(n + 3, n))
        H = A.T @ A + 1e-3 * np.eye(n)
        f = rng.normal(size=n) * rng.choice([1e-4, 1e-2, 1.0])
        lower = -rng.uniform(0, 1, n) * rng.choice([1e-3, 1e-1, 1.0])
        upper = rng.uniform(0, 1, n) * rng.choice([1e-3, 1e-1, 1.0])
        if rng.uniform() < 0.2:  # a box without the origin (a joint beyond its limit)
            shift = rng.normal(size=n) * 0.5
            lower, upper = lower + shift, upper + shift
        x, solved = box_qp(H, f, lower, upper)
        assert solved
        assert np.all(x >= lower) and np.all(x <= upper)
        gradient = H @ x + f
        free = (x > lower) & (x < upper)
        assert np.all(np.abs(gradient[free]) <= 1e-9 * (1 + np.abs(f).max()))
        assert np.all(gradient[x == lower] >= -1e-9) and np.all(gradient[x == upper] <= 1e-9)
        held_bounds += int((~free).sum())
        reference = solve_with_daqp(H, f, None, None, lower, upper)
        np.testing.assert_allclose(x, reference, atol=1e-5)  # daqp: primal_tol 1e-6
    assert held_bounds > 500
    _, solved = box_qp(np.eye(2), np.zeros(2), np.array([0.0, 1.0]), np.array([1.0, 0.5]))
    assert not solved  # an empty box goes to daqp, which reports it


def test_clearance_rows_are_minks_collision_rows(ik) -> None:
    """Every pair mink's limits constrain gets the same row over the moving joints; the
    pairs skipped as out of reach are those mink leaves at zero."""
    obstacles = ((0.62, -0.1, 0.04, 0.9), (0.5, -0.3, 0.03, 0.95))
    near_ik = ArmIK(obstacles=obstacles)
    columns = near_ik._active[True]
    constrained = 0
    for q in _random_configurations(near_ik, 40, seed=1):
        near_ik.configuration.update(q)
        rows = [limit.compute_qp_inequalities(near_ik.configuration, near_ik.dt)
                for limit in near_ik.limits]
        G_mink = np.vstack([r.G for r in rows])
        h_mink = np.concatenate([r.h for r in rows])
        kept = np.isfinite(h_mink)
        G, h = near_ik.clearances.at(near_ik.configuration.data, near_ik.dt, columns)
        if G is None:
            assert not kept.any()
            continue
        constrained += len(h)
        np.testing.assert_allclose(G, G_mink[kept][:, columns], atol=1e-12)
        np.testing.assert_allclose(h, h_mink[kept], rtol=1e-12)
    assert constrained >= 40  # the configurations did bring pairs within reach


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


def test_gripper_opening_spans_the_pr2s_and_inverts(ik) -> None:
    gripper = Gripper(ik.model)
    assert 0.085 <= gripper.max_opening <= 0.095
    for opening in (0.01, 0.04, 0.08):
        data = mujoco.MjData(ik.model)
        data.qpos[gripper.finger_qpos] = gripper.angle_for(opening)
        assert gripper.opening(data) == pytest.approx(opening, abs=1e-4)
    with pytest.raises(ValueError, match="opening"):
        gripper.angle_for(0.2)


def test_head_look_at_centres_the_point(ik) -> None:
    model = ik.model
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
    scene, data, start, _ = _grasp(seed, target)
    outcome = run_grasp(scene, data, target)
    assert outcome.attempted, outcome.detail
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


def test_grasp_experiment_counts_add_up_and_resume(tmp_path) -> None:
    from transgrasp_env.experiments.grasp_eval import GraspEvalConfig, run_grasp_eval

    out = tmp_path / "grasp.json"
    summary = run_grasp_eval(GraspEvalConfig(scenes=1, seed_start=301), out)
    assert summary["placements"] == 5
    assert summary["reachable"] + sum(summary["not_attempted"].values()) == 5
    assert summary["succeeded"] <= summary["reachable"]
    assert sum(row["placements"] for row in summary["by_object"].values()) == 5
    log = out.with_suffix(".scenes.jsonl").read_text()
    again = run_grasp_eval(GraspEvalConfig(scenes=1, seed_start=301), out)
    assert out.with_suffix(".scenes.jsonl").read_text() == log  # nothing re-run
    assert again["succeeded"] == summary["succeeded"]
    assert "| **all**" in out.with_suffix(".md").read_text()
