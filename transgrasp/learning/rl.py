"""RL baselines on the task with Stable-Baselines3: SAC and PPO on the dense reward.

`train_rl` trains one algorithm with one seed on the task (env `version`: v1, whose dense
reward makes knocking an object over a failure, or v0; `state` observations as
`StateFeatures`, `ee_delta`, `reward_type="dense"`, the target in `band`), evaluating the
deterministic policy every `eval_every` steps on fixed held-out env seeds and appending
each evaluation — success rate, mean return, the mean reward terms of the training
episodes since the last one — to `<out>/curve.jsonl`. The model (and SAC's replay buffer)
is saved with each evaluation: a rerun resumes from the last.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from transgrasp.learning.task import TASK_BANDS, TASK_VERSIONS, make_task_env
from transgrasp_env.control.grasp_sequence import KNOCKED_TILT, knocked
from transgrasp.learning.wrappers import REWARD_TERMS, RewardTerms, StateFeatures

ALGORITHMS = ("sac", "ppo")
EVAL_SEED_START = 260000  # held-out env seeds the curves are measured on


@dataclass(frozen=True)
class RLConfig:
    algorithm: str = "sac"
    seed: int = 0
    steps: int = 100_000
    band: str = "near"
    version: str = "v1"  # the env's: v0's dense reward paid for sweeping the glass over
    eval_every: int = 10_000
    eval_episodes: int = 10
    max_episode_steps: int | None = None  # None: the task's

    def __post_init__(self) -> None:
        if self.algorithm not in ALGORITHMS:
            raise ValueError(f"algorithm must be one of {ALGORITHMS}, got {self.algorithm!r}")
        if self.version not in TASK_VERSIONS:
            raise ValueError(f"version must be one of {tuple(TASK_VERSIONS)}, got {self.version!r}")
        if self.band not in TASK_BANDS:
            raise ValueError(f"band must be one of {tuple(TASK_BANDS)}, got {self.band!r}")
        for name in ("steps", "eval_every", "eval_episodes"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be at least 1, got {getattr(self, name)}")


def make_rl_env(config: RLConfig):
    import gymnasium as gym

    env = make_task_env(config.band, version=config.version, obs_mode="state",
                        control_mode="ee_delta", reward_type="dense")
    if config.max_episode_steps is not None:
        env = gym.wrappers.TimeLimit(env.env, config.max_episode_steps)  # in place of the task's
    return StateFeatures(RewardTerms(env))


def evaluate(model, config: RLConfig) -> dict:
    """Success rate and mean return of the deterministic policy on the held-out seeds, and
    the shares of its episodes that end with the target tipped over (`tipped`: beyond
    `KNOCKED_TILT`, not lifted) or another object knocked (`knocked`: tilted or shifted, the
    executor's thresholds), which v0's dense reward left unpunished."""
    env = make_rl_env(config)
    successes, returns, tips, knocks = 0, [], 0, 0
    for k in range(config.eval_episodes):
        observation, info = env.reset(seed=EVAL_SEED_START + k)
        start = np.asarray(info["object_poses"])
        total, done = 0.0, False
        while not done:
            action, _ = model.predict(observation, deterministic=True)
            observation, reward, terminated, truncated, info = env.step(action)
            total += float(reward)
            done = terminated or truncated
        successes += bool(info["is_success"])
        returns.append(total)
        end = np.asarray(info["object_poses"])
        moved = knocked(start[:, :2, 3], end[:, :2, 3], end[:, 2, 2])
        target = info["target_index"]
        tips += bool(end[target, 2, 2] < np.cos(KNOCKED_TILT) and not info["is_success"])
        knocks += bool(np.delete(moved, target).any())
    env.close()
    n = config.eval_episodes
    return {"success_rate": successes / n, "mean_return": float(np.mean(returns)),
            "tipped": tips / n, "knocked": knocks / n}


def evaluate_saved(config: RLConfig, folder: Path, episodes: int) -> dict:
    """`evaluate` of the model last saved in `folder` on `episodes` held-out seeds."""
    from stable_baselines3 import PPO, SAC

    import torch

    torch.set_num_threads(1)
    model = {"sac": SAC, "ppo": PPO}[config.algorithm].load(Path(folder) / "model.zip",
                                                              device="cpu")
    return evaluate(model, RLConfig(**{**asdict(config), "eval_episodes": episodes}))


def train_rl(config: RLConfig, out: Path, progress: Callable[[int], object] | None = None
             ) -> list[dict]:
    """Trains (or resumes) one run into `out`; returns its curve."""
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.callbacks import BaseCallback

    import torch

    torch.set_num_threads(1)  # small networks: one core each, runs side by side
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    settings, curve_path, model_path = out / "config.json", out / "curve.jsonl", out / "model.zip"
    if settings.exists() and json.loads(settings.read_text()) != {**asdict(config), "steps": None}:
        raise ValueError(f"{out} holds a run with {settings.read_text()}; use another --out")
    settings.write_text(json.dumps({**asdict(config), "steps": None}))
    curve = [json.loads(line) for line in curve_path.read_text().splitlines()] \
        if curve_path.exists() else []
    env = make_rl_env(config)
    algorithm = {"sac": SAC, "ppo": PPO}[config.algorithm]
    if model_path.exists() and curve:
        model = algorithm.load(model_path, env=env, device="cpu")
        if config.algorithm == "sac" and (out / "replay_buffer.pkl").exists():
            model.load_replay_buffer(out / "replay_buffer.pkl")
    else:
        curve = []
        curve_path.unlink(missing_ok=True)
        rollout = {"n_steps": min(2048, config.steps), "batch_size": min(64, config.steps)} \
            if config.algorithm == "ppo" else {}
        model = algorithm("MlpPolicy", env, seed=config.seed, device="cpu", verbose=0, **rollout)
    done = curve[-1]["steps"] if curve else 0
    start = time.perf_counter() - (curve[-1]["seconds"] if curve else 0.0)  # across resumes

    class Evaluations(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.terms: list[dict] = []

        def _on_step(self) -> bool:
            for info, finished in zip(self.locals["infos"], self.locals["dones"]):
                if "reward_terms" in info:
                    self._episode.append(info["reward_terms"])
                if finished and self._episode:
                    self.terms.append({t: float(np.mean([s[t] for s in self._episode]))
                                       for t in REWARD_TERMS})
                    self._episode = []
            if progress is not None:
                progress(1)
            if self.num_timesteps % config.eval_every == 0:
                self._record()
            return True

        def _on_training_start(self) -> None:
            self._episode: list[dict] = []

        def _record(self) -> None:
            point = {"steps": int(self.num_timesteps), **evaluate(self.model, config),
                     "train_episodes": len(self.terms),
                     "reward_terms": {t: float(np.mean([e[t] for e in self.terms]))
                                      for t in REWARD_TERMS} if self.terms else {},
                     "seconds": time.perf_counter() - start}
            self.terms = []
            self.model.save(model_path)
            if config.algorithm == "sac":
                self.model.save_replay_buffer(out / "replay_buffer.pkl")
            with curve_path.open("a") as log:
                log.write(json.dumps(point) + "\n")
            curve.append(point)

    if progress is not None:
        progress(done)
    if done < config.steps:
        model.learn(total_timesteps=config.steps - done, callback=Evaluations(),
                    reset_num_timesteps=not curve)
    env.close()
    return curve
