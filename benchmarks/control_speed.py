"""Grasp-controller timing: one IK solve per control step, and a whole grasp episode.

Run: python benchmarks/control_speed.py
Prints markdown tables. Targets (issue 5): IK solve per control step <= 0.2 ms. The
reference row, in the same run, is what a plain mink user writes for the same tasks and
limits: `mink.solve_ik` with ConfigurationLimit, VelocityLimit and the same collision
limits as QP rows, over all of the robot's joints.
"""

from __future__ import annotations

import time

import transgrasp_env  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)
import mink
import mujoco
import numpy as np

from transgrasp_env import build_scene
from transgrasp_env.control import ArmIK, run_grasp
from transgrasp_env.control.grasp_planner import other_objects, side_grasp_pose

IK_TARGET_MS = 0.2
REPEATS = 5


def ik_step_ms(ik: ArmIK, steps: int = 400) -> float:
    """Median wall time of one IK step while tracking a slow circle in front of the robot."""
    model = ik.model
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    q = data.qpos.copy()
    times = []
    for k in range(steps):
        angle = 2 * np.pi * k / steps
        target = side_grasp_pose(np.array([0.6 + 0.05 * np.cos(angle), -0.2 + 0.05 * np.sin(angle),
                                           0.9]), -0.3)
        start = time.perf_counter()
        q = ik.step(q, target)
        times.append(time.perf_counter() - start)
    return 1e3 * float(np.median(times[20:]))


class PlainMinkIK:
    """The reference: ArmIK's tasks and limits through mink.solve_ik, nothing left out."""

    def __init__(self, ik: ArmIK) -> None:
        self.model, self._ik = ik.model, ik
        self._limits = [mink.ConfigurationLimit(ik.model),
                        mink.VelocityLimit(ik.model, ik.bounds.velocities), *ik.limits]

    def step(self, q: np.ndarray, target: np.ndarray) -> np.ndarray:
        ik = self._ik
        ik.configuration.update(q)
        ik.frame_task.set_target(mink.SE3.from_matrix(target))
        velocity = mink.solve_ik(ik.configuration, [ik.frame_task, ik.posture_task], ik.dt,
                                 solver="daqp", limits=self._limits)
        ik.configuration.integrate_inplace(velocity, ik.dt)
        return ik.configuration.q.copy()


def main() -> None:
    scene = build_scene(1)
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    others = other_objects(scene.model, data, scene.objects, scene.objects[0].name)
    obstacles = tuple((xy[0], xy[1], r, top) for xy, r, top in others)
    table_only = ArmIK(scene.table)
    rows = [("reference: plain mink.solve_ik, same tasks and limits", PlainMinkIK(table_only)),
            ("ArmIK: torso + right arm, table clearance only", table_only),
            (f"ArmIK: same, plus {len(obstacles)} object obstacles",
             ArmIK(scene.table, obstacles=obstacles))]
    # best of 5 runs, interleaved (each run: the median step over a circle): what the code
    # costs, not what this shared machine's neighbours cost in one run
    runs = [[ik_step_ms(ik) for _, ik in rows] for _ in range(REPEATS)]
    timings = [(label, min(run[i] for run in runs)) for i, (label, _) in enumerate(rows)]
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
