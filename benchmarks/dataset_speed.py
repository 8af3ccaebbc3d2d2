"""`transgrasp dataset`: one worker against two on the same set, in the same run.

Run: python benchmarks/dataset_speed.py [--scenes 20] [--views 4] [--seed-start 0]
Writes the set twice (640x480, into temporary folders), times each whole run (models,
camera, every scene, workers started included), checks the two sets hold the same bytes,
and prints a markdown table. Targets (issue): --workers 2 in <= 0.7 x the time of
--workers 1, and >= 4 frames/s per core.
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

from transgrasp.dataset import DatasetConfig, write_dataset
from transgrasp.experiments.workers import Workers


def same_files(a: Path, b: Path) -> bool:
    names = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file() and p.suffix != ".jsonl")
    return all((a / n).read_bytes() == (b / n).read_bytes() for n in names) and \
        len(names) == sum(1 for p in b.rglob("*") if p.is_file() and p.suffix != ".jsonl")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=20)
    parser.add_argument("--views", type=int, default=4)
    parser.add_argument("--seed-start", type=int, default=0)
    args = parser.parse_args()
    config = DatasetConfig(scenes=args.scenes, views=args.views, seed_start=args.seed_start)
    frames = config.scenes * config.views
    rows, dirs = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for count in (1, 2):
            out = Path(tmp) / f"workers_{count}"
            start = time.perf_counter()
            write_dataset(config, out, workers=Workers(processes=count))
            seconds = time.perf_counter() - start
            rows.append((count, seconds, frames / seconds, frames / seconds / count))
            dirs.append(out)
        identical = same_files(*dirs)
    print(f"{config.scenes} scenes x {config.views} views, {config.width}x{config.height}; "
          f"{platform.machine()}, {os.cpu_count()} cores; identical files: {identical}\n")
    print("| workers | seconds | frames/s | frames/s per worker | time vs 1 worker |")
    print("| ---: | ---: | ---: | ---: | ---: |")
    for count, seconds, rate, per_core in rows:
        print(f"| {count} | {seconds:.1f} | {rate:.2f} | {per_core:.2f} | "
              f"{seconds / rows[0][1]:.2f} |")


if __name__ == "__main__":
    main()
