"""Loads the TransGrasp PR2 (robot file + scene file) with its meshes from example-robot-data."""

from __future__ import annotations

from functools import cache

import mujoco

from transgrasp_env.asset_paths import pr2_dir
from transgrasp_env.pr2.description import pr2_description_dir
from transgrasp_env.pr2.names import max_velocity_name

MESH_SUBDIR = "meshes/"


def _resolve_meshes(spec: mujoco.MjSpec) -> None:
    """Points every PR2 mesh at the installed example-robot-data (none are copied here)."""
    root = pr2_description_dir()
    for mesh in spec.meshes:
        start = mesh.file.find(MESH_SUBDIR)
        if start >= 0:
            mesh.file = str(root / mesh.file[start:])


def load_pr2_spec() -> mujoco.MjSpec:
    """The PR2 on a floor (`assets/pr2/scene.xml`) as an editable MjSpec."""
    spec = mujoco.MjSpec.from_file(str(pr2_dir() / "scene.xml"))
    _resolve_meshes(spec)
    return spec


def load_pr2() -> mujoco.MjModel:
    """The compiled PR2 alone, standing on a floor, with its `home` keyframe."""
    return load_pr2_spec().compile()


@cache
def bare_pr2() -> mujoco.MjModel:
    """One shared compiled PR2 alone (read it, do not change it): the robot's joint layout,
    actuator ranges and `home` keyframe, which every scene's robot part shares."""
    return load_pr2()


def joint_max_velocity(model: mujoco.MjModel, joint: str) -> float:
    """The URDF's velocity limit of `joint` (rad/s or m/s), as the robot file keeps it."""
    numeric = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, max_velocity_name(joint))
    if numeric < 0:
        raise ValueError(f"joint {joint!r} has no velocity limit in the robot file")
    return float(model.numeric_data[model.numeric_adr[numeric]])
