"""`transgrasp dataset`: seeded scenes seen by the head Kinect, written in the BOP format.

Each scene is one seed's `build_scene` (through a `ScenePool`: one compiled model and one
renderer per worker), its objects settled, seen from `views` robot poses (`views.py`).
Per view: the Kinect's colour and depth, the ideal depth, and per object in view its pose,
full and visible masks and counts (`bop.py`). A scene is written into a folder of its own
and renamed into place when complete, and logged; a rerun with the same settings skips the
logged scenes and redoes any other (a worker that died left at most a partial folder). A
seed whose objects cannot all be placed (about 1 in 300) is logged as skipped.
"""

from __future__ import annotations

import json
import shutil
import time
from dataclasses import asdict, dataclass, field, fields
from functools import partial
from pathlib import Path

import mujoco
import numpy as np

from transgrasp.dataset import bop
from transgrasp.dataset.masks import bbox, silhouette, trim_to_render
from transgrasp.dataset.views import draw_views, pose_robot
from transgrasp.experiments.results_log import ResultsLog, run_resumable
from transgrasp.experiments.workers import Workers
from transgrasp_env.camera import camera_intrinsics
from transgrasp_env.errors import PlacementError
from transgrasp_env.objects import (THESIS_OBJECTS, ObjectDefinition, list_objects, load_object,
                                    render_mesh)
from transgrasp_env.pr2.model import bare_pr2
from transgrasp_env.pr2.names import HEAD_CAMERA
from transgrasp_env.scene import PoolError, ScenePool, Table, build_scene
from transgrasp_env.sensors import KinectConfig, KinectSensor

SPLIT = "train"
SETTLE_LIMIT = 1.0  # s simulated at most for the objects to come to rest, as at an env's reset


@dataclass(frozen=True)
class DatasetConfig:
    """What a data set holds: `scenes` seeds from `seed_start`, `views` per scene, frames of
    width×height from a Kinect with `kinect`'s settings; each scene's `objects` (names or
    files) and `n_distractors` drawn from the library's non-glass objects."""

    scenes: int = 20
    views: int = 4
    seed_start: int = 0
    width: int = 640
    height: int = 480
    kinect: KinectConfig = field(default_factory=KinectConfig)
    objects: tuple[str, ...] = THESIS_OBJECTS
    n_distractors: int = 3

    def __post_init__(self) -> None:
        for name in ("scenes", "views", "width", "height"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 1:
                raise ValueError(f"dataset {name} must be a positive integer, got {value!r}")
        if self.seed_start < 0:
            raise ValueError(f"seed_start must be non-negative, got {self.seed_start}")
        if self.n_distractors < 0:
            raise ValueError(f"n_distractors must be non-negative, got {self.n_distractors}")
        object.__setattr__(self, "objects", tuple(str(o) for o in self.objects))

    def settings(self) -> dict:
        """Everything but the number of scenes: a set grows only under the same settings."""
        values = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "scenes"}
        values["kinect"] = asdict(self.kinect)
        values["objects"] = list(self.objects)
        return values


def object_models(config: DatasetConfig) -> dict[int, ObjectDefinition]:
    """BOP `obj_id` → definition of every object kind a scene can hold: the library's and
    the configured ones, sorted by name, from 1."""
    definitions = {d.name: d for d in [*map(load_object, list_objects()),
                                       *map(load_object, config.objects)]}
    return {i: definitions[name] for i, name in enumerate(sorted(definitions), start=1)}


def kinect_config(choice: str | Path) -> KinectConfig:
    """"default", "ideal", or a JSON file of `KinectConfig` fields (the rest default)."""
    if str(choice) == "default":
        return KinectConfig()
    if str(choice) == "ideal":
        return KinectConfig(ideal=True)
    path = Path(choice)
    if not path.is_file():
        raise ValueError(f"--kinect takes 'default', 'ideal' or a JSON file; {path} is none")
    values = json.loads(path.read_text())
    known = {f.name for f in fields(KinectConfig)}
    unknown = sorted(set(values) - known) if isinstance(values, dict) else None
    if unknown is None or unknown:
        raise ValueError(f"{path}: expected an object of KinectConfig fields "
                         f"({', '.join(sorted(known))}); unknown: {unknown}")
    return KinectConfig(**values)


class _Writer:
    """One worker's pool, sensor and meshes (kept across its scenes)."""

    def __init__(self, config: DatasetConfig) -> None:
        self.config = config
        self.options = dict(objects=config.objects, n_distractors=config.n_distractors)
        try:
            self.pool: ScenePool | None = ScenePool(**self.options)
        except PoolError:  # an object that may also be drawn as a distractor: build each scene
            self.pool = None
        self.data = mujoco.MjData(self.pool.model) if self.pool else None
        self.sensor: KinectSensor | None = None
        self.ids = {d.name: i for i, d in object_models(config).items()}
        self.meshes: dict[str, tuple[np.ndarray, np.ndarray]] = {}

    def mesh(self, definition: ObjectDefinition) -> tuple[np.ndarray, np.ndarray]:
        if definition.name not in self.meshes:
            mesh = render_mesh(definition)
            self.meshes[definition.name] = (np.asarray(mesh.vertices), np.asarray(mesh.faces))
        return self.meshes[definition.name]

    def write_scene(self, seed: int, split_dir: Path) -> dict:
        config, start = self.config, time.perf_counter()
        try:
            scene = self.pool.scene(seed) if self.pool else build_scene(seed, **self.options)
        except PlacementError as error:  # about 1 seed in 300 with the defaults
            return {"seed": seed, "skipped": str(error)}
        if self.sensor is not None and self.pool:
            self.sensor.set_scene(scene, texture=self.pool.texture_id)
        else:  # the first scene, or each scene's own model
            self.close()
            self.sensor = KinectSensor(scene, config.width, config.height, config.kinect)
            self.data = mujoco.MjData(scene.model) if not self.pool else self.data
        data = self.data
        scene.reset(data)
        scene.settle(data, SETTLE_LIMIT)
        start_qpos = data.qpos.copy()
        final = split_dir / f"{seed:06d}"
        partial_dir = split_dir / f"{seed:06d}.partial"
        shutil.rmtree(partial_dir, ignore_errors=True)
        for folder in ("rgb", "depth", "depth_ideal", "mask", "mask_visib"):
            (partial_dir / folder).mkdir(parents=True)
        cameras, gts, infos = {}, {}, {}
        annotations = 0
        for image, view in enumerate(draw_views(scene, seed, config.views)):
            pose_robot(scene, data, start_qpos, view)
            frame = self.sensor.capture(data, np.random.default_rng([seed, image]))
            cameras[str(image)], gts[str(image)], infos[str(image)] = self._annotate(
                scene, frame, image, partial_dir)
            annotations += len(gts[str(image)])
        bop.write_json(partial_dir / "scene_camera.json", cameras)
        bop.write_json(partial_dir / "scene_gt.json", gts)
        bop.write_json(partial_dir / "scene_gt_info.json", infos)
        shutil.rmtree(final, ignore_errors=True)
        partial_dir.rename(final)
        return {"seed": seed, "scene_id": seed, "images": config.views,
                "objects": [o.name for o in scene.objects], "annotations": annotations,
                "wall_seconds": round(time.perf_counter() - start, 3)}

    def _annotate(self, scene, frame, image: int, folder: Path) -> tuple[dict, list, list]:
        K, width, height = frame.K, frame.width, frame.height
        camera_from_world = np.linalg.inv(frame.world_from_camera)
        name = f"{image:06d}"
        bop.write_png(folder / "rgb" / f"{name}.png", frame.rgb)
        depth = bop.depth_png(frame.depth)
        bop.write_png(folder / "depth" / f"{name}.png", depth)
        bop.write_png(folder / "depth_ideal" / f"{name}.png",
                      bop.depth_png(frame.ground_truth.ideal_depth))
        camera = {"cam_K": bop.row_major(K), "depth_scale": bop.DEPTH_SCALE,
                  "cam_R_w2c": bop.row_major(camera_from_world[:3, :3]),
                  "cam_t_w2c": bop.translation_mm(camera_from_world[:3, 3])}
        gt, info = [], []
        visible_owner = frame.ground_truth.object_ids
        for index, (placed, seen) in enumerate(zip(scene.objects, frame.ground_truth.objects)):
            camera_from_object = camera_from_world @ seen.pose
            vertices, faces = self.mesh(placed.definition)
            in_camera = vertices @ camera_from_object[:3, :3].T + camera_from_object[:3, 3]
            mask = silhouette(in_camera, faces, K, width, height)
            if not mask.any():
                continue  # out of view: not annotated in this image
            owned = visible_owner == index
            mask = trim_to_render(mask, owned, frame.ground_truth.ideal_depth,
                                  float(in_camera[:, 2].min()))
            if not mask.any():
                continue  # it only grazed the image's pixels
            visible = mask & owned
            k = len(gt)
            bop.write_png(folder / "mask" / f"{name}_{k:06d}.png", mask.astype(np.uint8) * 255)
            bop.write_png(folder / "mask_visib" / f"{name}_{k:06d}.png",
                          visible.astype(np.uint8) * 255)
            gt.append({"obj_id": self.ids[placed.kind],
                       "cam_R_m2c": bop.row_major(camera_from_object[:3, :3]),
                       "cam_t_m2c": bop.translation_mm(camera_from_object[:3, 3])})
            count_all, count_visib = int(mask.sum()), int(visible.sum())
            info.append({"bbox_obj": bbox(mask), "bbox_visib": bbox(visible),
                         "px_count_all": count_all, "px_count_visib": count_visib,
                         "px_count_valid": int((mask & (depth > 0)).sum()),
                         "visib_fract": count_visib / count_all})
        return camera, gt, info

    def close(self) -> None:
        if self.sensor is not None:
            self.sensor.close()
            self.sensor = None


_WRITERS: dict[DatasetConfig, _Writer] = {}  # this process's, one per configuration


def write_scene(seed: int, config: DatasetConfig, out: Path) -> dict:
    """Writes scene `seed` of the set at `out` (in any process); returns its log record."""
    writer = _WRITERS.get(config)
    if writer is None:
        writer = _WRITERS[config] = _Writer(config)
    return writer.write_scene(seed, Path(out) / SPLIT)


def write_dataset(config: DatasetConfig, out: Path, progress=None,
                  workers: Workers = Workers()) -> dict:
    """Writes (or, with the same settings, completes or extends) the set at `out`; returns
    `dataset.json`'s content. Scenes run on `workers`; the files do not depend on them."""
    out = Path(out)
    check_settings(config, out)
    (out / SPLIT).mkdir(parents=True, exist_ok=True)
    models = object_models(config)
    bop.write_models(out / "models", models)
    K = camera_intrinsics(bare_pr2(), HEAD_CAMERA, config.width, config.height)
    bop.write_json(out / "camera.json", bop.camera_json(K, config.width, config.height))
    _write_manifest(out, config, models)  # the settings first: a rerun is checked against them
    seeds = range(config.seed_start, config.seed_start + config.scenes)
    try:
        run_resumable(out / "dataset.json", seeds, partial(write_scene, config=config, out=out),
                      progress=progress, workers=workers)
    finally:  # this process's writer (one worker, in-process) frees its renderer
        writer = _WRITERS.pop(config, None)
        if writer is not None:
            writer.close()
    return _write_manifest(out, config, models)


def check_settings(config: DatasetConfig, out: Path) -> None:
    """Raises if `out` holds a set written with other settings (a set grows only under its
    own: seeds and scenes may differ)."""
    manifest = Path(out) / "dataset.json"
    if manifest.is_file():
        earlier = json.loads(manifest.read_text())
        if earlier.get("settings") != json.loads(json.dumps(config.settings())):
            raise ValueError(f"{out} holds a data set written with other settings "
                             f"({manifest}); write to another folder")


def _write_manifest(out: Path, config: DatasetConfig, models: dict[int, ObjectDefinition]
                    ) -> dict:
    """dataset.json (settings, objects, the scenes written so far) and the set's README."""
    log = out / "dataset.scenes.jsonl"
    records = ResultsLog(log).load().values()
    written = sorted(r["seed"] for r in records if "skipped" not in r)
    manifest = {"format": "BOP", "generator": f"transgrasp {_version()}", "split": SPLIT,
                "settings": config.settings(), "scene_ids": written,
                "images": len(written) * config.views,
                "objects": {str(i): d.name for i, d in models.items()},
                "table": asdict(Table())}
    bop.write_json(out / "dataset.json", manifest)
    (out / "README.md").write_text(bop.README.format(
        version=manifest["generator"], scenes=len(written), views=config.views,
        width=config.width, height=config.height, split=SPLIT))
    return manifest


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("transgrasp")
    except PackageNotFoundError:
        return "unknown"
