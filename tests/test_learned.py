"""Learned perception: the network, instances from its maps, training on a tiny set (the
loss falls, a checkpoint resumes to the same weights), the shipped models through the
experiments, and the thesis's LDA method."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from perception import Detection
from perception.learned import (LearnedCompleter, LearnedSegmenter, NetworkSpec, UNet,
                                WeightsError, instance_labels, load_model, contacts_of)
from perception.learned.lda import LdaDetector, LdaModel, dense_sift, words
from perception.learned.segmenter import TUNED
from perception.learned.weights import SHIPPED, SHIPPED_NAMES
from policies import PerceptionGraspPolicy
from transgrasp.dataset import DatasetConfig, write_dataset
from transgrasp.experiments import depth_eval, detection_eval
from transgrasp.learning.train import TrainConfig, TrainingError, train
from transgrasp.learning.training_set import TrainingSetError, load_training_set

TINY = dict(scenes=3, views=2, seed_start=310000, width=320, height=240)


@pytest.fixture(scope="module")
def tiny_set(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("learn") / "set"
    write_dataset(DatasetConfig(**TINY), out)
    return out


def test_the_network_keeps_the_frame_size_at_any_size() -> None:
    net = UNet(NetworkSpec(inputs=5, outputs=2, widths=(8, 12, 16))).eval()
    for height, width in ((240, 320), (120, 164), (62, 90)):
        with torch.inference_mode():
            assert net(torch.zeros(1, 5, height, width)).shape == (1, 2, height, width)
    with pytest.raises(ValueError, match="stage widths"):
        NetworkSpec(inputs=3, outputs=2, widths=(8,))


def test_contacts_split_touching_glass_and_specks_are_dropped() -> None:
    labels = np.zeros((40, 60), np.int16)
    labels[5:35, 5:30] = 1
    labels[5:35, 30:55] = 2  # touching the first along column 30
    labels[36:39, 5:8] = 3  # alone: no contact, however thin
    contact = contacts_of(labels)
    assert contact[20, 29] and contact[20, 30] and not contact[20, 15]
    assert not contact[5, 15] and not contact[labels == 3].any()  # edges on the background
    found = instance_labels(labels > 0, contact, min_area=50)
    assert found.max() == 2
    assert len(np.unique(found[labels == 1])) == 1 and len(np.unique(found[labels == 2])) == 1
    assert (found > 0).sum() == np.isin(labels, [1, 2]).sum()  # every pixel but the speck's
    speck = np.zeros((40, 60), bool)
    speck[2:5, 2:5] = True
    assert instance_labels(speck, np.zeros_like(speck), min_area=50).max() == 0


def test_the_set_is_read_at_the_networks_size_with_glass_targets(tiny_set: Path) -> None:
    data = load_training_set(tiny_set)
    assert len(data) == 6 and data.rgb.shape == (6, 240, 320, 3)
    assert (data.labels > 0).any() and (data.contact <= (data.labels > 0)).all()
    glass = data.labels > 0
    assert np.isnan(data.depth[glass]).mean() > 0.3  # glass is mostly holes to the Kinect
    assert np.isfinite(data.ideal[glass]).all()  # which the ideal depth fills
    assert np.isfinite(data.inpainted).all()
    training, validation = data.split(0.34)
    assert set(validation.scene_ids) == {TINY["seed_start"] + 2}
    assert not set(training.scene_ids) & set(validation.scene_ids)
    with pytest.raises(TrainingSetError, match="no dataset.json"):
        load_training_set(tiny_set / "train")


@pytest.mark.parametrize("kind, inputs", [("segmenter", "rgb"), ("segmenter", "rgbd"),
                                          ("completer", "completion")])
def test_a_few_steps_lower_the_loss_and_write_a_model(tiny_set: Path, tmp_path: Path,
                                                      kind: str, inputs: str) -> None:
    config = TrainConfig(kind=kind, inputs=inputs, steps=24, batch=2, checkpoint_every=6,
                         validation_share=0.34, widths=(8, 12, 16), learning_rate=5e-3)
    losses = []
    card = train(config, tiny_set, tmp_path / "model.pt", lambda step, loss: losses.append(loss))
    assert len(losses) == 24 and np.mean(losses[-6:]) < 0.95 * np.mean(losses[:6])
    assert [h["step"] for h in card["history"]] == [6, 12, 18, 24]
    model, fed, meta = load_model(tmp_path / "model.pt", kind)
    assert fed == inputs and meta["frames"] == {"training": 4, "validation": 2}
    assert (tmp_path / "model.png").is_file() and json.loads(
        (tmp_path / "model.json").read_text())["step"] == 24
    method = (LearnedSegmenter if kind == "segmenter" else LearnedCompleter)(tmp_path / "model.pt")
    rgb = np.full((480, 640, 3), 128, np.uint8)
    depth = np.full((480, 640), 1.0, np.float32)
    depth[200:260, 300:340] = np.nan
    K = np.array([[525.0, 0, 319.5], [0, 525.0, 239.5], [0, 0, 1]])
    result = method(rgb, depth, K)
    if kind == "segmenter":
        assert isinstance(result, Detection)
        assert all(c.mask.shape == (480, 640) and c.mask.dtype == bool for c in result.candidates)
    else:
        assert result.shape == (480, 640) and np.isfinite(result).all()
        assert np.isfinite(result[200:260, 300:340]).all()  # the hole is filled


def test_training_resumes_from_its_checkpoint_to_the_same_weights(tiny_set: Path,
                                                                  tmp_path: Path) -> None:
    config = TrainConfig(steps=8, batch=2, checkpoint_every=4, validation_share=0.34,
                         widths=(8, 12, 16))
    train(config, tiny_set, tmp_path / "whole.pt")
    stopped = train(config, tiny_set, tmp_path / "parts.pt", minutes=0.0)  # stops at step 4
    assert stopped["step"] == 4 and not (tmp_path / "parts.pt").exists()
    assert train(config, tiny_set, tmp_path / "parts.pt")["step"] == 8
    whole, _, _ = load_model(tmp_path / "whole.pt", "segmenter")
    parts, _, _ = load_model(tmp_path / "parts.pt", "segmenter")
    for a, b in zip(whole.state_dict().values(), parts.state_dict().values()):
        assert torch.allclose(a.float(), b.float(), atol=1e-6)
    with pytest.raises(TrainingError, match="other settings"):
        train(TrainConfig(steps=9, batch=2, checkpoint_every=4, validation_share=0.34,
                          widths=(8, 12, 16)), tiny_set, tmp_path / "parts.pt")


def test_fine_tuning_starts_from_the_given_weights(tiny_set: Path, tmp_path: Path) -> None:
    config = TrainConfig(steps=4, batch=2, checkpoint_every=4, validation_share=0.34,
                         widths=(8, 12, 16))
    train(config, tiny_set, tmp_path / "base.pt")
    base, _, _ = load_model(tmp_path / "base.pt", "segmenter")
    tuned = replace(config, steps=1, learning_rate=1e-9, init=str(tmp_path / "base.pt"))
    train(tuned, tiny_set, tmp_path / "tuned.pt")
    start, _, _ = load_model(tmp_path / "tuned.pt", "segmenter")  # one step, barely moved
    train(replace(tuned, init=None), tiny_set, tmp_path / "afresh.pt")
    afresh, _, _ = load_model(tmp_path / "afresh.pt", "segmenter")
    # the weights (not batch norm's running statistics, which one step moves)
    assert all(torch.allclose(a, b, atol=1e-5) for a, b in
               zip(base.parameters(), start.parameters()))
    assert not all(torch.allclose(a, b, atol=1e-5) for a, b in
                   zip(base.parameters(), afresh.parameters()))
    with pytest.raises(TrainingError, match="widths"):
        train(replace(tuned, widths=(8, 12)), tiny_set, tmp_path / "other.pt")
    with pytest.raises(TrainingError, match="on rgb"):
        train(replace(tuned, inputs="rgbd"), tiny_set, tmp_path / "other.pt")


def test_bad_training_settings_and_model_files_are_named(tmp_path: Path) -> None:
    with pytest.raises(TrainingError, match="takes inputs"):
        TrainConfig(kind="completer", inputs="rgb")
    with pytest.raises(TrainingError, match="kind"):
        TrainConfig(kind="detector")
    with pytest.raises(WeightsError, match="no model file"):
        LearnedSegmenter(tmp_path / "missing.pt")
    with pytest.raises(ValueError, match="contact_threshold"):
        LearnedSegmenter(contact_threshold=1.5)
    rgbd = LearnedSegmenter("segmenter_rgbd", min_area=100)  # its own tuned thresholds
    assert (rgbd.threshold, rgbd.contact_threshold, rgbd.min_area) == (
        *TUNED["segmenter_rgbd"][:2], 100)
    (tmp_path / "junk.pt").write_bytes(b"not a model")
    with pytest.raises(WeightsError, match="not a readable model"):
        LearnedCompleter(tmp_path / "junk.pt")
    with pytest.raises(WeightsError, match="holds a segmenter"):
        LearnedCompleter("segmenter_rgb")


def test_the_shipped_models_are_small_and_say_how_they_were_made() -> None:
    for name, (kind, inputs) in SHIPPED_NAMES.items():
        path = SHIPPED / f"{name}.pt"
        assert path.stat().st_size <= 10e6
        _, fed, meta = load_model(name, kind)
        assert fed == inputs and meta["command"].startswith(f"transgrasp train {kind}")
        assert meta["step"] == meta["settings"]["train"]["steps"]
    card = json.loads((SHIPPED / "lda.json").read_text())
    assert card["command"].startswith("transgrasp train lda")


def test_the_shipped_methods_find_the_glass_of_a_rendered_scene_and_its_depth() -> None:
    seed = 15001  # a scene of the learned methods' tuning seeds
    config = detection_eval.DetectionEvalConfig(methods=("learned_rgb", "learned_rgbd"))
    counts = detection_eval.evaluate_scene(seed, config)["methods"]
    for method in ("learned_rgb", "learned_rgbd"):
        assert counts[method]["glass_retrieved"] >= 0.6 * counts[method]["glass_in_view"] > 0
        assert counts[method]["correct"] >= 0.6 * counts[method]["candidates"]
    errors = depth_eval.evaluate_scene(seed, depth_eval.DepthEvalConfig(
        methods=("inpaint", "learned", "learned_models")))["methods"]
    assert errors["learned"]["glass"]["rmse"] < 0.5 * errors["inpaint"]["glass"]["rmse"]
    # the recognised glass drawn from its model: closer than the U-Net's guess
    drawn, guessed = errors["learned_models"]["glass"], errors["learned"]["glass"]
    assert drawn["mae"] < 0.7 * guessed["mae"] and drawn["delta_1.05"] > guessed["delta_1.05"] + 0.05


def test_the_known_glass_models_split_the_learned_instances_that_merge_touching_glass() -> None:
    seed = 16024  # a tuning scene where the RGB-D segmenter merges five glasses into three
    config = detection_eval.DetectionEvalConfig(methods=("learned_rgbd", "learned_rgbd_models"))
    counts = detection_eval.evaluate_scene(seed, config)["methods"]
    plain, explained = counts["learned_rgbd"], counts["learned_rgbd_models"]
    assert plain["candidates"] < plain["glass_in_view"] == 5
    assert explained["glass_retrieved"] == explained["correct"] == 5
    frame, _ = detection_eval.eval_frame(seed, config)
    detection = detection_eval.detector_named("learned_rgbd_models")(frame.rgb, frame.depth,
                                                                      frame.K)
    assert all(c.placement is not None and c.scores["model_fit"] >= 0.5
               for c in detection.candidates)
    assert all("no glass model fits" in why for _, why in detection.rejected)


def test_the_policy_plans_a_grasp_from_the_learned_detector() -> None:
    import gymnasium as gym

    from transgrasp_env import PR2_GLASS_GRASP_ID

    env = gym.make(PR2_GLASS_GRASP_ID, obs_mode="rgbd", control_mode="grasp_pose")
    try:
        observation, info = env.reset(seed=1)
        policy = PerceptionGraspPolicy(detector=detection_eval.detector_named("learned_rgbd"))
        assert policy(observation) is not None
        assert policy.last_target.model == info["target"]
    finally:
        env.close()


def test_lda_mixtures_are_scikit_learns_and_its_detector_runs(tiny_set: Path) -> None:
    from sklearn.decomposition import LatentDirichletAllocation

    data = load_training_set(tiny_set)
    descriptors, grid = dense_sift(data.rgb[0])
    assert descriptors.shape == (grid[0] * grid[1], 128)
    counts = words(descriptors)
    fitted = LatentDirichletAllocation(n_components=6, max_iter=5, random_state=0).fit(counts)
    stored = LdaModel(fitted.components_, float(fitted.doc_topic_prior_), np.zeros(12), 0.0,
                      np.zeros(12), np.ones(12))
    assert np.allclose(stored.mixtures(counts[:200]), fitted.transform(counts[:200]), atol=2e-3)
    detection = LdaDetector()(data.rgb[0].repeat(2, 0).repeat(2, 1),
                              np.ones((480, 640), np.float32), np.eye(3))
    assert all(c.mask.shape == (480, 640) for c in detection.candidates)


def test_torch_and_scikit_learn_load_only_with_the_learned_methods() -> None:
    code = ("import sys, perception, policies, transgrasp.experiments.detection_eval, "
            "transgrasp.experiments.grasp_eval, transgrasp.experiments.expert_eval, "
            "transgrasp.experiments.policy_eval, transgrasp.learning.demos, transgrasp.cli; "
            "print([m for m in ('torch', 'sklearn', 'minari', 'stable_baselines3') "
            "if m in sys.modules] or False)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_on_raytraced_frames_the_learned_methods_use_the_model_fine_tuned_on_them() -> None:
    assert detection_eval.FOR_SENSOR[("learned_rgbd", "raytraced")].endswith(
        "segmenter_rgbd_raytraced")
    assert detection_eval.detector_named("learned_rgbd", "raytraced").threshold == \
        TUNED["segmenter_rgbd_raytraced"][0]
    assert detection_eval.detector_named("learned_rgb_models", "raytraced").models
    assert detection_eval.detector_named("learned_rgb").threshold == TUNED["segmenter_rgb"][0]
    drawn = depth_eval.completer_named("learned_models", "raytraced")
    assert "learn_set_raytraced" in drawn.fallback.meta["command"]
    assert "learn_set_raytraced" in drawn.detector.meta["command"]
    assert "learn_set_raytraced" not in depth_eval.completer_named("learned").meta["command"]
    seed = 9003  # a ray-traced tuning scene: five glasses, two dark and two steel distractors
    config = detection_eval.DetectionEvalConfig(sensor="raytraced")
    frame, _ = detection_eval.eval_frame(seed, config)
    truth = frame.ground_truth
    glass = detection_eval.glass_in_view(frame, config)
    opaque = [i for i, o in enumerate(truth.objects) if o.optical_class != "glass"]

    def counts(detection):
        return detection_eval.match_candidates([c.mask for c in detection.candidates],
                                               truth.object_ids, glass, opaque, 0.5)

    tuned = counts(detection_eval.run_method("learned_rgbd_models", frame.rgb, frame.depth,
                                             frame.K, sensor="raytraced"))
    fast = counts(detection_eval.segmenter_rgbd_with_models()(frame.rgb, frame.depth, frame.K))
    assert len(glass) == 5 and tuned["correct"] >= 4 and tuned["candidates"] <= 5
    assert fast["correct"] <= 2
