"""Derives `assets/pr2/pr2.xml` from the PR2 URDF shipped in example-robot-data.

MuJoCo's own URDF importer does the kinematic conversion (bodies, joints, inertias,
mimic joints → joint equalities); this module then reshapes the result into a
Menagerie-style robot file and adds what the URDF lacks. Every change is listed in
`assets/pr2/README.md`; rerun with `python -m transgrasp_env.pr2.derive` after
changing anything here, and the tests compare the output with the URDF again.
"""

from __future__ import annotations

import argparse
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

from transgrasp_env.asset_paths import pr2_dir
from transgrasp_env.pr2.description import URDF_PACKAGE_PREFIX, pr2_description_dir, pr2_urdf_path
from transgrasp_env.pr2.names import (BASE_JOINTS, CONTINUOUS_JOINT_SUFFIXES, HEAD_CAMERA,
                                      max_velocity_name)

# Colours of the real robot: light shells, grey joints, black grippers and head.
MATERIALS = {
    "pr2_white": "0.87 0.87 0.85 1",
    "pr2_light_grey": "0.62 0.63 0.64 1",
    "pr2_dark_grey": "0.26 0.27 0.28 1",
    "pr2_black": "0.07 0.07 0.08 1",
}
MESH_MATERIAL = {
    "base": "pr2_dark_grey", "caster": "pr2_black", "wheel": "pr2_black",
    "torso_lift": "pr2_light_grey", "head_pan": "pr2_dark_grey", "head_tilt": "pr2_white",
    "tilting_hokuyo": "pr2_black", "shoulder_pan": "pr2_white", "shoulder_lift": "pr2_light_grey",
    "upper_arm_roll": "pr2_dark_grey", "upper_arm": "pr2_white", "forearm_roll": "pr2_dark_grey",
    "elbow_flex": "pr2_light_grey", "forearm": "pr2_white", "wrist_flex": "pr2_light_grey",
    "wrist_roll": "pr2_dark_grey", "gripper_palm": "pr2_dark_grey", "l_finger": "pr2_light_grey",
    "l_finger_tip": "pr2_black",
}

BASE_JOINT_AXES = (("slide", "1 0 0"), ("slide", "0 1 0"), ("hinge", "0 0 1"))
FINGER_ANGLE_MAX = 0.548  # rad, r_gripper_l_finger_joint upper limit in the URDF

# Position-servo stiffness per actuated joint (N/m or Nm/rad); damping is critical
# (dampratio 1). Forces stay within the URDF's effort limits (actuatorfrcrange). The wrist
# flex is the stiffest servo for its inertia: at 110 its step response at the 10 ms timestep
# matches a 5 ms step within 4 % (at 150, 7 %: tests/test_pr2.py).
SERVO_KP = {
    "base_x_joint": 40000.0, "base_y_joint": 40000.0, "base_yaw_joint": 8000.0,
    "torso_lift_joint": 40000.0, "head_pan_joint": 40.0, "head_tilt_joint": 60.0,
    "laser_tilt_mount_joint": 5.0,
    "shoulder_pan_joint": 1200.0, "shoulder_lift_joint": 1200.0, "upper_arm_roll_joint": 600.0,
    "elbow_flex_joint": 600.0, "forearm_roll_joint": 150.0, "wrist_flex_joint": 110.0,
    "wrist_roll_joint": 60.0,
}
GRIPPER_KP = 40.0
GRIPPER_FORCE = 6.0  # Nm on the finger joint ≈ 60 N squeeze at the pads
ARMATURE = {"shoulder": 0.2, "upper_arm": 0.1, "elbow": 0.1, "forearm": 0.05, "wrist": 0.02,
            "gripper": 0.002, "head": 0.01, "laser": 0.001}

# Kinect on the head plate: a housing and the depth camera (ROS: head_mount_kinect_*).
KINECT_MOUNT_POS = "-0.01 0 0.125"  # m, in head_plate_frame
KINECT_FOVY_DEG = 43.0
KINECT_FOVX_DEG = 57.0
KINECT_RESOLUTION = (640, 480)

# Finger pad boxes on each fingertip (half sizes, centre in the l_finger_tip mesh frame).
PAD_HALF = "0.016 0.003 0.0095"
PAD_Y = -0.0128

HOME = {  # arms out to the sides, elbows up: clear of the table and of the head camera's view
    "torso_lift_joint": 0.2, "head_tilt_joint": 0.75,
    "r_shoulder_pan_joint": -1.5, "r_shoulder_lift_joint": -0.3, "r_upper_arm_roll_joint": -1.5,
    "r_elbow_flex_joint": -1.9, "r_forearm_roll_joint": math.pi, "r_wrist_flex_joint": -1.2,
    "r_wrist_roll_joint": math.pi,
    "l_shoulder_pan_joint": 1.5, "l_shoulder_lift_joint": -0.3, "l_upper_arm_roll_joint": 1.5,
    "l_elbow_flex_joint": -1.9, "l_forearm_roll_joint": math.pi, "l_wrist_flex_joint": -1.2,
    "l_wrist_roll_joint": math.pi,
    "r_gripper_l_finger_joint": 0.3, "l_gripper_l_finger_joint": 0.3,
}


def import_urdf() -> mujoco.MjSpec:
    """The URDF as MuJoCo imports it, with visuals and every frame link kept."""
    text = pr2_urdf_path().read_text().replace(URDF_PACKAGE_PREFIX, "")
    compiler = ('<mujoco><compiler discardvisual="false" fusestatic="false" '
                'balanceinertia="true" strippath="false"/></mujoco>')
    text = re.sub(r"(<robot[^>]*>)", r"\1" + compiler, text, count=1)
    spec = mujoco.MjSpec.from_string(text)
    spec.meshdir = str(pr2_description_dir())
    return spec


def _armature(joint_name: str) -> float:
    for key, value in ARMATURE.items():
        if key in joint_name:
            return value
    return 0.0


def _servo_kp(joint_name: str) -> float:
    for suffix, kp in SERVO_KP.items():
        if joint_name.endswith(suffix):
            return kp
    raise KeyError(joint_name)


def _is_marker(geom: ET.Element) -> bool:
    """URDF frame links carry tiny boxes only so that Gazebo loads them: drop those."""
    size = [float(v) for v in geom.get("size", "1").split()]
    return geom.get("type") == "box" and max(size) <= 0.005


def _reshape_geoms(body: ET.Element) -> None:
    for geom in list(body.findall("geom")):
        if _is_marker(geom):
            body.remove(geom)
            continue
        visual = geom.get("contype") == "0"
        for attr in ("contype", "conaffinity", "group", "density", "rgba", "name"):
            geom.attrib.pop(attr, None)
        if geom.get("quat") == "1 0 0 0":
            del geom.attrib["quat"]
        if "pos" in geom.attrib and np.allclose([float(v) for v in geom.get("pos").split()], 0,
                                                atol=1e-9):
            del geom.attrib["pos"]
        mesh = geom.get("mesh")
        if visual:
            geom.set("class", "visual")
            geom.set("material", MESH_MATERIAL.get(mesh, "pr2_black"))
        elif mesh == "l_finger_tip":
            body.remove(geom)  # replaced by a finger pad below
        else:
            geom.set("class", "collision")
        if mesh is not None and geom.get("type") == "mesh":
            del geom.attrib["type"]


PARALLEL_LINK_NOTE = (
    "The gripper's parallel links are the four-bar's second bar; the URDF gives them no "
    "geometry and a mimic joint each (one with multiplier -1 but a positive range). They are "
    "kept as bodies, welded to the palm: two fewer joint equalities per gripper, same fingers."
)


def urdf_joint_velocities() -> dict[str, float]:
    """The URDF's joint velocity limits (rad/s or m/s) of every joint that has one."""
    velocities = {}
    for joint in ET.parse(pr2_urdf_path()).getroot().iter("joint"):
        limit = joint.find("limit")
        if limit is not None and "velocity" in limit.attrib:
            velocities[joint.get("name")] = float(limit.get("velocity"))
    return velocities


def urdf_joint_ranges() -> dict[str, str]:
    """The URDF's joint limits, as written there (the importer rounds them to 6 digits)."""
    ranges = {}
    for joint in ET.parse(pr2_urdf_path()).getroot().iter("joint"):
        limit = joint.find("limit")
        if limit is not None and "lower" in limit.attrib and joint.get("type") != "continuous":
            ranges[joint.get("name")] = f"{limit.get('lower')} {limit.get('upper')}"
    return ranges


def _reshape_joints(body: ET.Element, ranges: dict[str, str]) -> None:
    for joint in list(body.findall("joint")):
        name = joint.get("name")
        if name in ranges:
            joint.set("range", ranges[name])
        if any(name.endswith(s) for s in CONTINUOUS_JOINT_SUFFIXES):
            joint.attrib.pop("range", None)  # unlimited; the importer writes [0, 0]
        if name.endswith("parallel_root_joint"):
            body.remove(joint)  # see PARALLEL_LINK_NOTE
            continue
        armature = _armature(name)
        if armature:
            joint.set("armature", f"{armature:g}")


def _add_finger_pad(body: ET.Element) -> None:
    name = body.get("name")
    if not name.endswith("finger_tip_link"):
        return
    side = -1.0 if "_r_finger" in name else 1.0  # the right tip's mesh is mirrored
    ET.SubElement(body, "geom", {"name": name.replace("_link", "_pad"), "class": "finger_pad",
                                 "size": PAD_HALF, "pos": f"0.0135 {side * PAD_Y:g} 0"})


def _add_frame_site(body: ET.Element) -> None:
    """A site at a jointless link's frame, so that its URDF name survives fusion."""
    if body.find("joint") is None and body.get("name") != "base_footprint":
        ET.SubElement(body, "site", {"name": body.get("name"), "class": "frame"})


def _add_kinect(head_plate: ET.Element) -> None:
    mount = ET.SubElement(head_plate, "body", {"name": "head_mount_kinect_link",
                                               "pos": KINECT_MOUNT_POS})
    ET.SubElement(mount, "inertial", {"pos": "-0.02 0 0", "mass": "0.5",
                                      "diaginertia": "0.003 0.0005 0.003"})
    ET.SubElement(mount, "geom", {"class": "visual", "type": "box", "size": "0.022 0.14 0.02",
                                  "pos": "-0.024 0 0", "material": "pr2_black"})
    ET.SubElement(mount, "geom", {"class": "visual", "type": "box", "size": "0.02 0.03 0.015",
                                  "pos": "-0.03 0 -0.035", "material": "pr2_black"})
    fx = KINECT_RESOLUTION[0] / 2 / math.tan(math.radians(KINECT_FOVX_DEG) / 2)
    fy = KINECT_RESOLUTION[1] / 2 / math.tan(math.radians(KINECT_FOVY_DEG) / 2)
    # MuJoCo cameras look down −z with y up: x_cam = −y_link, y_cam = z_link.
    ET.SubElement(mount, "camera", {
        "name": HEAD_CAMERA, "pos": "0.001 0 0", "xyaxes": "0 -1 0 0 0 1",
        "resolution": f"{KINECT_RESOLUTION[0]} {KINECT_RESOLUTION[1]}",
        "focalpixel": f"{fx:.3f} {fy:.3f}", "principalpixel": "0 0",
        "sensorsize": f"{KINECT_RESOLUTION[0] * 1e-5:g} {KINECT_RESOLUTION[1] * 1e-5:g}"})
    ET.SubElement(mount, "site", {"name": "head_mount_kinect_optical_frame", "class": "frame",
                                  "pos": "0.001 0 0", "quat": "0.5 -0.5 0.5 -0.5"})


def _defaults(root: ET.Element) -> None:
    default = ET.Element("default")
    pr2 = ET.SubElement(default, "default", {"class": "pr2"})
    ET.SubElement(pr2, "position", {"dampratio": "1"})
    visual = ET.SubElement(pr2, "default", {"class": "visual"})
    ET.SubElement(visual, "geom", {"type": "mesh", "contype": "0", "conaffinity": "0",
                                   "group": "2", "density": "0"})
    collision = ET.SubElement(pr2, "default", {"class": "collision"})
    # contype 2 / conaffinity 0: touches what accepts bit 2 (objects, table), never another
    # robot geom and never the floor (the base is driven, not rolled).
    ET.SubElement(collision, "geom", {"type": "mesh", "group": "3", "contype": "2",
                                      "conaffinity": "0", "density": "0",
                                      "rgba": "0.5 0.3 0.3 0.4"})
    frame = ET.SubElement(pr2, "default", {"class": "frame"})
    ET.SubElement(frame, "site", {"size": "0.005", "group": "5", "rgba": "1 0.5 0 1"})
    pad = ET.SubElement(pr2, "default", {"class": "finger_pad"})
    ET.SubElement(pad, "geom", {"type": "box", "group": "3", "contype": "2", "conaffinity": "0",
                                "density": "0", "condim": "4", "priority": "1",
                                "friction": "1.5 0.02 0.002", "solimp": "0.95 0.99 0.001",
                                "rgba": "0.3 0.3 0.8 0.5"})
    root.insert(1, default)


def _actuators(root: ET.Element, joint_names: list[str]) -> None:
    actuator = ET.SubElement(root, "actuator")
    for name in joint_names:
        if "gripper" in name or name.endswith("_tip_joint"):
            continue
        attrs = {"name": name.removesuffix("_joint"), "joint": name, "class": "pr2",
                 "kp": f"{_servo_kp(name):g}"}
        if any(name.endswith(s) for s in CONTINUOUS_JOINT_SUFFIXES):
            attrs["ctrlrange"] = f"{-2 * math.pi:.6f} {2 * math.pi:.6f}"
        elif name.startswith("base_x") or name.startswith("base_y"):
            attrs["ctrlrange"] = "-10 10"
        elif name == "base_yaw_joint":
            attrs["ctrlrange"] = f"{-2 * math.pi:.6f} {2 * math.pi:.6f}"
        else:
            attrs["inheritrange"] = "1"
        ET.SubElement(actuator, "position", attrs)
    for side in ("r", "l"):
        ET.SubElement(actuator, "position", {
            "name": f"{side}_gripper", "joint": f"{side}_gripper_l_finger_joint", "class": "pr2",
            "kp": f"{GRIPPER_KP:g}", "ctrlrange": f"0 {FINGER_ANGLE_MAX}",
            "forcerange": f"-{GRIPPER_FORCE:g} {GRIPPER_FORCE:g}"})


def _velocity_limits(root: ET.Element, joint_names: list[str]) -> None:
    """The URDF's joint velocity limits, kept in the robot file as custom numerics (MJCF
    joints have no velocity limit) so that nothing parses the URDF at run time."""
    velocities = urdf_joint_velocities()
    custom = ET.SubElement(root, "custom")
    for name in joint_names:
        if name in velocities:
            ET.SubElement(custom, "numeric", {"name": max_velocity_name(name),
                                              "data": f"{velocities[name]:g}"})


def _home_keyframe(root: ET.Element, xml: str) -> None:
    spec = mujoco.MjSpec.from_string(xml)
    spec.meshdir = str(pr2_description_dir())
    model = spec.compile()
    qpos = model.qpos0.copy()
    for name, value in HOME.items():
        qpos[model.joint(name).qposadr[0]] = value
    for eq in range(model.neq):  # fingers follow the driven finger joint
        j1, j2 = model.eq_obj1id[eq], model.eq_obj2id[eq]
        qpos[model.jnt_qposadr[j1]] = model.eq_data[eq, 1] * qpos[model.jnt_qposadr[j2]]
    ctrl = [qpos[model.jnt_qposadr[model.actuator_trnid[a, 0]]] for a in range(model.nu)]
    keyframe = ET.SubElement(root, "keyframe")
    ET.SubElement(keyframe, "key", {"name": "home",
                                    "qpos": " ".join(f"{v:.6g}" for v in qpos),
                                    "ctrl": " ".join(f"{v:.6g}" for v in ctrl)})


def derive_pr2_xml() -> str:
    """The TransGrasp PR2 robot file, as MJCF text."""
    root = ET.fromstring(import_urdf().to_xml())
    root.find("compiler").attrib.clear()
    # Jointless URDF links are fused into their moving parent when compiled (half the bodies,
    # ~1.4x faster stepping); each keeps its name and frame as a site (`_add_frame_site`).
    root.find("compiler").attrib.update({"angle": "radian", "autolimits": "true",
                                         "fusestatic": "true"})
    _defaults(root)
    asset = root.find("asset")
    for mesh in asset.findall("mesh"):
        mesh.attrib.pop("content_type", None)
    for name, rgba in MATERIALS.items():
        ET.SubElement(asset, "material", {"name": name, "rgba": rgba, "specular": "0.3",
                                          "shininess": "0.4"})
    base = root.find("worldbody/body")
    assert base.get("name") == "base_footprint"
    base.set("childclass", "pr2")
    for i, (name, (kind, axis)) in enumerate(zip(BASE_JOINTS, BASE_JOINT_AXES)):
        base.insert(1 + i, ET.Element("joint", {"name": name, "type": kind, "axis": axis,
                                                "damping": "10"}))
    ranges = urdf_joint_ranges()
    for body in base.iter("body"):
        body.set("gravcomp", "1")
        _reshape_geoms(body)
        _reshape_joints(body, ranges)
        _add_finger_pad(body)
        _add_frame_site(body)
        if body.get("name") == "head_plate_frame":
            _add_kinect(body)
    joint_names = [j.get("name") for j in base.iter("joint")]
    equality = root.find("equality")
    for eq in list(equality):
        if eq.get("joint1") not in joint_names:
            equality.remove(eq)
    _actuators(root, joint_names)
    _velocity_limits(root, joint_names)
    ET.indent(root, space="  ")
    _home_keyframe(root, ET.tostring(root, encoding="unicode"))
    ET.indent(root, space="  ")
    header = ("<!-- PR2 for TransGrasp: generated from example-robot-data's pr2.urdf by "
              "`python -m transgrasp_env.pr2.derive`; see README.md here. Do not edit by hand. -->\n")
    return header + ET.tostring(root, encoding="unicode") + "\n"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=pr2_dir() / "pr2.xml")
    args = parser.parse_args(argv)
    args.out.write_text(derive_pr2_xml())
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
