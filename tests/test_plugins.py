"""Anyone's method through the experiments: the example plug-ins run from the command line,
a plug-in that returns a malformed result stops the run naming the method and the scene
(the finished scenes kept), and depth completion is scored with TransCG's metrics."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from perception import DepthCompleter, Detector, PoseEstimator, depth_errors
from perception.depth_completion import inpaint_fill, nearest_fill
from policies import GraspPolicy, PerceptionGraspPolicy
from transgrasp.cli import main
from transgrasp.experiments.results_log import ResultsLog
from transgrasp.plugins import PluginError, load_method

ROOT = Path(__file__).resolve().parents[1]
HOLES = f"{ROOT / 'examples' / 'hole_detector.py'}:make_detector"
RIM = f"{ROOT / 'examples' / 'rim_completer.py'}:make_completer"
SMALL = ["--width", "160", "--height", "120"]


def test_the_project_and_the_examples_implement_the_protocols() -> None:
    assert isinstance(load_method(HOLES), Detector)
    assert isinstance(load_method(RIM), DepthCompleter)
    assert isinstance(PerceptionGraspPolicy(), GraspPolicy)


def test_a_plugin_detector_runs_through_table_6_1(tmp_path, capsys) -> None:
    out = tmp_path / "detection.json"
    assert main(["eval", "detection", "--scenes", "2", "--seed-start", "5000", "--methods",
                 "thesis", HOLES, "--out", str(out), *SMALL]) == 0
    summary = json.loads(out.read_text())
    holes = summary["methods"][HOLES]
    assert holes["candidates"] > 0 and holes["glass_in_view"] > 0
    assert holes["precision"] < summary["methods"]["thesis"]["precision"]  # a floor
    assert summary["config"]["methods"] == ["thesis", HOLES]
    assert HOLES in capsys.readouterr().out


def _broken(tmp_path: Path) -> str:
    """A detector whose masks are the wrong size from its second frame on."""
    path = tmp_path / "broken.py"
    path.write_text("import numpy as np\n"
                    "from perception import Detection, make_candidate\n"
                    "class Broken:\n"
                    "    calls = 0\n"
                    "    def __call__(self, rgb, depth, K):\n"
                    "        Broken.calls += 1\n"
                    "        shape = depth.shape if Broken.calls == 1 else (4, 4)\n"
                    "        mask = np.zeros(shape, bool); mask[:2, :2] = True\n"
                    "        return Detection((make_candidate(mask, {}),), (), {})\n"
                    "def make():\n"
                    "    return Broken()\n")
    return f"{path}:make"


def test_a_malformed_result_stops_the_run_naming_method_and_scene(tmp_path, capsys) -> None:
    broken = _broken(tmp_path)
    out = tmp_path / "detection.json"
    assert main(["eval", "detection", "--scenes", "2", "--seed-start", "5000", "--methods",
                 broken, "--out", str(out), *SMALL]) == 2
    error = capsys.readouterr().err
    assert "scene 5001" in error and broken in error and "(4, 4)" in error
    assert list(ResultsLog(out.with_suffix(".scenes.jsonl")).load()) == [5000]  # kept


def test_a_method_path_that_does_not_load_says_why(tmp_path) -> None:
    with pytest.raises(PluginError, match="no file"):
        load_method(f"{tmp_path / 'missing.py'}:make")
    with pytest.raises(PluginError, match="no callable 'nothing'"):
        load_method(f"{ROOT / 'examples' / 'hole_detector.py'}:nothing")
    with pytest.raises(PluginError, match="does not import"):
        load_method("no_such_package.module:make")


def test_depth_errors_follow_transcg() -> None:
    truth = np.full((4, 4), 1.0)
    prediction = truth.copy()
    prediction[0, :] = 1.2  # a quarter of the pixels 20 % too far
    prediction[1, 0] = np.nan  # one pixel not given
    errors = depth_errors(prediction, truth)
    assert errors["coverage"] == pytest.approx(15 / 16)
    assert errors["mae"] == pytest.approx(4 * 0.2 / 15)
    assert errors["rmse"] == pytest.approx(np.sqrt(4 * 0.04 / 15))
    assert errors["rel"] == pytest.approx(4 * 0.2 / 15)
    assert errors["delta_1.05"] == pytest.approx(11 / 15)
    assert errors["delta_1.25"] == pytest.approx(1.0)
    mask = np.zeros((4, 4), bool)
    mask[0, :2] = True
    assert depth_errors(prediction, truth, mask)["delta_1.10"] == 0.0
    assert depth_errors(prediction, np.zeros((4, 4))) is None  # no true depth


def test_the_baselines_fill_a_hole_between_two_depths() -> None:
    depth = np.tile(np.linspace(1.0, 2.0, 9, dtype=np.float32), (9, 1))
    holed = depth.copy()
    holed[3:6, 3:6] = np.nan
    for fill in (nearest_fill, inpaint_fill):
        filled = fill(None, holed, np.eye(3))
        assert np.isfinite(filled).all() and np.abs(filled - depth).max() <= 0.25 + 1e-6  # 2 px
        assert np.array_equal(filled[~np.isnan(holed)], depth[~np.isnan(holed)])


@pytest.mark.slow
def test_eval_depth_scores_raw_filled_and_plugin_depth_on_the_glass(tmp_path) -> None:
    out = tmp_path / "depth.json"
    assert main(["eval", "depth", "--scenes", "1", "--seed-start", "5000", "--methods", "raw",
                 "nearest", "inpaint", RIM, "--out", str(out), *SMALL]) == 0
    summary = json.loads(out.read_text())
    raw, nearest = summary["methods"]["raw"]["glass"], summary["methods"]["nearest"]["glass"]
    assert raw["coverage"] < 0.5 < nearest["coverage"] == pytest.approx(1.0)  # glass: holes
    assert summary["methods"]["raw"]["all"]["coverage"] > 0.8
    for method in ("nearest", "inpaint", RIM):
        glass = summary["methods"][method]["glass"]
        assert 0 < glass["rmse"] < 0.5 and 0 <= glass["delta_1.25"] <= 1
    assert "| inpaint | glass |" in out.with_suffix(".md").read_text()


@pytest.mark.slow
def test_a_plugin_pose_estimator_runs_through_the_pose_experiment(tmp_path) -> None:
    fit_only = f"{ROOT / 'examples' / 'fit_only_estimator.py'}:make_estimator"
    assert isinstance(load_method(fit_only), PoseEstimator)
    out = tmp_path / "pose.json"
    assert main(["eval", "pose", "--scenes", "1", "--seed-start", "5000", "--objects", "thesis",
                 "--methods", "ours", fit_only, "--out", str(out)]) == 0
    methods = json.loads(out.read_text())["methods"]
    assert methods[fit_only]["detected"] > 0
    assert methods[fit_only]["position_error_median_m"] < 0.02  # the fit alone is close


@pytest.mark.slow
def test_a_plugin_policy_runs_through_table_6_2_and_the_demo(tmp_path) -> None:
    policy = f"{ROOT / 'examples' / 'first_view_policy.py'}:make_policy"
    out = tmp_path / "grasp.json"
    assert main(["eval", "grasp", "--scenes", "1", "--seed-start", "0", "--policy", policy,
                 "--out", str(out)]) == 0
    summary = json.loads(out.read_text())
    assert summary["config"]["policy"] == policy and summary["placements"] == 1
    assert summary["succeeded"] + sum(summary["failures"].values()) == 1
    demo = tmp_path / "demo"
    assert main(["demo", "--seed", "1", "--policy", policy, "--out", str(demo),
                 "--width", "160", "--height", "120"]) == 0
    assert json.loads((demo / "summary.json").read_text())["policy"] == policy


def test_a_plugin_policy_whose_action_is_malformed_is_named(tmp_path, capsys) -> None:
    path = tmp_path / "nan_policy.py"
    path.write_text("import numpy as np\n"
                    "class NaNPolicy:\n"
                    "    last_plan = None\n"
                    "    def reset(self):\n"
                    "        pass\n"
                    "    def __call__(self, observation):\n"
                    "        return np.full(7, np.nan, np.float32)\n"
                    "def make(target, arm, base_motion):\n"
                    "    return NaNPolicy()\n")
    assert main(["eval", "grasp", "--scenes", "1", "--seed-start", "0", "--policy",
                 f"{path}:make", "--out", str(tmp_path / "grasp.json")]) == 2
    error = capsys.readouterr().err
    assert "scene 0" in error and "nan_policy.py:make" in error and "NaN" in error


def test_the_perception_policy_reads_obstacles_from_completed_depth() -> None:
    """Given a completer, the policy still finds and recognises glass in the raw depth (its
    holes), but reads the other things on the table from the completed depth: filled holes
    are no obstacles any more."""
    import gymnasium as gym

    from transgrasp_env import PR2_GLASS_GRASP_ID

    env = gym.make(PR2_GLASS_GRASP_ID, obs_mode="rgbd", control_mode="grasp_pose",
                   width=320, height=240)
    observation, _ = env.reset(seed=3)
    env.close()
    calls = []

    def counted(rgb, depth, K):
        calls.append(depth.shape)
        return nearest_fill(rgb, depth, K)

    raw = PerceptionGraspPolicy(models=["beaker_250ml"]).perceive(observation)
    filled = PerceptionGraspPolicy(models=["beaker_250ml"],
                                   completer=counted).perceive(observation)
    assert calls == [(240, 320)]
    assert [o.model for o in filled.objects] == [o.model for o in raw.objects]
    assert len(filled.obstacles) < len(raw.obstacles)
    with pytest.raises(TypeError, match="DepthCompleter"):
        PerceptionGraspPolicy(completer="nearest")
