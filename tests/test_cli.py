"""The `transgrasp` command line: the README's main job and its errors."""

from __future__ import annotations

import json

import imageio.v3 as iio
import numpy as np

from transgrasp.cli import main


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


def test_detect_command_on_a_recorded_frame_with_and_without_models(tmp_path, capsys) -> None:
    frames = tmp_path / "frames"
    assert main(["capture", "--seed", "2", "--out", str(frames), "--width", "320",
                 "--height", "240"]) == 0
    files = [str(frames / f"seed0002_{part}") for part in ("rgb.png", "depth.png",
                                                           "intrinsics.json")]
    arguments = ["detect", "--rgb", files[0], "--depth", files[1], "--intrinsics", files[2]]
    assert main([*arguments, "--out", str(tmp_path / "free")]) == 0
    assert main([*arguments, "--out", str(tmp_path / "models"), "--models", "goblet_a",
                 "goblet_b", "beaker_250ml", "graduated_cylinder_100ml",
                 "test_tube_16x150"]) == 0
    free = json.loads((tmp_path / "free" / "seed0002_thesis_candidates.json").read_text())
    known = json.loads((tmp_path / "models" / "seed0002_thesis_candidates.json").read_text())
    assert free["candidates"] and known["candidates"]
    assert all("model_fit" in c["scores"] for c in known["candidates"])
    assert not any("model_fit" in c["scores"] for c in free["candidates"])
    # with models every candidate is recognised and placed, in front of the camera
    assert "estimates" not in free and len(known["estimates"]) == len(known["candidates"])
    for estimate in known["estimates"]:
        assert estimate["model"] in ("goblet_a", "goblet_b", "beaker_250ml",
                                     "graduated_cylinder_100ml", "test_tube_16x150")
        pose = np.array(estimate["camera_from_object"])
        assert pose.shape == (4, 4) and 0.3 < pose[2, 3] < 2.0 and 0 <= estimate["score"] <= 1
    assert main([*arguments, "--out", str(tmp_path / "all"), "--models", "all"]) == 0
    assert "in the camera frame" in capsys.readouterr().out
    assert main([*arguments, "--out", str(tmp_path / "bad"), "--models", "no_such_glass"]) == 2
    assert "no_such_glass" in capsys.readouterr().err
