"""Resets: the scene pool against compiling each scene, steps/s with resets counted, memory
over many resets, and `make_vec` scaling — each beside its baseline in the same run.

Run: python benchmarks/reset_speed.py [--resets N] [--memory-resets M] [--steps S]
Prints markdown tables. Targets (issue): reset median <= 5 ms (state) and <= 40 ms (rgbd,
640x480, first frame included); state/ee_delta steps/s with resets >= 0.9 x without; RSS
growth < 20 MB over 10 000 resets after the first 100; 2 async envs on 2 cores >= 1.6 x one.
"""

from __future__ import annotations

import argparse
import platform
import resource
import time

import numpy as np

import transgrasp_env  # noqa: F401  (sets MUJOCO_GL, registers the env)
import gymnasium as gym
import mujoco

from transgrasp_env import PR2_GLASS_GRASP_ID, build_scene


def _rss_mb() -> float:
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * resource.getpagesize() / 2**20


def reset_times(obs_mode: str, resets: int) -> list[float]:
    env = gym.make(PR2_GLASS_GRASP_ID, obs_mode=obs_mode, disable_env_checker=True)
    env.reset(seed=0)  # the pool's compile and the renderers' creation
    times = []
    for seed in range(1, resets + 1):
        start = time.perf_counter()
        env.reset(seed=seed)
        times.append(time.perf_counter() - start)
    env.close()
    return times


def compile_times(resets: int) -> list[float]:
    """The old reset's core: compile the seed's scene and make its MjData."""
    times = []
    for seed in range(1, resets + 1):
        start = time.perf_counter()
        scene = build_scene(seed)
        data = mujoco.MjData(scene.model)
        scene.reset(data)
        times.append(time.perf_counter() - start)
    return times


def steps_per_second(steps: int) -> tuple[float, float]:
    """(steps/s over the steps alone, steps/s with the resets counted), from one run."""
    env = gym.make(PR2_GLASS_GRASP_ID, obs_mode="state", disable_env_checker=True)
    env.reset(seed=0)
    env.action_space.seed(0)
    timed = 0.0
    start = time.perf_counter()
    for _ in range(steps):
        step_start = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        timed += time.perf_counter() - step_start
        if terminated or truncated:
            env.reset()
    total = time.perf_counter() - start
    env.close()
    return steps / timed, steps / total


def memory_growth(resets: int) -> tuple[float, float]:
    env = gym.make(PR2_GLASS_GRASP_ID, obs_mode="state", disable_env_checker=True)
    for seed in range(100):
        env.reset(seed=seed)
    after_100 = _rss_mb()
    for seed in range(100, resets):
        env.reset(seed=seed)
    env.close()
    return after_100, _rss_mb() - after_100


def vec_rate(n_envs: int, steps: int) -> float:
    envs = gym.make_vec(PR2_GLASS_GRASP_ID, num_envs=n_envs, vectorization_mode="async",
                        vector_kwargs={"context": "spawn"}, obs_mode="state")
    envs.reset(seed=0)
    envs.action_space.seed(0)
    for _ in range(20):
        envs.step(envs.action_space.sample())
    start = time.perf_counter()
    for _ in range(steps):
        envs.step(envs.action_space.sample())
    rate = n_envs * steps / (time.perf_counter() - start)
    envs.close()
    return rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resets", type=int, default=100)
    parser.add_argument("--memory-resets", type=int, default=2000)
    parser.add_argument("--steps", type=int, default=3000)
    args = parser.parse_args()
    print(f"mujoco {mujoco.__version__}, {platform.processor() or platform.machine()}; "
          f"{args.resets} resets, {args.steps} steps, {args.memory_resets} resets for memory\n")

    print("| reset | median ms | p90 ms | target |")
    print("| --- | ---: | ---: | --- |")
    baseline = compile_times(min(args.resets, 30))
    print(f"| compiling the scene (build_scene + MjData, the old reset's core) | "
          f"{1e3 * np.median(baseline):.1f} | {1e3 * np.percentile(baseline, 90):.1f} | — |")
    for obs_mode, target in (("state", 5), ("rgbd", 40)):
        times = reset_times(obs_mode, args.resets if obs_mode == "state" else args.resets // 4)
        median = 1e3 * float(np.median(times))
        verdict = "met" if median <= target else "MISSED"
        print(f"| env reset, {obs_mode}{' 640x480 with its frame' if obs_mode == 'rgbd' else ''} "
              f"| {median:.1f} | {1e3 * np.percentile(times, 90):.1f} | <= {target} ms ({verdict}) |")

    print("\n| state / ee_delta, random actions, 250-step episodes, one run | steps/s |")
    print("| --- | ---: |")
    without, with_resets = steps_per_second(args.steps)
    verdict = "met" if with_resets >= 0.9 * without else "MISSED"
    print(f"| steps only | {without:,.0f} |")
    print(f"| resets counted | {with_resets:,.0f} ({with_resets / without:.2f} x; target "
          f">= 0.9 x: {verdict}) |")

    first, growth = memory_growth(args.memory_resets)
    verdict = "met" if growth < 20 else "MISSED"
    print(f"\nRSS after 100 resets {first:.0f} MB; growth over the next "
          f"{args.memory_resets - 100}: {growth:+.1f} MB (target < 20 MB over 10 000: {verdict})")

    one, two = vec_rate(1, args.steps // 3), vec_rate(2, args.steps // 3)
    verdict = "met" if two >= 1.6 * one else "MISSED"
    print(f"\nmake_vec async, state/ee_delta: 1 env {one:,.0f} steps/s, 2 envs {two:,.0f} "
          f"({two / one:.2f} x; target >= 1.6 x on 2 cores: {verdict})")


if __name__ == "__main__":
    main()
