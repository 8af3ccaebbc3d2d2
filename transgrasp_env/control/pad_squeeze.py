"""What the finger pads squeeze: per pad and object, their net contact force along the pad's
face normal.

A pad squeezing a thin glass often touches two of its convex collision pieces at once (the
crease between two pieces of a stem): the pieces push the pad back and sideways, from two
sides, and the normal forces of those contacts add up to far more than the pad presses.
Summing the contacts' force vectors first and projecting on the pad's face normal counts
only what the pad squeezes — for one flat contact it is that contact's normal force.
Vectorised over `data.contact` so that it can run after every physics step.
"""

from __future__ import annotations

import mujoco
import numpy as np

PAD_FACE_AXIS = 1  # the pad boxes' thin axis (y) is their face normal, across the fingers


class PadSqueeze:
    """Squeeze (N) of pad geoms `pads` on the owners of other geoms (`geom_owner`: per
    geom, an owner index in [0, n_owners) or −1 for none)."""

    def __init__(self, model: mujoco.MjModel, pads: np.ndarray, geom_owner: np.ndarray,
                 n_owners: int) -> None:
        self.pads = np.asarray(pads, dtype=np.int64)
        self.pad_slot = np.full(model.ngeom, -1, dtype=np.int64)
        self.pad_slot[self.pads] = np.arange(len(self.pads))
        self.geom_owner = np.asarray(geom_owner, dtype=np.int64)
        if self.geom_owner.shape != (model.ngeom,):
            raise ValueError(f"geom_owner needs one entry per geom ({model.ngeom}), got "
                             f"{self.geom_owner.shape}")
        self.n_owners = int(n_owners)
        self._wrench = np.zeros(6)

    def at(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        """(n_owners, len(pads)) squeeze of each pad on each owner, N."""
        out = np.zeros((self.n_owners, len(self.pads)))
        if data.ncon == 0:
            return out
        geom = data.contact.geom
        slot = self.pad_slot[geom]
        owner = self.geom_owner[geom]
        first = (slot[:, 0] >= 0) & (owner[:, 1] >= 0)  # the pad is geom1
        second = (slot[:, 1] >= 0) & (owner[:, 0] >= 0)
        touching = np.flatnonzero(first | second)
        if len(touching) == 0:
            return out
        frames = data.contact.frame
        wrench = self._wrench
        for i in touching:
            if first[i]:  # the contact pushes geom2 (the object) along +normal
                pad, obj, sign = slot[i, 0], owner[i, 1], 1.0
            else:
                pad, obj, sign = slot[i, 1], owner[i, 0], -1.0
            mujoco.mj_contactForce(model, data, int(i), wrench)
            on_object = sign * (wrench[:3] @ frames[i].reshape(3, 3))  # world frame
            face_normal = data.geom_xmat[self.pads[pad]].reshape(3, 3)[:, PAD_FACE_AXIS]
            out[obj, pad] += on_object @ face_normal
        return np.abs(out)
