"""The PR2 gripper: opening ↔ finger angle, force-limited closing, and what the pads feel."""

from __future__ import annotations

import mujoco
import numpy as np

from transgrasp_env.control.pad_squeeze import PadSqueeze
from transgrasp_env.pr2.names import Side, gripper_actuator, gripper_finger_joint, side_prefix

FINGER_JOINT_SUFFIXES = ("gripper_l_finger_joint", "gripper_r_finger_joint",
                         "gripper_l_finger_tip_joint", "gripper_r_finger_tip_joint")
PAD_SUFFIXES = ("gripper_l_finger_tip_pad", "gripper_r_finger_tip_pad")


class Gripper:
    """One gripper of a model: its driven actuator, its pads, and its opening table.

    The command is the real PR2 gripper's: a position (here an opening in metres) and a
    maximum effort (here the squeeze force in newtons). The fingers close until they meet
    something, then push with at most that force — the actuator's force limit.
    """

    def __init__(self, model: mujoco.MjModel, side: Side = "right") -> None:
        prefix = f"{side_prefix(side)}_"
        self.model = model
        self.actuator = model.actuator(gripper_actuator(side)).id
        self.finger_qpos = model.joint(gripper_finger_joint(side)).qposadr[0]
        self.pads = np.array([model.geom(name).id for name in pad_geom_names(side)])
        self._angles, self._openings = self._opening_table(model, prefix)
        self._default_forcerange = model.actuator_forcerange[self.actuator].copy()
        self._last_command = (np.nan, np.nan)  # (opening, its finger angle): commands repeat
        self._squeeze: dict[int, PadSqueeze] = {}  # per body pressed on

    @staticmethod
    def _opening_table(model: mujoco.MjModel, prefix: str) -> tuple[np.ndarray, np.ndarray]:
        """Distance between the pads' inner faces over the finger angle, by forward kinematics."""
        data = mujoco.MjData(model)
        addresses = [model.joint(prefix + s).qposadr[0] for s in FINGER_JOINT_SUFFIXES]
        pads = [model.geom(prefix + s).id for s in PAD_SUFFIXES]
        low, high = model.joint(prefix + FINGER_JOINT_SUFFIXES[0]).range
        angles = np.linspace(low, high, 64)
        openings = []
        for angle in angles:
            data.qpos[addresses] = angle  # the joint equalities hold every finger joint equal
            mujoco.mj_kinematics(model, data)
            a, b = data.geom_xpos[pads[0]], data.geom_xpos[pads[1]]
            across = data.geom_xmat[pads[0]].reshape(3, 3)[:, 1]
            thickness = 2 * model.geom_size[pads[0], 1]
            openings.append(abs(float((a - b) @ across)) - thickness)
        return angles, np.maximum(np.array(openings), 0.0)

    @property
    def max_opening(self) -> float:
        return float(self._openings[-1])

    def angle_for(self, opening: float) -> float:
        """Finger angle (rad) that opens the pads `opening` metres apart."""
        if not 0.0 <= opening <= self.max_opening + 1e-9:
            raise ValueError(f"gripper opening must be within [0, {self.max_opening:.4f}] m, "
                             f"got {opening}")
        return float(np.interp(opening, self._openings, self._angles))

    def opening(self, data: mujoco.MjData) -> float:
        """Current distance between the pads (m)."""
        return float(np.interp(data.qpos[self.finger_qpos], self._angles, self._openings))

    def torque_for(self, squeeze: float, opening: float) -> float:
        """Finger-joint torque (Nm) that squeezes with `squeeze` N at `opening` (virtual work)."""
        rate = np.gradient(self._openings, self._angles)
        return float(squeeze * np.interp(opening, self._openings, rate))

    def command(self, model: mujoco.MjModel, data: mujoco.MjData, opening: float,
                max_squeeze: float | None = None) -> None:
        """Drives toward `opening`, pushing with at most `max_squeeze` N once blocked."""
        if opening != self._last_command[0]:
            self._last_command = (opening, self.angle_for(opening))
        data.ctrl[self.actuator] = self._last_command[1]
        if max_squeeze is None:
            model.actuator_forcerange[self.actuator] = self._default_forcerange
        else:
            torque = self.torque_for(max_squeeze, max(self.opening(data), 0.005))
            model.actuator_forcerange[self.actuator] = [-torque, torque]

    def pad_forces(self, model: mujoco.MjModel, data: mujoco.MjData, body: int
                   ) -> np.ndarray:
        """Squeeze (N) each pad exerts on `body`: (left, right) — see `PadSqueeze`."""
        squeeze = self._squeeze.get(body)
        if squeeze is None:
            owner = np.where(model.geom_bodyid == body, 0, -1)
            squeeze = self._squeeze[body] = PadSqueeze(model, self.pads, owner, 1)
        return squeeze.at(model, data)[0]


def pad_geom_names(side: Side = "right") -> tuple[str, str]:
    """The finger-pad geoms of one gripper: (left finger, right finger)."""
    return tuple(f"{side_prefix(side)}_{suffix}" for suffix in PAD_SUFFIXES)
