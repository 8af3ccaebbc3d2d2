"""Pre-grasp → approach → close → lift → hold: the ROS manipulation pipeline's stages.

`GraspSequence.update` is called once per control step and writes the position targets
(torso, arm, gripper) into `data.ctrl`; `GraspSequence.monitor` is called after every
physics step and watches the glass. Each stage has its own success test and timeout and a
failure says why: unreachable or blocked (the planner's verdicts, before anything moves),
collision, missed, slipped or broke. The sequence keeps no
state of the environment beyond its stage and its commanded arm configuration.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import mujoco
import numpy as np

from transgrasp_env.control.grasp_planner import (GraspPlan, PlanFailure, executor_plan,
                                                  other_objects, plan_grasp)
from transgrasp_env.control.grasp_success import evaluate
from transgrasp_env.control.gripper import Gripper
from transgrasp_env.control.ik import ArmIK
from transgrasp_env.objects import Grasp
from transgrasp_env.poses import body_pose, pose_error, site_pose
from transgrasp_env.pr2.names import BASE_BODY, Side, tool_frame
from transgrasp_env.scene import Scene

SQUEEZE = 15.0  # N: the gripper's max effort when closing on glass
CLOSE_SPEED = 0.08  # m/s of pad travel: slow enough that the first pad to touch does not knock
REACHED_POSITION = 0.005  # m and ...
REACHED_ORIENTATION = np.radians(3.0)  # ... rad: a stage's pose counts as reached
OPEN_SLACK = 0.003  # m: the gripper counts as open this short of its opening
KNOCKED_TILT = np.radians(15.0)
KNOCKED_SHIFT = 0.03  # m


def knocked(start_xy: np.ndarray, xy: np.ndarray, cos_tilt: np.ndarray) -> np.ndarray:
    """Whether objects are knocked over: tilted beyond `KNOCKED_TILT` (`cos_tilt`: the z
    axis's upward component) or moved beyond `KNOCKED_SHIFT` across the table from
    `start_xy`; (..., 2), (..., 2), (...) in, (...) bool out."""
    shift = np.linalg.norm(np.asarray(xy) - np.asarray(start_xy), axis=-1)
    return (np.asarray(cos_tilt) < np.cos(KNOCKED_TILT)) | (shift > KNOCKED_SHIFT)


class Stage(Enum):
    PRE_GRASP = "pre_grasp"
    APPROACH = "approach"
    CLOSE = "close"
    LIFT = "lift"
    HOLD = "hold"
    SUCCEEDED = "succeeded"
    FAILED = "failed"


STAGE_TIMEOUTS = {Stage.PRE_GRASP: 2.0, Stage.APPROACH: 1.5, Stage.CLOSE: 2.0,
                  Stage.LIFT: 1.5, Stage.HOLD: 1.0}  # s beyond the planned motion


@dataclass
class GraspOutcome:
    """How a grasp went: success, or the stage it failed in and why."""

    target: str
    attempted: bool = False  # the planner found a reachable, clear grasp and the arm moved
    success: bool = False
    stage: Stage = Stage.PRE_GRASP
    reason: str = ""
    detail: str = ""
    broken: bool = False
    peak_squeeze: float = 0.0  # N, the most either pad pressed on the target
    knocked_over: list[str] = field(default_factory=list)
    duration: float = 0.0  # s of simulated time


class GraspSequence:
    """Grasps one object of a scene with one arm, from a plan made at the start."""

    def __init__(self, scene: Scene, target: str, side: Side = "right",
                 control_dt: float = 0.04, squeeze: float = SQUEEZE,
                 grasp_pose: np.ndarray | None = None, opening: float | None = None) -> None:
        """`grasp_pose` (world 4×4 tool frame) and `opening` (m) impose the grasp instead of
        choosing one of the target's taught grasps."""
        self.scene = scene
        self.placed = scene.object(target)
        self.side = side
        self._imposed = (None if grasp_pose is None else
                         (np.asarray(grasp_pose, dtype=float), opening))
        self.ik: ArmIK | None = None  # made at the start, around the objects as they stand
        self.gripper = Gripper(scene.model, side)
        self.control_dt = control_dt
        self.squeeze = min(squeeze, 0.5 * self.placed.definition.break_force)
        self.site = scene.model.site(tool_frame(side)).id
        self.body = scene.model.body(target).id
        self._actuators: np.ndarray | None = None
        self.plan: GraspPlan | PlanFailure | None = None
        self.outcome = GraspOutcome(target=target)
        self._q_command: np.ndarray | None = None
        self._trajectory: tuple[np.ndarray, ...] = ()
        self._stage_time = 0.0
        self._start: dict[str, np.ndarray] = {}

    @property
    def done(self) -> bool:
        return self.outcome.stage in (Stage.SUCCEEDED, Stage.FAILED)

    def _fail(self, reason: str, detail: str) -> None:
        self.outcome.success = False
        self.outcome.reason, self.outcome.detail = reason, detail
        self.outcome.stage = Stage.FAILED

    def _begin(self, data: mujoco.MjData) -> None:
        model = self.scene.model
        table = self.scene.table
        base = body_pose(data, model.body(BASE_BODY).id)
        if self._imposed is None:  # planned here, around the objects where they stand
            others = other_objects(data, self.scene.objects, self.placed.name)
            self.ik = ArmIK(self.side, table, others, self.control_dt, base)
            q_start = self.ik.from_robot(data.qpos)
            self.plan = plan_grasp(self.ik, q_start, self.placed, body_pose(data, self.body),
                                   others)
        else:  # a commanded grasp knows the table and nothing else of the world
            pose, opening = self._imposed
            self.ik = ArmIK(self.side, table, (), self.control_dt, base)
            q_start = self.ik.from_robot(data.qpos)
            opening = self.gripper.max_opening if opening is None else opening
            grasp = Grasp(name="commanded", height=float(pose[2, 3] - table.height),
                          opening=min(opening, self.gripper.max_opening))
            self.plan = (executor_plan(self.ik, q_start, self.placed.name, grasp, pose)
                         or PlanFailure(self.placed.name, "unreachable",
                                        "the IK misses the commanded grasp by more than 1 mm / 1°"))
        self._actuators = np.array([model.actuator(j.removesuffix("_joint")).id
                                    for j in self.ik.joints])
        self._start = {o.name: data.body(o.name).xpos.copy() for o in self.scene.objects}
        self._q_command = q_start
        if isinstance(self.plan, PlanFailure):
            self._fail(self.plan.reason, self.plan.detail)
            return
        self.outcome.attempted = True
        self._trajectory = self.plan.transit
        self.gripper.command(model, data, 0.0)  # closed on the way over, as the IK sees it

    def _enter(self, stage: Stage, data: mujoco.MjData) -> None:
        self.outcome.stage = stage
        self._stage_time = 0.0
        self._trajectory = {Stage.APPROACH: self.plan.approach, Stage.LIFT: self.plan.lift_path,
                            Stage.HOLD: self.plan.lift_path[-1:]}.get(stage, ())

    def _timeout(self, stage: Stage) -> float:
        """A stage's time limit: its own margin beyond the time its motion is planned to take."""
        return STAGE_TIMEOUTS[stage] + len(self._trajectory) * self.control_dt

    def update(self, data: mujoco.MjData) -> None:
        """One control step: advance the stage, write the torso/arm/gripper targets."""
        if self.plan is None:
            self._begin(data)
        if self.done:
            return
        stage = self.outcome.stage
        self._stage_time += self.control_dt
        self.outcome.duration += self.control_dt
        if self._stage_time > self._timeout(stage):
            reason = {Stage.PRE_GRASP: "collision", Stage.APPROACH: "collision",
                      Stage.CLOSE: "missed", Stage.LIFT: "slipped", Stage.HOLD: "slipped"}[stage]
            if stage is not Stage.HOLD:
                self._fail(reason, f"{stage.value} did not finish in {self._timeout(stage):.1f} s")
                return
        if stage is Stage.PRE_GRASP and self._stage_time >= \
                (len(self._trajectory) - self.plan.descent) * self.control_dt:
            self.gripper.command(self.scene.model, data, self.plan.grasp.opening)  # way down
        if stage is Stage.CLOSE:  # pads close at a steady speed, force-limited once blocked
            opening = max(self.plan.grasp.opening - CLOSE_SPEED * self._stage_time, 0.0)
            self.gripper.command(self.scene.model, data, opening, self.squeeze)
        if self._trajectory:
            step = min(round(self._stage_time / self.control_dt) - 1, len(self._trajectory) - 1)
            self._q_command = self._trajectory[max(step, 0)]
            data.ctrl[self._actuators] = self._q_command
        self._check_progress(data, stage)

    def _check_progress(self, data: mujoco.MjData, stage: Stage) -> None:
        model = self.scene.model
        if stage in (Stage.PRE_GRASP, Stage.APPROACH, Stage.LIFT):
            goal = {Stage.PRE_GRASP: self.plan.pre_grasp, Stage.APPROACH: self.plan.grasp_pose,
                    Stage.LIFT: self.plan.lift}[stage]
            position, orientation = pose_error(site_pose(data, self.site), goal)
            walked = self._stage_time >= len(self._trajectory) * self.control_dt
            if stage is Stage.PRE_GRASP:  # in with the gripper open
                walked &= self.gripper.opening(data) >= self.plan.grasp.opening - OPEN_SLACK
            if walked and position <= REACHED_POSITION and orientation <= REACHED_ORIENTATION:
                self._enter({Stage.PRE_GRASP: Stage.APPROACH, Stage.APPROACH: Stage.CLOSE,
                             Stage.LIFT: Stage.HOLD}[stage], data)
        elif stage is Stage.CLOSE:
            finger_speed = abs(data.qvel[model.jnt_dofadr[model.joint(
                model.actuator_trnid[self.gripper.actuator, 0]).id]])
            closing_time = self.plan.grasp.opening / CLOSE_SPEED
            if self._stage_time > min(0.3, closing_time) and finger_speed < 0.02:
                forces = self.gripper.pad_forces(model, data, self.body)
                if np.all(forces > 0.5):
                    self._enter(Stage.LIFT, data)
                else:
                    self._fail("missed", f"the fingers closed on nothing (pad forces {forces} N)")
        elif stage is Stage.HOLD and self._stage_time >= STAGE_TIMEOUTS[Stage.HOLD]:
            self._finish(data)

    def _finish(self, data: mujoco.MjData) -> None:
        model = self.scene.model
        height = data.body(self.body).xpos[2] - self.scene.table.height
        grasp = evaluate(height, self.gripper.pad_forces(model, data, self.body),
                         self.outcome.broken)
        over = []
        for placed in self.scene.objects:
            if placed.name == self.placed.name:
                continue
            body = data.body(placed.name)
            if knocked(self._start[placed.name][:2], body.xpos[:2], body.xmat[8]):
                over.append(placed.name)
        self.outcome.knocked_over = over
        if not (grasp.lifted and grasp.held):
            self._fail("slipped", f"object {height:.3f} m above the table, between the fingers: "
                                  f"{grasp.held}")
        elif over:
            self._fail("collision", f"knocked over {', '.join(over)}")
        else:
            self.outcome.success = True
            self.outcome.stage = Stage.SUCCEEDED

    def monitor(self, data: mujoco.MjData) -> None:
        """After each physics step: a squeeze beyond the glass's break force breaks it."""
        if self.outcome.stage not in (Stage.CLOSE, Stage.LIFT, Stage.HOLD, Stage.APPROACH):
            return
        forces = self.gripper.pad_forces(self.scene.model, data, self.body)
        peak = float(forces.max())
        self.outcome.peak_squeeze = max(self.outcome.peak_squeeze, peak)
        if peak > self.placed.definition.break_force and not self.outcome.broken:
            self.outcome.broken = True
            self._fail("broke", f"squeezed with {peak:.1f} N, the glass breaks at "
                                f"{self.placed.definition.break_force:.0f} N")


def run_grasp(scene: Scene, data: mujoco.MjData, target: str, side: Side = "right",
              control_dt: float = 0.04, on_control_step=None, grasp_pose: np.ndarray | None = None,
              opening: float | None = None) -> GraspOutcome:
    """Runs a whole grasp sequence in `data`; `on_control_step(data)` e.g. records video.

    Without `grasp_pose` the target's taught grasps are planned; with it (world 4×4 tool
    frame, and `opening` in m) that grasp is executed."""
    model = scene.model
    substeps = max(1, round(control_dt / model.opt.timestep))
    sequence = GraspSequence(scene, target, side, control_dt, grasp_pose=grasp_pose,
                             opening=opening)
    while not sequence.done:
        sequence.update(data)
        for _ in range(substeps):
            mujoco.mj_step(model, data)
            sequence.monitor(data)
        if on_control_step is not None:
            on_control_step(data)
    return sequence.outcome
