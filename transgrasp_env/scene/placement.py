"""Where objects stand: seeded, non-overlapping spots on the table at chosen robot distances."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.spatial.transform import Rotation

from transgrasp_env.scene.table import Table

CLEARANCE = 0.03  # m between neighbouring objects: room for a finger
EDGE_MARGIN = 0.02  # m from an object to a table edge
MAX_BEARING = math.radians(40.0)  # rad either side of straight ahead


@dataclass(frozen=True)
class Spot:
    """An object's footprint: centre on the table (robot frame, m), radius, yaw."""

    xy: np.ndarray
    radius: float
    yaw: float

    @property
    def distance(self) -> float:
        """Horizontal distance from the robot's centre (base_footprint) to the object's axis."""
        return float(np.hypot(*self.xy))

    @cached_property
    def rotation(self) -> Rotation:
        """The object's turn about the vertical."""
        return Rotation.from_euler("z", self.yaw)


def sample_spots(radii: list[float], ranges: list[tuple[float, float]], table: Table,
                 rng: np.random.Generator, tries_per_object: int = 200) -> list[Spot] | None:
    """One spot per radius, its distance from the robot within the matching (near, far) of
    `ranges`, or None when they did not all fit after the given tries.

    Each draw is `low + (high - low) * rng.random()`, which is what `rng.uniform(low, high)`
    computes (the same numbers, a quarter of the call's cost), in plain floats."""
    spots: list[Spot] = []
    taken: list[tuple[float, float, float]] = []  # x, y, radius of the spots so far
    bearings = 2 * MAX_BEARING
    for radius, (near, far) in zip(radii, ranges):
        low, span = near ** 2, far ** 2 - near ** 2
        for _ in range(tries_per_object):
            distance = math.sqrt(low + span * rng.random())  # uniform over the area
            bearing = -MAX_BEARING + bearings * rng.random()
            x, y = distance * math.cos(bearing), distance * math.sin(bearing)
            if not table.contains((x, y), radius + EDGE_MARGIN):
                continue
            if all(_apart(x - sx, y - sy, radius + sr + CLEARANCE) for sx, sy, sr in taken):
                yaw = -math.pi + 2 * math.pi * rng.random()
                spots.append(Spot(xy=np.array([x, y]), radius=radius, yaw=yaw))
                taken.append((x, y, radius))
                break
        else:
            return None
    return spots


def _apart(dx: float, dy: float, gap: float) -> bool:
    """Whether the offset (dx, dy) is at least `gap` long."""
    return math.sqrt(dx * dx + dy * dy) >= gap
