"""The per-scene results log: whole lines, a torn last line survived, timings set aside."""

from __future__ import annotations

from transgrasp.experiments.results_log import ResultsLog, without_timings


def test_a_torn_last_line_is_skipped_and_the_next_record_starts_a_line(tmp_path) -> None:
    log = ResultsLog(tmp_path / "run.scenes.jsonl")
    log.append({"seed": 1, "ok": True})
    with log.path.open("a") as handle:
        handle.write('{"seed": 2, "ok"')  # a run killed mid-write
    log.append({"seed": 3, "ok": False})
    assert log.load() == {1: {"seed": 1, "ok": True}, 3: {"seed": 3, "ok": False}}
    assert log.path.read_text().count("\n") == 3


def test_timings_are_taken_out_at_any_depth() -> None:
    record = {"seed": 4, "wall_seconds": 1.2, "methods": {"a": {"seconds": 3, "recall": 0.5}},
              "runs": [{"ms_per_frame": 9, "n": 1}]}
    assert without_timings(record) == {"seed": 4, "methods": {"a": {"recall": 0.5}},
                                       "runs": [{"n": 1}]}
