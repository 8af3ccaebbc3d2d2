"""Lab lighting drawn from the seed: ceiling lamps whose reflections make glass highlights."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

MAX_LAMPS = 3


@dataclass(frozen=True)
class Lamp:
    """A spot lamp above the table (world frame)."""

    position: np.ndarray
    direction: np.ndarray  # unit
    diffuse: float
    cutoff: float  # degrees
    specular: float


def draw_lamps(target: np.ndarray, rng: np.random.Generator) -> list[Lamp]:
    """One to `MAX_LAMPS` lamps above and around `target` (the table centre)."""
    lamps = []
    for _ in range(int(rng.integers(1, MAX_LAMPS + 1))):
        offset = np.array([rng.uniform(-1.2, 0.8), rng.uniform(-1.2, 1.2), rng.uniform(1.2, 2.0)])
        position = target + offset
        direction = target - position
        lamps.append(Lamp(position=position, direction=direction / np.linalg.norm(direction),
                          diffuse=float(rng.uniform(0.35, 0.7)), cutoff=float(rng.uniform(50, 80)),
                          specular=float(rng.uniform(0.5, 1.0))))
    return lamps


def add_lamp(spec: mujoco.MjSpec, index: int, lamp: Lamp) -> None:
    """Adds `lamp`. Lights cast no shadows: on a CPU renderer shadows cost about 8x a frame."""
    spec.worldbody.add_light(
        name=f"lamp_{index}", pos=lamp.position, dir=lamp.direction,
        type=mujoco.mjtLightType.mjLIGHT_SPOT, cutoff=lamp.cutoff, exponent=1.0,
        castshadow=False, diffuse=[lamp.diffuse] * 3, specular=[lamp.specular] * 3,
        ambient=[0.0] * 3)


def write_lamps(model: mujoco.MjModel, lamps: list[Lamp]) -> None:
    """Sets a compiled model's `lamp_0` … lights to `lamps`, switching the rest off."""
    for index in range(MAX_LAMPS):
        light = model.light(f"lamp_{index}")
        if index < len(lamps):
            lamp = lamps[index]
            light.active = 1
            light.pos, light.dir = lamp.position, lamp.direction
            light.diffuse, light.specular = [lamp.diffuse] * 3, [lamp.specular] * 3
            light.cutoff = lamp.cutoff
        else:
            light.active = 0
