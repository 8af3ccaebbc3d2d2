"""Names of the PR2's joints, frames, actuators and head camera (the URDF's, where it has them)."""

from __future__ import annotations

from typing import Literal

Side = Literal["right", "left"]
SIDE_PREFIX: dict[str, str] = {"right": "r", "left": "l"}

BASE_BODY = "base_footprint"  # the base frame: on the floor under the base's centre
BASE_JOINTS = ("base_x_joint", "base_y_joint", "base_yaw_joint")
TORSO_JOINT = "torso_lift_joint"
HEAD_JOINTS = ("head_pan_joint", "head_tilt_joint")
ARM_JOINT_SUFFIXES = ("shoulder_pan_joint", "shoulder_lift_joint", "upper_arm_roll_joint",
                      "elbow_flex_joint", "forearm_roll_joint", "wrist_flex_joint",
                      "wrist_roll_joint")
CONTINUOUS_JOINT_SUFFIXES = ("forearm_roll_joint", "wrist_roll_joint")

HEAD_CAMERA = "head_kinect"
HEAD_CAMERA_OPTICAL_FRAME = "head_mount_kinect_optical_frame"
HOME_KEYFRAME = "home"


def side_prefix(side: Side) -> str:
    """"r" or "l": the URDF's prefix of one side's names."""
    if side not in SIDE_PREFIX:
        raise ValueError(f"arm side must be 'right' or 'left', got {side!r}")
    return SIDE_PREFIX[side]


def arm_joints(side: Side = "right") -> tuple[str, ...]:
    """The seven arm joints of one side, shoulder to wrist."""
    return tuple(f"{side_prefix(side)}_{suffix}" for suffix in ARM_JOINT_SUFFIXES)


def tool_frame(side: Side = "right") -> str:
    """The gripper tool frame (a site), between the finger pads."""
    return f"{side_prefix(side)}_gripper_tool_frame"


def gripper_actuator(side: Side = "right") -> str:
    """The one actuator that drives both fingers of a gripper (finger angle, rad)."""
    return f"{side_prefix(side)}_gripper"


def gripper_finger_joint(side: Side = "right") -> str:
    """The driven finger joint; the other finger joints follow it through joint equalities."""
    return f"{side_prefix(side)}_gripper_l_finger_joint"


def max_velocity_name(joint: str) -> str:
    """The robot file's custom numeric that holds `joint`'s velocity limit (rad/s or m/s)."""
    return f"{joint}_max_velocity"
