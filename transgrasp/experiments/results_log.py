"""Append-only per-scene results, so that an interrupted experiment resumes where it stopped."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from pathlib import Path

from transgrasp.experiments.workers import Workers, map_seeds


class ResultsLog:
    """One JSON object per line, keyed by seed; lines are written whole and flushed."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)

    def load(self) -> dict[int, dict]:
        """Finished records by seed; a torn last line (a run killed mid-write) is ignored."""
        records: dict[int, dict] = {}
        if not self.path.exists():
            return records
        for line in self.path.read_text().splitlines():
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue
            records[int(record["seed"])] = record
        return records

    def append(self, record: dict) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        torn = False
        if self.path.exists() and self.path.stat().st_size:
            with self.path.open("rb") as handle:
                handle.seek(-1, 2)
                torn = handle.read(1) != b"\n"
        with self.path.open("a") as handle:
            if torn:
                handle.write("\n")  # drop into a fresh line after a torn write
            handle.write(json.dumps(record) + "\n")
            handle.flush()


TIMINGS = ("seconds", "ms_per_frame", "wall_seconds")  # the fields that vary run to run


def without_timings(value):
    """`value` (a record or summary, nested dicts and lists) without its `TIMINGS` fields:
    what must come out the same on any workers."""
    if isinstance(value, dict):
        return {k: without_timings(v) for k, v in value.items() if k not in TIMINGS}
    if isinstance(value, list):
        return [without_timings(v) for v in value]
    return value


def run_resumable(out: Path, seeds: Iterable[int], evaluate: Callable[[int], dict],
                  is_complete: Callable[[dict], bool] = lambda record: True,
                  progress: Callable[[int], object] | None = None,
                  workers: Workers = Workers()) -> list[dict]:
    """Records for `seeds`, evaluating (on `workers`) only those not already in the log
    beside `out`; each record is logged as it arrives. `evaluate` must pickle (a module
    function, or a functools.partial of one) when it runs on other processes or on Ray."""
    log = ResultsLog(Path(out).with_suffix(".scenes.jsonl"))
    done = log.load()
    seeds = list(seeds)
    todo = [seed for seed in seeds if seed not in done or not is_complete(done[seed])]
    if progress is not None and len(seeds) > len(todo):
        progress(len(seeds) - len(todo))

    def record(result: dict) -> None:
        done[int(result["seed"])] = result
        log.append(result)
        if progress is not None:
            progress(1)

    lost = map_seeds(evaluate, todo, workers, record)
    if lost:
        raise LostScenes(f"{len(lost)} scenes were lost to a worker that died ({lost[:5]}…); "
                         "what finished is in the log: rerun to redo the rest")
    return [done[seed] for seed in seeds]


class LostScenes(RuntimeError):
    """A worker died: its scenes are not in the log (rerun to redo them)."""


def write_results(out: Path, summary: dict, markdown: str) -> None:
    """`out` as JSON, replaced whole (never half-written), and the markdown table beside it."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    temporary = out.with_suffix(".json.tmp")
    temporary.write_text(json.dumps(summary, indent=2) + "\n")
    temporary.replace(out)
    out.with_suffix(".md").write_text(markdown)
