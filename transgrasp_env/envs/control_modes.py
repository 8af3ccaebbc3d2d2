"""The env's control modes: each owns its action space and what one action does.

A mode acts on a `Simulation` (the env): the compiled scene, its `MjData`, the target and
the one call that advances physics by a control step. `ee_delta`, `base_ee_delta` and
`joint_pos` write actuator targets and advance one control step; `grasp_pose` runs a whole
grasp sequence, or, with base motion, first drives the base to where it can.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import asdict
from typing import Any, ClassVar, Protocol

import mujoco
import numpy as np
from gymnasium import spaces

from transgrasp_env.control import ArmIK, GraspSequence, Gripper, look_at
from transgrasp_env.control.base_drive import (MAX_ACCELERATION, MAX_SPEED, MAX_TURN_ACCELERATION,
                                               MAX_TURN_RATE, BaseDrive, continuing)
from transgrasp_env.control.base_planner import path_length
from transgrasp_env.control.grasp_planning import GraspPlanner
from transgrasp_env.grasp_action import grasp_pose_from_action
from transgrasp_env.objects import Grasp
from transgrasp_env.poses import body_pose, site_pose
from transgrasp_env.pr2.model import bare_pr2
from transgrasp_env.pr2.names import (BASE_BODY, BASE_JOINTS, HEAD_JOINTS, TORSO_JOINT, Side,
                                      arm_joints, tool_frame)
from transgrasp_env.scene import Scene

HEAD_TURN_TIME = 1.0  # s the head is given to turn onto the grasp after a drive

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

    def robot_touches_table(self) -> bool:
        """Whether any robot geom touches the table (top or legs) now."""

    def control_step_done(self) -> None:
        """After the physics steps of one control step (records a frame if asked)."""


class ControlMode(ABC):
    """One way of commanding the torso, one arm and its gripper."""

    name: ClassVar[str]

    def __init__(self, side: Side = "right") -> None:
        robot = bare_pr2()
        if side not in ("right", "left"):
            raise ValueError(f"{self.name} moves one arm: arm must be 'right' or 'left', got "
                             f"{side!r}" + (" ('auto' is for grasp_pose)" if side == "auto" else ""))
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
        if getattr(self, "_ids_of", None) != (model, self.side):  # a new model or arm
            self._ids_of = (model, self.side)
            self.gripper = Gripper(model, self.side)
            self.actuators = np.array([model.actuator(j.removesuffix("_joint")).id
                                       for j in self.joints])
            self.site = model.site(tool_frame(self.side)).id
            self.substeps = max(1, round(sim.control_dt / model.opt.timestep))
            self.base_actuators = np.array([model.actuator(j.removesuffix("_joint")).id
                                            for j in BASE_JOINTS])
            self.head_actuators = np.array([model.actuator(j.removesuffix("_joint")).id
                                            for j in HEAD_JOINTS])
            self.base_body = model.body(BASE_BODY).id
            self.base_yaw_qpos = int(model.joint(BASE_JOINTS[2]).qposadr[0])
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


class BaseEndEffectorDelta(EndEffectorDelta):
    """`base_ee_delta`: drive the base (velocity in its own frame) and step the tool frame's
    target, held in the base frame so that it rides along with the base."""

    name = "base_ee_delta"

    def _action_space(self) -> spaces.Box:
        return spaces.Box(-1.0, 1.0, (10,), np.float32)

    def begin(self, sim: Simulation) -> None:
        super().begin(sim)
        self.base_command = sim.data.ctrl[self.base_actuators].copy()  # x, y, yaw (world)
        self.base_velocity = np.zeros(3)  # vx, vy (base frame), yaw rate
        self.target = np.linalg.inv(sim.world_from_base()) @ self.target  # base frame

    def apply(self, action: np.ndarray, sim: Simulation) -> None:
        dt, velocity = sim.control_dt, self.base_velocity
        # each velocity towards the commanded one within the acceleration limits (floats:
        # a step does this once, and numpy's per-call cost would be most of it)
        for axis, (top, change) in enumerate(((MAX_SPEED, MAX_ACCELERATION),
                                              (MAX_SPEED, MAX_ACCELERATION),
                                              (MAX_TURN_RATE, MAX_TURN_ACCELERATION))):
            wanted = float(action[axis]) * top
            velocity[axis] += min(max(wanted - velocity[axis], -change * dt), change * dt)
        speed = math.hypot(velocity[0], velocity[1])
        if speed > MAX_SPEED:
            velocity[:2] *= MAX_SPEED / speed
        c, s = math.cos(self.base_command[2]), math.sin(self.base_command[2])
        vx, vy, turn = velocity
        self.base_command += (dt * (c * vx - s * vy), dt * (s * vx + c * vy), dt * turn)
        sim.data.ctrl[self.base_actuators] = self.base_command
        world_from_base = sim.world_from_base()
        self.ik.set_base_pose(world_from_base)
        tool_in_base = (sim.data.site_xpos[self.site] - world_from_base[:3, 3]) @ \
            world_from_base[:3, :3]
        advance_target(self.target, action[3:], tool_in_base, self.POSITION_STEP,
                       self.ROTATION_STEP, self.TARGET_LEAD)
        self.q_command = self.ik.step(self.q_command, world_from_base @ self.target, True)
        sim.data.ctrl[self.actuators] = self.q_command
        self._advance(sim, 0.5 * (action[9] + 1.0) * self.max_opening)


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
    """`grasp_pose`: one grasp (tool pose in the base frame + opening), run start to end.

    `arm="auto"` grasps with the arm that reaches it (nearest shoulder first). With
    `base_motion`, a grasp no arm reaches from where the base stands drives the base to
    the nearest stand (in travel) along the table from which one does, turns the head onto
    it and ends the step there: the next action, from the new view, grasps."""

    name = "grasp_pose"

    def __init__(self, side: str = "right", base_motion: bool = False) -> None:
        self.arm, self.base_motion = side, bool(base_motion)
        super().__init__("right" if side == "auto" else side)

    def _action_space(self) -> spaces.Box:
        low = np.array([*GRASP_POSITION_LOW, -np.pi, -np.pi, -np.pi, 0.0], np.float32)
        high = np.array([*GRASP_POSITION_HIGH, np.pi, np.pi, np.pi, self.max_opening], np.float32)
        return spaces.Box(low, high, dtype=np.float32)

    def apply(self, action: np.ndarray, sim: Simulation) -> None:
        pose_base, opening = grasp_pose_from_action(action)
        pose = sim.world_from_base() @ pose_base
        if self.arm == "auto" or self.base_motion:
            grasp = Grasp(name="commanded", height=float(pose[2, 3] - sim.scene.table.height),
                          opening=min(opening, self.max_opening))
            planner = GraspPlanner(sim.scene.table, self.arm, self.base_motion)
            choice = planner.execution(sim.world_from_base(), sim.data.qpos, grasp, pose,
                                       sim.target_name)
            if choice is not None:
                self._use_arm(choice.side, sim)
                if choice.stand is not None:
                    self.extra_info = {"grasp": _not_attempted(sim.target_name, "drove", (
                        f"drove {path_length(list(choice.path)):.2f} m to the table's "
                        f"{choice.stand.edge} edge; grasp again from there")),
                                       "drive": self._drive(choice.path, pose[:3, 3], sim)}
                    return
        sequence = GraspSequence(sim.scene, sim.target_name, self.side, sim.control_dt,
                                 grasp_pose=pose, opening=opening)
        while not sequence.done:
            sequence.update(sim.data)
            for _ in range(self.substeps):
                sim.physics_step()
                sequence.monitor(sim.data)
            sim.control_step_done()
        outcome = asdict(sequence.outcome)
        outcome["stage"] = sequence.outcome.stage.value
        outcome["arm"] = self.side
        self.extra_info = {"grasp": outcome}

    def begin(self, sim: Simulation) -> None:
        self.side = "right" if self.arm == "auto" else self.arm  # each episode starts so
        self.joints = (TORSO_JOINT, *arm_joints(self.side))
        super().begin(sim)

    def _use_arm(self, side: Side, sim: Simulation) -> None:
        if side != self.side:
            self.side = side
            self.joints = (TORSO_JOINT, *arm_joints(side))
            model = sim.scene.model
            self.gripper = Gripper(model, side)
            self.actuators = np.array([model.actuator(j.removesuffix("_joint")).id
                                       for j in self.joints])
            self.site = model.site(tool_frame(side)).id
            self._ids_of = (model, side)

    def _drive(self, path, look_point: np.ndarray, sim: Simulation) -> dict:
        """Drives the base along `path`, then turns the head onto `look_point`; counts the
        control steps on which the robot touched the table."""
        model, data = sim.scene.model, sim.data
        drive = BaseDrive(continuing(list(path), float(data.qpos[self.base_yaw_qpos])))
        steps = int(np.ceil(drive.duration / sim.control_dt))
        touching, head = 0, None
        for k in range(1, steps + 1 + int(np.ceil(HEAD_TURN_TIME / sim.control_dt))):
            data.ctrl[self.base_actuators] = drive.at(k * sim.control_dt)
            if k > steps and head is None:
                head = look_at(model, data, look_point)
                data.ctrl[self.head_actuators] = head
            touched = False
            for _ in range(self.substeps):
                sim.physics_step()
                touched = touched or sim.robot_touches_table()
            touching += touched
            sim.control_step_done()
        end = body_pose(data, self.base_body)
        return {"path": [list(p) for p in path], "duration": round(steps * sim.control_dt, 3),
                "table_contact_steps": int(touching),
                "base_pose": end}


def _not_attempted(target: str, reason: str, detail: str) -> dict:
    return {"target": target, "attempted": False, "success": False, "stage": "drove",
            "reason": reason, "detail": detail, "broken": False, "peak_squeeze": 0.0,
            "knocked_over": [], "duration": 0.0, "arm": ""}


CONTROL_MODES: dict[str, type[ControlMode]] = {
    mode.name: mode for mode in (EndEffectorDelta, BaseEndEffectorDelta, JointPositions,
                                 GraspPose)}
