"""The `transgrasp` command line: the README's main job and its errors."""

from __future__ import annotations

import json

import imageio.v3 as iio
import numpy as np

from transgrasp_env.cli import main


def test_scene_command_writes_pictures_and_a_summary(tmp_path, capsys) -> None:
    out = tmp_path / "scene"
    assert main(["scene", "--seed", "4", "--out", str(out), "--width", "160", "--height", "120"]) == 0
    summary = json.loads((out / "scene.json").read_text())
    assert summary["seed"] == 4 and len(summary["objects"]) == 8
    assert iio.imread(out / "head_camera.png").shape == (120, 160, 3)
    assert iio.imread(out / "overview.png").std() > 5  # not a blank frame
    printed = capsys.readouterr().out
    assert all(o["name"] in printed for o in summary["objects"])


def test_scene_command_reports_bad_requests_without_a_traceback(tmp_path, capsys) -> None:
    assert main(["scene", "--distance", "0.9", "0.4", "--out", str(tmp_path)]) == 2
    assert "distance_range" in capsys.readouterr().err


def test_capture_command_records_a_frame_perception_can_read(tmp_path, capsys) -> None:
    from perception import read_rgbd

    out = tmp_path / "frames"
    assert main(["capture", "--seed", "2", "--out", str(out), "--width", "160",
                 "--height", "120"]) == 0
    frame = read_rgbd(out / "seed0002_rgb.png", out / "seed0002_depth.png",
                      out / "seed0002_intrinsics.json")
    assert frame.rgb.shape == (120, 160, 3) and frame.depth.shape == (120, 160)
    assert 0.01 < np.isnan(frame.depth).mean() < 0.9
    assert "without depth" in capsys.readouterr().out
