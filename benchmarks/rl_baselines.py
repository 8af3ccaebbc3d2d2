"""SAC and PPO (Stable-Baselines3) on the learning task's dense reward: success curves.

Run: python benchmarks/rl_baselines.py [--steps N] [--seeds 0 1 2] [--algorithms sac ppo]
         [--out runs/rl] [--plot docs/rl_curves.png]
Each (algorithm, seed) trains in its own folder under --out (`transgrasp.learning.rl`):
interrupt and rerun to resume, or raise --steps to go on. The target in the near band
(the beaker 0.35-0.5 m out), `state` observations, `ee_delta`, `reward_type="dense"`;
every --eval-every steps the deterministic policy runs on --eval-episodes held-out seeds
from 260000. Prints a markdown table (best and last success rate, the reward terms of
the last training episodes) and plots success against env steps.
Target (issue): SAC >= 50 % success within 1 M steps.
"""

from __future__ import annotations

import argparse
import platform
from pathlib import Path

import numpy as np


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--algorithms", nargs="+", default=["sac", "ppo"],
                        choices=["sac", "ppo"])
    parser.add_argument("--eval-every", type=int, default=10_000)
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--out", type=Path, default=Path("runs/rl"))
    parser.add_argument("--plot", type=Path, default=None)
    args = parser.parse_args()

    from tqdm import tqdm

    from transgrasp.learning.rl import RLConfig, train_rl

    curves = {}
    for algorithm in args.algorithms:
        for seed in args.seeds:
            config = RLConfig(algorithm=algorithm, seed=seed, steps=args.steps,
                              eval_every=args.eval_every, eval_episodes=args.eval_episodes)
            with tqdm(total=args.steps, desc=f"{algorithm} seed {seed}", unit="step",
                      mininterval=5) as bar:
                curves[algorithm, seed] = train_rl(config, args.out / f"{algorithm}_seed{seed}",
                                                   bar.update)
    print(f"{platform.machine()}; task near band, dense reward, ee_delta, state; "
          f"{args.eval_episodes} held-out episodes per point\n")
    print("| algorithm | seed | env steps | best success (at steps) | last success | "
          "last terms: distance m / touch / lift / success / broken | hours |")
    print("| --- | ---: | ---: | ---: | ---: | --- | ---: |")
    for (algorithm, seed), curve in curves.items():
        if not curve:
            continue
        best = max(curve, key=lambda p: p["success_rate"])
        terms = curve[-1]["reward_terms"]
        shown = " / ".join(f"{terms.get(t, float('nan')):.3f}"
                           for t in ("distance", "touch", "lift", "success", "broken"))
        print(f"| {algorithm} | {seed} | {curve[-1]['steps']:,} | {best['success_rate']:.0%} "
              f"({best['steps']:,}) | {curve[-1]['success_rate']:.0%} | {shown} | "
              f"{curve[-1]['seconds'] / 3600:.2f} |")
    if args.plot is not None:
        _plot(curves, args.plot)
        print(f"\nwrote {args.plot}")


def _plot(curves: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, (success, distance) = plt.subplots(1, 2, figsize=(10, 3.6))
    colours = {"sac": "tab:blue", "ppo": "tab:orange"}
    for (algorithm, seed), curve in curves.items():
        steps = np.array([p["steps"] for p in curve])
        success.plot(steps, [p["success_rate"] for p in curve], color=colours[algorithm],
                     alpha=0.8, label=f"{algorithm.upper()} seed {seed}")
        distance.plot(steps, [p["reward_terms"].get("distance", np.nan) for p in curve],
                      color=colours[algorithm], alpha=0.8)
    success.set(xlabel="env steps", ylabel="success rate (held-out seeds)", ylim=(-0.05, 1.05))
    distance.set(xlabel="env steps", ylabel="mean tool–grasp-point distance (m)")
    success.legend(fontsize=7)
    figure.suptitle("RL on TransGrasp's dense reward (near band, ee_delta, state)")
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
