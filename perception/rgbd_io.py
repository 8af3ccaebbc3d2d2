"""RGB-D frames on disk in the usual formats, for simulated and real Kinect recordings alike.

- colour: 8-bit RGB PNG;
- depth: 16-bit PNG in millimetres, 0 = no reading (the OpenNI / TUM convention);
- intrinsics: JSON `{"K": [[fx, 0, cx], [0, fy, cy], [0, 0, 1]], "width": W, "height": H}`,
  optionally with `"world_from_camera"` (4×4, optical frame).

In memory, depth is float32 metres with NaN for no reading.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from perception.frame_check import check_intrinsics, check_pose, check_rgbd

MAX_DEPTH_MM = 65535


@dataclass(frozen=True)
class RGBDFrame:
    """A colour image, its registered depth and the camera's intrinsics."""

    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32 m, NaN = no reading
    K: np.ndarray  # (3, 3)
    world_from_camera: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        check_rgbd(self.rgb, self.depth, self.K)
        if self.world_from_camera is not None:
            check_pose(self.world_from_camera)


def depth_to_millimetres(depth: np.ndarray) -> np.ndarray:
    """float32 metres (NaN = none) -> uint16 millimetres (0 = none), rounded to the mm."""
    with np.errstate(invalid="ignore"):
        mm = np.rint(np.nan_to_num(depth, nan=0.0) * 1000.0)
    return np.clip(mm, 0, MAX_DEPTH_MM).astype(np.uint16)


def depth_from_millimetres(mm: np.ndarray) -> np.ndarray:
    """uint16 millimetres (0 = none) -> float32 metres (NaN = none)."""
    depth = mm.astype(np.float32) / np.float32(1000.0)
    depth[mm == 0] = np.nan
    return depth


def write_rgbd(frame: RGBDFrame, directory: Path, stem: str) -> dict[str, Path]:
    """Writes `<stem>_rgb.png`, `<stem>_depth.png`, `<stem>_intrinsics.json`; returns the paths."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = {"rgb": directory / f"{stem}_rgb.png", "depth": directory / f"{stem}_depth.png",
             "intrinsics": directory / f"{stem}_intrinsics.json"}
    if not cv2.imwrite(str(paths["rgb"]), cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR)):
        raise OSError(f"could not write {paths['rgb']}")
    if not cv2.imwrite(str(paths["depth"]), depth_to_millimetres(frame.depth)):
        raise OSError(f"could not write {paths['depth']}")
    meta = {"K": np.asarray(frame.K, float).tolist(), "width": frame.rgb.shape[1],
            "height": frame.rgb.shape[0], "depth_unit": "mm, 0 = no reading"}
    if frame.world_from_camera is not None:
        meta["world_from_camera"] = np.asarray(frame.world_from_camera, float).tolist()
    paths["intrinsics"].write_text(json.dumps(meta, indent=2) + "\n")
    return paths


def read_intrinsics(path: Path, size: tuple[int, int] | None = None
                    ) -> tuple[np.ndarray, np.ndarray | None]:
    """K (3×3) and, if recorded, world_from_camera (4×4) from an intrinsics JSON file;
    checked against the image `size` (width, height) and the file's own width and height."""
    try:
        meta = json.loads(Path(path).read_text())
        K = np.array(meta["K"], dtype=float)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{path}: not an intrinsics file with a 'K' 3x3 matrix ({exc})") from None
    recorded = (meta.get("width"), meta.get("height"))
    if size is not None and None not in recorded and tuple(recorded) != tuple(size):
        raise ValueError(f"{path}: width x height {recorded[0]}x{recorded[1]} disagree with "
                         f"the image's {size[0]}x{size[1]}")
    width, height = size or recorded
    try:
        if width is not None and height is not None:
            check_intrinsics(K, int(width), int(height))
        pose = meta.get("world_from_camera")
        pose = check_pose(pose) if pose is not None else None
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
    return K, pose


def read_rgbd(rgb_path: Path, depth_path: Path, intrinsics_path: Path) -> RGBDFrame:
    """Reads a frame written by `write_rgbd`, or a real recording in the same formats."""
    raw = cv2.imread(str(rgb_path), cv2.IMREAD_UNCHANGED)
    if raw is None:
        raise ValueError(f"{rgb_path}: not a readable colour image")
    if raw.dtype != np.uint8:
        raise ValueError(f"{rgb_path}: a colour image must be 8-bit, this one is {raw.dtype} "
                         "(a depth image given as the colour one?)")
    bgr = cv2.cvtColor(raw, cv2.COLOR_GRAY2BGR) if raw.ndim == 2 else raw[:, :, :3]
    mm = cv2.imread(str(depth_path), cv2.IMREAD_UNCHANGED)
    if mm is None or mm.dtype != np.uint16 or mm.ndim != 2:
        raise ValueError(f"{depth_path}: depth must be a single-channel 16-bit PNG in mm")
    K, pose = read_intrinsics(intrinsics_path, (bgr.shape[1], bgr.shape[0]))
    return RGBDFrame(rgb=cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), depth=depth_from_millimetres(mm),
                     K=K, world_from_camera=pose)
