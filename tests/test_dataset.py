"""`transgrasp dataset`: read back with a BOP reader written here, from the format's
description alone (not from the writer's code)."""

from __future__ import annotations

import json
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
import trimesh

from transgrasp.cli import main
from transgrasp.dataset import DatasetConfig, kinect_config, write_dataset
from transgrasp.dataset.masks import silhouette, trim_to_render
from transgrasp.experiments.workers import Workers
from transgrasp.experiments.results_log import ResultsLog

SMALL = dict(scenes=2, views=2, seed_start=300, width=640, height=480)


class BopSet:
    """A BOP data set on disk: camera, models, and per scene its images and annotations."""

    def __init__(self, root: Path, split: str = "train") -> None:
        self.root = Path(root)
        self.camera = json.loads((self.root / "camera.json").read_text())
        self.models_info = json.loads((self.root / "models" / "models_info.json").read_text())
        self.split = self.root / split
        self._models: dict[int, trimesh.Trimesh] = {}

    def model(self, obj_id: int) -> trimesh.Trimesh:
        if obj_id not in self._models:
            self._models[obj_id] = trimesh.load(self.root / "models" / f"obj_{obj_id:06d}.ply",
                                                force="mesh", process=False)
        return self._models[obj_id]

    def scenes(self) -> list[Path]:
        return sorted(p for p in self.split.iterdir() if p.is_dir())

    def images(self, scene: Path):
        """(image id, camera entry, [(gt, gt_info, mask, mask_visib)], depth mm, ideal mm)."""
        cameras = json.loads((scene / "scene_camera.json").read_text())
        gts = json.loads((scene / "scene_gt.json").read_text())
        infos = json.loads((scene / "scene_gt_info.json").read_text())
        for key in sorted(cameras, key=int):
            im = int(key)
            scale = cameras[key]["depth_scale"]
            depth = iio.imread(scene / "depth" / f"{im:06d}.png").astype(float) * scale
            ideal = iio.imread(scene / "depth_ideal" / f"{im:06d}.png").astype(float) * scale
            annotations = [(gt, info,
                            iio.imread(scene / "mask" / f"{im:06d}_{k:06d}.png") > 127,
                            iio.imread(scene / "mask_visib" / f"{im:06d}_{k:06d}.png") > 127)
                           for k, (gt, info) in enumerate(zip(gts[key], infos[key]))]
            yield im, cameras[key], annotations, depth, ideal


@pytest.fixture(scope="module")
def small_set(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("bop") / "set"
    write_dataset(DatasetConfig(**SMALL), out)
    return out


GRAZING = np.cos(np.radians(80))  # a surface seen at more than 80° from its normal is
# a silhouette's edge: its points land in pixels whose centres it may not cover


def _camera_facing_points(mesh: trimesh.Trimesh, gt: dict, n: int = 3000) -> np.ndarray:
    """Points (camera frame, mm) on the model's surface whose face looks at the camera."""
    points, faces = trimesh.sample.sample_surface(mesh, n, seed=0)
    R = np.array(gt["cam_R_m2c"]).reshape(3, 3)
    t = np.array(gt["cam_t_m2c"])
    in_camera = points @ R.T + t
    normals = mesh.face_normals[faces] @ R.T
    facing = -(normals * in_camera).sum(axis=1) / np.linalg.norm(in_camera, axis=1)
    return in_camera[facing > GRAZING]


def test_every_annotated_object_lies_in_its_mask(small_set: Path) -> None:
    bop = BopSet(small_set)
    K = np.array([[bop.camera["fx"], 0, bop.camera["cx"]], [0, bop.camera["fy"], bop.camera["cy"]],
                  [0, 0, 1]])
    width, height = bop.camera["width"], bop.camera["height"]
    checked = 0
    for scene in bop.scenes():
        for _, camera, annotations, depth, ideal in bop.images(scene):
            assert np.allclose(np.array(camera["cam_K"]).reshape(3, 3), K)
            assert depth.shape == ideal.shape == (height, width)
            for gt, info, mask, visib in annotations:
                points = _camera_facing_points(bop.model(gt["obj_id"]), gt)
                uv = points @ K.T
                uv = np.rint(uv[:, :2] / uv[:, 2:]).astype(int)
                inside = (uv[:, 0] >= 0) & (uv[:, 0] < width) & (uv[:, 1] >= 0) & \
                    (uv[:, 1] < height)
                if inside.sum() < 20:
                    continue  # barely in view
                share = mask[uv[inside, 1], uv[inside, 0]].mean()
                assert share >= 0.95, (scene.name, gt, share)
                assert not (visib & ~mask).any()
                assert info["px_count_all"] == mask.sum()
                assert info["px_count_visib"] == visib.sum()
                assert info["visib_fract"] == pytest.approx(visib.sum() / mask.sum())
                assert info["px_count_valid"] == (mask & (depth > 0)).sum()
                ys, xs = np.nonzero(mask)
                assert info["bbox_obj"] == [xs.min(), ys.min(), np.ptp(xs) + 1, np.ptp(ys) + 1]
                checked += 1
    assert checked >= 10


def test_poses_stand_the_objects_upright_on_the_table(small_set: Path) -> None:
    """Model-to-camera and world-to-camera together put every object upright on the top."""
    bop = BopSet(small_set)
    manifest = json.loads((small_set / "dataset.json").read_text())
    table_mm = manifest["table"]["height"] * 1000
    for scene in bop.scenes():
        for _, camera, annotations, _, ideal in bop.images(scene):
            R_w2c = np.array(camera["cam_R_w2c"]).reshape(3, 3)
            t_w2c = np.array(camera["cam_t_w2c"])
            for gt, _, _, _ in annotations:
                R = R_w2c.T @ np.array(gt["cam_R_m2c"]).reshape(3, 3)
                position = R_w2c.T @ (np.array(gt["cam_t_m2c"]) - t_w2c)
                assert R[:, 2] @ [0, 0, 1] > 0.999
                assert position[2] == pytest.approx(table_mm, abs=3.0)
                assert str(gt["obj_id"]) in bop.models_info and str(gt["obj_id"]) in manifest["objects"]


def test_glass_leaves_holes_the_ideal_depth_fills(small_set: Path) -> None:
    bop = BopSet(small_set)
    manifest = json.loads((small_set / "dataset.json").read_text())
    glass = {int(i) for i, name in manifest["objects"].items()
             if name in ("beaker_250ml", "goblet_a", "goblet_b", "graduated_cylinder_100ml",
                         "test_tube_16x150")}
    seen, read = 0, 0
    for scene in bop.scenes():
        for _, _, annotations, depth, ideal in bop.images(scene):
            for gt, info, _, visib in annotations:
                if gt["obj_id"] in glass and visib.sum() > 50:
                    assert (ideal[visib] > 0).all()  # opaque in the ideal depth
                    seen += visib.sum()
                    read += (depth[visib] > 0).sum()
    assert seen > 0 and read / seen < 0.5  # the Kinect reads little of the glass


def test_models_are_in_millimetres_with_their_symmetry(small_set: Path) -> None:
    bop = BopSet(small_set)
    manifest = json.loads((small_set / "dataset.json").read_text())
    beaker = next(int(i) for i, name in manifest["objects"].items() if name == "beaker_250ml")
    info = bop.models_info[str(beaker)]
    assert info["size_z"] == pytest.approx(95.0, abs=0.5)  # Ø 70 × 95 mm
    assert info["diameter"] == pytest.approx(np.hypot(70.0, 95.0), abs=1.0)
    assert info["symmetries_continuous"] == [{"axis": [0, 0, 1], "offset": [0, 0, 0]}]
    assert bop.model(beaker).bounds[1][2] == pytest.approx(95.0, abs=0.5)


@pytest.mark.slow
def test_the_files_do_not_depend_on_the_workers_and_a_rerun_resumes(tmp_path: Path) -> None:
    config = DatasetConfig(scenes=2, views=2, seed_start=310, width=160, height=120)
    one, two = tmp_path / "one", tmp_path / "two"
    write_dataset(config, one)
    write_dataset(config, two, workers=Workers(processes=2))
    files = sorted(p.relative_to(one) for p in one.rglob("*") if p.is_file()
                   and p.suffix != ".jsonl")
    assert len(files) > 20
    for name in files:
        assert (one / name).read_bytes() == (two / name).read_bytes(), name

    # a scene lost mid-way: its log line gone, a partial folder left behind
    log = one / "dataset.scenes.jsonl"
    log.write_text("".join(line + "\n" for line in log.read_text().splitlines()
                           if '"seed": 311' not in line))
    lost = one / "train" / "000311"
    before = (lost / "scene_gt.json").read_bytes()
    lost.rename(one / "train" / "000311.partial")
    redone = []
    write_dataset(config, one, progress=redone.append)
    assert sum(redone) == 2  # one scene already done, one redone
    assert (lost / "scene_gt.json").read_bytes() == before
    assert not (one / "train" / "000311.partial").exists()


def test_a_set_grows_only_under_its_own_settings(tmp_path: Path) -> None:
    config = DatasetConfig(scenes=1, views=1, seed_start=320, width=160, height=120)
    write_dataset(config, tmp_path / "set")
    write_dataset(DatasetConfig(scenes=2, views=1, seed_start=320, width=160, height=120),
                  tmp_path / "set")
    manifest = json.loads((tmp_path / "set" / "dataset.json").read_text())
    assert manifest["scene_ids"] == [320, 321] and manifest["images"] == 2
    with pytest.raises(ValueError, match="other settings"):
        write_dataset(DatasetConfig(scenes=1, views=2, seed_start=320, width=160, height=120),
                      tmp_path / "set")


def test_a_seed_whose_objects_do_not_fit_is_skipped_and_logged(tmp_path: Path) -> None:
    crowded = DatasetConfig(scenes=1, views=1, seed_start=330, width=160, height=120,
                            objects=("beaker_250ml",) * 30, n_distractors=0)
    manifest = write_dataset(crowded, tmp_path / "set")
    assert manifest["scene_ids"] == [] and manifest["images"] == 0
    (record,) = ResultsLog(tmp_path / "set" / "dataset.scenes.jsonl").load().values()
    assert record["seed"] == 330 and "could not place" in record["skipped"]
    assert not any((tmp_path / "set" / "train").iterdir())


def test_objects_one_scene_pool_cannot_hold_are_built_scene_by_scene(tmp_path: Path) -> None:
    config = DatasetConfig(scenes=2, views=1, seed_start=340, width=160, height=120,
                           objects=("goblet_a", "black_mug"), n_distractors=2)
    manifest = write_dataset(config, tmp_path / "set")
    assert manifest["scene_ids"] == [340, 341]
    names = ResultsLog(tmp_path / "set" / "dataset.scenes.jsonl").load()[340]
    assert names["objects"][:2] == ["goblet_a", "black_mug"] and len(names["objects"]) == 4


def test_kinect_settings_by_name_or_file(tmp_path: Path) -> None:
    assert kinect_config("ideal").ideal and not kinect_config("default").ideal
    good = tmp_path / "kinect.json"
    good.write_text(json.dumps({"max_range": 3.0, "glass_hole": 0.5}))
    assert kinect_config(good).max_range == 3.0
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"max_rnage": 3.0}))
    with pytest.raises(ValueError, match="max_rnage"):
        kinect_config(bad)
    assert main(["dataset", "--scenes", "1", "--kinect", str(tmp_path / "none.json"),
                 "--out", str(tmp_path / "x")]) == 2


def test_bad_settings_are_named() -> None:
    with pytest.raises(ValueError, match="views"):
        DatasetConfig(views=0)
    with pytest.raises(ValueError, match="scenes"):
        DatasetConfig(scenes=-1)


def test_silhouette_fills_overlapping_triangles_and_trims_its_outline() -> None:
    K = np.array([[100.0, 0, 15.5], [0, 100.0, 15.5], [0, 0, 1]])
    # two overlapping squares of two triangles each, 1 m ahead
    square = np.array([[-0.1, -0.1, 1], [0.1, -0.1, 1], [0.1, 0.1, 1], [-0.1, 0.1, 1]])
    vertices = np.vstack([square, square + [0.05, 0.0, 0.0]])
    faces = np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]])
    mask = silhouette(vertices, faces, K, 34, 32)
    assert mask[16, 6:31].all() and mask[6:26, 16].all()  # no hole where they overlap
    assert mask[6:27, 6:32].all() and mask.sum() == 21 * 26  # every pixel an edge touches
    owner = np.zeros_like(mask)
    owner[7:26, 7:31] = True  # the renderer's: the pixels whose centres the squares cover
    owner[15, 15] = False  # one hidden by something
    trimmed = trim_to_render(mask, owner, np.full(mask.shape, np.nan), 1.0)
    assert trimmed[15, 15] and trimmed.sum() == 19 * 24  # the outline goes, the inside stays
    hidden = trim_to_render(mask, np.zeros_like(mask), np.full(mask.shape, 0.5), 1.0)
    assert (hidden == mask).all()  # hidden by something nearer: the outline stays
