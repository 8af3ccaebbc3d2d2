"""A learned low-level policy's success on the learning task, on held-out env seeds.

Each seed is one episode of the task (`transgrasp.learning.task`, `state`, `ee_delta`)
under a behaviour-cloned model (`transgrasp train bc`); success = the env's (lifted 10 cm,
held, nothing broken). The expert's success on the same seeds is `eval expert`'s.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from policies.cloned import ClonedPolicy
from transgrasp.experiments.results_log import run_experiment
from transgrasp.experiments.run_config import RunConfig
from transgrasp.experiments.workers import Workers
from transgrasp.learning.task import TASK_BANDS, make_task_env

_LOADED: dict = {}  # this process's (model, env) per config


@dataclass(frozen=True)
class PolicyEvalConfig(RunConfig):
    """`scenes` task seeds from `seed_start` under the cloned `models` (.pt files; several
    act as their mean action)."""

    models: tuple[str, ...] = ()
    scenes: int = 100
    band: str = "near_middle"

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "models", tuple(str(m) for m in self.models))
        missing = [m for m in self.models if not Path(m).is_file()]
        if not self.models or missing:
            raise ValueError(f"models must be cloned policy files (transgrasp train bc), got "
                             f"{list(self.models)!r}" + (f"; not found: {missing}" if missing else ""))
        if self.band not in TASK_BANDS:
            raise ValueError(f"band must be one of {tuple(TASK_BANDS)}, got {self.band!r}")

    @property
    def default_stem(self) -> str:
        stem = "+".join(Path(m).stem for m in self.models)
        return f"policy_{stem}_{self.band}_seeds_{self.seed_start}"


def evaluate_scene(seed: int, config: PolicyEvalConfig) -> dict:
    if config not in _LOADED:
        _LOADED[config] = (ClonedPolicy.load(*map(Path, config.models)),
                           make_task_env(config.band))
    policy, env = _LOADED[config]
    observation, info = env.reset(seed=seed)
    steps, peak_lift = 0, 0.0
    while True:
        observation, _, terminated, truncated, info = env.step(policy(observation))
        steps += 1
        peak_lift = max(peak_lift, float(info["lift_height"]))
        if terminated or truncated:
            break
    return {"seed": seed, "target": info["target"], "success": bool(info["is_success"]),
            "broken": bool(info["broken"]), "steps": steps, "peak_lift_m": peak_lift,
            "touched": bool(np.all(info["pad_forces"] > 0.1))}


def is_whole(record: dict, config: PolicyEvalConfig) -> bool:
    return isinstance(record["success"], bool)


def summarise(records: list[dict], config: PolicyEvalConfig) -> dict:
    return {"experiment": "a cloned policy on the learning task", "models": list(config.models),
            "band": config.band, "scenes": len(records),
            "successes": sum(r["success"] for r in records),
            "success_rate": float(np.mean([r["success"] for r in records])),
            "broken": sum(r["broken"] for r in records),
            "lifted_above_2cm": sum(r["peak_lift_m"] > 0.02 for r in records),
            "seeds": [config.seed_start, config.seed_start + config.scenes - 1],
            "config": asdict(config)}


def markdown_table(summary: dict) -> str:
    return "\n".join([
        f"Cloned policy {' + '.join(Path(m).name for m in summary['models'])} on the task "
        f"({summary['band']}), seeds "
        f"{summary['seeds'][0]}–{summary['seeds'][1]}:", "",
        "| scenes | lifted (success) | success rate | lifted > 2 cm at some point | broken |",
        "| ---: | ---: | ---: | ---: | ---: |",
        f"| {summary['scenes']} | {summary['successes']} | {summary['success_rate']:.1%} | "
        f"{summary['lifted_above_2cm']} | {summary['broken']} |", ""])


def run_policy_eval(config: PolicyEvalConfig, out: Path,
                    progress: Callable[[int], object] | None = None,
                    workers: Workers = Workers(), restart: bool = False) -> dict:
    try:
        summary, _ = run_experiment(config, Path(out), evaluate_scene, is_whole, summarise,
                                    markdown_table, progress, workers, restart)
    finally:
        while _LOADED:
            _LOADED.popitem()[1][1].close()
    return summary
