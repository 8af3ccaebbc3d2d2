"""The protocol a grasp policy implements to run through Table 6.2's experiment and the demo."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class GraspPolicy(Protocol):
    """An observation of `TransGrasp/PR2GlassGrasp-v0` (`grasp_pose` control) → a `grasp_pose`
    action, or None when it has nothing to grasp; `last_plan` then says why (an object with
    a `reason`). `reset()` at each episode's start. A policy that claims to perceive reads
    only the observation."""

    last_plan: object

    def reset(self) -> None: ...

    def __call__(self, observation: dict) -> np.ndarray | None: ...
