"""Steps/s for learning: TransGrasp's state/ee_delta env beside FetchPickAndPlace-v4.

Run: python benchmarks/learning_speed.py [--steps N] [--rounds R]
Each round runs Fetch and then TransGrasp, each in a fresh process (so neither warms the
other's caches), random actions, resets included (TransGrasp's task episodes: the learning
task's 400 steps; Fetch's 50) and also `step` alone. Prints a markdown table; the verdict
is on the median round's ratio (the machine's speed swings, the ratio much less).
Target (issue): TransGrasp ≥ 2.0× Fetch, resets included.
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

TARGET = 2.0


def _rate(which: str, steps: int, seed: int = 0) -> dict:
    """(steps/s with resets, steps/s of `step` alone) of `which` over `steps` random steps."""
    if which == "fetch":
        sys.path.insert(0, str(Path(__file__).parent))
        from fetch_peer import make_fetch

        env = make_fetch()
    else:
        from transgrasp.learning.task import make_task_env

        env = make_task_env("near_middle", obs_mode="state", control_mode="ee_delta")
    env.action_space.seed(seed)
    env.reset(seed=seed)
    for _ in range(20):  # warm up
        env.step(env.action_space.sample())
    env.reset(seed=seed + 1)
    stepping, total_start = 0.0, time.perf_counter()
    for _ in range(steps):
        action = env.action_space.sample()
        start = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(action)
        stepping += time.perf_counter() - start
        if terminated or truncated:
            env.reset()
    total = time.perf_counter() - total_start
    env.close()
    return {"with_resets": steps / total, "step_only": steps / stepping}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--one", choices=["fetch", "transgrasp"], help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        print(json.dumps(_rate(args.one, args.steps)))
        return
    rounds = []
    for _ in range(args.rounds):
        measured = {}
        for which in ("fetch", "transgrasp"):
            result = subprocess.run([sys.executable, __file__, "--one", which, "--steps",
                                     str(args.steps)], capture_output=True, text=True, check=True)
            measured[which] = json.loads(result.stdout.strip().splitlines()[-1])
        rounds.append(measured)
    import mujoco

    print(f"{platform.machine()}, mujoco {mujoco.__version__}; {args.rounds} rounds × "
          f"{args.steps} random steps each, alternating fresh processes\n")
    print("| measure | Fetch steps/s (range) | TransGrasp steps/s (range) | ratio, median round "
          "(range) | target |")
    print("| --- | ---: | ---: | ---: | ---: |")
    for key, label in (("with_resets", "resets included"), ("step_only", "`step` only")):
        fetch = np.array([r["fetch"][key] for r in rounds])
        ours = np.array([r["transgrasp"][key] for r in rounds])
        ratio = ours / fetch
        verdict = "met" if np.median(ratio) >= TARGET else "MISSED"
        print(f"| {label} | {np.median(fetch):,.0f} ({fetch.min():,.0f}–{fetch.max():,.0f}) | "
              f"{np.median(ours):,.0f} ({ours.min():,.0f}–{ours.max():,.0f}) | "
              f"{np.median(ratio):.2f}× ({ratio.min():.2f}–{ratio.max():.2f}) | "
              + (f">= {TARGET}× ({verdict})" if key == "with_resets" else "-") + " |")


if __name__ == "__main__":
    main()
