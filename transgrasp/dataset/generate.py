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
from dataclasses import asdict, dataclass, field, fields, replace
from functools import partial
from pathlib import Path

import mujoco
import numpy as np

from transgrasp.dataset import bop
from transgrasp.dataset.masks import bbox, silhouette, trim_to_render
from transgrasp.dataset.views import draw_views, pose_robot
from transgrasp.experiments.results_log import (ResultsLog, RunLogError, run_resumable,
                                                settings_difference)
from transgrasp.experiments.workers import Workers
from transgrasp.version import code_version
from transgrasp_env.camera import camera_intrinsics
from transgrasp_env.errors import PlacementError
from transgrasp_env.objects import (THESIS_OBJECTS, ObjectDefinition, check_unique_names,
                                    list_objects, load_object, render_mesh)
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
    every = [*map(load_object, list_objects()), *map(load_object, config.objects)]
    check_unique_names(every)
    definitions = {d.name: d for d in every}
    return {i: definitions[name] for i, name in enumerate(sorted(definitions), start=1)}


def kinect_config(choice: str | Path, sensor: str = "fast") -> KinectConfig:
    """"default", "ideal", or a JSON file of `KinectConfig` fields (the rest default), with
    `sensor` ("fast" or "raytraced") as its model unless the file names one."""
    return replace(_kinect_choice(choice), **({} if sensor == "fast" else {"model": sensor}))


def _kinect_choice(choice: str | Path) -> KinectConfig:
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
        ir = ("ir",) if config.kinect.model == "raytraced" else ()
        for folder in ("rgb", "depth", "depth_ideal", "mask", "mask_visib") + ir:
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
        if frame.ir is not None:  # the ray-traced sensor's IR image (8-bit)
            bop.write_png(folder / "ir" / f"{name}.png", frame.ir)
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
                  workers: Workers = Workers(), restart: bool = False) -> dict:
    """Writes (or, with the same settings, completes or extends) the set at `out`; returns
    `dataset.json`'s content. Scenes run on `workers`; the files do not depend on them.
    `out` must be new, empty, or this set's own (`claim_folder`); a resume checks each
    logged scene's files and rewrites those that are missing or cut short."""
    out = Path(out)
    workers.check()
    claim_folder(config, out, restart)
    (out / SPLIT).mkdir(parents=True, exist_ok=True)
    models = object_models(config)
    bop.write_models(out / "models", models)
    K = camera_intrinsics(bare_pr2(), HEAD_CAMERA, config.width, config.height)
    bop.write_json(out / "camera.json", bop.camera_json(K, config.width, config.height))
    _write_manifest(out, config, models)  # the settings first: a rerun is checked against them
    seeds = range(config.seed_start, config.seed_start + config.scenes)
    try:
        run_resumable(out / "dataset.json", seeds, partial(write_scene, config=config, out=out),
                      config.settings(), partial(scene_is_whole, config=config, out=out),
                      progress=progress, workers=workers)
    finally:  # this process's writer (one worker, in-process) frees its renderer
        writer = _WRITERS.pop(config, None)
        if writer is not None:
            writer.close()
    return _write_manifest(out, config, models)


OWN_FILES = ("dataset.json", "dataset.scenes.jsonl", "README.md", "camera.json", "models", SPLIT)


def claim_folder(config: DatasetConfig, out: Path, restart: bool = False) -> None:
    """Checks that `out` may hold this set, before anything is written: a new or empty folder,
    or one whose `dataset.json` (the project's marker) says TransGrasp wrote it with the same
    settings (seeds and scenes may differ); and that it is writable. `restart` first removes
    a TransGrasp set's own files there (`OWN_FILES`). Raises `RunLogError` naming what is
    wrong."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise RunLogError(f"--out {out} is a file, not a folder")
    if out.is_dir() and any(out.iterdir()):
        earlier = _manifest(out).get("settings") or {}
        settings = json.loads(json.dumps(config.settings()))
        if restart:
            for name in OWN_FILES:
                path = out / name
                shutil.rmtree(path) if path.is_dir() else path.unlink(missing_ok=True)
        elif earlier != settings:
            raise RunLogError(f"{out} holds a data set written with other settings: "
                              f"{settings_difference(earlier, settings)}; write to another "
                              "folder, or --restart to discard it")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".transgrasp-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as error:
        raise RunLogError(f"cannot write into {out}: {error.strerror or error}") from error


def _manifest(out: Path) -> dict:
    """The `dataset.json` of a non-empty folder, which must be a TransGrasp set's."""
    path = out / "dataset.json"
    if not path.is_file():
        raise RunLogError(f"{out} is not empty and holds no TransGrasp data set (no "
                          "dataset.json): write to a new or empty folder")
    try:
        manifest = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise RunLogError(f"{path} cannot be read as JSON ({error}): repair it, or write to "
                          "a new folder") from error
    if not isinstance(manifest, dict) or not str(manifest.get("generator", "")).startswith(
            "transgrasp"):
        raise RunLogError(f"{path} is not a TransGrasp data set's manifest: write to a new or "
                          "empty folder")
    return manifest


PNG_END = b"\x00\x00\x00\x00IEND\xaeB`\x82"  # the last chunk of every whole PNG file


def _png_whole(path: Path) -> bool:
    try:
        with path.open("rb") as handle:
            handle.seek(-len(PNG_END), 2)
            return handle.read() == PNG_END
    except OSError:
        return False


def scene_is_whole(record: dict, config: DatasetConfig, out: Path) -> bool:
    """Whether a logged scene's files are all there and whole: its three JSON files, each
    view's images, each annotation's two masks (a skipped seed has none)."""
    if "skipped" in record:
        return True
    folder = Path(out) / SPLIT / f"{record['seed']:06d}"
    try:
        gts = json.loads((folder / "scene_gt.json").read_text())
        for name in ("scene_camera.json", "scene_gt_info.json"):
            if set(json.loads((folder / name).read_text())) != set(gts):
                return False
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return False
    images = [str(i) for i in range(config.views)]
    if set(gts) != set(images) or sum(map(len, gts.values())) != record["annotations"]:
        return False
    kinds = ("rgb", "depth", "depth_ideal") + (("ir",) if config.kinect.model == "raytraced" else ())
    files = [folder / kind / f"{int(i):06d}.png" for i in images for kind in kinds]
    files += [folder / kind / f"{int(i):06d}_{k:06d}.png" for i in images
              for k in range(len(gts[i])) for kind in ("mask", "mask_visib")]
    return all(_png_whole(path) for path in files)


def _write_manifest(out: Path, config: DatasetConfig, models: dict[int, ObjectDefinition]
                    ) -> dict:
    """dataset.json (settings, objects, the scenes written so far) and the set's README."""
    log = out / "dataset.scenes.jsonl"
    records = ResultsLog(log).load().values()
    written = sorted(r["seed"] for r in records if "skipped" not in r)
    manifest = {"format": "BOP", "generator": code_version(), "split": SPLIT,
                "settings": config.settings(), "scene_ids": written,
                "images": len(written) * config.views,
                "objects": {str(i): d.name for i, d in models.items()},
                "table": asdict(Table())}
    bop.write_json(out / "dataset.json", manifest)
    (out / "README.md").write_text(bop.README.format(
        version=manifest["generator"], scenes=len(written), views=config.views,
        width=config.width, height=config.height, split=SPLIT))
    return manifest

