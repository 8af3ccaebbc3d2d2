"""Adds defined objects (glassware, distractors) to an MjSpec as free bodies."""

from __future__ import annotations

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from transgrasp_env.objects import (ObjectDefinition, collision_piece_count, collision_pieces,
                                    mass_properties, render_mesh)
from transgrasp_env.scene.contact import (COLLISION_GROUP, VISUAL_GROUP, WORLD_CONAFFINITY,
                                          WORLD_CONTYPE)

OBJECT_FRICTION = (0.6, 0.01, 0.001)  # glass or ceramic on a laminate top or a rubber pad


def add_object_assets(spec: mujoco.MjSpec, defn: ObjectDefinition) -> None:
    """Meshes and material of one kind of object, shared by all its instances."""
    mesh = render_mesh(defn)
    spec.add_mesh(name=f"{defn.name}_visual", uservert=mesh.vertices.ravel(),
                  userface=mesh.faces.ravel(), smoothnormal=True)
    for k, piece in enumerate(collision_pieces(defn)):
        spec.add_mesh(name=f"{defn.name}_collision_{k}", uservert=piece.vertices.ravel(),
                      userface=piece.faces.ravel())
    material = spec.add_material(name=f"{defn.name}_material", rgba=list(defn.rgba))
    for attribute in ("specular", "shininess", "reflectance"):
        value = getattr(defn, attribute)
        if value is not None:
            setattr(material, attribute, value)


def add_object_body(spec: mujoco.MjSpec, defn: ObjectDefinition, body_name: str,
                    position: np.ndarray, yaw: float) -> mujoco.MjsBody:
    """One instance of `defn`, standing upright with its bottom centre at `position`."""
    quat_xyzw = Rotation.from_euler("z", yaw).as_quat()
    body = spec.worldbody.add_body(name=body_name, pos=position,
                                   quat=[quat_xyzw[3], *quat_xyzw[:3]])
    body.add_freejoint(name=f"{body_name}_joint")
    props = mass_properties(defn)
    body.explicitinertial = True
    body.mass = props.mass
    body.ipos = props.com
    inertia = props.inertia
    body.fullinertia = [inertia[0, 0], inertia[1, 1], inertia[2, 2],
                        inertia[0, 1], inertia[0, 2], inertia[1, 2]]
    body.add_geom(name=f"{body_name}_visual", type=mujoco.mjtGeom.mjGEOM_MESH,
                  meshname=f"{defn.name}_visual", material=f"{defn.name}_material",
                  contype=0, conaffinity=0, group=VISUAL_GROUP, density=0)
    for k in range(collision_piece_count(defn)):
        body.add_geom(name=f"{body_name}_collision_{k}", type=mujoco.mjtGeom.mjGEOM_MESH,
                      meshname=f"{defn.name}_collision_{k}", contype=WORLD_CONTYPE,
                      conaffinity=WORLD_CONAFFINITY, group=COLLISION_GROUP, density=0,
                      friction=list(OBJECT_FRICTION), rgba=[0.8, 0.3, 0.3, 0.5])
    return body
