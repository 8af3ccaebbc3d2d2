"""`transgrasp dataset`: one worker against two on the same set, in the same run.

Run: python benchmarks/dataset_speed.py [--scenes 20] [--views 4] [--seed-start 0] [--repeats 3]
Writes the set with 1 and with 2 workers, alternately, `--repeats` times each (640x480,
into temporary folders), times each whole run (models, camera, every scene, workers
started included), checks the sets hold the same bytes, and prints a markdown table of
the median times (the machine's speed drifts between runs; alternating shares the drift). Targets (issue): --workers 2 in <= 0.7 x the time of
--workers 1, and >= 4 frames/s per core.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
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
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    config = DatasetConfig(scenes=args.scenes, views=args.views, seed_start=args.seed_start)
    frames = config.scenes * config.views
    times: dict[int, list[float]] = {1: [], 2: []}
    with tempfile.TemporaryDirectory() as tmp:
        for repeat in range(args.repeats):
            for count in (1, 2):
                out = Path(tmp) / f"workers_{count}_{repeat}"
                start = time.perf_counter()
                write_dataset(config, out, workers=Workers(processes=count))
                times[count].append(time.perf_counter() - start)
        identical = all(same_files(Path(tmp) / "workers_1_0", Path(tmp) / f"workers_{count}_{r}")
                        for count in (1, 2) for r in range(args.repeats))
    print(f"{config.scenes} scenes x {config.views} views, {config.width}x{config.height}; "
          f"{platform.machine()}, {os.cpu_count()} cores; {args.repeats} runs each, "
          f"alternating; identical files: {identical}\n")
    print("| workers | median seconds | runs | frames/s | frames/s per worker | time vs 1 worker |")
    print("| ---: | ---: | --- | ---: | ---: | ---: |")
    base = statistics.median(times[1])
    for count, runs in times.items():
        seconds = statistics.median(runs)
        print(f"| {count} | {seconds:.1f} | {' '.join(f'{t:.1f}' for t in runs)} | "
              f"{frames / seconds:.2f} | {frames / seconds / count:.2f} | {seconds / base:.2f} |")


if __name__ == "__main__":
    main()
