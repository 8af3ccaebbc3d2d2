"""The behaviour-cloning network (PyTorch): an MLP with a tanh head, actions in [-1, 1]."""

from __future__ import annotations

import torch
from torch import nn


class ClonedMLP(nn.Module):
    """`inputs` features → `hidden` → `hidden` → `actions`, each in [-1, 1]."""

    def __init__(self, inputs: int, actions: int, hidden: int = 256) -> None:
        super().__init__()
        self.layers = nn.Sequential(nn.Linear(inputs, hidden), nn.ReLU(),
                                    nn.Linear(hidden, hidden), nn.ReLU(),
                                    nn.Linear(hidden, actions), nn.Tanh())

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        return self.layers(features)
