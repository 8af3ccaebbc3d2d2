"""The observation's poses in the robot's base frame, from MuJoCo's world poses in one pass.

Each env step reports the tool frame, the head camera (optical convention) and every
object in the base frame; built with numpy, those are a dozen small-array calls whose
overhead, not arithmetic, costs tens of µs a step.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def _to_base(base_pos, base_mat, pos, mat, column_signs, out):
    """out = T_base⁻¹ · (pos, mat with its columns scaled by `column_signs`)."""
    for i in range(3):
        translation = 0.0
        for k in range(3):
            translation += base_mat[3 * k + i] * (pos[k] - base_pos[k])
        for j in range(3):
            total = 0.0
            for k in range(3):
                total += base_mat[3 * k + i] * mat[3 * k + j]
            out[i, j] = total * column_signs[j]
        out[i, 3] = translation
    out[3, 0] = out[3, 1] = out[3, 2] = 0.0
    out[3, 3] = 1.0


@njit(cache=True, nogil=True)
def poses_in_base(xpos, xmat, base, site_pos, site_mat, camera_pos, camera_mat, optical_signs,
                  bodies):
    """(tool 4×4, camera 4×4 optical frame, objects N×4×4) in the frame of body `base`."""
    base_pos, base_mat = xpos[base], xmat[base]
    ones = np.ones(3)
    tool = np.empty((4, 4))
    _to_base(base_pos, base_mat, site_pos, site_mat, ones, tool)
    camera = np.empty((4, 4))
    _to_base(base_pos, base_mat, camera_pos, camera_mat, optical_signs, camera)
    objects = np.empty((len(bodies), 4, 4))
    for n in range(len(bodies)):
        _to_base(base_pos, base_mat, xpos[bodies[n]], xmat[bodies[n]], ones, objects[n])
    return tool, camera, objects
