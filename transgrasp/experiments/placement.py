"""Where an experiment's scenes put their objects: distance ranges from the robot, by seed."""

from __future__ import annotations

from collections.abc import Sequence


def placement_range(seed: int, ranges: Sequence[tuple[float, float]]) -> tuple[float, float]:
    """The (near, far) distance range (m) scene `seed` places its objects in: an
    experiment's `ranges` cycled through by seed, so that any run of consecutive seeds
    covers them all evenly."""
    return tuple(ranges[seed % len(ranges)])
