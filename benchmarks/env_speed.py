"""Gymnasium env steps per second, beside the raw physics of the same scene in the same run.

Run: python benchmarks/env_speed.py [--steps N] [--rgbd-steps M] [--seed S]
Prints markdown tables. One env step is one 40 ms control step (25 Hz): 5 physics steps
of 8 ms, plus the controller (the mink IK step for ee_delta) and the observation (a Kinect
frame for rgbd). Random actions from the action space; resets are not timed.
Targets (issue): state/ee_delta >= 2 000 steps/s; rgbd >= 25 steps/s at 640x480. Beside
the rate (steps over their total time) it prints 1 / the median step, which leaves out the
stalls of a shared machine.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

import transgrasp_env  # noqa: F401  (sets MUJOCO_GL, registers the env)
import gymnasium as gym
import mujoco

from transgrasp_env import PR2_GLASS_GRASP_ID, build_scene, load_pr2
from transgrasp_env.envs.pr2_glass_grasp_v0 import CONTROL_DT

STATE_TARGET = 2_000
RGBD_TARGET = 25


def physics_rate(seed: int, steps: int, settle: int = 1000) -> float:
    """Raw mj_step calls per second of the env's first scene, objects at rest."""
    env = gym.make(PR2_GLASS_GRASP_ID, obs_mode="state")
    env.reset(seed=seed)
    scene_seed = env.unwrapped.scene.seed
    env.close()
    model = build_scene(scene_seed).model
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    for _ in range(settle):
        mujoco.mj_step(model, data)
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data)
    return steps / (time.perf_counter() - start)


def env_rate(seed: int, steps: int, warmup: int = 20, **kwargs) -> tuple[float, dict]:
    """Env steps per second with random actions (resets excluded), and time per part."""
    env = gym.make(PR2_GLASS_GRASP_ID, disable_env_checker=True, **kwargs)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    unwrapped = env.unwrapped
    for _ in range(warmup):  # renderer creation, caches
        env.step(env.action_space.sample())
    parts = {"ik": 0.0, "physics": 0.0, "observe": 0.0}
    originals = {"ik": unwrapped._command, "physics": unwrapped._physics_step,
                 "observe": unwrapped._observe}

    def timed(name):
        def wrapper(*args):
            start = time.perf_counter()
            out = originals[name](*args)
            parts[name] += time.perf_counter() - start
            return out
        return wrapper

    step_times: list[float] = []
    for name in originals:
        setattr(unwrapped, f"_{dict(ik='command', physics='physics_step', observe='observe')[name]}",
                timed(name))
    while len(step_times) < steps:
        action = env.action_space.sample()
        start = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(action)
        step_times.append(time.perf_counter() - start)
        if terminated or truncated:
            env.reset()
    env.close()
    done = len(step_times)
    parts = {k: 1e3 * v / done for k, v in parts.items()}
    parts["median_step_rate"] = 1.0 / float(np.median(step_times))
    return done / sum(step_times), parts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="steps for the state runs")
    parser.add_argument("--rgbd-steps", type=int, default=100, help="steps for the rgbd runs")
    parser.add_argument("--physics-steps", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    physics = physics_rate(args.seed, args.physics_steps)
    runs = [
        ("state", "ee_delta", "-", dict(obs_mode="state", control_mode="ee_delta"), args.steps),
        ("state", "joint_pos", "-", dict(obs_mode="state", control_mode="joint_pos"), args.steps),
        ("rgbd", "ee_delta", "640x480", dict(width=640, height=480), args.rgbd_steps),
        ("rgbd", "ee_delta", "320x240", dict(width=320, height=240), args.rgbd_steps),
    ]
    timestep = load_pr2().opt.timestep
    substeps = round(CONTROL_DT / timestep)
    print(f"mujoco {mujoco.__version__}, gymnasium {gym.__version__}, "
          f"{platform.processor() or platform.machine()}, control 25 Hz = {substeps} x "
          f"{1e3 * timestep:g} ms physics steps; random actions, resets not timed\n")
    print("| measurement | steps/s | physics-step equivalent |")
    print("| --- | ---: | ---: |")
    print(f"| raw physics, env's scene, objects at rest | {physics:,.0f} mj_step/s | "
          f"{physics / substeps:,.0f} control steps/s |")
    print()
    print("| obs_mode | control_mode | image | env steps/s | target | 1 / median step | "
          "controller ms | physics ms | observation ms |")
    print("| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for obs_mode, control, image, kwargs, steps in runs:
        rate, parts = env_rate(args.seed, steps, **kwargs)
        target = STATE_TARGET if obs_mode == "state" else RGBD_TARGET
        verdict = "met" if rate >= target else "MISSED"
        print(f"| {obs_mode} | {control} | {image} | {rate:,.0f} | >= {target:,} ({verdict}) | "
              f"{parts['median_step_rate']:,.0f} | {parts['ik']:.3f} | {parts['physics']:.3f} | "
              f"{parts['observe']:.3f} |")
    print("\nenv steps/s: steps over their total time (the target's measure); 1 / median "
          "step: the same steps without the slowest ones (machine stalls, settling).")


if __name__ == "__main__":
    main()
