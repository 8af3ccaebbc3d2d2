"""Append-only per-scene results, so that an interrupted experiment resumes where it stopped."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from pathlib import Path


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
        text = self.path.read_text() if self.path.exists() else ""
        with self.path.open("a") as handle:
            if text and not text.endswith("\n"):
                handle.write("\n")  # drop into a fresh line after a torn write
            handle.write(json.dumps(record) + "\n")
            handle.flush()


def run_resumable(out: Path, seeds: Iterable[int], evaluate: Callable[[int], dict],
                  is_complete: Callable[[dict], bool] = lambda record: True,
                  progress: Callable[[int], object] | None = None) -> list[dict]:
    """Records for `seeds`, evaluating only those not already in the log beside `out`."""
    log = ResultsLog(Path(out).with_suffix(".scenes.jsonl"))
    done = log.load()
    records = []
    for seed in seeds:
        if seed not in done or not is_complete(done[seed]):
            done[seed] = evaluate(seed)
            log.append(done[seed])
        records.append(done[seed])
        if progress is not None:
            progress(1)
    return records


def write_results(out: Path, summary: dict, markdown: str) -> None:
    """`out` as JSON, replaced whole (never half-written), and the markdown table beside it."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    temporary = out.with_suffix(".json.tmp")
    temporary.write_text(json.dumps(summary, indent=2) + "\n")
    temporary.replace(out)
    out.with_suffix(".md").write_text(markdown)
