"""When a grasp has succeeded: one definition for the env's reward and the grasp sequence."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

LIFTED = 0.10  # m of the object's bottom above the table
HELD_FORCE = 0.1  # N each pad of the gripper presses on the object for it to count as held


@dataclass(frozen=True)
class GraspEvaluation:
    """What success is made of, for one object and one gripper."""

    lift_height: float  # m, the object's bottom above the table
    held: bool  # both pads press on it
    broken: bool  # a glass object was squeezed beyond its break force

    @property
    def lifted(self) -> bool:
        return self.lift_height >= LIFTED

    @property
    def success(self) -> bool:
        return self.lifted and self.held and not self.broken


def evaluate(lift_height: float, pad_forces: np.ndarray, broken: bool) -> GraspEvaluation:
    """Success of a grasp from the object's lift height (m), its (2,) pad squeezes (N) and
    whether any glass broke."""
    held = bool(pad_forces[0] > HELD_FORCE and pad_forces[1] > HELD_FORCE)
    return GraspEvaluation(lift_height=float(lift_height), held=held, broken=bool(broken))
