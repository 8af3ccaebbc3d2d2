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


def check_rgbd(rgb: np.ndarray, depth: np.ndarray, K: np.ndarray) -> None:
    """Raises TypeError/ValueError naming what is wrong with an RGB-D input."""
    if not isinstance(rgb, np.ndarray) or rgb.dtype != np.uint8:
        raise TypeError(f"rgb must be a uint8 array, got {getattr(rgb, 'dtype', type(rgb))}")
    if rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"rgb must have shape (H, W, 3), got {rgb.shape}")
    if not isinstance(depth, np.ndarray) or depth.dtype not in (np.float32, np.float64):
        raise TypeError(f"depth must be a float32 array in metres, got "
                        f"{getattr(depth, 'dtype', type(depth))}")
    if depth.shape != rgb.shape[:2]:
        raise ValueError(f"depth must have the colour image's shape {rgb.shape[:2]}, "
                         f"got {depth.shape}")
    K = np.asarray(K)
    if K.shape != (3, 3) or not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0:
        raise ValueError(f"K must be a finite 3x3 intrinsic matrix with positive focal "
                         f"lengths, got {K.tolist()}")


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


def read_intrinsics(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    """K (3×3) and, if recorded, world_from_camera (4×4) from an intrinsics JSON file."""
    try:
        meta = json.loads(Path(path).read_text())
        K = np.array(meta["K"], dtype=float)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{path}: not an intrinsics file with a 'K' 3x3 matrix ({exc})") from None
    pose = meta.get("world_from_camera")
    return K, (np.array(pose, dtype=float) if pose is not None else None)


def read_rgbd(rgb_path: Path, depth_path: Path, intrinsics_path: Path) -> RGBDFrame:
    """Reads a frame written by `write_rgbd`, or a real recording in the same formats."""
    bgr = cv2.imread(str(rgb_path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise ValueError(f"{rgb_path}: not a readable colour image")
    mm = cv2.imread(str(depth_path), cv2.IMREAD_UNCHANGED)
    if mm is None or mm.dtype != np.uint16 or mm.ndim != 2:
        raise ValueError(f"{depth_path}: depth must be a single-channel 16-bit PNG in mm")
    K, pose = read_intrinsics(intrinsics_path)
    return RGBDFrame(rgb=cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), depth=depth_from_millimetres(mm),
                     K=K, world_from_camera=pose)
