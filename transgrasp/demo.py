"""`transgrasp demo`: one headless grasp episode with the ground-truth oracle, on video.

The env runs in `grasp_pose` mode; the oracle (`policies.OracleGraspPolicy`) picks the
grasp from the privileged object poses, and the env records the outside "overview"
camera at every 40 ms control step of the sequence. Writes `demo.mp4`, a small
`demo.gif` and `summary.json` (success, broken, object, seed, reason, duration, …).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import gymnasium as gym
import imageio.v3 as iio
import numpy as np

from policies import OracleGraspPolicy
from transgrasp_env.envs import PR2_GLASS_GRASP_ID

FPS = 25
GIF_EVERY = 4  # frames: the gif runs at 6.25 fps, at half the video's size


def run_demo(seed: int, out: Path, width: int = 320, height: int = 240) -> dict:
    """Runs the episode, writes the files, returns the summary."""
    out = Path(out)
    start = time.perf_counter()
    env = gym.make(PR2_GLASS_GRASP_ID, obs_mode="state", control_mode="grasp_pose",
                   render_mode="rgb_array", render_width=width, render_height=height)
    try:
        observation, info = env.reset(seed=seed, options={"record_frames": True})
        frames = [env.render()]
        action = OracleGraspPolicy()(observation, info)
        observation, reward, terminated, truncated, info = env.step(action)
        frames += info["frames"]
        frames += [frames[-1]] * (FPS // 2)  # hold the last picture half a second
    finally:
        env.close()
    grasp = info["grasp"]
    target = info["target_index"]
    summary = {
        "success": bool(info["is_success"]),
        "broken": bool(info["broken"]),
        "object": info["target"],
        "object_kind": info["object_kinds"][target],
        "optical_class": info["optical_classes"][target],
        "seed": int(seed),
        "scene_seed": int(info["scene_seed"]),
        "reason": grasp["reason"] or ("succeeded" if info["is_success"] else "failed"),
        "stage": grasp["stage"],
        "detail": grasp["detail"],
        "duration": round(float(grasp["duration"]), 3),
        "lift_height_m": round(float(info["lift_height"]), 4),
        "peak_squeeze_n": round(float(grasp["peak_squeeze"]), 2),
        "reward": float(reward),
        "grasp_pose_action": np.round(action.astype(float), 5).tolist(),
        "frames": len(frames),
        "video": "demo.mp4",
        "gif": "demo.gif",
        "wall_seconds": round(time.perf_counter() - start, 2),
    }
    out.mkdir(parents=True, exist_ok=True)
    video = np.stack(frames)
    iio.imwrite(out / "demo.mp4", video, fps=FPS, codec="libx264", macro_block_size=2)
    small = video[::GIF_EVERY, ::2, ::2]
    iio.imwrite(out / "demo.gif", small, duration=1000 * GIF_EVERY / FPS, loop=0)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary
