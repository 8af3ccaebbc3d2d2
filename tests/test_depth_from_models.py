"""Glass depth drawn from known objects: a cup's outer wall where the ray meets it, its far
inner wall through its mouth, and holes along its outline; readings in front kept."""

from __future__ import annotations

import numpy as np

from perception.depth_from_models import WALL, ModelDepthCompleter, model_depth
from perception.detection import Detection
from perception.pose_model import PoseModel

K = np.array([[500.0, 0.0, 80.0], [0.0, 500.0, 60.0], [0.0, 0.0, 1.0]])
CUP = PoseModel.from_profile("cup", [[0.03, 0.0], [0.03, 0.10]])  # a 6 cm cylinder, 10 cm tall


def _standing(distance: float, tilt_deg: float) -> np.ndarray:
    """The cup's bottom centre `distance` m ahead, its axis up, seen from `tilt_deg` above."""
    tilt = np.radians(tilt_deg)
    rotation = np.array([[1.0, 0.0, 0.0],
                         [0.0, -np.sin(tilt), -np.cos(tilt)],
                         [0.0, np.cos(tilt), -np.sin(tilt)]])  # object z (up) -> camera -y
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = rotation, [0.0, 0.0, distance]
    return pose


def test_a_cup_seen_level_shows_its_front_wall_at_its_distance_less_its_radius() -> None:
    depth = model_depth(CUP, _standing(0.6, 0.0), K, (120, 160))
    # the column through the axis, 5 cm up the cup (image rows go down): its front wall
    row = int(round(K[1, 2] - K[1, 1] * 0.05 / 0.6))
    assert abs(depth[row, 80] - (0.6 - 0.03)) < 0.002
    assert np.isnan(depth[row, 80 + int(K[0, 0] * 0.04 / 0.6)])  # beside the cup: nothing
    assert np.isnan(depth[5, 5])


def test_through_its_mouth_a_ray_meets_the_far_inner_wall_not_a_lid() -> None:
    pose = _standing(0.6, 40.0)  # looking down into it
    pose[1, 3] = 0.06  # its foot below the image centre, its mouth in view
    depth = model_depth(CUP, pose, K, (120, 160))
    mouth = pose[:3, :3] @ [0.0, 0.0, 0.10] + pose[:3, 3]  # the centre of its top
    u, v = (K @ mouth)[:2] / mouth[2]
    inside = depth[int(round(v)), int(round(u))]
    # a lid would be at the mouth's depth; the far inner wall lies about a radius behind it
    assert inside > mouth[2] + 0.015
    assert inside < mouth[2] + 0.03 / np.cos(np.radians(40)) + WALL + 0.01


class _OneCup:
    def __init__(self, pose: np.ndarray) -> None:
        self.pose = pose


def test_the_completer_draws_the_recognised_cup_and_keeps_what_stands_in_front(monkeypatch):
    import perception.depth_from_models as module

    pose = _standing(0.6, 0.0)
    truth = model_depth(CUP, pose, K, (120, 160))

    class Estimate:
        model, camera_from_object = "cup", pose

    monkeypatch.setattr(module, "estimate_poses", lambda *args, **kwargs: [Estimate()])
    depth = np.full((120, 160), 1.5, np.float32)  # a wall behind
    on_cup = np.isfinite(truth)
    depth[on_cup] = np.nan  # the Kinect sees nothing on the glass
    depth[40:44, 70:90] = 0.4  # but reads a finger in front of it
    outline = np.zeros_like(on_cup)
    outline[:, 1:] |= on_cup[:, :-1] & ~on_cup[:, 1:]  # one pixel right of the cup: a hole too
    depth[outline] = np.nan
    completer = ModelDepthCompleter(lambda rgb, d, k: Detection((), (), {}), [CUP],
                                    lambda rgb, d, k: np.where(np.isfinite(d), d, 9.0))
    out = completer(np.zeros((120, 160, 3), np.uint8), depth, K)
    cup_only = on_cup.copy()
    cup_only[40:44, 70:90] = False
    assert np.allclose(out[cup_only], truth[cup_only])
    assert np.all(out[40:44, 70:90][np.isfinite(truth[40:44, 70:90])] == np.float32(0.4))
    assert np.all(out[outline] < 1.0)  # outline holes take the cup's depth, not the fallback's
    assert np.all(out[~on_cup & ~outline] == depth[~on_cup & ~outline])


def test_the_completer_and_the_learned_detector_name_bad_models() -> None:
    import pytest

    from perception.learned import LearnedSegmenter

    fallback = lambda rgb, d, k: d  # noqa: E731
    with pytest.raises(ValueError, match="at least one PoseModel"):
        ModelDepthCompleter(lambda rgb, d, k: Detection((), (), {}), [], fallback)
    with pytest.raises(ValueError, match="unique"):
        ModelDepthCompleter(lambda rgb, d, k: Detection((), (), {}), [CUP, CUP], fallback)
    with pytest.raises(TypeError, match="PoseModel instances, got str"):
        LearnedSegmenter("segmenter_rgbd", models=["beaker_250ml"])
