"""SAC and PPO (Stable-Baselines3) on the learning task's dense reward: success curves.

Run: python benchmarks/rl_baselines.py [--steps N] [--seeds 0 1 2] [--algorithms sac ppo]
         [--version v1] [--out runs/rl] [--plot docs/rl_curves.png]
Each (algorithm, seed) trains in its own folder under --out (`transgrasp.learning.rl`):
interrupt and rerun to resume, or raise --steps to go on. The target in the near band
(the beaker 0.35-0.5 m out), `state` observations, `ee_delta`, `reward_type="dense"`;
every --eval-every steps the deterministic policy runs on --eval-episodes held-out seeds
from 260000. Prints a markdown table (best and last success rate; the last model on
--final-episodes held-out seeds: success, target tipped over, another object knocked; the
reward terms of the last training episodes), plots success against env steps (--plot,
--v0-out for a v0 run's curves beside) and writes it all as JSON (--json).
Target (issue): SAC >= 50 % success within 1 M steps.
"""

from __future__ import annotations

import argparse
import json
import platform
from pathlib import Path

import numpy as np


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--algorithms", nargs="+", default=["sac", "ppo"],
                        choices=["sac", "ppo"])
    parser.add_argument("--version", choices=["v0", "v1"], default="v1",
                        help="the env's version (v1: knocking an object over is a failure)")
    parser.add_argument("--eval-every", type=int, default=10_000)
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--out", type=Path, default=Path("runs/rl"))
    parser.add_argument("--plot", type=Path, default=None)
    parser.add_argument("--final-episodes", type=int, default=20,
                        help="held-out seeds the last model of each run is evaluated on")
    parser.add_argument("--json", type=Path, default=None,
                        help="write the curves and the final evaluations here")
    parser.add_argument("--v0-out", type=Path, default=None,
                        help="a v0 run's --out, its curves drawn dashed beside")
    args = parser.parse_args()

    from tqdm import tqdm

    from transgrasp.learning.rl import RLConfig, evaluate_saved, train_rl

    curves, finals = {}, {}
    for algorithm in args.algorithms:
        for seed in args.seeds:
            config = RLConfig(algorithm=algorithm, seed=seed, steps=args.steps,
                              version=args.version, eval_every=args.eval_every,
                              eval_episodes=args.eval_episodes)
            with tqdm(total=args.steps, desc=f"{algorithm} seed {seed}", unit="step",
                      mininterval=5) as bar:
                folder = args.out / f"{algorithm}_seed{seed}"
                curves[algorithm, seed] = train_rl(config, folder, bar.update)
            if curves[algorithm, seed]:
                finals[algorithm, seed] = evaluate_saved(config, folder, args.final_episodes)
    print(f"{platform.machine()}; task near band, PR2GlassGrasp-{args.version}'s dense reward, "
          f"ee_delta, state; "
          f"{args.eval_episodes} held-out episodes per point\n")
    print(f"{args.final_episodes} held-out episodes of the last model: success, target "
          "tipped, another object knocked\n")
    print("| algorithm | seed | env steps | best success (at steps) | last success | "
          "last model: success / tipped / knocked | "
          "last terms: distance m / touch / lift / success / broken | hours |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | --- | ---: |")
    for (algorithm, seed), curve in curves.items():
        if not curve:
            continue
        best = max(curve, key=lambda p: p["success_rate"])
        terms = curve[-1]["reward_terms"]
        shown = " / ".join(f"{terms.get(t, float('nan')):.3f}"
                           for t in ("distance", "touch", "lift", "success", "broken"))
        print(f"| {algorithm} | {seed} | {curve[-1]['steps']:,} | {best['success_rate']:.0%} "
              f"({best['steps']:,}) | {curve[-1]['success_rate']:.0%} | "
              f"{finals[algorithm, seed]['success_rate']:.0%} / "
              f"{finals[algorithm, seed]['tipped']:.0%} / "
              f"{finals[algorithm, seed]['knocked']:.0%} | {shown} | "
              f"{curve[-1]['seconds'] / 3600:.2f} |")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({
            "version": args.version, "machine": platform.machine(),
            "eval_seed_start": 260000, "final_episodes": args.final_episodes,
            "runs": [{"algorithm": a, "seed": k, "curve": curves[a, k],
                      "last_model": finals.get((a, k))} for a, k in curves]}, indent=1))
        print(f"wrote {args.json}")
    if args.plot is not None:
        dashed = {} if args.v0_out is None else {
            key: _read_curve(args.v0_out / f"{key[0]}_seed{key[1]}") for key in curves}
        _plot(curves, {k: c for k, c in dashed.items() if c}, args.version, args.plot)
        print(f"\nwrote {args.plot}")


def _read_curve(folder: Path) -> list[dict]:
    path = folder / "curve.jsonl"
    return [json.loads(line) for line in path.read_text().splitlines()] if path.exists() else []


def _plot(curves: dict, dashed: dict, version: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, (success, distance) = plt.subplots(1, 2, figsize=(10, 3.6))
    colours = {"sac": "tab:blue", "ppo": "tab:orange"}
    for runs, style, label in ((curves, "-", version), (dashed, "--", "v0")):
        for (algorithm, seed), curve in runs.items():
            steps = np.array([p["steps"] for p in curve])
            success.plot(steps, [p["success_rate"] for p in curve], style,
                         color=colours[algorithm], alpha=0.8,
                         label=f"{algorithm.upper()} seed {seed}, {label}")
            distance.plot(steps, [p["reward_terms"].get("distance", np.nan) for p in curve],
                          style, color=colours[algorithm], alpha=0.8)
    success.set(xlabel="env steps", ylabel="success rate (held-out seeds)", ylim=(-0.05, 1.05))
    distance.set(xlabel="env steps", ylabel="mean tool–grasp-point distance (m)")
    success.legend(fontsize=7)
    figure.suptitle("RL on TransGrasp's dense reward (near band, ee_delta, state)")
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
