"""The IK's world: the PR2 cut down to the torso and one arm, a table top and obstacle slots.

`mink.solve_ik` builds its QP over every DOF of the model it is given; the arm moves 8 of
the PR2's 29. The arm model keeps only those joints (every other one deleted from the
`MjSpec`, with the equalities, actuators and keyframes that name them, and the visual
meshes), so mink's QP has 8 variables. Its world holds one box for the table top and
`MAX_OBSTACLES` upright cylinders for the objects around a grasp; each IK places them
in its own copy of the model (`place_table`, `place_obstacles`), so one compiled model
serves every table and every plan.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import mujoco
import numpy as np

from transgrasp_env.pr2.model import bare_pr2, load_pr2_spec
from transgrasp_env.pr2.names import HOME_KEYFRAME, TORSO_JOINT, Side, arm_joints
from transgrasp_env.scene.contact import WORLD_CONAFFINITY, WORLD_CONTYPE
from transgrasp_env.scene.table import Table

MAX_OBSTACLES = 16
TABLE_GEOM = "ik_table_top"
PARKED_Z = -10.0  # m: unused obstacle cylinders wait far below the floor


def obstacle_geom(index: int) -> str:
    return f"ik_obstacle_{index}"


@dataclass(frozen=True)
class Obstacle:
    """An upright cylinder standing on the table (an object near the grasp), world frame."""

    x: float
    y: float
    radius: float
    top: float  # m, z of its top


def arm_joint_names(side: Side) -> tuple[str, ...]:
    """The joints the IK moves, in its qpos order: the torso, then the arm shoulder → wrist."""
    return (TORSO_JOINT, *arm_joints(side))


@cache
def arm_model(side: Side = "right") -> mujoco.MjModel:
    """The compiled arm model of one side (shared: copy it before placing anything)."""
    spec = load_pr2_spec()
    spec.modelname = f"pr2 {side} arm for IK"
    keep = set(arm_joint_names(side))
    for element in (*spec.equalities, *spec.actuators, *spec.keys, *spec.sensors):
        spec.delete(element)
    for joint in list(spec.joints):
        if joint.name not in keep:
            spec.delete(joint)
    for geom in list(spec.geoms):
        if geom.type == mujoco.mjtGeom.mjGEOM_MESH and not (geom.contype or geom.conaffinity):
            spec.delete(geom)  # visual meshes: the IK neither sees nor collides them
    used = {geom.meshname for geom in spec.geoms}
    for mesh in list(spec.meshes):
        if mesh.name not in used:
            spec.delete(mesh)
    spec.worldbody.add_geom(name=TABLE_GEOM, type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.5, 0.5, 0.01],
                            contype=WORLD_CONTYPE, conaffinity=WORLD_CONAFFINITY)
    for index in range(MAX_OBSTACLES):
        spec.worldbody.add_geom(name=obstacle_geom(index), type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                                size=[0.01, 0.01, 0], pos=[0, 0, PARKED_Z - index],
                                contype=WORLD_CONTYPE, conaffinity=WORLD_CONAFFINITY)
    model = spec.compile()
    names = [model.joint(j).name for j in range(model.njnt)]
    if names != list(arm_joint_names(side)):
        raise RuntimeError(f"arm model joints {names} are not {arm_joint_names(side)}")
    return model


def home_configuration(side: Side = "right") -> np.ndarray:
    """(8,) the `home` keyframe's torso and arm joints."""
    return bare_pr2().key(HOME_KEYFRAME).qpos[robot_qpos_addresses(side)].copy()


def robot_qpos_addresses(side: Side = "right") -> np.ndarray:
    """Where the IK's joints sit in the robot's qpos (the same in every scene)."""
    robot = bare_pr2()
    return np.array([robot.joint(j).qposadr[0] for j in arm_joint_names(side)])


def _set_shape(model: mujoco.MjModel, geom: int, position: np.ndarray, size: np.ndarray,
               half_extents: np.ndarray, rotation: np.ndarray | None = None) -> None:
    """Moves (and turns) a world geom and resizes it, with the bounds collision queries read."""
    model.geom_sameframe[geom] = 0  # its pose comes from geom_pos/quat, never the world's
    model.geom_pos[geom] = position
    quat = np.array([1.0, 0.0, 0.0, 0.0])
    if rotation is not None:
        mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation, dtype=float).ravel())
    model.geom_quat[geom] = quat
    model.geom_size[geom] = size
    model.geom_aabb[geom] = [0.0, 0.0, 0.0, *half_extents]
    model.geom_rbound[geom] = float(np.linalg.norm(half_extents))


def place_table(model: mujoco.MjModel, table: Table,
                base_from_world: np.ndarray = np.eye(4)) -> None:
    """Puts the table-top box of an arm model (base frame) where `table`'s top is (world)."""
    half = np.array([table.depth / 2, table.width / 2, table.thickness / 2])
    centre = base_from_world[:3, :3] @ (table.centre - [0, 0, half[2]]) + base_from_world[:3, 3]
    _set_shape(model, model.geom(TABLE_GEOM).id, centre, half, half, base_from_world[:3, :3])


def place_obstacles(model: mujoco.MjModel, obstacles: tuple[Obstacle, ...], table: Table,
                    padding: float, base_from_world: np.ndarray = np.eye(4)) -> None:
    """Stands a cylinder (radius + `padding`) on the table for each obstacle (world) in the
    arm model (base frame); parks the rest."""
    if len(obstacles) > MAX_OBSTACLES:
        raise ValueError(f"the IK holds at most {MAX_OBSTACLES} obstacles, got {len(obstacles)}")
    for index in range(MAX_OBSTACLES):
        geom = model.geom(obstacle_geom(index)).id
        if index < len(obstacles):
            o = obstacles[index]
            half = max((o.top - table.height) / 2, 1e-3)
            radius = o.radius + padding
            foot = base_from_world[:3, :3] @ [o.x, o.y, table.height + half] \
                + base_from_world[:3, 3]
            _set_shape(model, geom, foot,
                       np.array([radius, half, 0.0]), np.array([radius, radius, half]))
        else:
            _set_shape(model, geom, np.array([0.0, 0.0, PARKED_Z - index]),
                       np.array([0.01, 0.01, 0.0]), np.array([0.01, 0.01, 0.01]))


def world_geoms(model: mujoco.MjModel, n_obstacles: int = MAX_OBSTACLES) -> list[int]:
    """The ids of the table-top box and the first `n_obstacles` obstacle cylinders."""
    return [model.geom(TABLE_GEOM).id, *(model.geom(obstacle_geom(i)).id
                                         for i in range(n_obstacles))]


def sync_world_geoms(model: mujoco.MjModel, data: mujoco.MjData,
                     n_obstacles: int = MAX_OBSTACLES) -> None:
    """Writes the placed table and obstacles into `data`'s geom poses: MuJoCo's kinematics
    leave the world body's geoms where the data first found them."""
    for geom in world_geoms(model, n_obstacles):
        data.geom_xpos[geom] = model.geom_pos[geom]
        mujoco.mju_quat2Mat(data.geom_xmat[geom], model.geom_quat[geom])

