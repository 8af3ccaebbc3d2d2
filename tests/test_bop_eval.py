"""Pose estimation on a BOP-format set: BOP19 results the toolkit's rules accept, scored with
MSSD and MSPD (the true poses score 1.0, a pose off by more than the largest threshold 0)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from perception.pose_metrics import MSSD_THRESHOLDS, mspd, mssd, symmetries
from transgrasp.cli import main
from transgrasp.dataset import DatasetConfig, write_dataset
from transgrasp.experiments.bop_eval import score


@pytest.fixture(scope="module")
def bop_set(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("bop") / "set"
    write_dataset(DatasetConfig(scenes=2, views=1, seed_start=360, width=320, height=240), out)
    return out


def _truth_csv(bop: Path, path: Path, shift_mm: float = 0.0) -> Path:
    """The set's own annotations written as a BOP19 results file (a reader-side writer,
    independent of the project's), each translation moved `shift_mm` along x."""
    rows = ["scene_id,im_id,obj_id,score,R,t,time"]
    for scene in sorted((bop / "train").iterdir()):
        for im_id, instances in json.loads((scene / "scene_gt.json").read_text()).items():
            for a in instances:
                t = np.asarray(a["cam_t_m2c"]) + [shift_mm, 0, 0]
                rows.append(f"{int(scene.name)},{im_id},{a['obj_id']},1.0,"
                            f"{' '.join(map(str, a['cam_R_m2c']))},{' '.join(map(str, t))},-1")
    path.write_text("\n".join(rows) + "\n")
    return path


def _check_bop_results(path: Path) -> None:
    """The BOP toolkit's checks on a results file: its header, 9 numbers of R (a rotation),
    3 of t, one time per image."""
    times: dict[tuple[str, str], str] = {}
    with path.open() as handle:
        reader = csv.reader(handle)
        assert next(reader) == ["scene_id", "im_id", "obj_id", "score", "R", "t", "time"]
        for row in reader:
            scene_id, im_id, obj_id, score_, R, t, seconds = row
            int(scene_id), int(im_id), int(obj_id), float(score_)
            rotation = np.array(R.split(), float).reshape(3, 3)
            assert np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-5)
            assert len(t.split()) == 3
            assert times.setdefault((scene_id, im_id), seconds) == seconds


def test_the_true_poses_score_one_and_a_far_pose_zero(bop_set, tmp_path) -> None:
    exact = score(str(bop_set), _truth_csv(bop_set, tmp_path / "truth.csv"))
    assert exact["instances"] > 0
    assert exact["AR_MSSD"] == pytest.approx(1.0) and exact["AR_MSPD"] == pytest.approx(1.0)
    far = score(str(bop_set), _truth_csv(bop_set, tmp_path / "far.csv", shift_mm=500.0))
    assert far["AR_MSSD"] == 0.0 and far["recall_2cm"] == 0.0


def test_a_turn_about_the_axis_of_a_solid_of_revolution_costs_nothing() -> None:
    angles = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    ring = np.stack([40 * np.cos(angles), 40 * np.sin(angles), np.zeros(64)], 1)
    vertices = np.vstack([ring, ring + [0, 0, 90]])
    info = {"diameter": float(np.hypot(80, 90)),
            "symmetries_continuous": [{"axis": [0, 0, 1], "offset": [0, 0, 0]}]}
    truth = np.eye(4)
    truth[:3, 3] = [0, 0, 800]
    turned = truth.copy()
    turned[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    K = np.array([[500.0, 0, 320], [0, 500.0, 240], [0, 0, 1]])
    syms = symmetries(info, vertices)
    assert mssd(turned, truth, vertices, syms) < 0.01 * info["diameter"] + 1e-6
    assert mssd(turned, truth, vertices, symmetries({"diameter": 1.0}, vertices)) > 50
    assert mspd(turned, truth, vertices, syms, K) < 1.0
    assert len(MSSD_THRESHOLDS) == 10


@pytest.mark.slow
def test_eval_pose_on_a_bop_set_writes_results_the_toolkit_accepts(bop_set, tmp_path) -> None:
    out = tmp_path / "pose_bop.json"
    assert main(["eval", "pose", "--bop", str(bop_set), "--methods", "ours",
                 "--out", str(out)]) == 0
    summary = json.loads(out.read_text())
    ours = summary["methods"]["ours"]
    _check_bop_results(tmp_path / ours["results"])
    assert 0.0 <= ours["AR_MSPD"] <= 1.0 and 0.0 <= ours["AR_MSSD"] <= 1.0
    assert ours["recall_2cm"] > 0  # it finds and places some of the glass
