"""The scripted expert against the `grasp_pose` oracle: does walking the executor's grasp
one control step at a time lift what the executor lifts?

Each seed is one scene of the learning task (`transgrasp.learning.task`): the oracle grasps
it in one `grasp_pose` step, and `ScriptedExpert` grasps the same scene (same env seed)
in `control_mode` steps. Target (issue): the expert lifts ≥ 90 % of what the oracle lifts.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from policies import OracleGraspPolicy
from policies.scripted_expert import EXPERT_CONTROL_MODES, ScriptedExpert
from transgrasp.experiments.results_log import run_experiment
from transgrasp.experiments.run_config import RunConfig
from transgrasp.experiments.workers import Workers
from transgrasp.learning.task import TASK_BANDS, make_task_env

_ENVS: dict = {}  # this process's envs, one per (config, control mode), kept across seeds


@dataclass(frozen=True)
class ExpertEvalConfig(RunConfig):
    """`scenes` task seeds from `seed_start`; the expert in `control_mode`, on `band`."""

    scenes: int = 100
    control_mode: str = "ee_delta"
    band: str = "near_middle"

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.control_mode not in EXPERT_CONTROL_MODES:
            raise ValueError(f"control_mode must be one of {EXPERT_CONTROL_MODES}, got "
                             f"{self.control_mode!r}")
        if self.band not in TASK_BANDS:
            raise ValueError(f"band must be one of {tuple(TASK_BANDS)}, got {self.band!r}")

    @property
    def default_stem(self) -> str:
        return f"expert_{self.control_mode}_{self.band}_seeds_{self.seed_start}"


def _env(config: ExpertEvalConfig, control_mode: str):
    key = (config, control_mode)
    if key not in _ENVS:
        _ENVS[key] = make_task_env(config.band, control_mode=control_mode)
    return _ENVS[key]


def evaluate_scene(seed: int, config: ExpertEvalConfig) -> dict:
    """The oracle's and the expert's episode on task seed `seed`."""
    env = _env(config, "grasp_pose")
    observation, info = env.reset(seed=seed)
    start = time.perf_counter()
    _, _, _, _, after = env.step(OracleGraspPolicy()(observation, info))
    record = {"seed": seed, "scene_seed": int(info["scene_seed"]), "target": info["target"],
              "distance": float(np.hypot(*info["object_poses"][info["target_index"], :2, 3])),
              "oracle_success": bool(after["is_success"]),
              "oracle_stage": after["grasp"]["stage"], "oracle_seconds": time.perf_counter() - start}
    env = _env(config, config.control_mode)
    observation, info = env.reset(seed=seed)
    expert = ScriptedExpert(config.control_mode)
    start, steps, planned = time.perf_counter(), 0, 0.0
    while True:
        action = expert(observation, info)
        if steps == 0:
            planned = time.perf_counter() - start
        observation, _, terminated, truncated, info = env.step(action)
        steps += 1
        if terminated or truncated:
            break
    record.update(expert_success=bool(info["is_success"]), expert_phase=expert.phase.value,
                  broken=bool(info["broken"]), steps=steps, plan_seconds=planned,
                  step_seconds=time.perf_counter() - start - planned)
    return record


def is_whole(record: dict, config: ExpertEvalConfig) -> bool:
    return isinstance(record["oracle_success"], bool) and isinstance(record["expert_success"], bool)


def summarise(records: list[dict], config: ExpertEvalConfig) -> dict:
    oracle = [r for r in records if r["oracle_success"]]
    both = [r for r in oracle if r["expert_success"]]
    steps = sum(r["steps"] for r in records)
    return {"experiment": "scripted expert against the grasp_pose oracle",
            "control_mode": config.control_mode, "band": config.band, "scenes": len(records),
            "oracle_lifts": len(oracle), "expert_lifts": sum(r["expert_success"] for r in records),
            "expert_lifts_of_oracle_lifts": len(both),
            "share_of_oracle": len(both) / len(oracle) if oracle else float("nan"),
            "expert_only": sum(r["expert_success"] and not r["oracle_success"] for r in records),
            "broken": sum(r["broken"] for r in records),
            "mean_steps_of_lifts": float(np.mean([r["steps"] for r in records if r["expert_success"]]))
            if any(r["expert_success"] for r in records) else float("nan"),
            "env_steps_per_s": steps / max(sum(r["step_seconds"] for r in records), 1e-9),
            "env_steps_per_s_with_planning": steps / max(
                sum(r["step_seconds"] + r["plan_seconds"] for r in records), 1e-9),
            "seeds": [config.seed_start, config.seed_start + config.scenes - 1],
            "config": asdict(config)}


def markdown_table(summary: dict) -> str:
    return "\n".join([
        f"Scripted expert ({summary['control_mode']}) against the grasp_pose oracle, task "
        f"{summary['band']}, seeds {summary['seeds'][0]}–{summary['seeds'][1]}:", "",
        "| scenes | oracle lifts | expert lifts | of the oracle's | share | expert only | "
        "broken | steps per lift | env steps/s (with planning) |",
        "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
        f"| {summary['scenes']} | {summary['oracle_lifts']} | {summary['expert_lifts']} | "
        f"{summary['expert_lifts_of_oracle_lifts']} | {summary['share_of_oracle']:.1%} | "
        f"{summary['expert_only']} | {summary['broken']} | {summary['mean_steps_of_lifts']:.0f} | "
        f"{summary['env_steps_per_s']:.0f} ({summary['env_steps_per_s_with_planning']:.0f}) |", ""])


def run_expert_eval(config: ExpertEvalConfig, out: Path,
                    progress: Callable[[int], object] | None = None,
                    workers: Workers = Workers(), restart: bool = False) -> dict:
    """Runs (or resumes) the comparison on `workers`; writes `out` and its markdown."""
    try:
        summary, _ = run_experiment(config, Path(out), evaluate_scene, is_whole, summarise,
                                    markdown_table, progress, workers, restart)
    finally:
        while _ENVS:
            _ENVS.popitem()[1].close()
    return summary
