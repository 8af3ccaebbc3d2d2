"""Grasp success with ground-truth object poses: every thesis object, one grasp an episode.

Each seeded scene holds the thesis's five glass objects and one distractor; each episode
resets the scene and grasps one of the five with the taught grasps. A placement the
planner finds no reachable, clear grasp for (before the arm moves) is reported as such
and left out of the success rate, which counts: lifted ≥ 10 cm, between the fingers
after a 1 s hold, not broken, nothing else knocked over. Every failure after the arm
started moving counts against it.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import mujoco

from transgrasp_env.control import run_grasp
from transgrasp_env.errors import SceneError
from transgrasp.experiments.placement import placement_range
from transgrasp.experiments.results_log import run_resumable, write_results
from transgrasp_env.objects import THESIS_OBJECTS
from transgrasp_env.scene import build_scene

PLACEMENT_RANGES = ((0.4, 0.6), (0.5, 0.8), (0.6, 0.9))  # m from the robot, by seed


@dataclass(frozen=True)
class GraspEvalConfig:
    scenes: int = 20
    seed_start: int = 2000
    side: str = "right"
    distractors: int = 1

    def __post_init__(self) -> None:
        if self.scenes < 1:
            raise ValueError(f"scenes must be at least 1, got {self.scenes}")


def evaluate_scene(seed: int, config: GraspEvalConfig) -> dict:
    """All five thesis objects of one scene, each grasped from a fresh start."""
    band = placement_range(seed, PLACEMENT_RANGES)
    try:
        scene = build_scene(seed, n_distractors=config.distractors, distance_range=band)
    except SceneError as exc:
        return {"seed": seed, "skipped": str(exc), "episodes": []}
    episodes = []
    for placed in scene.objects:
        if placed.kind not in THESIS_OBJECTS:
            continue
        data = mujoco.MjData(scene.model)
        scene.reset(data)
        start = time.perf_counter()
        outcome = run_grasp(scene, data, placed.name, side=config.side)
        episodes.append({"object": placed.kind, "distance": round(placed.distance, 3),
                         "attempted": outcome.attempted,
                         "success": outcome.success, "reason": outcome.reason,
                         "stage": outcome.stage.value, "detail": outcome.detail,
                         "broken": outcome.broken, "knocked_over": outcome.knocked_over,
                         "peak_squeeze_n": round(outcome.peak_squeeze, 2),
                         "sim_seconds": round(outcome.duration, 2),
                         "wall_seconds": round(time.perf_counter() - start, 3)})
    return {"seed": seed, "distance_range": list(band), "episodes": episodes}


def summarise(records: list[dict], config: GraspEvalConfig) -> dict:
    episodes = [e for r in records for e in r["episodes"]]
    attempted = [e for e in episodes if e["attempted"]]
    by_object = {}
    for kind in THESIS_OBJECTS:
        mine = [e for e in episodes if e["object"] == kind]
        tried = [e for e in mine if e["attempted"]]
        by_object[kind] = {"placements": len(mine), "reachable": len(tried),
                           "succeeded": sum(e["success"] for e in tried),
                           "success_rate": (sum(e["success"] for e in tried) / len(tried)
                                            if tried else float("nan")),
                           "failures": dict(Counter(e["reason"] for e in tried if not e["success"]))}
    succeeded = sum(e["success"] for e in attempted)
    return {"experiment": "grasp success with ground-truth poses (taught grasps)",
            "placements": len(episodes), "reachable": len(attempted), "succeeded": succeeded,
            "success_rate": succeeded / len(attempted) if attempted else float("nan"),
            "broken": sum(e["broken"] for e in episodes),
            "knocked_over": sum(bool(e["knocked_over"]) for e in episodes),
            "not_attempted": dict(Counter(e["reason"] for e in episodes if not e["attempted"])),
            "by_object": by_object,
            "seeds": sorted(r["seed"] for r in records if "skipped" not in r),
            "skipped_seeds": sorted(r["seed"] for r in records if "skipped" in r),
            "config": asdict(config)}


def markdown_table(summary: dict) -> str:
    lines = ["| object | placements | reachable | succeeded | success rate | failures |",
             "| --- | ---: | ---: | ---: | ---: | --- |"]
    for kind, row in summary["by_object"].items():
        failures = ", ".join(f"{k} {v}" for k, v in row["failures"].items()) or "—"
        lines.append(f"| {kind} | {row['placements']} | {row['reachable']} | {row['succeeded']} "
                     f"| {row['success_rate']:.1%} | {failures} |")
    lines.append(f"| **all** | {summary['placements']} | {summary['reachable']} | "
                 f"{summary['succeeded']} | **{summary['success_rate']:.1%}** | broken "
                 f"{summary['broken']}, knocked over {summary['knocked_over']} |")
    return "\n".join(lines) + "\n"


def run_grasp_eval(config: GraspEvalConfig, out: Path,
                   progress: Callable[[int], object] | None = None) -> dict:
    """Runs (or resumes) the experiment; writes `out` (JSON) and a markdown table beside it."""
    seeds = range(config.seed_start, config.seed_start + config.scenes)
    records = run_resumable(out, seeds, lambda seed: evaluate_scene(seed, config),
                            progress=progress)
    summary = summarise(records, config)
    write_results(out, summary, markdown_table(summary))
    return summary
