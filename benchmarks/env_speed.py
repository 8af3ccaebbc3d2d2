"""Gymnasium env steps per second, beside the raw physics of the same scene in the same run.

Run: python benchmarks/env_speed.py [--steps N] [--rounds R] [--rgbd-steps M] [--seed S]
Prints markdown tables. One env step is one 40 ms control step (25 Hz): 4 physics steps
of 10 ms, plus the controller (the mink IK step for ee_delta) and the observation (a Kinect
frame for rgbd). Random actions from the action space; resets are not timed.
Targets (issues): state/ee_delta >= 2 000 steps/s, state/base_ee_delta >= 1 500;
rgbd >= 25 steps/s at 640x480.
A shared machine's speed swings by up to 2x within minutes, so the state modes run in R
interleaved rounds, each beside a raw-physics measurement: the verdict is on the median
round, the range shows the swing, and env/physics (same round) is the machine-independent
figure. Beside each rate (steps over their total time) it prints 1 / the median step,
which leaves out the stalls.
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
STATE_TARGETS = {"base_ee_delta": 1_500}  # where a mode's target differs
RGBD_TARGET = 25
PARTS = ("controller", "physics", "observation")


class RestingPhysics:
    """Raw mj_step calls on the env's first scene, objects at rest (no env around them)."""

    def __init__(self, seed: int, settle: int = 1000) -> None:
        env = gym.make(PR2_GLASS_GRASP_ID, obs_mode="state")
        env.reset(seed=seed)
        self.model = build_scene(env.unwrapped.scene.seed).model
        env.close()
        self.data = mujoco.MjData(self.model)
        mujoco.mj_resetDataKeyframe(self.model, self.data, self.model.key("home").id)
        for _ in range(settle):
            mujoco.mj_step(self.model, self.data)

    def rate(self, steps: int) -> float:
        start = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(self.model, self.data)
        return steps / (time.perf_counter() - start)


class EnvRun:
    """One env with random actions; `rate` times steps, `parts` times the step's pieces."""

    def __init__(self, seed: int, warmup: int = 20, **kwargs) -> None:
        self.env = gym.make(PR2_GLASS_GRASP_ID, disable_env_checker=True, **kwargs)
        self.env.reset(seed=seed)
        self.env.action_space.seed(seed)
        for _ in range(warmup):  # renderer creation, caches
            self._step()

    def _step(self) -> float:
        action = self.env.action_space.sample()
        start = time.perf_counter()
        _, _, terminated, truncated, _ = self.env.step(action)
        elapsed = time.perf_counter() - start
        if terminated or truncated:
            self.env.reset()
        return elapsed

    def rate(self, steps: int) -> tuple[float, float]:
        """(steps over their total time, 1 / the median step)."""
        times = [self._step() for _ in range(steps)]
        return len(times) / sum(times), 1.0 / float(np.median(times))

    def parts(self, steps: int) -> dict[str, float]:
        """Mean ms per step in the controller (the control mode's own work: IK, targets), the
        physics steps and the observation."""
        unwrapped = self.env.unwrapped
        totals = {"apply": 0.0, "physics": 0.0, "observation": 0.0}

        def timed(name, method):
            def wrapper(*args):
                start = time.perf_counter()
                out = method(*args)
                totals[name] += time.perf_counter() - start
                return out
            return wrapper

        patched = ((unwrapped.controller, "apply", "apply"), (unwrapped, "physics_step", "physics"),
                   (unwrapped, "_observe", "observation"))
        for owner, attribute, name in patched:
            setattr(owner, attribute, timed(name, getattr(owner, attribute)))
        for _ in range(steps):
            self._step()
        for owner, attribute, _ in patched:
            delattr(owner, attribute)  # back to the class's methods
        totals["controller"] = totals.pop("apply") - totals["physics"]
        return {name: 1e3 * totals[name] / steps for name in PARTS}

    def close(self) -> None:
        self.env.close()


def _span(values: list[float]) -> str:
    return f"{min(values):,.0f}–{max(values):,.0f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="steps per round, state modes")
    parser.add_argument("--rounds", type=int, default=3, help="interleaved rounds, state modes")
    parser.add_argument("--rgbd-steps", type=int, default=100, help="steps for the rgbd runs")
    parser.add_argument("--physics-steps", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    if args.steps < 1 or args.rounds < 1 or args.rgbd_steps < 0 or args.physics_steps < 1:
        parser.error("--steps, --rounds and --physics-steps must be positive, --rgbd-steps >= 0")

    timestep = load_pr2().opt.timestep
    substeps = round(CONTROL_DT / timestep)
    print(f"mujoco {mujoco.__version__}, gymnasium {gym.__version__}, "
          f"{platform.processor() or platform.machine()}, control 25 Hz = {substeps} x "
          f"{1e3 * timestep:g} ms physics steps; random actions, resets not timed; "
          f"{args.rounds} rounds x {args.steps} steps (state)\n")

    physics = RestingPhysics(args.seed)
    state_runs = {control: EnvRun(args.seed, obs_mode="state", control_mode=control)
                  for control in ("ee_delta", "base_ee_delta", "joint_pos")}
    physics_rates: list[float] = []
    rates = {control: [] for control in state_runs}
    for _ in range(args.rounds):
        physics_rates.append(physics.rate(args.physics_steps))
        for control, run in state_runs.items():
            rates[control].append(run.rate(args.steps))

    print("| measurement | steps/s, median round (range) | physics-step equivalent |")
    print("| --- | ---: | ---: |")
    median_physics = float(np.median(physics_rates))
    print(f"| raw physics, env's scene, objects at rest | {median_physics:,.0f} mj_step/s "
          f"({_span(physics_rates)}) | {median_physics / substeps:,.0f} control steps/s |")
    print()
    print("| obs_mode | control_mode | image | env steps/s | target | 1 / median step | "
          "env / raw physics | controller ms | physics ms | observation ms |")
    print("| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")

    def row(obs_mode, control, image, round_rates, parts, physics_of_rounds):
        rate = float(np.median([r for r, _ in round_rates]))
        median_step = float(np.median([m for _, m in round_rates]))
        target = STATE_TARGETS.get(control, STATE_TARGET) if obs_mode == "state" else RGBD_TARGET
        verdict = "met" if rate >= target else "MISSED"
        shown = f"{rate:,.0f}" if len(round_rates) == 1 else \
            f"{rate:,.0f} ({_span([r for r, _ in round_rates])})"
        ratio = "-"
        if physics_of_rounds is not None:
            ratios = [r / (p / substeps) for (r, _), p in zip(round_rates, physics_of_rounds)]
            ratio = f"{np.median(ratios):.2f}"
        print(f"| {obs_mode} | {control} | {image} | {shown} | >= {target:,} ({verdict}) | "
              f"{median_step:,.0f} | {ratio} | {parts['controller']:.3f} | "
              f"{parts['physics']:.3f} | {parts['observation']:.3f} |")

    for control, run in state_runs.items():
        row("state", control, "-", rates[control], run.parts(args.steps // 4), physics_rates)
        run.close()
    for image, (width, height) in (("640x480", (640, 480)), ("320x240", (320, 240))):
        if not args.rgbd_steps:
            break
        run = EnvRun(args.seed, width=width, height=height)
        round_rates = [run.rate(args.rgbd_steps)]
        row("rgbd", "ee_delta", image, round_rates, run.parts(max(args.rgbd_steps // 4, 1)),
            None)
        run.close()
    print("\nenv steps/s: steps over their total time (the target's measure), median of the "
          "rounds; 1 / median step: the same without the slowest steps (machine stalls); "
          "env / raw physics: env steps/s over the resting scene's control-step equivalent "
          "in the same round; parts: mean ms a step, timed in a separate quarter-length run.")


if __name__ == "__main__":
    main()
