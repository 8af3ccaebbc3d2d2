"""Differential IK for one PR2 arm with mink: tool-frame pose, posture, limits, clearances.

`mink.solve_ik` (daqp) over the arm model (`arm_model.py`: torso + 7 arm joints). Tasks:
the tool frame's pose and a light posture task toward `home`. Limits: the joint ranges,
the URDF's joint velocities (kept in the robot file) and collision-avoidance limits between
the arm and gripper and the table top and the obstacles (upright cylinders for the other
objects). Holding the torso is a `DofFreezingTask` constraint.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass

import mink
import mujoco
import numpy as np

from transgrasp_env.control.arm_model import (MAX_OBSTACLES, TABLE_GEOM, Obstacle, arm_joint_names,
                                              arm_model, home_configuration, obstacle_geom,
                                              place_obstacles, place_table, sync_world_geoms,
                                              robot_qpos_addresses)
from transgrasp_env.poses import pose_error
from transgrasp_env.pr2.model import joint_max_velocity
from transgrasp_env.pr2.names import Side, side_prefix, tool_frame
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
DETECTION_MARGIN = 0.1  # m beyond a clearance at which its limit starts to act
OBSTACLE_PADDING = 0.005  # m added to an obstacle cylinder's radius
SHOULDER_BODY = "shoulder_pan_link"


@dataclass(frozen=True)
class IKSolution:
    """Where iterating the IK toward a target ended, and how far from it."""

    q: np.ndarray  # the IK's joints (torso, arm shoulder → wrist)
    position_error: float  # m
    orientation_error: float  # rad
    iterations: int

    @property
    def reached(self) -> bool:
        return (self.position_error <= POSITION_TOLERANCE
                and self.orientation_error <= ORIENTATION_TOLERANCE)


def _se3(pose: np.ndarray) -> mink.SE3:
    """A 4×4 pose as mink's SE3 (the quaternion by MuJoCo: `SE3.from_matrix` costs more
    than the rest of building the target)."""
    wxyz_xyz = np.empty(7)
    mujoco.mju_mat2Quat(wxyz_xyz[:4], np.ascontiguousarray(pose[:3, :3]).ravel())
    wxyz_xyz[4:] = pose[:3, 3]
    return mink.SE3(wxyz_xyz)


class ArmIK:
    """Moves the torso and one arm toward a tool-frame target (world 4×4); nothing else.

    Configurations are the IK's 8 joints (`joints`: torso, then the arm); `from_robot`
    takes them out of a robot qpos. `obstacles` are kept clear of, as is the table.
    `base_pose` is where the robot's base stands (world 4×4, default the world origin):
    every pose in and out is in the world; the arm model itself works in the base frame.
    """

    def __init__(self, side: Side = "right", table: Table = Table(),
                 obstacles: Sequence[Obstacle] = (), dt: float = 0.04,
                 base_pose: np.ndarray | None = None) -> None:
        self.side, self.table, self.dt = side, table, dt
        self.obstacles = tuple(obstacles)
        self.model = copy.copy(arm_model(side))  # this IK's table and obstacles go in its copy
        self.set_base_pose(np.eye(4) if base_pose is None else base_pose)
        self.joints = arm_joint_names(side)
        self.frame = tool_frame(side)
        self.configuration = mink.Configuration(self.model)
        home = home_configuration(side)
        self.configuration.update(home)
        self.frame_task = mink.FrameTask(self.frame, "site", position_cost=1.0,
                                         orientation_cost=0.5, lm_damping=1e-3)
        self.posture_task = mink.PostureTask(self.model, cost=1e-3)
        self.posture_task.set_target(home)
        self.tasks = [self.frame_task, self.posture_task]
        # with the torso held, the posture task cannot slide it down while the arm compensates
        self.hold_torso = [mink.DofFreezingTask(self.model, [0])]
        self.limits: list[mink.Limit] = [
            mink.ConfigurationLimit(self.model),
            mink.VelocityLimit(self.model, {j: joint_max_velocity(self.model, j)
                                            for j in self.joints})]
        self.clearance_limits = self._clearance_limits(len(self.obstacles))
        self.limits += self.clearance_limits
        self._robot_qpos = robot_qpos_addresses(side)

    def set_base_pose(self, base_pose: np.ndarray) -> None:
        """The base stands at `base_pose` (world 4×4): the table and obstacles move in the
        arm model's (base) frame."""
        self.base_pose = np.array(base_pose, dtype=float)
        inverse = np.eye(4)  # of a rigid transform: transpose the rotation
        inverse[:3, :3] = self.base_pose[:3, :3].T
        inverse[:3, 3] = -inverse[:3, :3] @ self.base_pose[:3, 3]
        self._base_from_world = inverse
        place_table(self.model, self.table, inverse)
        moved = hasattr(self, "configuration")  # after the IK's data was made
        if self.obstacles or not moved:  # parked slots stay parked wherever the base is
            place_obstacles(self.model, self.obstacles, self.table, OBSTACLE_PADDING, inverse)
        if moved:
            sync_world_geoms(self.model, self.configuration.data, len(self.obstacles))

    def _clearance_limits(self, n_obstacles: int) -> list[mink.CollisionAvoidanceLimit]:
        model = self.model
        table = [model.geom(TABLE_GEOM).id]
        others = [model.geom(obstacle_geom(i)).id for i in range(n_obstacles)]
        limits = []
        for bodies, (to_table, to_obstacles) in CLEARANCE.items():
            names = {f"{side_prefix(self.side)}_{b}" for b in bodies}
            geoms = [g for g in range(model.ngeom) if model.geom_contype[g]
                     and model.body(model.geom_bodyid[g]).name in names]
            for world, clearance in ((table, to_table), (others, to_obstacles)):
                if world:
                    limits.append(mink.CollisionAvoidanceLimit(
                        model, [(geoms, world)], minimum_distance_from_collisions=clearance,
                        collision_detection_distance=clearance + DETECTION_MARGIN))
        return limits

    def from_robot(self, robot_qpos: np.ndarray) -> np.ndarray:
        """The IK's joints (8,) out of a robot qpos (a scene's first `nq` of the bare PR2)."""
        return np.asarray(robot_qpos, dtype=float)[self._robot_qpos]

    @property
    def robot_qpos_addresses(self) -> np.ndarray:
        """Where the IK's joints sit in the robot's qpos."""
        return self._robot_qpos

    def tool_pose(self, q: np.ndarray | None = None) -> np.ndarray:
        """World 4×4 pose of the tool frame at `q` (default: the configuration last handed in)."""
        if q is not None:
            self.configuration.update(q)
        return self.base_pose @ self.configuration.get_transform_frame_to_world(
            self.frame, "site").as_matrix()

    def shoulder_position(self, q: np.ndarray) -> np.ndarray:
        """World position of the arm's shoulder at `q` (it moves with the torso only)."""
        self.configuration.update(q)
        position = self.configuration.data.body(f"{side_prefix(self.side)}_{SHOULDER_BODY}").xpos
        return self.base_pose[:3, :3] @ position + self.base_pose[:3, 3]

    def clearance_used(self, q: np.ndarray) -> float:
        """The largest share of any clearance this IK keeps that `q` eats into: 0 when every
        pair keeps its clearance, 1 when one touches, above 1 when one is inside another.

        The collision limits linearise around one closest point per geom pair, so a flat
        link sliding over the table can slip in at another point: plans check with this.
        """
        self.configuration.update(q)
        worst = 0.0
        fromto = np.empty(6)
        for limit in self.clearance_limits:
            keep = limit.minimum_distance_from_collisions
            for g1, g2 in limit.geom_id_pairs:
                distance = mujoco.mj_geomDistance(self.model, self.configuration.data, g1, g2,
                                                  keep, fromto)
                worst = max(worst, (keep - distance) / keep)
        return worst

    def obstacle_gap(self, q: np.ndarray, within: float = 0.1) -> float:
        """The smallest distance (m, at most `within`) from the arm or gripper at `q` to
        any obstacle cylinder (padding included)."""
        self.configuration.update(q)
        table = self.model.geom(TABLE_GEOM).id
        gap = within
        fromto = np.empty(6)
        for limit in self.clearance_limits:
            for g1, g2 in limit.geom_id_pairs:
                if table not in (g1, g2):
                    gap = min(gap, mujoco.mj_geomDistance(self.model, self.configuration.data,
                                                          g1, g2, within, fromto))
        return gap

    def step(self, q: np.ndarray, target: np.ndarray, move_torso: bool = True) -> np.ndarray:
        """One control step from `q` toward `target` (world 4×4): the next configuration."""
        configuration = self.configuration
        configuration.update(q)
        self.frame_task.set_target(_se3(self._base_from_world @ target))
        velocity = mink.solve_ik(configuration, self.tasks, self.dt, "daqp", limits=self.limits,
                                 constraints=None if move_torso else self.hold_torso)
        return configuration.integrate(velocity, self.dt)

    def solve(self, q: np.ndarray, target: np.ndarray, move_torso: bool = True,
              max_iterations: int = 300) -> IKSolution:
        """Iterates `step` to convergence; check `reached` — nothing is silently approximated."""
        q = np.array(q, dtype=float)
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
        return IKSolution(q=q, position_error=position, orientation_error=orientation,
                          iterations=iteration)


