"""The env's control modes: each owns its action space and what one action does.

A mode acts on a `Simulation` (the env): the compiled scene, its `MjData`, the target and
the one call that advances physics by a control step. `ee_delta` and `joint_pos` write
actuator targets and advance one control step; `grasp_pose` runs a whole grasp sequence.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import asdict
from typing import Any, ClassVar, Protocol

import mujoco
import numpy as np
from gymnasium import spaces

from transgrasp_env.control import ArmIK, GraspSequence, Gripper
from transgrasp_env.envs.grasp_action import grasp_pose_from_action
from transgrasp_env.poses import site_pose
from transgrasp_env.pr2.model import bare_pr2
from transgrasp_env.pr2.names import TORSO_JOINT, Side, arm_joints, tool_frame
from transgrasp_env.scene import Scene

GRASP_POSITION_LOW = (0.0, -1.5, 0.0)  # m, base frame
GRASP_POSITION_HIGH = (2.0, 1.5, 2.0)


class Simulation(Protocol):
    """What a control mode needs of the env."""

    scene: Scene
    data: mujoco.MjData
    control_dt: float

    @property
    def target_name(self) -> str: ...

    def world_from_base(self) -> np.ndarray: ...

    def physics_step(self) -> None:
        """One physics step, with the glass watched for breaking."""

    def control_step_done(self) -> None:
        """After the physics steps of one control step (records a frame if asked)."""


class ControlMode(ABC):
    """One way of commanding the torso, one arm and its gripper."""

    name: ClassVar[str]

    def __init__(self, side: Side = "right") -> None:
        robot = bare_pr2()
        self.side = side
        self.joints = (TORSO_JOINT, *arm_joints(side))
        self.max_opening = Gripper(robot, side).max_opening
        self.action_space = self._action_space()
        self.extra_info: dict[str, Any] = {}  # what the last action adds to the env's info

    @abstractmethod
    def _action_space(self) -> spaces.Box: ...

    def begin(self, sim: Simulation) -> None:
        """A new episode starts (possibly in a new scene)."""
        model = sim.scene.model
        self.gripper = Gripper(model, self.side)
        self.actuators = np.array([model.actuator(j.removesuffix("_joint")).id
                                   for j in self.joints])
        self.site = model.site(tool_frame(self.side)).id
        self.substeps = max(1, round(sim.control_dt / model.opt.timestep))
        self.gripper.command(model, sim.data, self.max_opening)

    @abstractmethod
    def apply(self, action: np.ndarray, sim: Simulation) -> None:
        """Carries out one (checked, clipped) action."""

    def _advance(self, sim: Simulation, opening: float) -> None:
        self.gripper.command(sim.scene.model, sim.data, min(max(opening, 0.0), self.max_opening))
        for _ in range(self.substeps):
            sim.physics_step()
        sim.control_step_done()


class EndEffectorDelta(ControlMode):
    """`ee_delta`: move the tool frame's target by a small step; the mink IK follows it."""

    name = "ee_delta"
    POSITION_STEP = 0.01  # m of tool-frame target motion per unit of action
    ROTATION_STEP = 0.05  # rad per unit of action
    TARGET_LEAD = 0.05  # m: the target stays this close to the actual tool frame

    def _action_space(self) -> spaces.Box:
        return spaces.Box(-1.0, 1.0, (7,), np.float32)

    def begin(self, sim: Simulation) -> None:
        super().begin(sim)
        table = sim.scene.table
        if getattr(self, "ik", None) is None or self.ik.table != table:
            self.ik = ArmIK(self.side, table, dt=sim.control_dt)
        self.q_command = self.ik.from_robot(sim.data.qpos)
        self.target = site_pose(sim.data, self.site)

    def apply(self, action: np.ndarray, sim: Simulation) -> None:
        advance_target(self.target, action, sim.data.site_xpos[self.site], self.POSITION_STEP,
                       self.ROTATION_STEP, self.TARGET_LEAD)
        self.q_command = self.ik.step(self.q_command, self.target, move_torso=True)
        sim.data.ctrl[self.actuators] = self.q_command
        self._advance(sim, 0.5 * (action[6] + 1.0) * self.max_opening)


def advance_target(target: np.ndarray, action: np.ndarray, tool_position: np.ndarray,
                   position_step: float, rotation_step: float, lead: float) -> None:
    """Moves `target` (world 4×4, in place) by `action[:3]`·position_step (m, world axes) and
    rotates it by the rotation vector `action[3:6]`·rotation_step (rad, world axes); then, if
    its origin is over `lead` m from `tool_position`, pulls it back to that distance, so that
    a blocked arm does not wind the target up."""
    rotvec = np.asarray(action[3:6], dtype=float) * rotation_step
    angle = float(np.linalg.norm(rotvec))
    if angle >= 1e-12:
        quat, rotation = np.empty(4), np.empty(9)
        mujoco.mju_axisAngle2Quat(quat, rotvec / angle, angle)
        mujoco.mju_quat2Mat(rotation, quat)
        target[:3, :3] = rotation.reshape(3, 3) @ target[:3, :3]
    target[:3, 3] += np.asarray(action[:3], dtype=float) * position_step
    offset = target[:3, 3] - tool_position
    distance = float(np.linalg.norm(offset))
    if distance > lead:
        target[:3, 3] = tool_position + offset * (lead / distance)


class JointPositions(ControlMode):
    """`joint_pos`: position targets for the torso, the 7 arm joints and the gripper opening."""

    name = "joint_pos"

    def _action_space(self) -> spaces.Box:
        robot = bare_pr2()
        # the actuators' ranges: continuous joints (forearm and wrist roll) have their own
        ranges = np.array([robot.actuator_ctrlrange[robot.actuator(j.removesuffix("_joint")).id]
                           for j in self.joints])
        low = np.append(ranges[:, 0], 0.0)
        high = np.append(ranges[:, 1], self.max_opening)
        return spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)

    def apply(self, action: np.ndarray, sim: Simulation) -> None:
        sim.data.ctrl[self.actuators] = action[:8]
        self._advance(sim, float(action[8]))


class GraspPose(ControlMode):
    """`grasp_pose`: one grasp (tool pose in the base frame + opening), run start to end."""

    name = "grasp_pose"

    def _action_space(self) -> spaces.Box:
        low = np.array([*GRASP_POSITION_LOW, -np.pi, -np.pi, -np.pi, 0.0], np.float32)
        high = np.array([*GRASP_POSITION_HIGH, np.pi, np.pi, np.pi, self.max_opening], np.float32)
        return spaces.Box(low, high, dtype=np.float32)

    def apply(self, action: np.ndarray, sim: Simulation) -> None:
        pose_base, opening = grasp_pose_from_action(action)
        sequence = GraspSequence(sim.scene, sim.target_name, self.side, sim.control_dt,
                                 grasp_pose=sim.world_from_base() @ pose_base, opening=opening)
        while not sequence.done:
            sequence.update(sim.data)
            for _ in range(self.substeps):
                sim.physics_step()
                sequence.monitor(sim.data)
            sim.control_step_done()
        outcome = asdict(sequence.outcome)
        outcome["stage"] = sequence.outcome.stage.value
        self.extra_info = {"grasp": outcome}


CONTROL_MODES: dict[str, type[ControlMode]] = {
    mode.name: mode for mode in (EndEffectorDelta, JointPositions, GraspPose)}
