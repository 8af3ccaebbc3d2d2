"""Hand-built scenes for sensor tests: a flat wall, and a box in front of it, facing the Kinect."""

from __future__ import annotations

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

import transgrasp_env
from transgrasp_env.camera import camera_pose_optical
from transgrasp_env.pr2.names import HEAD_CAMERA
from transgrasp_env.scene import Scene, Table


def _home_camera_pose() -> np.ndarray:
    model = transgrasp_env.load_pr2()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    return camera_pose_optical(model, data, HEAD_CAMERA)


def wall_scene(wall_distance: float, tilt_deg: float = 0.0,
               box_distance: float | None = None) -> tuple[Scene, mujoco.MjData]:
    """The PR2 at home facing a 4 m diffuse wall `wall_distance` ahead of its Kinect,
    turned `tilt_deg` about the camera's vertical axis; optionally a 10 cm box nearer,
    centred on the optical axis, facing the camera."""
    camera = _home_camera_pose()
    spec = transgrasp_env.load_pr2_spec()
    axis = camera[:3, 2]

    def facing(distance: float, tilt: float) -> tuple[np.ndarray, np.ndarray]:
        rotation = camera[:3, :3] @ Rotation.from_euler("y", tilt, degrees=True).as_matrix()
        quat = Rotation.from_matrix(rotation).as_quat()
        return camera[:3, 3] + distance * axis, np.array([quat[3], *quat[:3]])

    pos, quat = facing(wall_distance, tilt_deg)
    spec.worldbody.add_geom(name="wall", type=mujoco.mjtGeom.mjGEOM_BOX, size=[2, 2, 0.005],
                            pos=pos, quat=quat, rgba=[0.8, 0.8, 0.8, 1])
    if box_distance is not None:
        pos, quat = facing(box_distance, 0.0)
        spec.worldbody.add_geom(name="box", type=mujoco.mjtGeom.mjGEOM_BOX,
                                size=[0.05, 0.05, 0.005], pos=pos, quat=quat,
                                rgba=[0.6, 0.6, 0.6, 1])
    model = spec.compile()
    scene = Scene(model=model, seed=0, objects=(), table=Table(),
                  geom_optical_class=("diffuse",) * model.ngeom,
                  geom_object=np.full(model.ngeom, -1))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    return scene, data
