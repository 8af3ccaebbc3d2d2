"""The scripted expert's episodes as a Minari data set (`transgrasp demos`).

Written with Minari's own `DataCollector` round the task env (`learning.task`), one
episode per seed from `seed_start`, into `out` as Minari's local store
(`MINARI_DATASETS_PATH=out`, dataset `demo_dataset_id(config)`): read it back with
`minari.load_dataset(id)` under the same path (`load_demos`). Every `chunk` episodes are
added to the set and its log beside it (`<id>.json`: the settings, each episode's env
seed, the seeds without a grasp) is rewritten: a rerun goes on from there. Scenes where the expert finds no grasp are not stepped, so not kept
(the summary counts them); failed grasps are kept (their episodes end truncated).

`noise` > 0 injects seeded Gaussian noise into the arm's entries of each action before the
env runs it, DART-style (Laskey et al. 2017): the set records the expert's own action for
the states the noise leads to, so a clone learns to come back to the path.
"""

from __future__ import annotations

import json
import os
import time
import warnings
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

from policies.scripted_expert import EXPERT_CONTROL_MODES, Phase, ScriptedExpert
from transgrasp.learning.task import TASK_BANDS, make_task_env, task_kwargs
from transgrasp.version import code_version

OBS_MODES = ("state", "rgbd")


class DemoError(ValueError):
    """A demonstration set that cannot be written or read as asked."""


@dataclass(frozen=True)
class DemoConfig:
    """`episodes` expert episodes from env seed `seed_start`, in `control_mode`, observed
    in `obs_mode` (rgbd at `width`×`height`), on the task's `band`; `noise`: σ of the
    noise injected into the arm's action entries (in action units, of [-1, 1]; 0: none)."""

    episodes: int = 100
    seed_start: int = 250000
    control_mode: str = "ee_delta"
    obs_mode: str = "state"
    band: str = "near_middle"
    width: int = 160
    height: int = 120
    noise: float = 0.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.noise < 1.0:
            raise DemoError(f"noise must be in [0, 1) (σ in action units), got {self.noise}")
        if self.noise and self.control_mode == "joint_pos":
            raise DemoError("noise is injected into ee_delta and base_ee_delta actions; "
                            "joint_pos actions are joint angles")
        if self.episodes < 1:
            raise DemoError(f"episodes must be at least 1, got {self.episodes}")
        if self.seed_start < 0:
            raise DemoError(f"seed_start must be non-negative, got {self.seed_start}")
        if self.control_mode not in EXPERT_CONTROL_MODES:
            raise DemoError(f"control_mode must be one of {EXPERT_CONTROL_MODES}, got "
                            f"{self.control_mode!r}")
        if self.obs_mode not in OBS_MODES:
            raise DemoError(f"obs_mode must be one of {OBS_MODES}, got {self.obs_mode!r}")
        if self.band not in TASK_BANDS:
            raise DemoError(f"band must be one of {tuple(TASK_BANDS)}, got {self.band!r}")


def demo_dataset_id(config: DemoConfig) -> str:
    """Minari id: `transgrasp/pr2-glass-grasp/expert-<mode>-<obs>-<band>-v0`."""
    mode = config.control_mode.replace("_", "-")
    return f"transgrasp/pr2-glass-grasp/expert-{mode}-{config.obs_mode}-{config.band.replace('_', '-')}-v0"


@contextmanager
def minari_path(out: Path):
    """Minari's local store at `out` for the duration (it reads the environment variable)."""
    previous = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(Path(out).resolve())
    try:
        yield
    finally:
        if previous is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = previous


def load_demos(out: Path, dataset_id: str):
    """The Minari data set `dataset_id` from the store at `out`."""
    import minari

    with minari_path(out):
        try:
            return minari.load_dataset(dataset_id)
        except FileNotFoundError as exc:
            raise DemoError(f"no demonstrations {dataset_id!r} in {out}: write them with "
                            f"`transgrasp demos --out {out}`") from exc


class ExecutedNoise(gym.Wrapper):
    """Runs each action with Gaussian noise of σ `noise` on its arm entries (all but the
    last, the gripper), clipped to the action space; the noise is drawn from the reset's
    seed. `executed` is the action the env last ran."""

    def __init__(self, env: gym.Env, noise: float) -> None:
        super().__init__(env)
        self.noise = noise
        self.executed: np.ndarray | None = None
        self._rng = np.random.default_rng(0)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            self._rng = np.random.default_rng([seed, 0xDA27])
        return self.env.reset(seed=seed, options=options)

    def step(self, action):
        action = np.array(action, np.float32)
        action[:-1] += self._rng.normal(0.0, self.noise, len(action) - 1).astype(np.float32)
        space = self.action_space
        self.executed = np.clip(action, space.low, space.high)
        return self.env.step(self.executed)


def _settings_path(out: Path, config: DemoConfig) -> Path:
    return Path(out) / f"{demo_dataset_id(config).replace('/', '__')}.json"


def record_demos(config: DemoConfig, out: Path, progress: Callable[[int], object] | None = None,
                 chunk: int = 10, restart: bool = False) -> dict:
    """Records (or resumes) the set; returns its summary (also written beside it as JSON)."""
    import minari
    from minari import DataCollector

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    dataset_id = demo_dataset_id(config)
    settings = _settings_path(out, config)
    with minari_path(out):
        if restart and dataset_id in minari.list_local_datasets():
            minari.delete_dataset(dataset_id)
        dataset = minari.load_dataset(dataset_id) if dataset_id in \
            minari.list_local_datasets() else None
        previous = json.loads(settings.read_text()) if settings.exists() and dataset else None
        if previous is not None and {k: v for k, v in previous["config"].items()
                                     if k != "episodes"} != {k: v for k, v in asdict(config).items()
                                                             if k != "episodes"}:
            raise DemoError(f"{out} holds {dataset_id} recorded with {previous['config']}; "
                            f"these settings are {asdict(config)} (--restart discards it)")
        recorded: list[int] = list(previous["seeds"]) if previous else []
        if dataset is not None and dataset.total_episodes != len(recorded):
            raise DemoError(f"{dataset_id} in {out} has {dataset.total_episodes} episodes, its "
                            f"log {settings.name} names {len(recorded)} (a run killed between "
                            f"the two writes): --restart records it afresh")
        done = set(recorded)
        skipped = set(previous.get("skipped", [])) if previous else set()
        seeds = [s for s in range(config.seed_start, config.seed_start + config.episodes)
                 if s not in done and s not in skipped]
        if progress is not None:
            progress(config.episodes - len(seeds))
        env = make_task_env(config.band, obs_mode=config.obs_mode,
                            control_mode=config.control_mode, width=config.width,
                            height=config.height)
        noisy = ExecutedNoise(env, config.noise) if config.noise else None
        collector = DataCollector(noisy or env, record_infos=False, jpeg_encoding=False)
        expert = ScriptedExpert(config.control_mode)
        steps, seconds, pending = 0, 0.0, 0
        began = time.perf_counter()
        try:
            for seed in seeds:
                observation, info = collector.reset(seed=seed)
                expert.reset()
                action = expert(observation, info)
                if expert.phase is Phase.GAVE_UP:
                    skipped.add(seed)  # nothing stepped: the collector keeps no episode
                else:
                    start = time.perf_counter()
                    while True:
                        observation, _, terminated, truncated, info = collector.step(action)
                        if noisy is not None:
                            expert.executed(noisy.executed)
                        steps += 1
                        if terminated or truncated:
                            break
                        action = expert(observation, info)
                    seconds += time.perf_counter() - start
                    pending += 1
                    recorded.append(seed)
                if pending >= chunk:
                    dataset = _flush(collector, dataset, dataset_id, config)
                    _write_settings(settings, config, recorded, skipped)
                    pending = 0
                if progress is not None:
                    progress(1)
            if dataset is None and not pending:
                raise DemoError(f"the expert found no grasp in any of the {len(seeds)} scenes "
                                f"from seed {config.seed_start}")
            if pending:  # every episode ended in a step (lifted, broken or out of time)
                dataset = _flush(collector, dataset, dataset_id, config)
            _write_settings(settings, config, recorded, skipped)
        finally:
            collector.close()
        recording = time.perf_counter() - began
    return _summary(dataset, config, skipped, steps, seconds, recording)


def _flush(collector, dataset, dataset_id: str, config: DemoConfig):
    if dataset is not None:
        collector.add_to_dataset(dataset)
        return dataset
    with warnings.catch_warnings():  # Minari asks for an e-mail address and a code link
        warnings.filterwarnings("ignore", category=UserWarning, module="minari")
        return collector.create_dataset(
            dataset_id=dataset_id, eval_env=collector.env.spec,
            algorithm_name=f"policies.ScriptedExpert({config.control_mode!r})" + (
                f" with DART noise σ={config.noise} run, its own actions recorded"
                if config.noise else ""),
            author="TransGrasp",
            description=(f"Scripted-expert (an oracle: privileged object poses) episodes of "
                         f"TransGrasp/PR2GlassGrasp-v0, the learning task {config.band} "
                         f"({json.dumps(task_kwargs(config.band, config.obs_mode, config.control_mode, config.width, config.height))}); "
                         f"one episode per env seed from {config.seed_start}; code "
                         f"{code_version()}"),
            requirements=["transgrasp"])


def _write_settings(path: Path, config: DemoConfig, recorded: list[int], skipped: set[int]
                    ) -> None:
    """The set's log: its settings, the env seed of each episode in order, the seeds
    without a grasp (written whole: a temporary file, then renamed)."""
    temporary = path.with_suffix(".tmp")
    temporary.write_text(json.dumps({"config": asdict(config), "seeds": recorded,
                                     "skipped": sorted(skipped)}, indent=2))
    temporary.replace(path)


def episode_seeds(out: Path, config: DemoConfig) -> list[int]:
    """The env seed of each episode of the set at `out`, in order."""
    path = _settings_path(out, config)
    if not path.exists():
        raise DemoError(f"no demonstration log {path.name} in {out}")
    return list(json.loads(path.read_text())["seeds"])


def _summary(dataset, config: DemoConfig, skipped: set[int], steps: int, seconds: float,
             recording: float) -> dict:
    """The set, and this run's speed: its env steps over the time spent stepping (the env,
    the expert's actions and the collector), and over the whole run (resets, the expert's
    planning, scenes without a grasp and the writes too)."""
    episodes = list(dataset.iterate_episodes())
    lifted = sum(bool(e.terminations[-1]) and float(e.rewards[-1]) > 0 for e in episodes)
    return {"dataset_id": demo_dataset_id(config), "episodes": len(episodes),
            "lifted": int(lifted), "no_grasp_found": len(skipped),
            "steps": int(dataset.total_steps),
            "env_steps_per_s_this_run": steps / seconds if seconds else float("nan"),
            "env_steps_per_s_with_planning": steps / recording if steps else float("nan"),
            "config": asdict(config)}
