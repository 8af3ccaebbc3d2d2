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
    `ranges`, or None when they did not all fit after the given tries."""
    spots: list[Spot] = []
    for radius, (near, far) in zip(radii, ranges):
        for _ in range(tries_per_object):
            distance = math.sqrt(rng.uniform(near ** 2, far ** 2))  # uniform over the area
            bearing = rng.uniform(-MAX_BEARING, MAX_BEARING)
            xy = distance * np.array([math.cos(bearing), math.sin(bearing)])
            if not table.contains(xy, radius + EDGE_MARGIN):
                continue
            if all(_apart(xy - s.xy, radius + s.radius + CLEARANCE) for s in spots):
                spots.append(Spot(xy=xy, radius=radius, yaw=float(rng.uniform(-math.pi, math.pi))))
                break
        else:
            return None
    return spots


def _apart(offset: np.ndarray, gap: float) -> bool:
    """Whether a 2-vector is at least `gap` long (the Euclidean norm as numpy computes it)."""
    return math.sqrt(offset.dot(offset)) >= gap
