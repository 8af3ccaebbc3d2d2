"""Stable-Baselines3 learns on the env: a few PPO updates in `base_ee_delta` (state obs)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.logger import Logger

import transgrasp_env  # noqa: F401  (registers the env)


def test_ppo_runs_a_few_updates_on_base_ee_delta() -> None:
    torch.set_num_threads(1)
    env = gym.make("TransGrasp/PR2GlassGrasp-v0", obs_mode="state",
                   control_mode="base_ee_delta", reward_type="dense", max_episode_steps=32)
    model = PPO("MultiInputPolicy", env, n_steps=64,
                batch_size=32, n_epochs=1, seed=0, device="cpu")
    model.set_logger(Logger(folder=None, output_formats=[]))  # no log folder left in /tmp
    model.learn(total_timesteps=128)
    assert model.num_timesteps >= 128
    observation, _ = env.reset(seed=1)
    action, _ = model.predict(observation, deterministic=True)
    assert action.shape == (10,) and np.all(np.abs(action) <= 1.0)
    observation, reward, *_ = env.step(action)
    assert np.isfinite(reward) and np.isfinite(observation["base_pose"]).all()
    env.close()
