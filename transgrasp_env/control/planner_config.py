"""The grasp planner's tuned numbers, each with its reason, in one frozen config."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GraspPlannerConfig:
    """How the planner turns taught grasps into motions the executor carries out."""

    pre_grasp_backoff: float = 0.10  # m back along the approach
    lift_height: float = 0.15  # m
    low_lift_height: float = 0.12  # m: where the arm does not get that high (success: 0.10 m)
    corridor_length: float = 0.45  # m from the fingertips back past the wrist to the forearm
    fingertip_reach: float = 0.03  # m the fingertips reach beyond the grasp point
    finger_width: float = 0.04  # m from a pad's inner face to the outside of its fingertip,
    # plus margin
    arm_clearance_below: float = 0.04  # m: objects this far below the grasp height pass
    # under the arm
    yaw_offsets_deg: tuple[float, ...] = (0, 15, -15, 30, -30, 45, -45, 60, -60, 75, -75, 90,
                                          -90)  # approach directions round the axis, nearest
    # the straight line from the shoulder first
    pitches_deg: tuple[float, ...] = (0, 20, 40, 60, 80)  # approach tilted down: keeps the
    # forearm off the table
    safe_above_objects: float = 0.08  # m: the arm comes in this far above the tallest object
    above_step: float = 0.05  # m: ... or, out of reach there, this much lower at a time
    transit_above_table: float = 0.25  # m: for a commanded grasp, which knows nothing of the
    # objects, the tallest is taken this tall (the library's tallest glass)
    transit_speed: float = 0.12  # m/s of the tool frame between waypoints
    approach_speed: float = 0.04  # m/s into the grasp and up with the object: the arm lags
    # its command, and the slower it goes the less it cuts the corner (a pad can clip a tube)
    settle_steps: int = 60  # extra IK steps allowed at a path's end to converge onto its pose
    clearance_slack: float = 0.8  # a planned motion may use up to this share of each
    # clearance, no more
    approach_deviation: float = 0.004  # m the tool may stray from the straight line into the
    # grasp: the IK, held off the table by its clearance limits, can slide and settle in
    descent_deviation: float = 0.01  # m, from the way down onto the pre-grasp, which ends by
    # the glass
    transit_dip: float = 0.06  # m the tool may sag below the straight line of its way over
    # (which comes in `safe_above_objects` over the tallest glass: 2 cm over it) ...
    near_the_glass: float = 0.12  # m ... where it passes this close to the glass's axis
    over_clearance: float = 0.03  # m the arm and gripper keep from every other object on the
    # way over: the arm lags there by centimetres, and skimming a rim knocks the glass over
    palm_box: tuple[tuple[float, float], ...] = ((-0.151, -0.055), (-0.05, 0.05),
                                                 (-0.024, 0.024))  # m: the PR2 palm's
    # collision mesh bounds in the tool frame (x along the approach): it must not come down
    # on the target (a steep approach of a short glass puts it on the rim)
    target_clearance: float = 0.005  # m the palm keeps from the target itself
    height_tolerance: float = 0.0005  # m: a fitted table plane's height is known to a
    # fraction of a mm

    @property
    def yaw_offsets(self) -> np.ndarray:
        return np.radians(list(self.yaw_offsets_deg))

    @property
    def pitches(self) -> np.ndarray:
        return np.radians(list(self.pitches_deg))


PLANNER = GraspPlannerConfig()  # the settings the planner and the env's executor use
