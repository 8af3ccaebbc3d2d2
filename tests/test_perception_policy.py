"""Perception in the loop: the policy sees only the observation, the env executes a
commanded grasp knowing only the table, and Table 6.2's experiment counts every placement."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import transgrasp_env
from perception.detection import DetectionConfig
from policies import PerceivedPolicyConfig, PerceptionGraspPolicy
from transgrasp.experiments.results_log import ResultsLog
from transgrasp_env import PR2_GLASS_GRASP_ID
from transgrasp_env.control import GraspSequence


CONFIG = PerceivedPolicyConfig()


def _planned(policy: PerceptionGraspPolicy, perception, observation: dict):
    """What `policy` makes of `perception`: the Choice it acts on, or the PlanFailure."""
    policy.act(perception, observation)
    return policy.last_choice if policy.last_choice is not None else policy.last_plan


class NoPeeking(dict):
    """An info whose every access fails: a policy that claims to perceive must not read it."""

    def __getitem__(self, key):
        raise AssertionError(f"the policy read info[{key!r}]")

    get = __getattr__ = __contains__ = __iter__ = __getitem__



@pytest.fixture(scope="module")
def env():
    env = gym.make(PR2_GLASS_GRASP_ID, obs_mode="rgbd", control_mode="grasp_pose")
    yield env
    env.close()


@pytest.mark.slow
def test_the_policy_grasps_from_the_observation_alone(env) -> None:
    observation, info = env.reset(seed=1)
    policy = PerceptionGraspPolicy()
    action = policy(observation, NoPeeking())
    assert action is not None and env.action_space.contains(action)
    assert policy.last_target.model == info["target"]  # the nearest glass, as the env's
    truth = info["object_poses"][info["target_index"]]
    assert np.linalg.norm(policy.last_target.base_from_object[:3, 3] - truth[:3, 3]) < 0.01
    assert abs(policy.last_perception.table.height - 0.75) < 0.01  # the fitted plane's
    observation, reward, terminated, truncated, info = env.step(action)
    assert info["is_success"] and not info["broken"], info["grasp"]


def test_a_frame_without_glass_gives_no_action_and_says_why() -> None:
    quiet = gym.make(PR2_GLASS_GRASP_ID, obs_mode="rgbd", control_mode="grasp_pose",
                     objects=["white_mug"], n_distractors=0, width=320, height=240)
    observation, _ = quiet.reset(seed=0)
    policy = PerceptionGraspPolicy()
    assert policy(observation) is None
    assert policy.last_plan.reason == "not_detected" and policy.last_target is None
    quiet.close()
    with pytest.raises(ValueError, match="not among the models"):
        PerceptionGraspPolicy(target="teapot")


def test_a_commanded_grasp_is_executed_knowing_only_the_table() -> None:
    """The env's grasp_pose execution plans the same motion wherever the other objects
    stand: it does not read their true poses (collisions happen, and are reported)."""
    scene = transgrasp_env.build_scene(301, n_distractors=1, distance_range=(0.5, 0.8))
    target = scene.object("beaker_250ml")
    pose = np.eye(4)
    pose[:3, :3] = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    pose[:3, 3] = target.position + [0, 0, 0.05]
    plans = []
    for shift in (0.0, 0.05):
        data = mujoco.MjData(scene.model)
        scene.reset(data)
        other = scene.model.joint(f"{scene.objects[0].name}_joint").qposadr[0]
        data.qpos[other] += shift  # move a neighbour: the plan must not notice
        mujoco.mj_forward(scene.model, data)
        sequence = GraspSequence(scene, "beaker_250ml", grasp_pose=pose, opening=0.08)
        sequence.update(data)
        assert sequence.ik.obstacles == ()
        plans.append(sequence.plan)
    if hasattr(plans[0], "transit"):
        assert all(np.array_equal(a, b) for a, b in zip(plans[0].transit, plans[1].transit))
    else:
        assert plans[0].reason == plans[1].reason


@pytest.mark.slow
def test_table_6_2_counts_every_placement_with_one_cause(tmp_path) -> None:
    from transgrasp.experiments.grasp_eval import (CAUSES, GraspEvalConfig, placement,
                                                   run_grasp_eval)

    config = GraspEvalConfig(scenes=3, seed_start=0, poses="truth")
    assert [placement(s, config) for s in range(3)] == [
        ("beaker_250ml", "near"), ("graduated_cylinder_100ml", "near"),
        ("test_tube_16x150", "near")]
    assert placement(3, config)[1] == "middle" and placement(6, config)[1] == "far"
    out = tmp_path / "grasp_truth.json"
    summary = run_grasp_eval(config, out)
    records = list(ResultsLog(out.with_suffix(".scenes.jsonl")).load().values())
    assert summary["placements"] == 3 == len(records)
    near = summary["by_band"]["near"]
    assert near["placements"] == 3 and near["range_m"] == [0.35, 0.5]
    assert near["succeeded"] + sum(near["failures"].values()) == 3
    assert set(near["failures"]) <= set(CAUSES)
    for record in records:
        assert 0.35 <= record["distance"] < 0.5
        assert record["success"] or record["cause"] in CAUSES
    assert (tmp_path / "grasp_by_distance.png").stat().st_size > 1000
    assert "| near" in out.with_suffix(".md").read_text()


def test_a_table_edge_out_of_view_is_taken_over_the_base_front() -> None:
    """The table box is the fitted plane's inlier hull; where the hull's front runs along
    the image's bottom row the front edge lies out of view, and the robot, facing the
    table, takes it over the front of its own base. A back edge along the image's top row
    is not taken as seen."""
    from perception.detection import TablePlane
    from policies.perceived import perceived_table
    from transgrasp_env.control import base_front

    K = np.array([[500.0, 0, 319.5], [0, 500.0, 239.5], [0, 0, 1]])
    tilt = np.radians(30)  # optical frame: z ahead and down, y down, x to the robot's right
    ahead = np.array([np.cos(tilt), 0, -np.sin(tilt)])
    down = np.array([-np.sin(tilt), 0, -np.cos(tilt)])
    world_from_camera = np.eye(4)
    world_from_camera[:3, :3] = np.column_stack([np.cross(down, ahead), down, ahead])
    world_from_camera[:3, 3] = [0.0, 0.0, 1.35]
    rotation, origin = world_from_camera[:3, :3], world_from_camera[:3, 3]
    up = rotation.T @ [0, 0, 1.0]  # the table z = 0.75, in the camera frame
    normal, offset = up, -(up @ (rotation.T @ (np.array([0, 0, 0.75]) - origin)))
    basis = np.array([rotation.T @ [1.0, 0, 0], rotation.T @ [0, 1.0, 0]])
    def on_table(row: float) -> np.ndarray:  # where the image column's centre meets z = 0.75
        ray = np.linalg.inv(K) @ [319.5, row, 1.0]
        return origin + rotation @ (ray * (0.6 / -(rotation @ ray)[2]))

    bottom = on_table(479.0)

    def table_from(near_x: float, far_x: float = 1.5):
        corners = np.array([[near_x, -0.3, 0.75], [near_x, 0.3, 0.75], [far_x, 0.7, 0.75],
                            [far_x, -0.7, 0.75]])
        in_camera = (corners - origin) @ rotation
        hull = ((in_camera + offset * normal) @ basis.T).astype(np.float32)
        plane = TablePlane(normal=normal, offset=float(offset), hull=hull, basis=basis,
                           inlier_count=1000)
        return perceived_table(plane, world_from_camera, K, (480, 640), np.eye(4), CONFIG)

    seen, back_seen = table_from(bottom[0] + 0.1)
    assert back_seen
    assert seen.front == pytest.approx(bottom[0] + 0.1 - CONFIG.table_margin, abs=1e-6)
    assert seen.height == pytest.approx(0.75, abs=1e-6)
    cut, _ = table_from(bottom[0])  # the view ends on the table
    assert cut.front == pytest.approx(base_front(np.eye(4)) - CONFIG.top_over_base, abs=1e-9)
    above, _ = table_from(on_table(479.0 - CONFIG.front_border_px + 1)[0])  # cut a few rows up
    assert above.front == pytest.approx(cut.front, abs=1e-9)
    assert cut.front + cut.depth == pytest.approx(1.5 + CONFIG.table_margin, abs=1e-6)
    assert bottom[0] - CONFIG.table_margin > cut.front  # what it saw ends farther out than that
    assert not table_from(bottom[0] + 0.1, on_table(0.0)[0])[1]  # it ends at the top row


def test_each_grasp_setting_logs_to_its_own_file() -> None:
    """A run resumes its log: two settings sharing one would mix their placements."""
    from transgrasp.experiments.grasp_eval import ARMS, POSES, GraspEvalConfig

    stems = {GraspEvalConfig(poses=poses, arm=arm, base_motion=moving).default_stem
             for poses in POSES for arm in ARMS for moving in (False, True)}
    assert len(stems) == len(POSES) * len(ARMS) * 2
    assert GraspEvalConfig(poses="truth").default_stem == "grasp_truth_seeds_0"  # the thesis's
    assert GraspEvalConfig(arm="auto", base_motion=True, seed_start=9).default_stem == \
        "grasp_perceived_either_arm_base_motion_seeds_9"


@pytest.mark.slow
def test_a_target_not_found_sends_the_robot_to_look_closer_then_from_another_side(
        start_with_base_motion) -> None:
    """With base motion, a frame without the target is answered by a drive to look closer
    at the farthest thing it could not make out; a second such frame by a drive to a stand
    facing the table from another side, looking at the middle of what it saw; a third, by
    `not_detected`."""
    from perception.detection.detector import Detection
    from policies.perceived import Perception, heading_of, turn_between
    from transgrasp_env.control import Obstacle
    from transgrasp_env.scene import Table

    observation = start_with_base_motion
    spots = [Obstacle(1.3, -0.5, 0.04, 0.9), Obstacle(1.35, 0.45, 0.04, 0.9),
             Obstacle(1.4, 0.0, 0.04, 0.9), Obstacle(0.6, 0.1, 0.04, 0.9)]
    seen = Perception(detection=Detection(candidates=(), rejected=(), timings={}), objects=(),
                      obstacles=tuple(spots), table=Table())
    policy = PerceptionGraspPolicy(target="beaker_250ml", arm="auto", base_motion=True)
    choice = _planned(policy, seen, observation)
    assert policy.looking and choice.stand is not None
    point = choice.plan.grasp_pose[:2, 3]
    np.testing.assert_allclose(point, [1.35, 0.45], atol=1e-9)  # the farthest from the robot
    side = _planned(policy, seen, observation)
    assert policy.looking and side.stand is not None
    start = np.asarray(observation["base_pose"], dtype=float)
    assert turn_between(heading_of(side.stand.pose), heading_of(start)) >= CONFIG.new_side
    middle = np.mean([(o.x, o.y) for o in spots], axis=0)
    shift = middle - side.plan.grasp_pose[:2, 3]  # the spot moved along a table axis
    assert min(abs(shift)) < 1e-9
    assert np.isclose(np.linalg.norm(shift), CONFIG.side_look_shifts).any()
    assert _planned(policy, seen, observation).reason == "not_detected"
    policy.reset()
    assert _planned(policy, seen, observation).stand is not None  # a new episode looks again


@pytest.mark.slow
def test_a_look_from_another_side_faces_a_side_no_view_was_taken_from(
        start_with_base_motion) -> None:
    """Glass hidden from two views stays hidden from their sides: the look from another
    side faces at least `CONFIG.new_side` off every heading the robot has looked from, not only
    off the heading it stands at now."""
    from perception.detection.detector import Detection
    from policies.perceived import Perception, heading_of, turn_between
    from transgrasp_env.control import Obstacle
    from transgrasp_env.scene import Table

    observation = start_with_base_motion
    seen = Perception(detection=Detection(candidates=(), rejected=(), timings={}), objects=(),
                      obstacles=(Obstacle(0.9, -0.35, 0.04, 0.9),), table=Table())
    def side_look(history: list[float]) -> float:
        policy = PerceptionGraspPolicy(target="beaker_250ml", arm="auto", base_motion=True)
        policy.looks, policy.headings = 1, list(history)  # it looks from another side
        choice = _planned(policy, seen, observation)
        assert policy.looking and choice.stand is not None
        return heading_of(choice.stand.pose)

    first = side_look([])  # the nearest other side
    assert turn_between(first, 0.0) >= CONFIG.new_side
    then = side_look([first])  # a view from that side was taken before the start's
    assert turn_between(then, 0.0) >= CONFIG.new_side
    assert turn_between(then, first) >= CONFIG.new_side


@pytest.mark.slow
def test_a_look_drives_on_the_real_table_even_when_the_perceived_one_is_short(
        start_with_base_motion) -> None:
    """The view often ends before the table's back edge (from the start, 0.16 m short of it
    in the median). A look planned on a table up to `CONFIG.unseen_back` short must still be
    one the env answers by driving on the real table (not by a grasp from here that its IK
    misses): checked with the back edge farther and the front edge ±2 cm."""
    from perception.detection.detector import Detection
    from policies.perceived import Perception
    from transgrasp_env.control import GraspPlanner, Obstacle
    from transgrasp_env.objects import Grasp
    from transgrasp_env.scene import Table

    observation = start_with_base_motion
    base = np.asarray(observation["base_pose"], dtype=float)
    for spots in ([(0.6, 0.0), (0.62, 0.1)], [(0.9, 0.3), (1.0, -0.2), (0.7, 0.0)]):
        seen = Perception(detection=Detection(candidates=(), rejected=(), timings={}),
                          objects=(), obstacles=tuple(Obstacle(x, y, 0.04, 0.9) for x, y in spots),
                          table=Table(depth=Table().depth - CONFIG.unseen_back))
        policy = PerceptionGraspPolicy(target="beaker_250ml", arm="auto", base_motion=True)
        policy.looks = 1  # nothing far: it looks from another side
        look = _planned(policy, seen, observation)
        assert policy.looking, spots
        real = GraspPlanner(Table(), "auto", base_motion=True).execution(
            base, observation["joint_pos"], Grasp(name="look", height=0.08, opening=0.08),
            look.plan.grasp_pose, "look")
        assert real is not None and real.stand is not None, spots


@pytest.mark.slow
def test_a_look_is_planned_on_the_table_every_view_showed(
        monkeypatch, start_with_base_motion) -> None:
    """Seen from a side, the table's front edge is out of view (the side view's table
    starts far out): a look is planned on the table covering every view of the episode."""
    from perception.detection.detector import Detection
    from policies import perceived as perception
    from transgrasp_env.control import GraspPlanner, Obstacle
    from transgrasp_env.scene import Table

    observation = start_with_base_motion
    fronts: list[float] = []
    execution = GraspPlanner.execution
    monkeypatch.setattr(GraspPlanner, "execution", lambda planner, *args: fronts.append(
        planner.table.front) or execution(planner, *args))
    spots = (Obstacle(1.1, 0.25, 0.04, 0.9),)
    nothing = Detection(candidates=(), rejected=(), timings={})
    policy = PerceptionGraspPolicy(target="beaker_250ml", arm="auto", base_motion=True)
    policy.looks = 1  # it looks from another side
    _planned(policy, perception.Perception(nothing, (), spots, Table(), True), observation)
    assert policy.looking and max(fronts) < 0.35
    fronts.clear()
    policy.looks, policy.looking = 1, False
    from_the_side = perception.Perception(nothing, (), spots, Table(front=0.65, depth=0.85), True)
    _planned(policy, from_the_side, observation)
    assert policy.looking and fronts and max(fronts) < 0.35  # not the side view's 0.65
    assert policy.seen_table.front == pytest.approx(0.3)
    assert policy.seen_table.front + policy.seen_table.depth == pytest.approx(1.5)


@pytest.mark.slow
def test_a_look_checks_a_farther_back_edge_only_where_the_view_missed_it(
        monkeypatch, start_with_base_motion) -> None:
    """A look from another side is planned against a deeper table only when the view may
    have ended before the table's back edge; where it saw that edge, the table it saw."""
    from perception.detection.detector import Detection
    from policies import perceived as perception
    from transgrasp_env.control import GraspPlanner, Obstacle
    from transgrasp_env.scene import Table

    observation = start_with_base_motion
    deeper: list[Table] = []
    monkeypatch.setattr(GraspPlanner, "on_table",  # the table it takes the view to miss
                        lambda planner, table: deeper.append(table) or planner)
    for back_seen in (False, True):
        seen = perception.Perception(Detection(candidates=(), rejected=(), timings={}), (),
                                     (Obstacle(1.1, 0.0, 0.04, 0.9),), Table(), back_seen)
        policy = PerceptionGraspPolicy(target="beaker_250ml", arm="auto", base_motion=True)
        policy.looks = 1  # it looks from another side
        _planned(policy, seen, observation)
        assert policy.looking
        assert bool(deeper) is not back_seen
        deeper.clear()



def _seen_beaker(x: float, y: float, score: float):
    """A beaker perceived standing at (x, y) on the default table, matched with `score`."""
    from policies.perceived import PerceivedObject
    from transgrasp_env.scene import Table

    pose = np.eye(4)
    pose[:3, 3] = [x, y, Table().height]
    return PerceivedObject("beaker_250ml", pose, score, None, pose)


@pytest.mark.slow
def test_the_target_is_the_best_match_of_its_model_not_other_glass_taken_for_it(
        start_observation) -> None:
    """Two objects recognised as the target model: one matching it far worse is other glass
    taken for it and is passed over though nearer; two matching it equally well are both
    it, and the nearer is grasped."""
    from perception.detection.detector import Detection
    from policies.perceived import Perception
    from transgrasp_env.scene import Table

    observation, beaker = start_observation, _seen_beaker
    nothing = Detection(candidates=(), rejected=(), timings={})
    near, far = beaker(0.5, 0.15, 0.7), beaker(0.65, -0.15, 0.95)
    policy = PerceptionGraspPolicy(target="beaker_250ml", arm="auto")
    _planned(policy, Perception(nothing, (near, far), (), Table()), observation)
    assert policy.last_target is far
    alike = beaker(0.5, 0.15, 0.95 - CONFIG.same_match / 2)
    _planned(policy, Perception(nothing, (alike, far), (), Table()), observation)
    assert policy.last_target is alike


@pytest.mark.slow
def test_where_the_best_match_has_no_grasp_the_next_recognised_as_the_target_is_tried(
        start_observation) -> None:
    """The best match out of reach (other glass taken for the target, or the target seen
    too far): the worse match that can be grasped is; where none can, the best match's
    failure is what the policy says."""
    from perception.detection.detector import Detection
    from policies.perceived import Perception
    from transgrasp_env.control import PlanFailure
    from transgrasp_env.scene import Table

    observation, beaker = start_observation, _seen_beaker
    nothing = Detection(candidates=(), rejected=(), timings={})
    out_of_reach, reachable = beaker(1.15, 0.0, 0.95), beaker(0.5, 0.15, 0.7)
    policy = PerceptionGraspPolicy(target="beaker_250ml", arm="auto")
    choice = _planned(policy, Perception(nothing, (out_of_reach, reachable), (), Table()),
                          observation)
    assert not isinstance(choice, PlanFailure) and policy.last_target is reachable
    choice = _planned(policy, Perception(nothing, (out_of_reach, beaker(1.2, 0.3, 0.7)), (),
                                     Table()), observation)
    assert isinstance(choice, PlanFailure) and choice.reason == "unreachable"
    assert policy.last_target is out_of_reach


@pytest.mark.slow
def test_where_every_grasp_is_blocked_the_regions_are_planned_at_their_measured_bias(
        start_observation) -> None:
    """A ring of regions round the beaker, each bounded a little taller than the corridor
    passes over: planned again with the regions at the bias they are read with (taller
    than they are), it is grasped; regions taller than that bias explains stay blocked,
    and a recognised object's cylinder is never shrunk."""
    from perception.detection.detector import Detection
    from policies.perceived import Perception, view_obstacles
    from transgrasp_env.control import Obstacle, PlanFailure
    from transgrasp_env.scene import Table

    observation, table = start_observation, Table()
    nothing = Detection(candidates=(), rejected=(), timings={})
    beaker = _seen_beaker(0.5, 0.15, 0.9)

    def ring(top: float) -> tuple[Obstacle, ...]:
        return tuple(Obstacle(0.5 + 0.1 * np.cos(a), 0.15 + 0.1 * np.sin(a), 0.03,
                              table.height + top) for a in np.radians(np.arange(0, 360, 30)))

    policy = PerceptionGraspPolicy(target="beaker_250ml", arm="auto")
    lower = max(step[1] for step in CONFIG.tightened)
    choice = _planned(policy, Perception(nothing, (beaker,), ring(0.05), table), observation)
    assert not isinstance(choice, PlanFailure) and policy.last_target is beaker
    choice = _planned(policy, Perception(nothing, (beaker,), ring(0.05 + lower), table),
                          observation)
    assert isinstance(choice, PlanFailure) and choice.reason == "blocked"
    neighbour = _seen_beaker(0.7, 0.15, 0.9)
    shrunk = view_obstacles(Perception(nothing, (beaker, neighbour), ring(0.05), table),
                             but=beaker, tightened=CONFIG.tightened[-1])
    assert shrunk[0].top == pytest.approx(table.height + 0.095)  # the neighbour's model
    assert all(o.top == pytest.approx(table.height + 0.05 - lower) for o in shrunk[1:])


@pytest.mark.slow
def test_a_target_the_new_view_misses_after_a_drive_is_grasped_where_it_was_seen(
        monkeypatch, start_with_base_motion) -> None:
    """With base motion, the target it drove to grasp may be missed in the view from the
    stand (a thin tube side on, glass behind glass): the robot grasps it where it saw it
    (the base pose is exact), and what the new view made of it there is no obstacle."""
    from perception.detection.detector import Detection
    from policies.perceived import Perception, PerceivedObject
    from transgrasp_env.control import Obstacle
    from transgrasp_env.scene import Table

    observation = start_with_base_motion
    pose = np.eye(4)
    pose[:3, 3] = [1.15, 0.1, Table().height]  # beyond reach from the start
    beaker = PerceivedObject("beaker_250ml", pose, 0.9, None, pose)
    nothing = Detection(candidates=(), rejected=(), timings={})
    from_the_stand = Perception(nothing, (), (Obstacle(1.15, 0.1, 0.05, 0.85),), Table())
    views = [Perception(nothing, (beaker,), (), Table()), from_the_stand]
    policy = PerceptionGraspPolicy(target="beaker_250ml", arm="auto", base_motion=True)
    monkeypatch.setattr(policy, "perceive", lambda observation: views.pop(0))
    assert policy(observation) is not None
    assert policy.last_choice.stand is not None and not policy.looking  # drives to grasp
    assert policy(observation) is not None and not policy.looking
    assert policy.last_target is beaker
    grasp_point = policy.last_plan.grasp_pose[:2, 3]
    assert np.hypot(*(grasp_point - pose[:2, 3])) < 0.01
    fresh = PerceptionGraspPolicy(target="beaker_250ml", arm="auto", base_motion=True)
    fresh.looks = 2  # no look left: the same view alone finds nothing
    assert _planned(fresh, from_the_stand, observation).reason == "not_detected"


@pytest.mark.slow
def test_a_blocked_target_looked_at_from_another_side_is_grasped_where_it_was_seen(
        monkeypatch, start_with_base_motion) -> None:
    """A target blocked from every stand sends the robot to look at its neighbours from
    another side; where the view from there misses the target itself, it is planned where
    it was seen."""
    from perception.detection.detector import Detection
    from policies import perceived as perception
    from transgrasp_env.control import GraspPlanner, PlanFailure
    from transgrasp_env.scene import Table

    observation = start_with_base_motion
    pose = np.eye(4)
    pose[:3, 3] = [0.8, 0.1, Table().height]
    beaker = perception.PerceivedObject("beaker_250ml", pose, 0.9, None, pose)
    nothing = Detection(candidates=(), rejected=(), timings={})
    views = [perception.Perception(nothing, (beaker,), (), Table()),
             perception.Perception(nothing, (), (), Table())]
    plan = GraspPlanner.plan
    planned = []

    def blocked_at_first(planner, base, q, placed, obstacles):
        planned.append(placed.pose[:2, 3].copy())
        if len(planned) == 1:
            return PlanFailure(placed.name, "blocked", "its neighbours, seen from here")
        return plan(planner, base, q, placed, obstacles)

    monkeypatch.setattr(GraspPlanner, "plan", blocked_at_first)
    policy = PerceptionGraspPolicy(target="beaker_250ml", arm="auto", base_motion=True)
    monkeypatch.setattr(policy, "perceive", lambda observation: views.pop(0))
    assert policy(observation) is not None and policy.looking  # to another side
    assert policy(observation) is not None and not policy.looking
    assert policy.last_target is beaker and len(planned) == 2
    np.testing.assert_allclose(planned[1], pose[:2, 3])


@pytest.mark.slow
def test_what_a_view_without_the_target_showed_is_planned_round_after_the_look(
        monkeypatch, start_with_base_motion) -> None:
    """With base motion, the obstacles of a view that missed the target (the robot then
    drives to look) are kept: the view from the new spot may not show them; what stood where
    the target is found is the target, not an obstacle."""
    from perception.detection.detector import Detection
    from policies import perceived as perception
    from transgrasp_env.control import GraspPlanner, Obstacle
    from transgrasp_env.scene import Table

    observation = start_with_base_motion
    pose = np.eye(4)
    pose[:3, 3] = [1.15, 0.1, Table().height]
    beaker = perception.PerceivedObject("beaker_250ml", pose, 0.9, None, pose)
    nothing = Detection(candidates=(), rejected=(), timings={})
    thermos = Obstacle(0.9, 0.3, 0.04, 1.0)
    unmade_target = Obstacle(1.15, 0.1, 0.04, 0.85)  # the beaker, not made out at first
    views = [perception.Perception(nothing, (), (thermos, unmade_target), Table()),
             perception.Perception(nothing, (beaker,), (), Table())]
    plan = GraspPlanner.plan
    obstacles = []

    def recorded(planner, base, q, placed, others):
        obstacles.append(list(others))
        return plan(planner, base, q, placed, others)

    monkeypatch.setattr(GraspPlanner, "plan", recorded)
    policy = PerceptionGraspPolicy(target="beaker_250ml", arm="auto", base_motion=True)
    monkeypatch.setattr(policy, "perceive", lambda observation: views.pop(0))
    assert policy(observation) is not None and policy.looking
    policy(observation)
    assert policy.last_target is beaker
    assert obstacles[-1] == [thermos]


def test_table_6_2_scores_a_target_an_earlier_view_saw() -> None:
    """The policy may grasp an object an earlier view of the episode saw: the experiment
    knows it as the target from that view, and measures its pose error in the world (the
    base has moved since)."""
    from types import SimpleNamespace

    from transgrasp.experiments.grasp_eval import choose_action

    world_from_base = np.eye(4)
    world_from_base[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]  # turned a quarter
    world_from_base[:3, 3] = [0.8, 0.9, 0.0]
    truth = np.eye(4)
    truth[:3, 3] = [0.5, 0.1, 0.75]  # the target, in the base frame now
    seen = np.eye(4)
    seen[:3, 3] = (world_from_base @ truth)[:3, 3] + [0.003, 0.0, 0.0]
    earlier = SimpleNamespace(world_from_object=seen)
    object_ids = np.zeros((4, 4), int)
    object_ids[:2] = 1
    other = SimpleNamespace(model="goblet_a", distance=0.7, world_from_object=np.eye(4),
                            estimate=SimpleNamespace(mask=object_ids == 1))

    class Remembering(SimpleNamespace):
        def __call__(self, observation: dict) -> np.ndarray:
            return np.zeros(8)

    policy = Remembering(last_plan=None, looking=False, last_target=earlier,
                         last_perception=SimpleNamespace(objects=(other,)))
    record: dict = {}
    action, cause, chosen_right = choose_action(policy, {"base_pose": world_from_base},
                                       {"object_ids": object_ids}, 0, truth, record,
                                       {id(earlier): True})
    assert action is not None and cause is None and chosen_right
    assert record["perceived"] == [["goblet_a", 0.7, False]]
    assert record["position_error"] == pytest.approx(0.003, abs=1e-6)


def test_a_named_target_none_was_recognised_as_is_looked_for_in_the_glass_seen(
        monkeypatch) -> None:
    """Where no object was recognised as the named target, the policy looks for it hidden
    in the silhouettes detected (`look_for`) and recognises again; a target recognised, or
    "nearest", is not looked for."""
    from perception import ObjectEstimate
    from perception.detection.detector import Detection
    from policies import perceived as perception

    first, looked = (Detection(candidates=(), rejected=(), timings={}) for _ in range(2))
    tube = ObjectEstimate("test_tube_16x150", np.eye(4), 0.9, np.zeros((4, 4), bool))
    beaker = ObjectEstimate("beaker_250ml", np.eye(4), 0.9, np.zeros((4, 4), bool))
    calls = []
    monkeypatch.setattr(perception, "detect", lambda *args, **kwargs: first)
    monkeypatch.setattr(perception, "estimate_poses", lambda *args, detection, **kwargs:
                        [beaker] if detection is first else [beaker, tube])
    monkeypatch.setattr(perception, "look_for", lambda detection, K, models, name, config:
                        calls.append((name, config)) or looked)
    observation = {"rgb": np.zeros((4, 4, 3), np.uint8), "depth": np.ones((4, 4), np.float32),
                   "camera_K": np.eye(3), "camera_pose": np.eye(4), "base_pose": np.eye(4)}
    raytraced = DetectionConfig.for_sensor("raytraced")
    seen = PerceptionGraspPolicy(target="test_tube_16x150", config=PerceivedPolicyConfig(
        detection=raytraced)).perceive(observation)
    # with the detection thresholds of the policy's config (those of its sensor)
    assert calls == [("test_tube_16x150", raytraced)] and seen.detection is looked
    assert [o.model for o in seen.objects] == ["beaker_250ml", "test_tube_16x150"]
    for target in ("beaker_250ml", "nearest"):
        seen = PerceptionGraspPolicy(target=target).perceive(observation)
        assert len(calls) == 1 and seen.detection is first
