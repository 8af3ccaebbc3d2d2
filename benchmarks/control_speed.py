"""Grasp-controller timing: one IK solve per control step, and a whole grasp episode.

Run: python benchmarks/control_speed.py
Prints markdown tables. Target: IK solve per control step <= 0.2 ms. `ArmIK` is
`mink.solve_ik` (daqp) over the arm model (torso + 7 arm joints); the reference row, in the
same run, is the same tasks and limits over the whole PR2 model (29 DOFs, the other joints
frozen by the posture task only), what a plain mink user writes first.
"""

from __future__ import annotations

import time

import transgrasp_env  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)
import mink
import mujoco
import numpy as np

from transgrasp_env import build_scene, load_pr2_spec
from transgrasp_env.control import ArmIK, run_grasp
from transgrasp_env.control.arm_model import home_configuration
from transgrasp_env.control.grasp_planner import other_objects, side_grasp_pose
from transgrasp_env.pr2.model import joint_max_velocity
from transgrasp_env.scene.contact import WORLD_CONAFFINITY, WORLD_CONTYPE

IK_TARGET_MS = 0.2
REPEATS = 5


def _circle(k: int, steps: int) -> np.ndarray:
    angle = 2 * np.pi * k / steps
    return side_grasp_pose(np.array([0.6 + 0.05 * np.cos(angle), -0.2 + 0.05 * np.sin(angle),
                                     0.9]), -0.3)


def ik_step_ms(ik, q: np.ndarray, steps: int = 400) -> float:
    """Median wall time of one IK step while tracking a slow circle in front of the robot."""
    times = []
    for k in range(steps):
        target = _circle(k, steps)
        start = time.perf_counter()
        q = ik.step(q, target)
        times.append(time.perf_counter() - start)
    return 1e3 * float(np.median(times[20:]))


class WholeRobotIK:
    """The reference: ArmIK's tasks and table clearance through mink.solve_ik over the
    whole PR2 (every joint a QP variable)."""

    def __init__(self, ik: ArmIK) -> None:
        spec = load_pr2_spec()
        table = ik.table
        spec.worldbody.add_geom(name="table_top", type=mujoco.mjtGeom.mjGEOM_BOX,
                                size=[table.depth / 2, table.width / 2, table.thickness / 2],
                                pos=table.centre - [0, 0, table.thickness / 2],
                                contype=WORLD_CONTYPE, conaffinity=WORLD_CONAFFINITY)
        self.model = spec.compile()
        self.configuration = mink.Configuration(self.model)
        self.configuration.update_from_keyframe("home")
        self.frame_task = mink.FrameTask(ik.frame, "site", position_cost=1.0,
                                         orientation_cost=0.5, lm_damping=1e-3)
        self.posture_task = mink.PostureTask(self.model, cost=1e-3)
        self.posture_task.set_target_from_configuration(self.configuration)
        velocities = {j: joint_max_velocity(self.model, j) for j in ik.joints}
        self.limits = [mink.ConfigurationLimit(self.model), mink.VelocityLimit(self.model, velocities)]
        table_top = [self.model.geom("table_top").id]
        for limit in ik.clearance_limits:
            names = {ik.model.body(ik.model.geom_bodyid[g]).name for pair in limit.geom_id_pairs
                     for g in pair if ik.model.geom_bodyid[g] != 0}
            geoms = [g for g in range(self.model.ngeom) if self.model.geom_contype[g]
                     and self.model.body(self.model.geom_bodyid[g]).name in names]
            self.limits.append(mink.CollisionAvoidanceLimit(
                self.model, [(geoms, table_top)],
                minimum_distance_from_collisions=limit.minimum_distance_from_collisions,
                collision_detection_distance=limit.collision_detection_distance))
        self.dt = ik.dt

    def step(self, q: np.ndarray, target: np.ndarray) -> np.ndarray:
        self.configuration.update(q)
        self.frame_task.set_target(mink.SE3.from_matrix(target))
        velocity = mink.solve_ik(self.configuration, [self.frame_task, self.posture_task],
                                 self.dt, solver="daqp", limits=self.limits)
        return self.configuration.integrate(velocity, self.dt)


def main() -> None:
    scene = build_scene(1)
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    obstacles = other_objects(data, scene.objects, scene.objects[0].name)
    table_only = ArmIK("right", scene.table)
    whole = WholeRobotIK(table_only)
    rows = [("reference: mink.solve_ik over the whole PR2 (29 DOFs), same tasks, table clearance",
             whole, whole.model.key("home").qpos.copy()),
            ("ArmIK: mink.solve_ik over the arm model (torso + right arm), table clearance",
             table_only, home_configuration()),
            (f"ArmIK: same, plus {len(obstacles)} object obstacles",
             ArmIK("right", scene.table, obstacles), home_configuration())]
    # best of 5 runs, interleaved (each run: the median step over a circle): what the code
    # costs, not what this shared machine's neighbours cost in one run
    runs = [[ik_step_ms(ik, q) for _, ik, q in rows] for _ in range(REPEATS)]
    timings = [(label, min(run[i] for run in runs)) for i, (label, *_) in enumerate(rows)]
    print(f"| IK (mink tasks and limits), per control step | median ms, best of {REPEATS} | vs reference "
          "| target |")
    print("| --- | ---: | ---: | ---: |")
    for label, ms in timings:
        print(f"| {label} | {ms:.3f} | {ms / timings[0][1]:.2f} | <= {IK_TARGET_MS} |")

    print("\n| grasp episode (seed 1, ground-truth pose) | planning + execution wall s | "
          "simulated s | success |")
    print("| --- | ---: | ---: | --- |")
    for placed in scene.objects[:3]:
        data = mujoco.MjData(scene.model)
        scene.reset(data)
        start = time.perf_counter()
        outcome = run_grasp(scene, data, placed.name)
        print(f"| {placed.name} | {time.perf_counter() - start:.2f} | {outcome.duration:.1f} | "
              f"{outcome.success} {outcome.reason} |")


if __name__ == "__main__":
    main()
