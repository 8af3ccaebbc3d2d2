"""One experiment on each engine: in-process, two local workers, Ray on a local instance.

Run: python benchmarks/engines.py [--scenes 8] [--seed-start 4000]
Runs `eval detection` (640x480, every method) on the same seeds with each engine, prints
the wall time of each and whether its summary JSON equals the one-worker run's once the
timings (`seconds`, `ms_per_frame`) are taken out. Target (issue): `--ray` and
`--workers 1` give the same JSON except timings.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

from transgrasp.experiments import DetectionEvalConfig, run_detection_eval
from transgrasp.experiments.results_log import without_timings
from transgrasp.experiments.workers import Workers


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=8)
    parser.add_argument("--seed-start", type=int, default=4000)
    args = parser.parse_args()
    config = DetectionEvalConfig(scenes=args.scenes, seed_start=args.seed_start)
    engines = {"--workers 1": Workers(), "--workers 2": Workers(processes=2),
               "--ray (local instance)": Workers(ray="")}
    rows, reference = [], None
    with tempfile.TemporaryDirectory() as tmp:
        for index, (name, workers) in enumerate(engines.items()):
            out = Path(tmp) / f"run_{index}" / "detection.json"
            out.parent.mkdir()
            start = time.perf_counter()
            run_detection_eval(config, out, workers=workers)
            seconds = time.perf_counter() - start
            summary = without_timings(json.loads(out.read_text()))
            reference = summary if reference is None else reference
            rows.append((name, seconds, summary == reference))
    print(f"eval detection, {config.scenes} scenes from seed {config.seed_start}, "
          f"{config.width}x{config.height}; {platform.machine()}, {os.cpu_count()} cores\n")
    print("| engine | seconds | JSON equal to --workers 1 (timings aside) |")
    print("| --- | ---: | --- |")
    for name, seconds, same in rows:
        print(f"| {name} | {seconds:.1f} | {'yes' if same else 'NO'} |")


if __name__ == "__main__":
    main()
