"""The lab table in front of the PR2: its size, and a top whose look the seed varies."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import mujoco
import numpy as np

from transgrasp_env.scene.contact import WORLD_CONTYPE, WORLD_CONAFFINITY

# Table tops a lab has: light laminate, grey epoxy resin, pale wood, white melamine.
TOP_COLOURS = np.array([[0.78, 0.74, 0.66], [0.45, 0.47, 0.48], [0.72, 0.58, 0.42],
                        [0.88, 0.88, 0.86], [0.60, 0.64, 0.60]])


NEAREST_FRONT = 0.2  # m: a front edge nearer the robot's start would cut into its base


@dataclass(frozen=True)
class Table:
    """A rectangular table in the robot's frame (x ahead, y left, metres).

    The front edge stands just beyond the PR2's base; the top is higher than the base, so
    the base may sit partly under it, as on the real robot.
    """

    height: float = 0.75
    front: float = 0.30
    depth: float = 1.2
    width: float = 1.4
    thickness: float = 0.03

    def __post_init__(self) -> None:
        for name in ("height", "depth", "width", "thickness"):
            if getattr(self, name) <= 0:
                raise ValueError(f"table {name} must be positive, got {getattr(self, name)}")
        if self.front < NEAREST_FRONT:
            raise ValueError(f"table front edge at x={self.front} m would cut into the PR2's base")

    @staticmethod
    def nearest_front_at(x: float) -> float:
        """A front edge at `x`, or as near the robot's start as a table's may be."""
        return max(float(x), NEAREST_FRONT)

    @property
    def centre(self) -> np.ndarray:
        return np.array([self.front + self.depth / 2, 0.0, self.height])

    def contains(self, xy: np.ndarray, margin: float) -> bool:
        """Whether a point of the top lies at least `margin` inside its edges."""
        x, y = xy
        return (self.front + margin <= x <= self.front + self.depth - margin
                and abs(y) <= self.width / 2 - margin)


@dataclass(frozen=True)
class TableLook:
    """A table top's look, as the seed draws it: colour, grain, gloss."""

    colour: np.ndarray
    grain: float  # share of texels marked (MuJoCo's random mark)
    mark_shade: float  # the marks' colour as a share of the top's
    specular: float
    shininess: float

    @staticmethod
    def draw(rng: np.random.Generator) -> "TableLook":
        colour = np.clip(TOP_COLOURS[rng.integers(len(TOP_COLOURS))] + rng.normal(0, 0.03, 3), 0, 1)
        return TableLook(colour=colour, grain=float(rng.uniform(0.02, 0.2)),
                         mark_shade=float(rng.uniform(0.8, 0.95)),
                         specular=float(rng.uniform(0.05, 0.3)),
                         shininess=float(rng.uniform(0.1, 0.5)))


TEXTURE_SIZE = 256  # texels a side; the top repeats the texture 3 x 3


@cache
def _grain_order() -> tuple[np.ndarray, np.ndarray]:
    """A fixed field of uniform draws, one a texel (the grain's pattern, the same for every
    table, as MuJoCo's builtin random marks are), sorted: its values and their texels."""
    field = np.random.default_rng(0).random(TEXTURE_SIZE * TEXTURE_SIZE)
    order = np.argsort(field, kind="stable")
    return field[order], order


def top_texture_pixels(look: TableLook) -> np.ndarray:
    """(TEXTURE_SIZE² · 3,) uint8 RGB texels of the top: its colour, with the texels whose
    grain draw falls below `look.grain` marked in the mark shade."""
    values, order = _grain_order()
    base = (255 * look.colour).astype(np.uint8)
    mark = (255 * np.clip(look.colour * look.mark_shade, 0, 1)).astype(np.uint8)
    texels = np.empty((len(order), 3), np.uint8)
    texels[:] = base
    texels[order[:int(np.searchsorted(values, look.grain))]] = mark
    return texels.ravel()


def add_top_texture(spec: mujoco.MjSpec, look: TableLook) -> None:
    """The top's texture for `look` (`top_texture_pixels`, which a pool writes per scene)."""
    texture = spec.add_texture(name="table_top", type=mujoco.mjtTexture.mjTEXTURE_2D,
                               width=TEXTURE_SIZE, height=TEXTURE_SIZE, nchannel=3)
    texture.data = top_texture_pixels(look).tobytes()


def add_table(spec: mujoco.MjSpec, table: Table, look: TableLook) -> None:
    """Adds the table (top and legs) to `spec`, with the top's `look`."""
    add_top_texture(spec, look)
    top = spec.add_material(name="table_top", rgba=[1, 1, 1, 1], specular=look.specular,
                            shininess=look.shininess)
    top.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "table_top"
    top.texrepeat = [3, 3]
    spec.add_material(name="table_leg", rgba=[0.3, 0.3, 0.32, 1])
    body = spec.worldbody.add_body(name="table", pos=table.centre)
    half = [table.depth / 2, table.width / 2, table.thickness / 2]
    body.add_geom(name="table_top", type=mujoco.mjtGeom.mjGEOM_BOX, size=half,
                  pos=[0, 0, -table.thickness / 2], material="table_top",
                  contype=WORLD_CONTYPE, conaffinity=WORLD_CONAFFINITY, friction=[0.6, 0.01, 0.001])
    leg_height = table.height - table.thickness
    for sx in (-1, 1):
        for sy in (-1, 1):
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.025, 0.025, leg_height / 2],
                          pos=[sx * (half[0] - 0.05), sy * (half[1] - 0.05),
                               -table.thickness - leg_height / 2],
                          material="table_leg", contype=WORLD_CONTYPE,
                          conaffinity=WORLD_CONAFFINITY, group=2)  # a driving base bumps them
