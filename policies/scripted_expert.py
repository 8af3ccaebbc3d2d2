"""The scripted expert: the `grasp_pose` executor's grasp, one 40 ms control step at a time.

An oracle (privileged: it plans from the true object poses in `info`, as
`OracleGraspPolicy` does). It takes the planner's motion — over and down onto the
pre-grasp, in to the grasp, close, up — and walks it as low-level actions: the tool
frame's pose of each planned control step as `ee_delta` / `base_ee_delta` actions (the
base held still), or the planned joint configurations as `joint_pos` actions. Each stage
waits, as the executor's does, until the arm has got there. It exists to make
demonstrations (`transgrasp demos`) and to be the upper bound of low-level policies.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np
from scipy.spatial.transform import Rotation

from policies.oracle import OracleGraspPolicy
from transgrasp_env.control import ArmIK, GraspPlan, Gripper
from transgrasp_env.control.grasp_sequence import (CLOSE_SPEED, OPEN_SLACK, REACHED_ORIENTATION,
                                                   REACHED_POSITION, STAGE_TIMEOUTS, Stage)
from transgrasp_env.envs.control_modes import EndEffectorDelta, advance_target
from transgrasp_env.envs.pr2_glass_grasp_v0 import CONTROL_DT
from transgrasp_env.poses import pose_error
from transgrasp_env.pr2.model import bare_pr2
from transgrasp_env.scene import Table

EXPERT_CONTROL_MODES = ("ee_delta", "base_ee_delta", "joint_pos")
MIN_CLOSE_TIME = 0.3  # s the fingers close for at least (as the executor's close stage)
SQUEEZE_DEPTH = 0.006  # m the closing command is held inside where the pads stopped: the
# gripper's position servo then squeezes with ≈ 8 N (the executor's effort limit holds its
# squeeze under 15 N; ee_delta's gripper has only the actuator's 6 N·m, ≈ 35 N)
SPEEDUP = {"transit": 0, "approach": 1, "lift": 2}  # planned control steps walked per step at
# most (0: no limit), as far as one action moves the target along the path: the executor's
# grasp takes ≈ 16 s; the approach keeps its pace (faster, the lagging arm knocks the glass
# over), the lift goes at twice it
JOINT_TRANSIT_STRIDE = 2  # joint_pos has no target to follow: twice the planned pace
SQUEEZE_TIME = 0.2  # s the pads squeeze before the lift
SETTLED_TRAVEL = 0.0005  # m a step: the arm has stopped
PRE_GRASP_REACHED = 0.01  # m: the arm settles a few mm short of the pre-grasp, 10 cm out


class Phase(Enum):
    """Where the expert is in its grasp: the executor's stages, and `gave_up` (no plan)."""

    TRANSIT = "transit"
    PRE_GRASP = "pre_grasp"
    APPROACH = "approach"
    CLOSE = "close"
    LIFT = "lift"
    HOLD = "hold"
    GAVE_UP = "gave_up"


@dataclass(frozen=True)
class _Step:
    pose: np.ndarray  # world 4×4 tool frame the step aims for
    q: np.ndarray  # the IK's 8 joints (torso, arm) there
    opening: float  # m, gripper command


class ScriptedExpert:
    """Maps (observation, info) of a `state` env in `control_mode` to one control step.

    `arm` must be the env's ("right" or "left"); `table` the scene's (the env's default).
    Call `reset()` at each new episode (it plans on the first call after). `phase` says
    where it is; `plan` holds the `GraspPlan` (or the `PlanFailure` that made it give up).
    """

    def __init__(self, control_mode: str = "ee_delta", arm: str = "right",
                 table: Table = Table()) -> None:
        if control_mode not in EXPERT_CONTROL_MODES:
            raise ValueError(f"the scripted expert acts in {EXPERT_CONTROL_MODES}, got "
                             f"{control_mode!r} (grasp_pose has OracleGraspPolicy)")
        if arm not in ("right", "left"):
            raise ValueError(f"the scripted expert moves one arm: 'right' or 'left', got {arm!r}")
        self.control_mode, self.arm, self.table = control_mode, arm, table
        self.oracle = OracleGraspPolicy(table, arm)
        self.max_opening = Gripper(bare_pr2(), arm).max_opening
        self._ik: ArmIK | None = None
        self.reset()

    def reset(self) -> None:
        """Forget the episode: the next call plans anew."""
        self.plan = None
        self.phase = Phase.TRANSIT
        self._steps: dict[Phase, list[_Step]] = {}
        self._index = 0  # steps walked in the current phase
        self._time = 0.0  # s in the current phase
        self._target: np.ndarray | None = None  # the env's ee_delta target, as it moves it
        self._gripped_at = 0.0  # s into the close stage the pads were blocked
        self._last_tool: np.ndarray | None = None  # world tool position a step ago
        self._settled = False
        self._sent: np.ndarray | None = None  # world tool pose the last action aimed for
        self._grip = np.nan  # m: the closing command once the pads are on the glass
        self._advanced_from: tuple[np.ndarray, np.ndarray] | None = None  # (target, tool)

    def __call__(self, observation: dict, info: dict) -> np.ndarray:
        if self.plan is None:
            self._begin(observation, info)
        if self.phase is Phase.GAVE_UP:
            self._advanced_from = None
            return self._hold(observation)
        step = self._next(observation)
        return self._action(step, observation)

    # ---------------------------------------------------------------- planning
    def _begin(self, observation: dict, info: dict) -> None:
        self.oracle(observation, info)
        self.plan = self.oracle.last_plan
        world_from_base = np.asarray(observation["base_pose"], float)
        if self._ik is None:
            self._ik = ArmIK(self.arm, self.table, (), CONTROL_DT, world_from_base)
        else:
            self._ik.set_base_pose(world_from_base)
        if not isinstance(self.plan, GraspPlan):
            self.phase = Phase.GAVE_UP
            return
        plan, opening = self.plan, self.plan.grasp.opening
        open_from = len(plan.transit) - plan.descent  # the gripper opens on the way down
        self._steps = {
            Phase.TRANSIT: [self._step(q, 0.0 if i < open_from else opening)
                            for i, q in enumerate(plan.transit)],
            Phase.APPROACH: [self._step(q, opening) for q in plan.approach],
            Phase.LIFT: [self._step(q, np.nan) for q in plan.lift_path],  # the grip held
        }
        if self.control_mode == "ee_delta":  # the env's target starts at the tool frame
            self._target = self._tool(observation)
        elif self.control_mode == "base_ee_delta":  # ... held in the base frame
            self._target = np.array(observation["tool_pose"], float)

    def _step(self, q: np.ndarray, opening: float) -> _Step:
        return _Step(self._ik.tool_pose(q), np.array(q, float), opening)

    # ---------------------------------------------------------------- stages
    def _enter(self, phase: Phase) -> None:
        self.phase, self._index, self._time = phase, 0, 0.0

    def _next(self, observation: dict) -> _Step:
        """The step to aim for now, advancing the phase as the executor's stages do."""
        plan = self.plan
        opening_now = float(observation["gripper_opening"][0])
        tool = self._tool(observation)
        # the arm stopped within a centimetre of where it is sent (it settles a few mm short)
        self._settled = (self._last_tool is not None and
                         np.linalg.norm(tool[:3, 3] - self._last_tool) < SETTLED_TRAVEL and
                         np.linalg.norm(tool[:3, 3] - self._target_position()) < PRE_GRASP_REACHED)
        self._last_tool = tool[:3, 3]
        self._time += CONTROL_DT
        if self.phase in (Phase.TRANSIT, Phase.APPROACH, Phase.LIFT):
            steps = self._steps[self.phase]
            if self._index < len(steps):
                self._index += 1
                stride = SPEEDUP[self.phase.value] or \
                    (JOINT_TRANSIT_STRIDE if self.control_mode == "joint_pos" else 0)
                while self._index < len(steps) and (not stride or self._index % stride) and \
                        self._in_one_step(steps[self._index].pose, observation):
                    self._index += 1  # on along the path, as far as the target can follow
                return steps[self._index - 1]
            self._enter({Phase.TRANSIT: Phase.PRE_GRASP, Phase.APPROACH: Phase.CLOSE,
                         Phase.LIFT: Phase.HOLD}[self.phase])
        if self.phase is Phase.PRE_GRASP:
            last = self._steps[Phase.TRANSIT][-1]
            opened = opening_now >= plan.grasp.opening - OPEN_SLACK
            if (opened and self._reached(observation, plan.pre_grasp, PRE_GRASP_REACHED)) or \
                    self._time > STAGE_TIMEOUTS[Stage.PRE_GRASP]:
                self._enter(Phase.APPROACH)
                return self._next_walked(observation)
            return last
        if self.phase is Phase.CLOSE:
            last = self._steps[Phase.APPROACH][-1]
            if self._index == 0 and self._time < STAGE_TIMEOUTS[Stage.APPROACH] and not (
                    self._reached(observation, plan.grasp_pose) or self._settled):
                return last  # in to the grasp first
            if self._index == 0:  # closing from now (the reach is not looked at again)
                self._index, self._time = 1, CONTROL_DT
            closing = self._time
            command = max(plan.grasp.opening - CLOSE_SPEED * closing, 0.0)
            if np.isnan(self._grip) and command < opening_now - SQUEEZE_DEPTH:
                self._grip, self._gripped_at = opening_now - SQUEEZE_DEPTH, closing  # blocked
            if not np.isnan(self._grip):
                command = self._grip
            squeezed = not np.isnan(self._grip) and closing - self._gripped_at >= SQUEEZE_TIME
            missed = command == 0.0 and closing > plan.grasp.opening / CLOSE_SPEED + MIN_CLOSE_TIME
            if squeezed or missed or closing > STAGE_TIMEOUTS[Stage.CLOSE]:
                self._grip = command
                self._enter(Phase.LIFT)
                return self._next_walked(observation)
            return _Step(last.pose, last.q, command)
        return self._steps[Phase.LIFT][-1] if self._steps[Phase.LIFT] else \
            self._steps[Phase.APPROACH][-1]

    def _next_walked(self, observation: dict) -> _Step:
        steps = self._steps[self.phase]
        if not steps:
            return self._next(observation)
        self._index = 1
        return steps[0]

    def _reached(self, observation: dict, goal: np.ndarray, within: float = REACHED_POSITION
                 ) -> bool:
        position, orientation = pose_error(self._tool(observation), goal)
        return position <= within and orientation <= REACHED_ORIENTATION

    def _target_position(self) -> np.ndarray:
        """World position the last action sent the tool frame to."""
        if self._sent is None:
            return np.full(3, np.inf)
        return self._sent[:3, 3]

    def _in_one_step(self, pose: np.ndarray, observation: dict) -> bool:
        """Whether one action takes the env's target onto `pose` (world 4×4): then the
        walk may skip ahead to it without cutting a corner of the planned path."""
        if self.control_mode == "joint_pos":
            return True
        if self.control_mode == "base_ee_delta":
            pose = np.linalg.inv(np.asarray(observation["base_pose"], float)) @ pose
        position, orientation = pose_error(self._target, pose)
        return (position < 0.99 * EndEffectorDelta.POSITION_STEP
                and orientation < 0.99 * EndEffectorDelta.ROTATION_STEP)

    # ---------------------------------------------------------------- actions
    @staticmethod
    def _tool(observation: dict) -> np.ndarray:
        return np.asarray(observation["base_pose"], float) @ np.asarray(observation["tool_pose"],
                                                                        float)

    def _action(self, step: _Step, observation: dict) -> np.ndarray:
        max_opening = self.max_opening
        self._sent = step.pose
        if np.isnan(step.opening):  # up with the glass: hold the squeeze
            step = _Step(step.pose, step.q, self._grip)
        if self.control_mode == "joint_pos":
            return np.append(step.q, min(step.opening, max_opening)).astype(np.float32)
        gripper = 2.0 * min(step.opening, max_opening) / max_opening - 1.0
        world_from_base = np.asarray(observation["base_pose"], float)
        if self.control_mode == "ee_delta":
            goal, tool = step.pose, self._tool(observation)[:3, 3]
        else:  # base_ee_delta: the target is held, and stepped, in the base frame
            goal = np.linalg.inv(world_from_base) @ step.pose
            tool = np.asarray(observation["tool_pose"], float)[:3, 3]
        delta = self._delta(goal)
        action = np.concatenate((delta, [gripper])).astype(np.float32)
        self._advanced_from = (self._target.copy(), tool)
        self._advance(action)
        if self.control_mode == "base_ee_delta":
            return np.concatenate(([0.0, 0.0, 0.0], action)).astype(np.float32)
        return action

    def _advance(self, action: np.ndarray) -> None:
        """Moves the emulated env target as the env moves it on `action` (7 entries)."""
        advance_target(self._target, np.clip(action, -1, 1).astype(float),
                       self._advanced_from[1], EndEffectorDelta.POSITION_STEP,
                       EndEffectorDelta.ROTATION_STEP, EndEffectorDelta.TARGET_LEAD)

    def executed(self, action: np.ndarray) -> None:
        """The env was sent `action`, not the last one this expert gave (a demonstration
        set's injected noise, DART-style): its emulation of the env's target follows it, so
        the next action corrects from where the arm really goes."""
        if self.control_mode == "joint_pos" or self._advanced_from is None:
            return
        action = np.asarray(action, float)
        self._target = self._advanced_from[0].copy()
        self._advance(action[3:] if self.control_mode == "base_ee_delta" else action)

    def _delta(self, goal: np.ndarray) -> np.ndarray:
        """The 6 ee_delta entries that move the env's target onto `goal` (or toward it, by
        the most one step allows)."""
        position = (goal[:3, 3] - self._target[:3, 3]) / EndEffectorDelta.POSITION_STEP
        rotvec = Rotation.from_matrix(goal[:3, :3] @ self._target[:3, :3].T).as_rotvec() \
            / EndEffectorDelta.ROTATION_STEP
        for part in (position, rotvec):
            largest = float(np.abs(part).max())
            if largest > 1.0:
                part /= largest
        return np.concatenate((position, rotvec))

    def _hold(self, observation: dict) -> np.ndarray:
        """No plan: keep still (the episode runs out)."""
        if self.control_mode == "joint_pos":
            q = self._ik.from_robot(observation["joint_pos"])
            return np.append(q, observation["gripper_opening"]).astype(np.float32)
        return np.zeros(10 if self.control_mode == "base_ee_delta" else 7, np.float32)
