"""Lab lighting drawn from the seed: ceiling lamps whose reflections make glass highlights."""

from __future__ import annotations

import mujoco
import numpy as np


def add_lights(spec: mujoco.MjSpec, target: np.ndarray, rng: np.random.Generator) -> None:
    """Adds one to three lamps above and around `target` (the table centre).

    Lights cast no shadows: on a CPU renderer shadows cost about 8x per frame.
    """
    for i in range(int(rng.integers(1, 4))):
        offset = np.array([rng.uniform(-1.2, 0.8), rng.uniform(-1.2, 1.2), rng.uniform(1.2, 2.0)])
        position = target + offset
        direction = target - position
        diffuse = float(rng.uniform(0.35, 0.7))
        spec.worldbody.add_light(
            name=f"lamp_{i}", pos=position, dir=direction / np.linalg.norm(direction),
            type=mujoco.mjtLightType.mjLIGHT_SPOT, cutoff=float(rng.uniform(50, 80)),
            exponent=1.0, castshadow=False, diffuse=[diffuse] * 3,
            specular=[float(rng.uniform(0.5, 1.0))] * 3, ambient=[0.0] * 3)
