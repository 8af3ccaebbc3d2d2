"""Pose estimation on any BOP-format data set: a method's estimates written in the BOP19
results format (`scene_id,im_id,obj_id,score,R,t,time`; R row-major, t in mm, time the
seconds for the whole image) and scored with the BOP metrics — MSSD and MSPD, recall at the
BOP thresholds and their mean (AR) — and with Lysenkov's 2 cm criterion.

The set is read as the BOP toolkit lays it out (`camera.json`, `models/`, per scene `rgb/`,
`depth/`, `scene_camera.json`, `scene_gt.json`, `scene_gt_info.json`). Its objects are
recognised among the set's own models: by name from `dataset.json` where TransGrasp wrote
the set (its glass objects), else each `models/obj_XXXXXX.ply` as a `PoseModel`. Scored are
the instances of those objects visible to at least 10 %.
"""

from __future__ import annotations

import csv
import json
import time
from dataclasses import asdict, dataclass
from functools import cache, partial
from pathlib import Path

import numpy as np
import trimesh

from perception import estimate_poses
from perception.methods import checked_estimates
from perception.pose_metrics import (MSPD_THRESHOLDS, MSSD_THRESHOLDS, mspd, mssd,
                                     recall_curve, symmetries)
from perception.pose_model import PoseModel
from transgrasp.dataset import bop
from transgrasp.experiments.detection_eval import method_stem
from transgrasp.experiments.results_log import run_resumable
from transgrasp.experiments.results_log import write_results as write_summary
from transgrasp.experiments.workers import Workers
from transgrasp.machine import machine
from transgrasp.plugins import in_scene, is_plugin, load_method

MIN_VISIBLE = 0.1  # BOP: instances visible less than this are not scored
LYSENKOV_MM = 20.0
HEADER = "scene_id,im_id,obj_id,score,R,t,time"


@dataclass(frozen=True)
class BopEvalConfig:
    """A BOP set's `split` scenes, estimated by `methods` (`ours`, `thesis` or import paths)."""

    bop: str
    methods: tuple[str, ...] = ("ours", "thesis")
    split: str = "train"

    def __post_init__(self) -> None:
        root = Path(self.bop)
        if not (root / "camera.json").is_file() or not (root / self.split).is_dir():
            raise ValueError(f"{root} is not a BOP data set with a {self.split!r} split "
                             "(camera.json and the split's folder)")
        unknown = [m for m in self.methods if m not in ("ours", "thesis") and not is_plugin(m)]
        if unknown or not self.methods:
            raise ValueError(f"methods must be ours, thesis or a pose estimator's import path, "
                             f"got {self.methods}")

    @property
    def scene_ids(self) -> list[int]:
        return sorted(int(p.name) for p in (Path(self.bop) / self.split).iterdir()
                      if p.is_dir() and p.name.isdigit())

    # run_experiment's interface: the scenes are the "seeds"
    @property
    def seed_start(self) -> int:
        return self.scene_ids[0] if self.scene_ids else 0

    @property
    def scenes(self) -> int:
        ids = self.scene_ids
        return ids[-1] - ids[0] + 1 if ids else 0


@cache
def set_models(bop: str) -> dict[int, PoseModel]:
    """obj_id → the PoseModel perception recognises it by (see the module's docstring)."""
    root = Path(bop)
    manifest = root / "dataset.json"
    if manifest.is_file():
        from transgrasp_env.objects import load_object, pose_model

        names = json.loads(manifest.read_text()).get("objects", {})
        return {int(i): pose_model(name) for i, name in names.items()
                if load_object(name).optical_class == "glass"}
    info = json.loads((root / "models" / "models_info.json").read_text())
    models = {}
    for obj_id in map(int, info):
        mesh = trimesh.load(root / "models" / f"obj_{obj_id:06d}.ply", force="mesh", process=False)
        mesh.apply_scale(0.001)
        models[obj_id] = PoseModel.from_mesh(f"obj_{obj_id:06d}", mesh)
    return models


def evaluate_scene(scene_id: int, config: BopEvalConfig) -> dict:
    """One scene: every image, every method's estimates (obj_id, score, R, t mm) and time."""
    scene = Path(config.bop) / config.split / f"{scene_id:06d}"
    if not scene.is_dir():
        return {"seed": scene_id, "skipped": "no such scene", "images": []}
    cameras = json.loads((scene / "scene_camera.json").read_text())
    default_scale = json.loads((Path(config.bop) / "camera.json").read_text())["depth_scale"]
    models = set_models(config.bop)
    ids = {m.name: i for i, m in models.items()}
    images = []
    for im_id in sorted(map(int, cameras)):
        camera = cameras[str(im_id)]
        rgb, depth, K = bop.read_image(scene, im_id, camera,
                                       camera.get("depth_scale", default_scale))
        entry = {"im_id": im_id, "estimates": {}, "time": {}}
        for method in config.methods:
            start = time.perf_counter()
            if is_plugin(method):
                with in_scene(f"scene {scene_id} image {im_id}"):
                    found = checked_estimates(load_method(method)(rgb, depth, K,
                                                                  tuple(models.values())),
                                              depth.shape, tuple(models.values()), method)
            else:
                found = estimate_poses(rgb, depth, K, tuple(models.values()), method=method)
            entry["time"][method] = time.perf_counter() - start
            entry["estimates"][method] = [
                [ids[e.model], float(e.score),
                 [float(v) for v in np.asarray(e.camera_from_object)[:3, :3].reshape(9)],
                 [float(v) * 1000.0 for v in np.asarray(e.camera_from_object)[:3, 3]]]
                for e in found]
        images.append(entry)
    return {"seed": scene_id, "images": images}


def is_whole(record: dict, config: BopEvalConfig) -> bool:
    return "skipped" in record or all(set(config.methods) <= set(image["estimates"])
                                      for image in record["images"])


def write_results(records: list[dict], method: str, path: Path) -> Path:
    """The method's estimates as a BOP19 results CSV (written whole)."""
    rows = [HEADER]
    for record in records:
        for image in record.get("images", []):
            seconds = image["time"][method]
            for obj_id, score, R, t in image["estimates"][method]:
                rows.append(f"{record['seed']},{image['im_id']},{obj_id},{score:.6f},"
                            f"{' '.join(f'{v:.8f}' for v in R)},"
                            f"{' '.join(f'{v:.4f}' for v in t)},{seconds:.4f}")
    temporary = path.with_suffix(".csv.tmp")
    temporary.write_text("\n".join(rows) + "\n")
    temporary.replace(path)
    return path


def read_results(path: Path) -> dict[tuple[int, int], list[tuple[int, float, np.ndarray]]]:
    """(scene_id, im_id) → [(obj_id, score, 4×4 pose, t in mm)] from a BOP19 results CSV."""
    out: dict[tuple[int, int], list] = {}
    with Path(path).open() as handle:
        for row in csv.DictReader(handle):
            pose = np.eye(4)
            pose[:3, :3] = np.array(row["R"].split(), float).reshape(3, 3)
            pose[:3, 3] = np.array(row["t"].split(), float)
            out.setdefault((int(row["scene_id"]), int(row["im_id"])), []).append(
                (int(row["obj_id"]), float(row["score"]), pose))
    return out


def score(bop: str, results: Path, split: str = "train") -> dict:
    """AR_MSSD, AR_MSPD (with recall at each threshold) and the 2 cm recall of a BOP19
    results file on the set's visible instances of its models."""
    root = Path(bop)
    camera = json.loads((root / "camera.json").read_text())
    info = json.loads((root / "models" / "models_info.json").read_text())
    models = set_models(bop)
    vertices = {}
    for obj_id in models:
        mesh = trimesh.load(root / "models" / f"obj_{obj_id:06d}.ply", force="mesh",
                            process=False)
        vertices[obj_id] = np.asarray(mesh.vertices, float)
    syms = {i: symmetries(info[str(i)], vertices[i]) for i in models}
    estimates = read_results(results)
    groups: dict[str, list] = {"mssd": [], "mspd": [], "cm": []}
    n_truth = 0
    for scene in sorted(p for p in (root / split).iterdir() if p.is_dir() and p.name.isdigit()):
        gts = json.loads((scene / "scene_gt.json").read_text())
        gt_info = json.loads((scene / "scene_gt_info.json").read_text())
        cameras = json.loads((scene / "scene_camera.json").read_text())
        for im_id, instances in gts.items():
            K = np.asarray(cameras[im_id]["cam_K"], float).reshape(3, 3)
            found = estimates.get((int(scene.name), int(im_id)), [])
            for obj_id in {a["obj_id"] for a in instances if a["obj_id"] in models}:
                truths = []
                for a, a_info in zip(instances, gt_info[im_id]):
                    if a["obj_id"] == obj_id and a_info["visib_fract"] >= MIN_VISIBLE:
                        pose = np.eye(4)
                        pose[:3, :3] = np.asarray(a["cam_R_m2c"], float).reshape(3, 3)
                        pose[:3, 3] = a["cam_t_m2c"]
                        truths.append(pose)
                if not truths:
                    continue
                n_truth += len(truths)
                mine = [(s, p) for i, s, p in found if i == obj_id]
                v, sy = vertices[obj_id], syms[obj_id]
                diameter = float(info[str(obj_id)]["diameter"])  # MSSD: a share of it
                groups["mssd"].append([(s, [mssd(p, t, v, sy) / diameter for t in truths])
                                       for s, p in mine])
                groups["mspd"].append([(s, [mspd(p, t, v, sy, K) for t in truths])
                                       for s, p in mine])
                groups["cm"].append([(s, [float(np.linalg.norm(p[:3, 3] - t[:3, 3]))
                                          for t in truths]) for s, p in mine])
    mssd_share = recall_curve(groups["mssd"], n_truth, MSSD_THRESHOLDS)
    mspd_px = recall_curve(groups["mspd"], n_truth, MSPD_THRESHOLDS * camera["width"] / 640)
    cm = recall_curve(groups["cm"], n_truth, np.array([LYSENKOV_MM]))
    return {"instances": n_truth, "AR_MSSD": float(mssd_share.mean()),
            "AR_MSPD": float(mspd_px.mean()), "recall_2cm": float(cm[0]),
            "MSSD_recall": dict(zip(map(lambda x: round(float(x), 2), MSSD_THRESHOLDS),
                                    map(float, mssd_share))),
            "MSPD_recall": dict(zip(map(int, MSPD_THRESHOLDS), map(float, mspd_px)))}


def markdown_table(summary: dict) -> str:
    lines = [f"Pose estimation on the BOP set {summary['bop']} ({summary['instances']} visible "
             "instances of its glass objects):", "",
             "| method | AR_MSSD | AR_MSPD | within 2 cm | results |",
             "| --- | ---: | ---: | ---: | --- |"]
    for method, row in summary["methods"].items():
        lines.append(f"| {method} | {row['AR_MSSD']:.3f} | {row['AR_MSPD']:.3f} | "
                     f"{row['recall_2cm']:.1%} | `{row['results']}` |")
    return "\n".join(lines) + "\n"


def run_bop_eval(config: BopEvalConfig, out: Path, progress=None, workers=None,
                 restart: bool = False) -> dict:
    """Runs (or resumes) the methods on every scene of the set; writes one BOP19 results CSV
    per method beside `out` (`<out stem>_<method>.csv`), their scores to `out` (JSON) and a
    markdown table."""
    out = Path(out)
    settings = {**asdict(config), "bop": str(Path(config.bop).resolve())}
    run = run_resumable(out, config.scene_ids, partial(evaluate_scene, config=config),
                        settings, partial(is_whole, config=config), progress=progress,
                        workers=workers or Workers(), restart=restart)
    methods = {}
    for method in config.methods:
        csv_path = write_results(run.records, method,
                                 out.with_name(f"{out.stem}_{method_stem(method)}.csv"))
        methods[method] = {**score(config.bop, csv_path, config.split),
                           "results": csv_path.name}
    summary = {"experiment": "pose estimation on a BOP set (BOP19 results, MSSD, MSPD)",
               "bop": settings["bop"], "split": config.split,
               "instances": next(iter(methods.values()))["instances"], "methods": methods,
               "scenes": len(run.records), "config": settings, "code": run.codes,
               "machine": machine()}
    write_summary(out, summary, markdown_table(summary))
    return summary
