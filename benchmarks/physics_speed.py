"""Physics steps per second: a full scene (5 glass objects + 3 distractors) beside the bare PR2.

Run: python benchmarks/physics_speed.py [--steps N] [--repeats R]
Prints a markdown table; the ratio column is against the bare PR2 measured in the same run.
Target (issue 2): the full scene steps at least 30 000 times a second on a 2-core laptop-class CPU.
"""

from __future__ import annotations

import argparse
import platform
import time

import transgrasp_env  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)
import mujoco

from transgrasp_env import build_scene, load_pr2

TARGET_STEPS_PER_S = 30_000


def steps_per_second(model: mujoco.MjModel, steps: int, repeats: int, settle: int = 1000) -> float:
    """Best of `repeats` timed runs of `steps` mj_step calls from the home keyframe."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    for _ in range(settle):  # let objects come to rest (and fall asleep, where allowed)
        mujoco.mj_step(model, data)
    best = 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(model, data)
        best = max(best, steps / (time.perf_counter() - start))
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5_000)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    bare = load_pr2()
    scene = build_scene(args.seed).model
    awake = build_scene(args.seed).model
    awake.opt.enableflags &= ~int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    rows = [("bare PR2, raw MuJoCo", bare), ("full scene, objects at rest (sleep on)", scene),
            ("full scene, every body awake (sleep off)", awake)]
    rates = [(label, steps_per_second(model, args.steps, args.repeats)) for label, model in rows]
    baseline = rates[0][1]
    print(f"mujoco {mujoco.__version__}, {platform.processor() or platform.machine()}, "
          f"timestep {bare.opt.timestep * 1e3:g} ms, best of {args.repeats} x {args.steps} steps\n")
    print("| model | physics steps/s | vs bare PR2 |")
    print("| --- | ---: | ---: |")
    for label, rate in rates:
        print(f"| {label} | {rate:,.0f} | {rate / baseline:.2f} |")
    verdict = "met" if rates[1][1] >= TARGET_STEPS_PER_S else "MISSED"
    print(f"\ntarget: full scene >= {TARGET_STEPS_PER_S:,} steps/s: {verdict}")


if __name__ == "__main__":
    main()
