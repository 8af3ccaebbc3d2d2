"""The pose experiment: per-object records matched to ground truth, summaries that add up,
resuming, and the CDF beside the JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

from transgrasp.experiments.pose_eval import PoseEvalConfig, pose_errors, run_pose_eval
from transgrasp.experiments.results_log import ResultsLog


def test_pose_errors_measure_origin_distance_and_axis_tilt() -> None:
    truth = np.eye(4)
    moved = np.eye(4)
    moved[:3, 3] = [0.003, 0.004, 0.0]
    tilt = np.radians(5)
    moved[:3, :3] = [[1, 0, 0], [0, np.cos(tilt), -np.sin(tilt)], [0, np.sin(tilt), np.cos(tilt)]]
    error, degrees = pose_errors(moved, truth)
    assert error == pytest.approx(0.005) and degrees == pytest.approx(5.0)


def test_a_small_pose_run_writes_its_results_and_resumes(tmp_path) -> None:
    out = tmp_path / "pose.json"
    config = PoseEvalConfig(scenes=1, seed_start=5000, objects="thesis", methods=("ours",),
                            width=320, height=240)
    summary = run_pose_eval(config, out)
    log = out.with_suffix(".scenes.jsonl")
    first = log.read_text()
    (record,) = ResultsLog(log).load().values()
    ours = summary["methods"]["ours"]
    assert ours["glass_in_view"] == len(record["objects"]) >= 4
    assert ours["detected"] == sum(o["detected"] for o in record["objects"])
    assert ours["identity_right"] <= ours["detected"]
    for obj in record["objects"]:
        if "ours" in obj["methods"]:
            assert obj["detected"] and obj["methods"]["ours"]["position_error"] >= 0
    again = run_pose_eval(config, out)
    assert log.read_text() == first  # nothing run again
    assert json.dumps(again["methods"]["ours"]) == json.dumps(ours)  # NaN where nothing was seen
    assert "| ours |" in out.with_suffix(".md").read_text()
    assert out.with_suffix(".cdf.png").stat().st_size > 1000


def test_bad_pose_experiment_settings_are_refused() -> None:
    with pytest.raises(ValueError, match="objects"):
        PoseEvalConfig(objects="everything")
    with pytest.raises(ValueError, match="methods"):
        PoseEvalConfig(methods=("magic",))
    with pytest.raises(ValueError, match="detector must be one of"):
        PoseEvalConfig(detector="magic")


def test_the_pose_run_takes_its_candidates_from_the_named_detector() -> None:
    from transgrasp.experiments.pose_eval import evaluate_scene

    config = PoseEvalConfig(scenes=1, seed_start=16024, objects="thesis", methods=("ours",),
                            detector="learned_rgbd")  # a tuning scene: it merges five into three
    assert config.default_stem.endswith("_detector_learned_rgbd")
    merged = evaluate_scene(16024, config)["detection"]
    split = evaluate_scene(16024, PoseEvalConfig(scenes=1, seed_start=16024, objects="thesis",
                                                 methods=("ours",),
                                                 detector="learned_rgbd_models"))["detection"]
    assert merged["candidates"] < merged["glass_in_view"] == 5
    assert split["correct"] == 5
