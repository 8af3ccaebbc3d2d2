"""The `ee_delta` action's tool-frame target: moved by each action, kept near the tool.

It runs every control step, where a dozen numpy calls on 3-vectors would cost more than
the arithmetic: one compiled pass updates the 4×4 target in place.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def advance_target(target, action, tool_position, position_step, rotation_step, lead):
    """Moves `target` (world 4×4, in place) by `action[:3]`·position_step (m, world axes) and
    rotates it by the rotation vector `action[3:6]`·rotation_step (rad, world axes); then,
    if its origin is over `lead` m from `tool_position`, pulls it back to that distance, so
    that a blocked arm does not wind the target up."""
    x, y, z = action[3] * rotation_step, action[4] * rotation_step, action[5] * rotation_step
    angle = np.sqrt(x * x + y * y + z * z)
    if angle >= 1e-12:  # Rodrigues
        x, y, z = x / angle, y / angle, z / angle
        s, c = np.sin(angle), np.cos(angle)
        t = 1.0 - c
        R = np.array([[c + x * x * t, x * y * t - z * s, x * z * t + y * s],
                      [y * x * t + z * s, c + y * y * t, y * z * t - x * s],
                      [z * x * t - y * s, z * y * t + x * s, c + z * z * t]])
        rotated = np.zeros((3, 3))
        for i in range(3):
            for j in range(3):
                for k in range(3):
                    rotated[i, j] += R[i, k] * target[k, j]
        target[:3, :3] = rotated
    squared = 0.0
    for i in range(3):
        target[i, 3] += action[i] * position_step
        squared += (target[i, 3] - tool_position[i]) ** 2
    distance = np.sqrt(squared)
    if distance > lead:
        for i in range(3):
            target[i, 3] = tool_position[i] + (target[i, 3] - tool_position[i]) * (lead / distance)
