"""Append-only per-scene results, so that an interrupted experiment resumes where it stopped."""

from __future__ import annotations

import json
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
