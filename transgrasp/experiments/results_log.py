"""Append-only per-scene results, so that an interrupted run resumes where it stopped.

A log is one JSON object per line: a header line (`{"header": {"settings": …, "code": …}}`),
written first and again by each other code version that resumes it; records, by seed. A run resumes a
log only under the settings its first header names (else `RunLogError`, naming each setting
that differs; `restart=True` discards the log), and redoes every logged record that is not
whole — with a `ResumeWarning` that says which.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, field
from functools import partial
from pathlib import Path

from transgrasp.experiments.workers import Workers, map_seeds
from transgrasp.machine import machine
from transgrasp.version import code_version
from transgrasp_env.errors import TransGraspError


class RunLogError(TransGraspError, ValueError):
    """A log (or output folder) this run must not write into: other settings, not a log of
    ours, or not writable."""


class ResumeWarning(UserWarning):
    """A resumed run redoes logged units that are not whole, or runs other code."""


@dataclass
class LogContents:
    """What a log holds: its headers in order, its records by seed (the last of each seed
    wins) and the lines that are neither (torn or malformed)."""

    headers: list[dict] = field(default_factory=list)
    records: dict[int, dict] = field(default_factory=dict)
    malformed: list[int] = field(default_factory=list)  # 1-based line numbers

    @property
    def settings(self) -> dict | None:
        return self.headers[0].get("settings") if self.headers else None

    @property
    def codes(self) -> list[str]:
        """Every code version that wrote into the log, in order, each once."""
        return list(dict.fromkeys(str(h.get("code")) for h in self.headers))


class ResultsLog:
    """One JSON object per line; lines are written whole and flushed."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)

    def read(self) -> LogContents:
        contents = LogContents()
        if not self.path.exists():
            return contents
        for number, line in enumerate(self.path.read_text().splitlines(), start=1):
            try:
                value = json.loads(line)
            except json.JSONDecodeError:
                value = None
            if isinstance(value, dict) and isinstance(value.get("header"), dict):
                contents.headers.append(value["header"])
            elif (isinstance(value, dict) and isinstance(value.get("seed"), int)
                  and not isinstance(value.get("seed"), bool)):
                contents.records[value["seed"]] = value
            elif line.strip():
                contents.malformed.append(number)
        return contents

    def load(self) -> dict[int, dict]:
        """Finished records by seed; a torn line (a run killed mid-write) is left out."""
        return self.read().records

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

    def open_for(self, settings: dict, restart: bool = False) -> LogContents:
        """The log's contents once it is checked to be this run's: written under `settings`
        (JSON-normalised) or new; `restart` discards what it holds. Appends this run's
        header where its code is new to the log; an unwritable place fails here, before any
        work."""
        settings = json.loads(json.dumps(settings))
        if restart and self.path.exists():
            self.path.unlink()
        contents = self.read()
        if contents.records and contents.settings is None:
            raise RunLogError(f"{self.path} holds records but no settings header (an older "
                              "transgrasp wrote it): use another --out, or --restart to "
                              "discard it")
        if contents.settings is not None and contents.settings != settings:
            raise RunLogError(f"{self.path} was written with other settings: "
                              f"{settings_difference(contents.settings, settings)}; use "
                              "another --out, or --restart to discard it")
        code = code_version()
        if contents.headers and code not in contents.codes:
            warnings.warn(f"{self.path} was written by {', '.join(contents.codes)}; resuming "
                          f"with {code} (the summary names every code that wrote it)",
                          ResumeWarning, stacklevel=3)
        try:
            if code not in contents.codes:
                self.append({"header": {"settings": settings, "code": code}})
                contents.headers.append({"settings": settings, "code": code})
            else:
                self.path.open("a").close()  # writable: fail here, not after the first scene
        except OSError as error:
            raise RunLogError(f"cannot write the log {self.path}: "
                              f"{error.strerror or error}") from error
        return contents


def run_settings(config) -> dict:
    """A run's settings: its config (a dataclass) but the number of scenes, which a resumed
    run may extend."""
    return {key: value for key, value in asdict(config).items() if key != "scenes"}


def settings_difference(before: dict, now: dict) -> str:
    """'poses: 'perceived' in the log, 'truth' now; …' for every key whose value differs."""
    keys = sorted(set(before) | set(now))
    missing = object()
    parts = [f"{key}: {before.get(key, missing)!r} in the log, {now.get(key, missing)!r} now"
             for key in keys if before.get(key, missing) != now.get(key, missing)]
    return "; ".join(parts).replace(f"{missing!r}", "(none)")


TIMINGS = ("seconds", "ms_per_frame", "wall_seconds")  # the fields that vary run to run


def without_timings(value):
    """`value` (a record or summary, nested dicts and lists) without its `TIMINGS` fields:
    what must come out the same on any workers."""
    if isinstance(value, dict):
        return {k: without_timings(v) for k, v in value.items() if k not in TIMINGS}
    if isinstance(value, list):
        return [without_timings(v) for v in value]
    return value


@dataclass(frozen=True)
class LoggedRun:
    """A run's records, in seed order, and every code version that wrote its log."""

    records: list[dict]
    codes: list[str]


def run_resumable(out: Path, seeds: Iterable[int], evaluate: Callable[[int], dict],
                  settings: dict, is_complete: Callable[[dict], bool] = lambda record: True,
                  progress: Callable[[int], object] | None = None,
                  workers: Workers = Workers(), restart: bool = False) -> LoggedRun:
    """Records for `seeds`, evaluating (on `workers`) only those not already whole in the
    log beside `out` (`out` with `.scenes.jsonl`), which must have been written under
    `settings`; each record is logged as it arrives. `is_complete(record)` says whether a
    logged record is whole for this run (one it rejects, or that raises, is redone).
    `evaluate` must pickle (a module function, or a functools.partial of one) when it runs on
    other processes or on Ray."""
    workers.check()  # an unreachable engine fails before the log is touched
    log = ResultsLog(Path(out).with_suffix(".scenes.jsonl"))
    contents = log.open_for(settings, restart)
    done, seeds = contents.records, list(seeds)
    broken = [seed for seed in seeds if seed in done and not _whole(done[seed], is_complete)]
    if broken or contents.malformed:
        lines = f"; lines {contents.malformed[:5]} are not records" if contents.malformed else ""
        warnings.warn(f"{log.path}: redoing {len(broken)} logged scenes that are not whole "
                      f"(seeds {broken[:5]}{'…' if len(broken) > 5 else ''}){lines}",
                      ResumeWarning, stacklevel=2)
    todo = [seed for seed in seeds if seed not in done or seed in broken]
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
    return LoggedRun([done[seed] for seed in seeds], contents.codes)


def run_experiment(config, out: Path, evaluate: Callable, is_whole: Callable,
                   summarise: Callable, markdown: Callable[[dict], str],
                   progress: Callable[[int], object] | None = None,
                   workers: Workers = Workers(), restart: bool = False
                   ) -> tuple[dict, list[dict]]:
    """An experiment's run: `evaluate(seed, config=config)` on the config's seeds, resumed
    from the log at `out` under the config's settings (records `is_whole(record,
    config=config)` kept); its summary (with the code versions) written to `out` as JSON and
    `markdown(summary)` beside it. Returns the summary and the records."""
    seeds = range(config.seed_start, config.seed_start + config.scenes)
    run = run_resumable(out, seeds, partial(evaluate, config=config), run_settings(config),
                        partial(is_whole, config=config), progress=progress, workers=workers,
                        restart=restart)
    summary = {**summarise(run.records, config), "code": run.codes, "machine": machine()}
    write_results(out, summary, markdown(summary))
    return summary, run.records


def _whole(record: dict, is_complete: Callable[[dict], bool]) -> bool:
    try:
        return bool(is_complete(record))
    except (KeyError, TypeError, ValueError, AttributeError, IndexError):
        return False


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
