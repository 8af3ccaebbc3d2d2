"""The Table 6.1 experiment: counts that add up, the thesis's metric definitions, resuming."""

from __future__ import annotations

import json

import numpy as np
import pytest

from transgrasp.experiments import DetectionEvalConfig, match_candidates, run_detection_eval


def test_matching_is_one_to_one_and_names_errors_on_opaque_objects() -> None:
    ids = np.full((20, 40), -1)
    ids[2:10, 2:10] = 0  # glass
    ids[2:10, 20:28] = 1  # opaque
    exact = ids == 0
    half = np.zeros_like(exact)
    half[2:10, 2:6] = True  # IoU 0.5 with the glass
    counts = match_candidates([exact, exact.copy(), ids == 1, half], ids, [0], [1], 0.5)
    assert counts == {"candidates": 4, "correct": 1, "glass_in_view": 1, "glass_retrieved": 1,
                      "on_opaque_objects": 1, "elsewhere": 2}


def test_a_small_run_writes_json_and_markdown_and_resumes(tmp_path) -> None:
    out = tmp_path / "detection.json"
    config = DetectionEvalConfig(scenes=1, seed_start=5000, width=320, height=240)
    first = run_detection_eval(config, out)
    log = out.with_suffix(".scenes.jsonl")
    assert len(log.read_text().splitlines()) == 2  # its settings, one scene
    bigger = DetectionEvalConfig(scenes=2, seed_start=5000, width=320, height=240)
    summary = run_detection_eval(bigger, out)
    assert len(log.read_text().splitlines()) == 3  # the first scene was not run again
    assert summary["seeds"] == [5000, 5001]
    on_disk = json.loads(out.read_text())
    assert on_disk["machine"]["cores"] >= 1 and on_disk["code"][0].startswith("transgrasp")
    for method in ("thesis", "lysenkov"):
        result = on_disk["methods"][method]
        assert result["candidates"] == result["correct"] + result["on_opaque_objects"] + result["elsewhere"]
        assert result["glass_in_view"] >= 5  # five thesis objects per scene, mostly in view
        if result["candidates"]:
            assert result["precision"] == pytest.approx(result["correct"] / result["candidates"])
        assert result["recall"] == pytest.approx(result["glass_retrieved"] / result["glass_in_view"])
    assert first["methods"]["thesis"]["glass_in_view"] <= on_disk["methods"]["thesis"]["glass_in_view"]
    assert "| thesis method" in out.with_suffix(".md").read_text()
    plot = out.with_suffix(".png")  # recall and precision by distance, beside the JSON
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and plot.stat().st_size > 10_000


def test_bad_experiment_settings_are_refused() -> None:
    with pytest.raises(ValueError, match="methods"):
        DetectionEvalConfig(methods=("nonsense",))
    with pytest.raises(ValueError, match="scenes"):
        DetectionEvalConfig(scenes=0)
