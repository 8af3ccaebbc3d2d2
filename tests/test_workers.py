"""Experiments on workers: the same records on 1 or 2 local processes and on Ray, and a
worker that dies loses only its own scene."""

from __future__ import annotations

import multiprocessing as mp
import os

import pytest

from transgrasp.experiments import DetectionEvalConfig, run_detection_eval
from transgrasp.experiments.results_log import ResultsLog, without_timings
from transgrasp.experiments.workers import WorkerError, Workers, map_seeds


def _records(out):
    records = ResultsLog(out.with_suffix(".scenes.jsonl")).load()
    return [without_timings(records[seed]) for seed in sorted(records)]


@pytest.mark.slow
def test_the_records_do_not_depend_on_the_workers(tmp_path) -> None:
    config = DetectionEvalConfig(scenes=2, seed_start=5000, width=160, height=120,
                                 methods=("thesis", "lysenkov"))
    runs = {}
    for name, workers in (("one", Workers()), ("two", Workers(processes=2)),
                          ("ray", Workers(ray=""))):
        out = tmp_path / name / "detection.json"
        summary = run_detection_eval(config, out, workers=workers)
        runs[name] = (_records(out), without_timings(summary["methods"]))
    assert runs["one"] == runs["two"] == runs["ray"]
    assert runs["one"][1]["thesis"]["glass_in_view"] > 0


def _dies_in_a_worker(seed: int) -> dict:
    if mp.parent_process() is not None:
        os._exit(3)  # a worker process killed mid-scene
    return {"seed": seed}


def test_a_dead_worker_loses_only_its_own_scene() -> None:
    """The spawned worker dies on the first seed it is handed (seed 1, handed out before
    this process starts on the rest); this process does the others."""
    got = []
    lost = map_seeds(_dies_in_a_worker, [1, 2, 3, 4], Workers(processes=2), got.append)
    assert 1 in lost
    assert sorted(lost + [r["seed"] for r in got]) == [1, 2, 3, 4]
    assert not set(lost) & {r["seed"] for r in got}


def _raises_in_a_worker(seed: int) -> dict:
    if mp.parent_process() is not None:
        raise ValueError(f"bad seed {seed}")
    return {"seed": seed}


def _raises_here(seed: int) -> dict:
    if mp.parent_process() is None:
        raise ValueError(f"bad seed {seed} here")
    return {"seed": seed}


def test_a_scene_that_raises_stops_the_run_with_its_traceback() -> None:
    before = set(mp.active_children())  # other tests' (vector envs) may still be running
    with pytest.raises(WorkerError, match="bad seed 1"):
        map_seeds(_raises_in_a_worker, [1, 2, 3], Workers(processes=2), lambda r: None)
    with pytest.raises(ValueError, match="here"):
        map_seeds(_raises_here, [1, 2, 3], Workers(processes=2), lambda r: None)
    assert set(mp.active_children()) <= before  # the workers were stopped


def test_worker_settings_are_checked() -> None:
    with pytest.raises(ValueError, match="processes"):
        Workers(processes=0)
    with pytest.raises(ValueError, match="either"):
        Workers(processes=2, ray="")
