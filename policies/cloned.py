"""A behaviour-cloned low-level policy: an MLP from the state observation to an action.

`state_features` is what the network sees: the tool frame, the gripper, the torso and
arm joints, and every object's position relative to the tool (the target's first) — no
`info`. `ClonedPolicy` loads a model `transgrasp train bc` wrote (PyTorch, the `learn`
extra, imported here only) and acts on observations alone.
"""

from __future__ import annotations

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
    """Maps a `state` observation to an action with a cloned MLP (`load` a `.pt` file)."""

    def __init__(self, network, mean: np.ndarray, scale: np.ndarray) -> None:
        self.network, self.mean, self.scale = network.eval(), mean, scale

    @classmethod
    def load(cls, path: Path) -> ClonedPolicy:
        import torch

        from policies.cloned_network import ClonedMLP

        state = torch.load(Path(path), map_location="cpu", weights_only=False)
        network = ClonedMLP(state["inputs"], state["actions"], state["hidden"])
        network.load_state_dict(state["weights"])
        return cls(network, np.asarray(state["mean"], np.float32),
                   np.asarray(state["scale"], np.float32))

    def __call__(self, observation: dict, info: dict | None = None) -> np.ndarray:
        import torch

        features = (state_features(observation) - self.mean) / self.scale
        with torch.no_grad():
            action = self.network(torch.from_numpy(features[None]))[0].numpy()
        return action.astype(np.float32)
