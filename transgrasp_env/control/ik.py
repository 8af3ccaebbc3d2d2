"""Differential IK for one PR2 arm with mink: tool-frame pose, posture, limits, table clearance."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import mink
import mujoco
import numpy as np

from transgrasp_env.control.ik_problem import (ClearanceRows, FrameAndPostureObjective,
                                               JointBounds, solve_qp)
from transgrasp_env.errors import TransGraspError
from transgrasp_env.pr2.derive import urdf_joint_velocities
from transgrasp_env.pr2.model import load_pr2_spec
from transgrasp_env.pr2.names import HOME_KEYFRAME, TORSO_JOINT, Side, arm_joints, tool_frame
from transgrasp_env.scene.contact import WORLD_CONAFFINITY, WORLD_CONTYPE
from transgrasp_env.scene.table import Table

POSITION_TOLERANCE = 1e-3  # m: a target is reached within 1 mm ...
ORIENTATION_TOLERANCE = np.radians(1.0)  # ... and 1°
# Clearance (m) kept from the table top and from obstacles (the other objects): generous
# for the arm, which lags its command, tight for the gripper, which must reach low grasps
# such as a goblet's stem and pass close by the target's neighbours.
ARM_BODIES = ("upper_arm_roll_link", "elbow_flex_link", "forearm_roll_link")
GRIPPER_BODIES = ("wrist_flex_link", "wrist_roll_link", "gripper_l_finger_link",
                  "gripper_r_finger_link", "gripper_l_finger_tip_link", "gripper_r_finger_tip_link")
CLEARANCE = {ARM_BODIES: (0.04, 0.03), GRIPPER_BODIES: (0.005, 0.01)}  # (table, obstacles)
OBSTACLE_PADDING = 0.005  # m added to an obstacle cylinder's radius


class UnreachableTarget(TransGraspError):
    """The tool frame cannot be brought to the target within tolerance."""


@dataclass(frozen=True)
class IKSolution:
    """Where iterating the IK toward a target ended, and how far from it."""

    qpos: np.ndarray  # robot configuration (the IK model's qpos)
    position_error: float  # m
    orientation_error: float  # rad
    iterations: int

    @property
    def reached(self) -> bool:
        return (self.position_error <= POSITION_TOLERANCE
                and self.orientation_error <= ORIENTATION_TOLERANCE)


Obstacle = tuple[float, float, float, float]  # x, y, radius, top z of an upright object


@cache
def ik_model(table: Table, obstacles: tuple[Obstacle, ...] = ()) -> mujoco.MjModel:
    """The PR2, the table top and upright cylinders for `obstacles`: robot qpos laid out as
    in every scene (the robot's joints come first)."""
    spec = load_pr2_spec()
    spec.worldbody.add_geom(name="table_top", type=mujoco.mjtGeom.mjGEOM_BOX,
                            size=[table.depth / 2, table.width / 2, table.thickness / 2],
                            pos=table.centre - [0, 0, table.thickness / 2],
                            contype=WORLD_CONTYPE, conaffinity=WORLD_CONAFFINITY)
    for i, (x, y, radius, top) in enumerate(obstacles):
        half = (top - table.height) / 2
        spec.worldbody.add_geom(name=f"obstacle_{i}", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                                size=[radius + OBSTACLE_PADDING, half, 0],
                                pos=[x, y, table.height + half],
                                contype=WORLD_CONTYPE, conaffinity=WORLD_CONAFFINITY)
    return spec.compile()


def pose_error(current: np.ndarray, target: np.ndarray) -> tuple[float, float]:
    """Position (m) and orientation (rad) distance between two 4×4 poses."""
    rotation = current[:3, :3].T @ target[:3, :3]
    angle = np.arccos(np.clip((np.trace(rotation) - 1) / 2, -1.0, 1.0))
    return float(np.linalg.norm(current[:3, 3] - target[:3, 3])), float(angle)


def _update_kinematics(configuration: mink.Configuration, qpos: np.ndarray) -> None:
    """`configuration.update(qpos)` without the equality-constraint rows mink also builds
    when the model has equalities (the grippers' couplings): no task here uses them."""
    configuration.data.qpos[:] = qpos
    mujoco.mj_kinematics(configuration.model, configuration.data)
    mujoco.mj_comPos(configuration.model, configuration.data)


class ArmIK:
    """Solves for torso + one arm toward a tool-frame target; every other joint is held.

    Tasks: the tool frame's pose, and a light posture task toward `home`. Limits: joint
    ranges and the URDF's joint velocities (as box bounds, `JointBounds`), and clearances
    between the arm/gripper and the table top and any obstacles (upright cylinders standing
    for the other objects), mink collision-avoidance limits passed as an explicit list.
    Each QP is over the moving joints only (`ik_problem`: mink's objective and rows,
    restricted to those joints' columns, built in compiled passes); daqp solves it, or, when
    no clearance row is in reach (most steps), a compiled box-constrained solver.
    """

    def __init__(self, table: Table = Table(), side: Side = "right", dt: float = 0.04,
                 obstacles: tuple[Obstacle, ...] = ()) -> None:
        self.model = ik_model(table, tuple(tuple(round(float(v), 4) for v in o)
                                           for o in obstacles))
        self.side = side
        self.dt = dt
        self.frame = tool_frame(side)
        self.configuration = mink.Configuration(self.model)
        self.configuration.update_from_keyframe(HOME_KEYFRAME)
        self.joints = (TORSO_JOINT, *arm_joints(side))
        active = {self.model.joint(j).dofadr[0] for j in self.joints}
        torso = self.model.joint(TORSO_JOINT).dofadr[0]
        self.frame_task = mink.FrameTask(self.frame, "site", position_cost=1.0,
                                         orientation_cost=0.5, lm_damping=1e-3)
        self.posture_task = mink.PostureTask(self.model, cost=1e-3)
        self.posture_task.set_target_from_configuration(self.configuration)
        # with the torso free (reaching) or held (moving the arm at a fixed height): the
        # posture task would otherwise slide the torso down while the arm compensates.
        # Frozen DOFs are left out of the QP (exactly what freezing them would give), so
        # daqp solves for 7 or 8 velocities instead of 29 with 21 equality constraints.
        self._active = {True: np.array(sorted(active)),
                        False: np.array(sorted(active - {torso}))}
        velocities = urdf_joint_velocities()
        prefix = "r_" if side == "right" else "l_"
        self.bounds = JointBounds(self.model, {j: velocities[j] for j in self.joints})
        self.limits: list[mink.CollisionAvoidanceLimit] = []
        table_top = [self.model.geom("table_top").id]
        others = [self.model.geom(f"obstacle_{i}").id for i in range(len(obstacles))]
        for bodies, (to_table, to_obstacles) in CLEARANCE.items():
            names = {prefix + b for b in bodies}
            geoms = [g for g in range(self.model.ngeom) if self.model.geom_contype[g]
                     and self.model.body(self.model.geom_bodyid[g]).name in names]
            for world, clearance in ((table_top, to_table), (others, to_obstacles)):
                if world:
                    self.limits.append(mink.CollisionAvoidanceLimit(
                        self.model, [(geoms, world)], minimum_distance_from_collisions=clearance,
                        collision_detection_distance=clearance + 0.1))
        self.clearances = ClearanceRows(self.model, self.limits)
        self.objective = FrameAndPostureObjective(self.model, self.frame_task, self.posture_task)
        self._qadr = np.array([self.model.joint(j).qposadr[0] for j in self.joints])
        # which of the bounded joints each QP variable is (the order of `self._active`)
        self._moving = {torso: np.array([list(self.bounds.dofs).index(d) for d in dofs])
                        for torso, dofs in self._active.items()}

    def clearance_violation(self, qpos: np.ndarray) -> float:
        """How far (m) `qpos` is inside the worst of the clearances this IK keeps; 0 if none.

        The IK's collision limits linearise around one closest point per geom pair, so a
        flat link sliding over the table can slip in at another point: plans check with this.
        """
        _update_kinematics(self.configuration, qpos)
        worst = 0.0
        fromto = np.empty(6)
        for limit in self.limits:
            keep = limit.minimum_distance_from_collisions
            for g1, g2 in limit.geom_id_pairs:
                distance = mujoco.mj_geomDistance(self.model, self.configuration.data, g1, g2,
                                                  keep, fromto)
                worst = max(worst, keep - distance)
        return worst

    @property
    def joint_qpos_addresses(self) -> np.ndarray:
        """qpos addresses (robot part, same in every scene) of the joints this IK moves."""
        return self._qadr

    def tool_pose(self, qpos: np.ndarray | None = None) -> np.ndarray:
        """World 4×4 pose of the tool frame at `qpos` (default: the configuration last handed in)."""
        if qpos is not None:
            _update_kinematics(self.configuration, qpos)
        return self.configuration.get_transform_frame_to_world(self.frame, "site").as_matrix()

    def step(self, qpos: np.ndarray, target: np.ndarray, move_torso: bool = True) -> np.ndarray:
        """One control step from robot configuration `qpos` toward `target` (world 4×4);
        returns the next configuration (the IK's own stays at `qpos`)."""
        configuration = self.configuration
        _update_kinematics(configuration, qpos)
        active = self._active[move_torso]
        H, c = self.objective.at(self.model, configuration.data, target, active)
        G, h = self.clearances.at(configuration.data, self.dt, active)
        q = configuration.data.qpos.copy()
        lower, upper = self.bounds.at(q, self.dt, self._moving[move_torso])
        velocity = np.zeros(self.model.nv)
        velocity[active] = solve_qp(H, c, G, h, lower, upper)
        mujoco.mj_integratePos(self.model, q, velocity, 1.0)  # the solution is Δq
        return q

    def solve(self, qpos: np.ndarray, target: np.ndarray, move_torso: bool = True,
              max_iterations: int = 300) -> IKSolution:
        """Iterates `step` to convergence; check `reached` — nothing is silently approximated."""
        q = np.array(qpos, dtype=float)
        previous = np.inf
        for iteration in range(1, max_iterations + 1):
            q = self.step(q, target, move_torso)
            position, orientation = pose_error(self.tool_pose(q), target)
            if position <= POSITION_TOLERANCE and orientation <= ORIENTATION_TOLERANCE:
                break
            progress = position + 0.1 * orientation
            if iteration > 40 and progress > previous - 1e-7:
                break  # stalled: at a limit or out of reach
            previous = progress
        return IKSolution(qpos=q, position_error=position, orientation_error=orientation,
                          iterations=iteration)
