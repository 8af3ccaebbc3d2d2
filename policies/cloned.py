"""A behaviour-cloned low-level policy: an MLP from the state observation to an action.

`state_features` is what the network sees: the tool frame, the gripper, the torso and
arm joints, and every object's position relative to the tool (the target's first) — no
`info`. `ClonedPolicy` loads one or more models `transgrasp train bc` wrote (PyTorch, the
`learn` extra, imported here only; several act as their mean) and acts on observations alone.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

ARM_JOINTS = slice(3, 14)  # torso, head pan/tilt, laser tilt, the right arm's 7 joints
FEATURES = 12 + 1 + 11 + 11 + 3 + 3  # + 3 per object (41 + 3N)


def state_features(observation: dict) -> np.ndarray:
    """The flat feature vector (float32) of one `state` observation."""
    tool = np.asarray(observation["tool_pose"], float)
    target = np.asarray(observation["target_pose"], float)
    objects = np.asarray(observation["object_poses"], float)[:, :3, 3] - tool[:3, 3]
    joints = np.asarray(observation["joint_pos"], float)
    velocities = np.asarray(observation["joint_vel"], float)
    return np.concatenate((tool[:3, :].ravel(), np.asarray(observation["gripper_opening"], float),
                           joints[ARM_JOINTS], velocities[ARM_JOINTS], target[:3, 2],
                           target[:3, 3] - tool[:3, 3], objects.ravel())).astype(np.float32)


def batch_features(observations: dict) -> np.ndarray:
    """`state_features` of every step of a Minari episode's observations (dict of arrays)."""
    steps = len(observations["tool_pose"])
    return np.stack([state_features({key: value[i] for key, value in observations.items()})
                     for i in range(steps)])


class ClonedPolicy:
    """Maps a `state` observation to an action with a cloned MLP, or to the mean action of
    several (an ensemble of clones trained with different seeds: `load` several `.pt`
    files). Each member is (network, feature mean, feature scale)."""

    def __init__(self, members: Sequence[tuple[object, np.ndarray, np.ndarray]]) -> None:
        if not members:
            raise ValueError("a cloned policy needs at least one network")
        self.members = [(network.eval(), mean, scale) for network, mean, scale in members]

    @classmethod
    def load(cls, *paths: Path) -> ClonedPolicy:
        import torch

        from policies.cloned_network import ClonedMLP

        members = []
        for path in paths:
            state = torch.load(Path(path), map_location="cpu", weights_only=False)
            network = ClonedMLP(state["inputs"], state["actions"], state["hidden"])
            network.load_state_dict(state["weights"])
            members.append((network, np.asarray(state["mean"], np.float32),
                            np.asarray(state["scale"], np.float32)))
        return cls(members)

    def __call__(self, observation: dict, info: dict | None = None) -> np.ndarray:
        import torch

        features = state_features(observation)
        actions = []
        with torch.no_grad():
            for network, mean, scale in self.members:
                x = torch.from_numpy(((features - mean) / scale)[None])
                actions.append(network(x)[0].numpy())
        return np.mean(actions, axis=0).astype(np.float32)
