"""Where the robot stands and looks for each view of a data-set scene.

View 0 is the scene's start (the robot where every episode starts, its head on the
objects). Every other view stands the base before one of the table's four edges — a
random place along it, 0–0.4 m farther out than a grasping stand — and turns the head
onto a point near the objects, so a scene is seen from several sides and distances. All
of it is drawn from the scene's seed and the view's index.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from transgrasp_env.control import EDGES, Stand, along_limit, look_at, stand_at
from transgrasp_env.control.base_planner import STAND_OFFSET
from transgrasp_env.pr2.names import BASE_JOINTS, HEAD_JOINTS
from transgrasp_env.scene import Scene

EXTRA_OFFSET = (0.0, 0.4)  # m beyond a grasping stand's distance from the edge
AIM_SPREAD = 0.1  # m, σ of the head's aim around the objects' centre, horizontally
AIM_HEIGHT = 0.05  # m above the table top


@dataclass(frozen=True)
class View:
    """A base pose (None: where the scene starts) and the head's world aim point."""

    stand: Stand | None
    aim: np.ndarray | None


def draw_views(scene: Scene, seed: int, count: int) -> list[View]:
    """`count` views of `scene`: the start, then stands round the table (see the module)."""
    views = [View(None, None)]
    centre = np.mean([o.position for o in scene.objects], axis=0)
    for index in range(1, count):
        rng = np.random.default_rng([seed, index])
        edge = EDGES[int(rng.integers(len(EDGES)))]
        limit = along_limit(scene.table, edge)
        stand = stand_at(scene.table, edge, float(rng.uniform(-limit, limit)),
                         STAND_OFFSET + float(rng.uniform(*EXTRA_OFFSET)))
        aim = np.array([*(centre[:2] + rng.normal(0.0, AIM_SPREAD, 2)),
                        scene.table.height + AIM_HEIGHT])
        views.append(View(stand, aim))
    return views


def pose_robot(scene: Scene, data: mujoco.MjData, start_qpos: np.ndarray, view: View) -> None:
    """Puts the robot of `data` (objects as they are) at `view`: base joints, then the head
    turned onto its aim; kinematics updated."""
    model = scene.model
    robot = [model.joint(j).qposadr[0] for j in (*BASE_JOINTS, *HEAD_JOINTS)]
    data.qpos[robot] = start_qpos[robot]
    if view.stand is not None:
        data.qpos[robot[:3]] = view.stand.x, view.stand.y, view.stand.yaw
        data.qpos[robot[3:]] = look_at(model, data, view.aim)
    mujoco.mj_forward(model, data)
