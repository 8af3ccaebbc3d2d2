"""Misuse and faults, as a new user meets them: each gives a clear error naming what is
wrong, or the right result, and no file is lost that the run did not write."""

from __future__ import annotations

import json
import multiprocessing as mp
import pickle
import time
from pathlib import Path

import cv2
import gymnasium as gym
import numpy as np
import pytest

import transgrasp_env  # noqa: F401  (registers the env)
from perception import RGBDFrame, detect, read_rgbd, write_rgbd
from transgrasp.cli import main
from transgrasp.dataset import DatasetConfig, write_dataset
from transgrasp.experiments.grasp_eval import GraspEvalConfig, run_grasp_eval
from transgrasp.experiments.results_log import (ResultsLog, ResumeWarning, RunLogError,
                                                run_resumable)
from transgrasp.experiments.workers import EngineError, Workers
from transgrasp_env.errors import RenderingError
from transgrasp_env.objects import ObjectDefinitionError, glass_pose_models, load_object
from transgrasp_env.scene import build_scene

K = np.array([[300.0, 0, 80], [0, 300.0, 60], [0, 0, 1]])


# --- 0. a split decision that does not rest on a CPU's last bits -------------------------

def test_the_tube_behind_the_beaker_is_placed_the_same_under_dft_rounding_noise(
        monkeypatch) -> None:
    """OpenCV correlates large templates by DFT, whose last bits differ between CPUs; the
    model fit's decisions must not turn on them."""
    from tests.test_detection import (  # the scene of the test that a CPU tipped
        test_a_tube_mostly_hidden_behind_a_beaker_is_split_off_by_what_it_leaves as split)

    exact = cv2.matchTemplate
    for seed in range(4):
        rng = np.random.default_rng(seed)

        def noisy(image, template, method, rng=rng):
            result = exact(image, template, method)
            return result + rng.uniform(-2e-4, 2e-4, result.shape).astype(result.dtype)

        monkeypatch.setattr(cv2, "matchTemplate", noisy)
        split()


# --- 1. logs keep their settings -------------------------------------------------------

def _square(seed: int) -> dict:
    return {"seed": seed, "value": seed * seed}


def test_a_log_is_resumed_only_under_its_own_settings(tmp_path) -> None:
    out = tmp_path / "run.json"
    run = run_resumable(out, range(3), _square, {"poses": "perceived", "seed_start": 0})
    assert [r["value"] for r in run.records] == [0, 1, 4] and len(run.codes) == 1
    with pytest.raises(RunLogError, match="poses: 'perceived' in the log, 'truth' now"):
        run_resumable(out, range(3), _square, {"poses": "truth", "seed_start": 0})
    again = run_resumable(out, range(3), _square, {"poses": "truth", "seed_start": 0},
                          restart=True)
    assert [r["value"] for r in again.records] == [0, 1, 4]
    assert ResultsLog(out.with_suffix(".scenes.jsonl")).read().settings["poses"] == "truth"


def test_a_log_without_settings_is_not_resumed(tmp_path) -> None:
    out = tmp_path / "old.json"
    ResultsLog(out.with_suffix(".scenes.jsonl")).append({"seed": 0, "value": 0})
    with pytest.raises(RunLogError, match="no settings header"):
        run_resumable(out, range(2), _square, {"a": 1})


def test_log_lines_that_are_not_whole_records_are_redone_and_said(tmp_path) -> None:
    out = tmp_path / "run.json"
    run_resumable(out, range(3), _square, {"a": 1})
    log = out.with_suffix(".scenes.jsonl")
    with log.open("a") as handle:
        handle.write('123\n{"object": "x"}\n{"seed": 1}\n')
    with pytest.warns(ResumeWarning, match=r"redoing 1 logged scenes .*seeds \[1\]"):
        run = run_resumable(out, range(3), _square, {"a": 1},
                            is_complete=lambda r: r["value"] >= 0)
    assert [r["value"] for r in run.records] == [0, 1, 4]


def test_default_grasp_logs_differ_by_every_setting_that_changes_results() -> None:
    stems = {GraspEvalConfig(seed_start=s, poses=p, arm=a, base_motion=b, width=w).default_stem
             for s in (0, 1) for p in ("perceived", "truth") for a in ("right", "auto")
             for b in (False, True) for w in (640, 320)}
    assert len(stems) == 32
    # and the tables say what perceived: the setting names a plugged-in detector
    assert GraspEvalConfig().setting == "fixed base, right arm"
    assert GraspEvalConfig(arm="auto", detector="learned_rgbd").setting == (
        "fixed base, either arm, detector learned_rgbd")


@pytest.mark.slow
def test_eval_grasp_refuses_another_settings_log_and_redoes_a_foreign_record(tmp_path) -> None:
    out = tmp_path / "grasp.json"
    truth = GraspEvalConfig(scenes=1, seed_start=0, poses="truth")
    first = run_grasp_eval(truth, out)
    with pytest.raises(RunLogError, match="poses: 'truth' in the log, 'perceived' now"):
        run_grasp_eval(GraspEvalConfig(scenes=1, seed_start=0, poses="perceived"), out)
    with pytest.raises(RunLogError, match="seed_start: 0 in the log, 1 now"):
        run_grasp_eval(GraspEvalConfig(scenes=1, seed_start=1, poses="truth"), out)
    log = ResultsLog(out.with_suffix(".scenes.jsonl"))
    record = log.load()[0]
    log.append({**record, "object": "test_tube_16x150" if record["object"] != "test_tube_16x150"
                else "beaker_250ml"})  # a record of another placement under this seed
    with pytest.warns(ResumeWarning, match="seeds \\[0\\]"):
        again = run_grasp_eval(truth, out)
    assert json.dumps(again["by_object"]) == json.dumps(first["by_object"])  # NaN: none placed


# --- 2, 3. data-set folders and resumes -------------------------------------------------

SMALL = DatasetConfig(scenes=2, views=1, seed_start=350, width=80, height=60)


def test_a_dataset_is_never_written_into_a_folder_that_is_not_its_own(tmp_path) -> None:
    out = tmp_path / "mine"
    (out / "models").mkdir(parents=True)
    (out / "train" / "000000").mkdir(parents=True)
    files = {"README.md": "my notes", "camera.json": "{}", "models/obj_000001.ply": "ply",
             "train/000000/important.txt": "keep me"}
    for name, text in files.items():
        (out / name).write_text(text)
    assert main(["dataset", "--scenes", "1", "--views", "1", "--out", str(out)]) == 2
    assert {name: (out / name).read_text() for name in files} == files
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()) == \
        sorted(files)


def test_a_dataset_resume_rewrites_scenes_whose_files_are_cut_or_gone(tmp_path) -> None:
    out = tmp_path / "set"
    write_dataset(SMALL, out)
    scene = out / "train" / "000350"
    rgb = scene / "rgb" / "000000.png"
    whole = rgb.read_bytes()
    rgb.write_bytes(whole[: len(whole) // 2])  # truncated
    gone = out / "train" / "000351"
    gt = (gone / "scene_gt.json").read_text()
    for path in sorted(gone.rglob("*"), reverse=True):
        path.rmdir() if path.is_dir() else path.unlink()
    gone.rmdir()
    with pytest.warns(ResumeWarning, match=r"redoing 2 logged scenes"):
        manifest = write_dataset(SMALL, out)
    assert rgb.read_bytes() == whole and (gone / "scene_gt.json").read_text() == gt
    assert manifest["scene_ids"] == [350, 351]


def test_a_corrupt_manifest_and_an_unwritable_folder_are_named(tmp_path) -> None:
    out = tmp_path / "set"
    write_dataset(DatasetConfig(scenes=1, views=1, seed_start=350, width=80, height=60), out)
    (out / "dataset.json").write_text('{"format": "BOP", ')
    with pytest.raises(RunLogError, match=r"dataset\.json cannot be read as JSON"):
        write_dataset(SMALL, out)
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    start = time.perf_counter()
    with pytest.raises(RunLogError, match="cannot write into"):
        write_dataset(SMALL, blocker / "set")
    assert time.perf_counter() - start < 5  # before the first scene, not after it


def test_a_dataset_resume_under_other_settings_names_them(tmp_path) -> None:
    out = tmp_path / "set"
    write_dataset(DatasetConfig(scenes=1, views=1, seed_start=350, width=80, height=60), out)
    with pytest.raises(RunLogError, match="views: 1 in the log, 2 now"):
        write_dataset(DatasetConfig(scenes=1, views=2, seed_start=350, width=80, height=60), out)


# --- 4, 5. frames and intrinsics --------------------------------------------------------

def _frame() -> tuple[np.ndarray, np.ndarray]:
    rgb = np.full((120, 160, 3), 180, np.uint8)
    depth = np.full((120, 160), 1.0, np.float32)
    depth[40:80, 60:100] = np.nan
    return rgb, depth


@pytest.mark.parametrize("change, message", [
    ((0, 2, 1e6), "principal point"),
    ((2, 2, 0.0), "upper-triangular with K\\[2,2\\] = 1"),
    ((1, 0, 5.0), "upper-triangular"),
    ((0, 0, np.nan), "finite"),
])
def test_bad_intrinsics_are_refused_at_once(change, message) -> None:
    rgb, depth = _frame()
    bad = K.copy()
    bad[change[0], change[1]] = change[2]
    start = time.perf_counter()
    with pytest.raises(ValueError, match=message):
        detect(rgb, depth, bad, models=glass_pose_models(["beaker_250ml"]))
    assert time.perf_counter() - start < 2


def test_empty_images_and_millimetre_depth_are_refused() -> None:
    with pytest.raises(ValueError, match="at least 16x16"):
        detect(np.zeros((0, 0, 3), np.uint8), np.zeros((0, 0), np.float32), K)
    rgb, depth = _frame()
    with pytest.raises(ValueError, match="millimetres"):
        detect(rgb, depth * 1000, K)
    assert detect(rgb, depth, K).candidates is not None  # the same frame in metres runs


def test_recorded_frames_are_checked_against_their_intrinsics_file(tmp_path) -> None:
    rgb, depth = _frame()
    paths = write_rgbd(RGBDFrame(rgb, depth, K), tmp_path, "f")
    meta = json.loads(paths["intrinsics"].read_text())
    wrong_size = tmp_path / "wrong_size.json"
    wrong_size.write_text(json.dumps({**meta, "width": 640, "height": 480}))
    with pytest.raises(ValueError, match="640x480 disagree with the image's 160x120"):
        read_rgbd(paths["rgb"], paths["depth"], wrong_size)
    flat_pose = tmp_path / "flat_pose.json"
    flat_pose.write_text(json.dumps({**meta, "world_from_camera": [[1, 0], [0, 1]]}))
    with pytest.raises(ValueError, match="world_from_camera must be a finite 4x4"):
        read_rgbd(paths["rgb"], paths["depth"], flat_pose)
    with pytest.raises(ValueError, match="a depth image given as the colour one"):
        read_rgbd(paths["depth"], paths["depth"], paths["intrinsics"])
    assert read_rgbd(paths["rgb"], paths["depth"], paths["intrinsics"]).rgb.shape == rgb.shape


def test_models_given_to_perception_must_be_glass(tmp_path, capsys) -> None:
    with pytest.raises(ObjectDefinitionError, match="black_mug is absorber, not glass"):
        glass_pose_models(["black_mug"])
    rgb, depth = _frame()
    paths = write_rgbd(RGBDFrame(rgb, depth, K), tmp_path, "f")
    assert main(["detect", "--rgb", str(paths["rgb"]), "--depth", str(paths["depth"]),
                 "--intrinsics", str(paths["intrinsics"]), "--models", "black_mug",
                 "--out", str(tmp_path / "out")]) == 2
    assert "not glass" in capsys.readouterr().err


# --- 6. object files ---------------------------------------------------------------------

def _object_file(folder: Path, stem: str, name: str, radius: str = "0.03",
                 density: str = "2230.0", top: str = "0.1") -> Path:
    path = folder / f"{stem}.toml"
    path.write_text(f'name = "{name}"\noptical_class = "glass"\ndensity = {density}\n'
                    f"[profile]\npoints = [[{radius}, 0.0], [{radius}, {top}]]\n")
    return path


def test_two_object_files_of_one_name_are_refused_naming_both(tmp_path) -> None:
    one = _object_file(tmp_path, "one", "vial")
    two = _object_file(tmp_path, "two", "vial", radius="0.02")
    with pytest.raises(ObjectDefinitionError, match=r"two\.toml: name: 'vial' is also .*one\.toml"):
        build_scene(0, objects=[one, two], n_distractors=0)
    with pytest.raises(ObjectDefinitionError, match="beaker_250ml"):
        build_scene(0, objects=["beaker_250ml", _object_file(tmp_path, "b", "beaker_250ml")],
                    n_distractors=0)
    assert len(build_scene(0, objects=[one, one], n_distractors=0).objects) == 2


@pytest.mark.parametrize("field, change, message", [
    ("density", dict(density="nan"), "density: must be a finite number"),
    ("density", dict(density="inf"), "density: must be a finite number"),
    ("density", dict(density="1e9"), "density: must be > 0 and at most"),
    ("radius", dict(radius="1e-6"), r"profile.points\[0\]: r must be at least 0.001 m"),
    ("profile", dict(top="nan"), r"profile.points\[1\]: expected \[r, z\], two finite numbers"),
    ("height", dict(top="0.001"), "at least 0.005 m tall"),
])
def test_impossible_object_values_are_refused_naming_the_field(tmp_path, field, change,
                                                               message) -> None:
    path = _object_file(tmp_path, "bad", "bad_vial", **change)
    with pytest.raises(ObjectDefinitionError, match=message):
        load_object(path)


# --- 7. engines --------------------------------------------------------------------------

def test_an_unreachable_ray_address_fails_quickly_naming_it(tmp_path, capsys) -> None:
    start = time.perf_counter()
    with pytest.raises(EngineError, match="no Ray cluster answers at 127.0.0.1:1"):
        Workers(ray="127.0.0.1:1").check()
    out = tmp_path / "set"
    assert main(["dataset", "--scenes", "1", "--views", "1", "--out", str(out),
                 "--ray", "bogus:1234"]) == 2
    assert "bogus:1234" in capsys.readouterr().err and not out.exists()
    assert time.perf_counter() - start < 30


def _reset_in_child(queue) -> None:
    env = gym.make("TransGrasp/PR2GlassGrasp-v0", obs_mode="rgbd", width=32, height=24)
    try:
        env.reset(seed=0)
        queue.put("rendered")
    except RenderingError as error:
        queue.put(str(error))


def test_a_fork_after_rendering_says_why_instead_of_hanging() -> None:
    env = gym.make("TransGrasp/PR2GlassGrasp-v0", obs_mode="rgbd", width=32, height=24)
    env.reset(seed=0)  # this process now holds an EGL context
    queue = mp.get_context("fork").Queue()
    child = mp.get_context("fork").Process(target=_reset_in_child, args=(queue,))
    child.start()
    message = queue.get(timeout=120)
    child.join(timeout=30)
    env.close()
    assert "spawn" in message and "fork" in message


def test_an_rgbd_env_pickles_and_goes_on_as_the_original() -> None:
    env = gym.make("TransGrasp/PR2GlassGrasp-v0", obs_mode="rgbd", width=32, height=24)
    env.reset(seed=3)
    copy = pickle.loads(pickle.dumps(env))
    action = np.zeros(env.action_space.shape, env.action_space.dtype)
    first, *_ = env.step(action)
    second, *_ = copy.step(action)
    for key in first:
        assert np.array_equal(first[key], second[key]), key
    env.close()
    copy.close()
