"""A `transgrasp dataset` set read for training: every image at the networks' 320×240 with
its targets (the glass objects' visible masks as instance labels, their outlines, the ideal
depth), split by scene into training and validation frames."""

from __future__ import annotations

import json
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from perception.depth_completion import inpaint_fill
from perception.learned.frames import NET_SIZE, downsampled
from perception.learned.instances import contacts_of
from transgrasp.dataset import bop


class TrainingSetError(ValueError):
    """A folder that is not a data set `transgrasp train` can read, named with why."""


@dataclass
class TrainingSet:
    """N frames at `NET_SIZE`: colour, the Kinect's depth (NaN = no reading) and its
    inpainting, the ideal depth, glass instance labels (0 = none) and their outlines."""

    rgb: np.ndarray  # (N, H, W, 3) uint8
    depth: np.ndarray  # (N, H, W) float32 m
    inpainted: np.ndarray  # (N, H, W) float32 m
    ideal: np.ndarray  # (N, H, W) float32 m, NaN = nothing there
    labels: np.ndarray  # (N, H, W) int16
    contact: np.ndarray  # (N, H, W) bool
    scene_ids: np.ndarray  # (N,) int

    def __len__(self) -> int:
        return len(self.scene_ids)

    def subset(self, index: np.ndarray) -> "TrainingSet":
        return TrainingSet(*(getattr(self, f)[index] for f in (
            "rgb", "depth", "inpainted", "ideal", "labels", "contact", "scene_ids")))

    def split(self, validation_share: float) -> tuple["TrainingSet", "TrainingSet"]:
        """(training, validation): the last `validation_share` of the scenes, at least one,
        are validation frames."""
        scenes = np.unique(self.scene_ids)
        if len(scenes) < 2:
            raise TrainingSetError(f"a set needs at least 2 scenes to hold some out for "
                                   f"validation, it has {len(scenes)}")
        held = scenes[-max(1, round(validation_share * len(scenes))):]
        out = np.isin(self.scene_ids, held)
        return self.subset(np.flatnonzero(~out)), self.subset(np.flatnonzero(out))


def glass_ids(root: Path) -> set[int]:
    """The set's obj_ids of glass objects (by the names its `dataset.json` gives)."""
    from transgrasp_env.objects import load_object

    manifest = root / "dataset.json"
    if not manifest.is_file():
        raise TrainingSetError(f"{root} has no dataset.json: write a set with "
                               f"`transgrasp dataset` (docs/dataset.md)")
    names = json.loads(manifest.read_text()).get("objects", {})
    return {int(i) for i, name in names.items() if load_object(name).optical_class == "glass"}


def _read_scene(scene: Path, glass: set[int], scale: float) -> list[tuple]:
    cameras = json.loads((scene / "scene_camera.json").read_text())
    annotations = json.loads((scene / "scene_gt.json").read_text())
    frames = []
    for im_id in sorted(map(int, cameras)):
        camera = cameras[str(im_id)]
        rgb, depth, _ = bop.read_image(scene, im_id, camera, camera.get("depth_scale", scale))
        raw = cv2.imread(str(scene / "depth_ideal" / f"{im_id:06d}.png"), cv2.IMREAD_UNCHANGED)
        ideal = raw.astype(np.float32) * np.float32(camera.get("depth_scale", scale) / 1000.0)
        ideal[raw == 0] = np.nan
        labels = np.zeros(depth.shape, np.int16)
        for k, annotation in enumerate(annotations.get(str(im_id), [])):
            if annotation["obj_id"] in glass:
                mask = cv2.imread(str(scene / "mask_visib" / f"{im_id:06d}_{k:06d}.png"),
                                  cv2.IMREAD_GRAYSCALE)
                labels[mask > 127] = k + 1
        small_rgb, small_depth = downsampled(rgb, depth)
        small_ideal = cv2.resize(ideal, NET_SIZE, interpolation=cv2.INTER_NEAREST)
        small_labels = cv2.resize(labels, NET_SIZE, interpolation=cv2.INTER_NEAREST)
        frames.append((small_rgb, small_depth, inpaint_fill(small_rgb, small_depth, np.eye(3)),
                       small_ideal, small_labels, contacts_of(small_labels),
                       int(scene.name)))
    return frames


def load_training_set(root: Path | str, progress: Callable[[int], object] | None = None,
                      threads: int = 2) -> TrainingSet:
    """Every scene of the set at `root` (its `train` split), read on `threads` threads;
    `progress(n)` after each scene of n images."""
    root = Path(root)
    glass = glass_ids(root)
    scenes = sorted(p for p in (root / "train").glob("[0-9]" * 6) if p.is_dir())
    if not scenes:
        raise TrainingSetError(f"{root}/train holds no scenes")
    scale = json.loads((root / "camera.json").read_text())["depth_scale"]
    frames: list[tuple] = []

    def read(scene: Path) -> list[tuple]:
        read_frames = _read_scene(scene, glass, scale)
        if progress is not None:
            progress(len(read_frames))
        return read_frames

    with ThreadPoolExecutor(threads) as pool:
        for scene_frames in pool.map(read, scenes):
            frames += scene_frames
    columns = list(zip(*frames))
    return TrainingSet(np.stack(columns[0]), np.stack(columns[1]), np.stack(columns[2]),
                       np.stack(columns[3]), np.stack(columns[4]), np.stack(columns[5]),
                       np.asarray(columns[6]))
