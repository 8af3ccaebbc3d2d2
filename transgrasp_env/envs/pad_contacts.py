"""What the finger pads press on: per object and pad, summed normal contact force.

Vectorised over `data.contact` so that it can run after every physics step at full speed;
only contacts between a pad and an object's geom reach `mj_contactForce`.
"""

from __future__ import annotations

import mujoco
import numpy as np

from transgrasp_env.control.gripper import PAD_SUFFIXES
from transgrasp_env.scene import Scene


class PadContacts:
    """Pad geoms of both grippers, and the scene's geom → object table."""

    SIDES = ("r_", "l_")

    def __init__(self, scene: Scene) -> None:
        model = scene.model
        self.pads = np.array([model.geom(side + suffix).id for side in self.SIDES
                              for suffix in PAD_SUFFIXES])
        self.pad_slot = np.full(model.ngeom, -1, dtype=np.int64)
        self.pad_slot[self.pads] = np.arange(len(self.pads))
        self.geom_object = np.asarray(scene.geom_object, dtype=np.int64)
        self.n_objects = len(scene.objects)
        self._wrench = np.zeros(6)

    def forces(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        """(n_objects, 4) normal force (N) of pads (r left, r right, l left, l right) on each
        object."""
        out = np.zeros((self.n_objects, len(self.pads)))
        if data.ncon == 0:
            return out
        geom = data.contact.geom
        slot = self.pad_slot[geom]
        owner = self.geom_object[geom]
        first = (slot[:, 0] >= 0) & (owner[:, 1] >= 0)
        second = (slot[:, 1] >= 0) & (owner[:, 0] >= 0)
        for i in np.flatnonzero(first | second):
            pad, obj = (slot[i, 0], owner[i, 1]) if first[i] else (slot[i, 1], owner[i, 0])
            mujoco.mj_contactForce(model, data, int(i), self._wrench)
            out[obj, pad] += self._wrench[0]
        return out
