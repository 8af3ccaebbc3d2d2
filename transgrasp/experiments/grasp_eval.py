"""Thesis §6.3 / Table 6.2: grasp success of the recognised object, by distance.

The thesis's protocol: one of the beaker, the graduated cylinder and the test tube is the
target, among the other thesis objects and Table 6.1's dark and shiny distractors; the
PR2 grasps it with its taught grasp from the pose perception gave it; success = it is
lifted. Each placement is one episode of `TransGrasp/PR2GlassGrasp-v0` (`grasp_pose`
control): the target stands in its distance band (`near` < 0.5 m, `middle` 0.5–0.9 m,
`far` 0.9–1.2 m from the base centre to its axis), the others in a range round it.
`poses="perceived"` runs `PerceptionGraspPolicy` on the Kinect frame; `"truth"` runs the
ground-truth oracle on the same placements (the upper bound). Every placement counts, and
each failure has one cause.
"""

from __future__ import annotations

import json
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

from policies import (MAX_ACTIONS, OracleGraspPolicy, PerceivedPolicyConfig,
                      PerceptionGraspPolicy)
from perception.detection import DetectionConfig
from perception.depth_completion import COMPLETERS
from perception.methods import MethodError
from transgrasp_env.control import PlanFailure
from transgrasp.experiments.results_log import run_experiment
from transgrasp.experiments.run_config import RunConfig
from transgrasp.experiments.depth_eval import LEARNED_COMPLETERS, completer_named
from transgrasp.experiments.detection_eval import LEARNED_DETECTORS, detector_named, method_stem
from transgrasp.experiments.workers import Workers
from transgrasp.plugins import is_plugin, load_factory
from transgrasp_env.envs import PR2_GLASS_GRASP_ID, InvalidAction
from transgrasp_env.objects import THESIS_OBJECTS, list_objects

TARGETS = ("beaker_250ml", "graduated_cylinder_100ml", "test_tube_16x150")
BANDS = {"near": (0.35, 0.5), "middle": (0.5, 0.9), "far": (0.9, 1.2)}  # m; nearer than
# 0.35 m an object would stand off the table's front edge
OTHERS = {"near": (0.45, 0.8), "middle": (0.45, 1.0), "far": (0.6, 1.2)}  # the other objects
THESIS_TABLE_6_2 = {"near": 0.8732, "middle": 0.2865, "far": 0.0}
CAUSES = ("not_detected", "misrecognised", "unreachable", "blocked", "collision", "missed",
          "slipped", "broken", "knocked_over", "no_action")  # no_action: a plug-in's own reason
POSES = ("perceived", "truth")
ARMS = ("right", "left", "auto")


@dataclass(frozen=True)
class GraspEvalConfig(RunConfig):
    """`scenes` placements, cycled over the three targets and then the three bands (so
    any 9 consecutive ones hold one of each), episode seeds from `seed_start`."""

    scenes: int = 540
    poses: str = "perceived"
    base_motion: bool = False  # the thesis's fixed base, or drive round the table
    arm: str = "right"  # "right", "left", or "auto" (whichever reaches)
    policy: str = ""  # a `policies.GraspPolicy`'s import path (FILE.py:factory) in place of
    # the perception policy (with poses "perceived": it sees the rgbd observation)
    completer: str = ""  # the perception policy's obstacles from depth completed by this
    # (raw, nearest, inpaint, learned, or a DepthCompleter's import path)
    detector: str = ""  # the perception policy's glass found by this in place of the thesis
    # method (learned_rgb, learned_rgbd, lda, or a Detector's import path)

    def __post_init__(self) -> None:
        super().__post_init__()
        completers = (*COMPLETERS, *LEARNED_COMPLETERS)
        if self.completer and (self.poses != "perceived" or self.policy or (
                self.completer not in completers and not is_plugin(self.completer))):
            raise ValueError(f"completer must be one of {completers} or an import path, "
                             f"for the perception policy; got {self.completer!r}")
        if self.detector and (self.poses != "perceived" or self.policy or (
                self.detector not in LEARNED_DETECTORS and not is_plugin(self.detector))):
            raise ValueError(f"detector must be one of {tuple(LEARNED_DETECTORS)} or an import "
                             f"path, for the perception policy; got {self.detector!r}")
        if self.policy and (not is_plugin(self.policy) or self.poses != "perceived"):
            raise ValueError(f"policy must be an import path (FILE.py:factory) with poses "
                             f"'perceived', got {self.policy!r} with {self.poses!r}")
        if self.poses not in POSES:
            raise ValueError(f"poses must be one of {POSES}, got {self.poses!r}")
        if self.arm not in ARMS:
            raise ValueError(f"arm must be one of {ARMS}, got {self.arm!r}")

    @property
    def default_stem(self) -> str:
        """The results' file name without its suffix: one per setting that changes results,
        so that a run resumes only its own log."""
        arm = {"right": "", "left": "_left_arm", "auto": "_either_arm"}[self.arm]
        moving = "_base_motion" if self.base_motion else ""
        policy = f"_{method_stem(self.policy)}" if self.policy else ""
        policy += f"_completed_{method_stem(self.completer)}" if self.completer else ""
        policy += f"_detected_{method_stem(self.detector)}" if self.detector else ""
        return f"grasp_{self.poses}{policy}{arm}{moving}{self.stem_suffix}"

    @property
    def setting(self) -> str:
        """How the robot may move and what perceives: 'fixed base, right arm', 'base motion,
        either arm, detector learned_rgbd', …"""
        arm = {"auto": "either arm", "right": "right arm", "left": "left arm"}[self.arm]
        parts = [f"{'base motion' if self.base_motion else 'fixed base'}, {arm}"]
        parts += [f"{name} {value}" for name, value in (("policy", self.policy), (
            "detector", self.detector), ("completer", self.completer)) if value]
        return ", ".join(parts)


def placement(seed: int, config: GraspEvalConfig) -> tuple[str, str]:
    """(target, band) of episode `seed`."""
    index = seed - config.seed_start
    return TARGETS[index % len(TARGETS)], tuple(BANDS)[(index // len(TARGETS)) % len(BANDS)]


def make_env(target: str, band: str, config: GraspEvalConfig) -> gym.Env:
    """The episode's env: Table 6.1's objects, the target in its band."""
    distractors = list_objects("absorber") + list_objects("specular")
    return gym.make(PR2_GLASS_GRASP_ID, objects=THESIS_OBJECTS, distractors=distractors,
                    distance_range=OTHERS[band], object_ranges={target: BANDS[band]},
                    target=target, control_mode="grasp_pose", arm=config.arm,
                    base_motion=config.base_motion,
                    obs_mode="rgbd" if config.poses == "perceived" else "state",
                    width=config.width, height=config.height,
                    kinect_config={"model": config.sensor})


def _owner(mask: np.ndarray, object_ids: np.ndarray) -> int:
    owners = object_ids[mask]
    owners = owners[owners >= 0]
    return int(np.bincount(owners).argmax()) if owners.size else -1


def _execution_cause(grasp: dict) -> str:
    if grasp["reason"] == "broke" or grasp["broken"]:
        return "broken"
    if grasp["knocked_over"]:
        return "knocked_over"
    return grasp["reason"] or "slipped"


_ENVS: dict = {}  # this process's envs, one per (config, target, band), kept across placements


def evaluate_scene(seed: int, config: GraspEvalConfig) -> dict:
    """One placement: perceive (or read the truth), plan, grasp; what happened and why."""
    target, band = placement(seed, config)
    env = _ENVS.get((config, target, band))
    if env is None:
        env = _ENVS[(config, target, band)] = make_env(target, band, config)
    start = time.perf_counter()
    observation, info = env.reset(seed=seed)
    index = info["target_index"]
    truth = np.asarray(info["object_poses"][index])
    record = {"seed": seed, "object": target, "band": band, "scene_seed": info["scene_seed"],
              "distance": round(float(np.hypot(*truth[:2, 3])), 4)}
    if config.policy:
        policy = load_factory(config.policy)(target=target, arm=config.arm,
                                             base_motion=config.base_motion)
        policy.reset()
    elif config.poses == "truth":
        policy = OracleGraspPolicy(arm=config.arm, base_motion=config.base_motion)
    else:
        completer = completer_named(config.completer, config.sensor) if config.completer else None
        detector = detector_named(config.detector, config.sensor) if config.detector else None
        policy = PerceptionGraspPolicy(
            target=target, arm=config.arm, base_motion=config.base_motion, completer=completer,
            detector=detector,
            config=PerceivedPolicyConfig(detection=DetectionConfig.for_sensor(config.sensor)))
    drives, contacts = 0, 0
    owners: dict[int, bool] = {}  # whether each object perceived this episode is the target
    for _ in range(MAX_ACTIONS):
        action, cause, chosen_right = choose_action(policy, observation, info, index, truth,
                                                    record, owners)
        if action is None:
            break
        try:
            observation, reward, terminated, truncated, info = env.step(action)
        except InvalidAction as error:
            if not config.policy:
                raise
            raise MethodError(f"scene {seed}: policy {config.policy}: {error}") from error
        grasp = info["grasp"]
        if grasp["stage"] != "drove":
            break
        drives += 1
        contacts += info["drive"]["table_contact_steps"]
        truth = np.asarray(info["object_poses"][index])  # in the new base frame
    if config.base_motion:
        record.update(drives=drives, table_contact_steps=contacts)
    if action is None:
        record.update(success=False, cause=cause, attempted=False,
                      wall_seconds=round(time.perf_counter() - start, 2))
        return record
    record.update(success=bool(info["is_success"]), stage=grasp["stage"], arm=grasp["arm"],
                  attempted=bool(grasp["attempted"]),
                  detail=grasp["detail"], broken=bool(info["broken"]),
                  peak_squeeze_n=round(float(grasp["peak_squeeze"]), 2),
                  sim_seconds=round(float(grasp["duration"]), 2),
                  wall_seconds=round(time.perf_counter() - start, 2))
    if not record["success"]:
        record["cause"] = ("misrecognised" if not chosen_right else
                           "unreachable" if grasp["stage"] == "drove" else _execution_cause(grasp))
    return record


def choose_action(policy, observation: dict, info: dict, index: int, truth: np.ndarray,
                  record: dict, owners: dict[int, bool]
                  ) -> tuple[np.ndarray | None, str | None, bool]:
    """The policy's action on this view, or None with the cause; whether the object it aims
    at is the target (`owners`: that, for every object perceived in the episode so far — the
    policy may aim at one an earlier view saw). Notes what perception saw (the last view's)
    in `record`."""
    if not isinstance(policy, OracleGraspPolicy) and not hasattr(policy, "last_perception"):
        action = policy(observation)  # a plug-in: what it saw and aimed at is its own
        if action is not None:
            return action, None, True
        reason = getattr(getattr(policy, "last_plan", None), "reason", "")
        return None, reason if reason in CAUSES else "no_action", True
    if isinstance(policy, OracleGraspPolicy):
        action = policy(observation, info)
        plan = policy.last_plan
        if isinstance(plan, PlanFailure):  # the oracle found no reachable, clear grasp
            return None, plan.reason, True
        return action, None, True
    action = policy(observation)
    plan = policy.last_plan
    perceived = policy.last_perception.objects
    owners.update({id(o): _owner(o.estimate.mask, info["object_ids"]) == index
                   for o in perceived})
    record["perceived"] = [[o.model, round(o.distance, 3), owners[id(o)]] for o in perceived]
    if action is None:
        seen = plan.reason == "not_detected" and any(owners[id(o)] for o in perceived)
        return None, "misrecognised" if seen else plan.reason, False
    if policy.looking:  # it drives closer to look again: nothing chosen yet
        return action, None, True
    grasped = policy.last_target
    chosen_right = owners[id(grasped)]
    if chosen_right:  # in the world: an earlier view's object is in an earlier base frame
        world_truth = np.asarray(observation["base_pose"], dtype=float) @ truth
        record["position_error"] = round(float(np.linalg.norm(
            grasped.world_from_object[:3, 3] - world_truth[:3, 3])), 5)
    return action, None, chosen_right


def _band_summary(records: list[dict]) -> dict:
    succeeded = sum(r["success"] for r in records)
    return {"placements": len(records), "succeeded": succeeded,
            "success_rate": succeeded / len(records) if records else float("nan"),
            "failures": dict(Counter(r["cause"] for r in records if not r["success"]))}


def summarise(records: list[dict], config: GraspEvalConfig) -> dict:
    by_band = {band: {"range_m": list(BANDS[band]),
                      **_band_summary([r for r in records if r["band"] == band]),
                      "thesis_success_rate": THESIS_TABLE_6_2[band]} for band in BANDS}
    errors = [r["position_error"] for r in records if "position_error" in r]
    return {"experiment": "thesis §6.3, Table 6.2: grasp success of the recognised object",
            "poses": config.poses, "setting": config.setting, **_band_summary(records),
            "unattempted": sum(not r.get("attempted", False) for r in records),
            "by_band": by_band,
            "by_object": {t: _band_summary([r for r in records if r["object"] == t])
                          for t in TARGETS},
            "broken": sum(bool(r.get("broken")) for r in records),
            "table_contact_steps": sum(r.get("table_contact_steps", 0) for r in records),
            "position_error_median_m": float(np.median(errors)) if errors else float("nan"),
            "seeds": [config.seed_start, config.seed_start + config.scenes - 1],
            "config": asdict(config)}


def markdown_table(summary: dict) -> str:
    setting = summary.get("setting", "fixed base, right arm")
    lines = [f"Grasp success by distance, {summary['poses']} poses, {setting}, "
             f"{summary['placements']} placements (episode seeds "
             f"{summary['seeds'][0]}–{summary['seeds'][1]}):", "",
             "| band | placements | succeeded | success rate | thesis | failures |",
             "| --- | ---: | ---: | ---: | ---: | --- |"]
    for band, row in summary["by_band"].items():
        failures = ", ".join(f"{k} {v}" for k, v in sorted(row["failures"].items())) or "—"
        low, high = row["range_m"]
        lines.append(f"| {band} ({low:.2f}–{high:.2f} m) | {row['placements']} | "
                     f"{row['succeeded']} | {row['success_rate']:.1%} | "
                     f"{row['thesis_success_rate']:.1%} | {failures} |")
    lines.append(f"| **all** | {summary['placements']} | {summary['succeeded']} | "
                 f"**{summary['success_rate']:.1%}** | — | broken {summary['broken']} |")
    lines += ["", "| object | placements | succeeded | success rate |",
              "| --- | ---: | ---: | ---: |"]
    for name, row in summary["by_object"].items():
        lines.append(f"| {name} | {row['placements']} | {row['succeeded']} | "
                     f"{row['success_rate']:.1%} |")
    return "\n".join(lines) + "\n"


def _label(summary: dict) -> str:
    setting = summary.get("setting", "fixed base, right arm")
    return f"{summary['poses']} poses, {setting}"


def grasp_chart(summaries: dict[str, dict], path: Path) -> None:
    """Bars per band: the runs given (by label: poses and setting) beside Table 6.2."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bands = list(BANDS)
    series = [(f"ours, {label}", [summaries[label]["by_band"][b]["success_rate"]
                                  for b in bands]) for label in sorted(summaries)]
    series.append(("thesis (Table 6.2)", [THESIS_TABLE_6_2[b] for b in bands]))
    figure, axis = plt.subplots(figsize=(6, 3.4 + 0.2 * len(series)), dpi=120)
    width = 0.8 / len(series)
    for k, (label, values) in enumerate(series):
        positions = np.arange(len(bands)) + (k - (len(series) - 1) / 2) * width
        axis.bar(positions, 100 * np.array(values), width, label=label)
    axis.set_xticks(range(len(bands)), [f"{b}\n{BANDS[b][0]:.2f}–{BANDS[b][1]:.2f} m"
                                        for b in bands])
    axis.set_ylabel("grasp success (%)")
    axis.set_ylim(0, 100)
    axis.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2,
                frameon=False)  # below the axes: the bars reach the top
    axis.grid(True, axis="y", alpha=0.3)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)


def is_whole(record: dict, config: GraspEvalConfig) -> bool:
    """Whether a logged record is this run's placement, with its outcome (and its cause)."""
    return ((record["object"], record["band"]) == placement(record["seed"], config)
            and isinstance(record["success"], bool) and float(record["distance"]) >= 0
            and (record["success"] or record["cause"] in CAUSES))


def run_grasp_eval(config: GraspEvalConfig, out: Path,
                   progress: Callable[[int], object] | None = None,
                   workers: Workers = Workers(), restart: bool = False) -> dict:
    """Runs (or resumes) the experiment on `workers`; writes `out` (JSON), its markdown
    table, and the chart `grasp_by_distance.png` beside it with every poses run found there."""
    out = Path(out)
    try:
        summary, _ = run_experiment(config, out, evaluate_scene, is_whole, summarise,
                                    markdown_table, progress, workers, restart)
    finally:
        while _ENVS:
            _ENVS.popitem()[1].close()
    found = {}
    for path in out.parent.glob("*.json"):
        try:
            other = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
        if other.get("experiment") == summary["experiment"] and other["seeds"] == summary["seeds"]:
            found[_label(other)] = other
    grasp_chart(found, out.parent / "grasp_by_distance.png")
    return summary
