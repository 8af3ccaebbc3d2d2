"""`transgrasp demo`: one headless grasp episode, perception in the loop, on video.

The env runs in `grasp_pose` mode with the head Kinect (`obs_mode="rgbd"`). The perception
policy (default) finds the glass in the Kinect frame, recognises and places it, and plans
the grasp from what it saw; `policy="oracle"` plans from the simulator's true poses
instead. The 640×480 video shows, over the whole grasp, the outside `grasp_view` camera
(the right gripper reaching the glass) above what the policy saw: the Kinect's colour with
the detections and the fitted models outlined and named, and its depth with the holes in
red. Writes `demo.mp4`, a small `demo.gif` and `summary.json` (success, the object, what
was perceived with its errors against the truth, the grasp's outcome). With `base_motion`
the robot may drive round the table and use either arm: each drive ends with a new look,
and the video (from the `overview` camera) shows each view's panels in turn.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import cv2
import gymnasium as gym
import imageio.v3 as iio
import numpy as np

from perception import overlay_picture, pose_picture
from perception.detection import DetectionConfig
from policies import (MAX_ACTIONS, OracleGraspPolicy, PerceivedPolicyConfig,
                      PerceptionGraspPolicy)
from transgrasp.experiments.detection_eval import LEARNED_DETECTORS, detector_named
from transgrasp.plugins import is_plugin, load_factory
from transgrasp_env.envs import PR2_GLASS_GRASP_ID
from transgrasp_env.sensors.preview import depth_picture

FPS = 25
GIF_EVERY = 4  # frames: the gif runs at 6.25 fps, at half the video's size
POLICIES = ("perception", "oracle")


def _panels(observation: dict, policy: PerceptionGraspPolicy, width: int, height: int
            ) -> np.ndarray:
    """(height, width, 3): the Kinect's colour with what perception found | its depth."""
    perception = policy.last_perception
    rgb = overlay_picture(observation["rgb"], perception.detection, show_rejected=False)
    rgb = pose_picture(rgb, [o.estimate for o in perception.objects], policy.models,
                       observation["camera_K"])
    depth = np.where(observation["depth"] > 0, observation["depth"], np.nan)
    valid = depth[np.isfinite(depth)]
    near, far = (np.percentile(valid, [1, 99]) if valid.size else (0.5, 4.0))
    half = (width // 2, height)
    return np.hstack([cv2.resize(rgb, half, interpolation=cv2.INTER_AREA),
                      cv2.resize(depth_picture(depth, near, far), (width - width // 2, height),
                                 interpolation=cv2.INTER_AREA)])


def _perceived(policy: PerceptionGraspPolicy, info: dict) -> list[dict]:
    """What the policy saw, each with its error against the true object under its mask."""
    out = []
    for seen in policy.last_perception.objects:
        owners = info["object_ids"][seen.estimate.mask]
        owners = owners[owners >= 0]
        entry = {"model": seen.model, "score": round(seen.score, 3),
                 "position_m": np.round(seen.base_from_object[:3, 3], 4).tolist()}
        if owners.size:
            index = int(np.bincount(owners).argmax())
            truth = np.asarray(info["object_poses"][index])
            entry.update(true_object=info["object_kinds"][index],
                         identity_right=info["object_kinds"][index] == seen.model,
                         position_error_m=round(float(np.linalg.norm(
                             seen.base_from_object[:3, 3] - truth[:3, 3])), 4))
        out.append(entry)
    return out


def _summary(policy: str, seed: int, info: dict, grasp: dict | None,
             perception: PerceptionGraspPolicy, action: np.ndarray | None, base_motion: bool,
             drives: int, frames: int, wall_seconds: float) -> dict:
    """summary.json: what happened, what was perceived (against the truth), why it failed."""
    plan = perception.last_plan
    return {
        "policy": policy,
        "success": bool(info["is_success"]),
        "broken": bool(info["broken"]),
        "object": info["target"],
        "optical_class": info["optical_classes"][info["target_index"]],
        "seed": int(seed),
        "scene_seed": int(info["scene_seed"]),
        "perceived": _perceived(perception, info),
        "planned_for": (perception.last_target.model if policy == "perception"
                        and perception.last_target is not None else None),
        "reason": ("succeeded" if info["is_success"] else
                   (grasp["reason"] if grasp else getattr(plan, "reason", "failed"))),
        "detail": grasp["detail"] if grasp else getattr(plan, "detail", ""),
        "duration": round(float(grasp["duration"]), 3) if grasp else 0.0,
        "lift_height_m": round(float(info["lift_height"]), 4),
        "grasp_pose_action": None if action is None else np.round(action.astype(float), 5).tolist(),
        "base_motion": bool(base_motion),
        "drives": drives,
        "arm": grasp["arm"] if grasp else None,
        "frames": frames,
        "video": "demo.mp4",
        "gif": "demo.gif",
        "wall_seconds": round(wall_seconds, 2),
    }


def run_demo(seed: int, out: Path, policy: str = "perception", width: int = 640,
             height: int = 480, base_motion: bool = False, target: str = "nearest",
             target_range: tuple[float, float] | None = None, sensor: str = "fast",
             detector: str = "") -> dict:
    """Runs the episode, writes the files (a `width`×`height` video), returns the summary.
    `detector` (learned_rgb, learned_rgbd, lda, or an import path) finds the glass for the
    perception policy in place of the thesis method.

    `target` (a glass object's name) with `target_range` (m from the robot) stands that
    object there: `target="beaker_250ml", target_range=(1.0, 1.2), base_motion=True` makes
    the robot drive round the table for it."""
    if policy not in POLICIES and not is_plugin(policy):
        raise ValueError(f"policy must be one of {POLICIES} or a grasp policy's import path "
                         f"(FILE.py:factory), got {policy!r}")
    if detector and detector not in LEARNED_DETECTORS and not is_plugin(detector):
        raise ValueError(f"detector must be one of {tuple(LEARNED_DETECTORS)} or a detector's "
                         f"import path (FILE.py:factory), got {detector!r}")
    if target_range is not None and target == "nearest":
        raise ValueError("target_range needs a target object's name, not 'nearest'")
    out = Path(out)
    start = time.perf_counter()
    arm = "auto" if base_motion else "right"
    env = gym.make(PR2_GLASS_GRASP_ID, obs_mode="rgbd", control_mode="grasp_pose",
                   render_mode="rgb_array", render_camera="overview" if base_motion else
                   "grasp_view", render_width=width, render_height=height // 2, target=target,
                   object_ranges=None if target_range is None else {target: target_range},
                   arm=arm, base_motion=base_motion, kinect_config={"model": sensor})
    perception = PerceptionGraspPolicy(
        target=target, arm=arm, base_motion=base_motion,
        config=PerceivedPolicyConfig(detection=DetectionConfig.for_sensor(sensor)),
        detector=detector_named(detector, sensor) if detector else None)
    oracle = OracleGraspPolicy(arm=arm, base_motion=base_motion)
    plugin = (load_factory(policy)(target=target, arm=arm, base_motion=base_motion)
              if is_plugin(policy) else None)
    if plugin is not None:
        plugin.reset()
    video, grasp, drives, action = [], None, 0, None
    try:
        observation, info = env.reset(seed=seed, options={"record_frames": True})
        frames = [env.render()]
        for _ in range(MAX_ACTIONS):
            action = perception(observation)  # the oracle's episodes show what perception saw
            if policy == "oracle":
                action = oracle(observation, info)
            elif plugin is not None:
                action = plugin(observation)
            panels = _panels(observation, perception, width, height - height // 2)
            if action is None:
                break
            observation, reward, terminated, truncated, info = env.step(action)
            frames += info["frames"]
            grasp = info["grasp"]
            video += [np.vstack([frame, panels]) for frame in frames]
            frames = []
            if grasp["stage"] != "drove":
                break
            drives += 1
        video += [np.vstack([frame, panels]) for frame in frames]  # nothing to grasp: the view
        video += [video[-1]] * (FPS // 2)  # hold the last picture half a second
    finally:
        env.close()
    summary = _summary(policy, seed, info, grasp, perception, action, base_motion, drives,
                       len(video), time.perf_counter() - start)
    video = np.stack(video)
    out.mkdir(parents=True, exist_ok=True)
    iio.imwrite(out / "demo.mp4", video, fps=FPS, codec="libx264", macro_block_size=2)
    iio.imwrite(out / "demo.gif", video[::GIF_EVERY, ::2, ::2], duration=1000 * GIF_EVERY / FPS,
                loop=0)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary
