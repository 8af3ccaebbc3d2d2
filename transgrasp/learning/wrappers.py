"""Gymnasium wrappers for learning on the task: flat features, the dense reward's terms."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from policies.cloned import FEATURES, state_features
from transgrasp_env.control.grasp_success import HELD_FORCE, LIFTED
from transgrasp_env.objects import load_object

REWARD_TERMS = ("distance", "touch", "lift", "success", "broken")


class StateFeatures(gym.ObservationWrapper):
    """The `state` observation as `policies.cloned.state_features`' flat vector."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        size = FEATURES + 3 * env.observation_space["object_poses"].shape[0]
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (size,), np.float32)

    def observation(self, observation: dict) -> np.ndarray:
        return state_features(observation)


class RewardTerms(gym.Wrapper):
    """Adds `info["reward_terms"]`: the dense reward's parts this step (distance to the
    grasp point in m, touch, touch·lift share, success, broken), for logging which term a
    run chased. Wraps a `state` env (before `StateFeatures`); the reward is the env's."""

    def step(self, action):
        observation, reward, terminated, truncated, info = self.env.step(action)
        index = info["target_index"]
        height = self._grasp_height(info["object_kinds"][index])
        pose = np.asarray(observation["target_pose"])  # base frame, as the tool's
        tool = np.asarray(observation["tool_pose"])[:3, 3]
        distance = float(np.linalg.norm(tool - (pose[:3, 3] + pose[:3, 2] * height)))
        touch = float(np.all(info["pad_forces"] > HELD_FORCE))
        info["reward_terms"] = {
            "distance": distance, "touch": touch,
            "lift": touch * min(max(info["lift_height"], 0.0) / LIFTED, 1.0),
            "success": float(info["is_success"]), "broken": float(info["broken"])}
        return observation, reward, terminated, truncated, info

    @staticmethod
    def _grasp_height(kind: str) -> float:
        definition = load_object(kind)
        return definition.grasps[0].height if definition.grasps else \
            0.5 * definition.profile.height
