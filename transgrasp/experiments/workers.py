"""Where an experiment's scenes run: in this process, on local worker processes, or on Ray.

Every experiment is a function of one seed returning one JSON record, so the engines only
differ in where that function runs: `Workers(processes=N)` runs scenes in this process and
on N - 1 spawned ones (an EGL context must not cross a fork), `Workers(ray="")` runs Ray
tasks on a local Ray instance, `Workers(ray="host:port")` on a cluster
(`pip install 'transgrasp[ray]'`).
Records come back to the calling process one at a time, in any order, and are handed to
`on_record` as they arrive — the results log is written there, so a worker that dies
loses only the scene it was on, which the next run redoes.
"""

from __future__ import annotations

import multiprocessing as mp
import socket
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait

from transgrasp_env.errors import TransGraspError


@dataclass(frozen=True)
class Workers:
    """Local processes (`processes`, this one included), or Ray (`ray`: "" for a local
    instance, or an address); the default runs everything in this process."""

    processes: int = 1
    ray: str | None = None

    def __post_init__(self) -> None:
        if self.processes < 1:
            raise ValueError(f"processes must be at least 1, got {self.processes}")
        if self.ray is not None and self.processes != 1:
            raise ValueError("give either processes or ray, not both")

    def check(self) -> None:
        """Raises EngineError, within `CONNECT_TIMEOUT`, where `ray` names a cluster address
        that nothing answers at: before a run writes anything (Ray itself would retry for
        ever, or fail with an unrelated authentication message)."""
        if not self.ray or self.ray in ("auto", "local"):
            return
        address = self.ray.removeprefix("ray://")
        host, _, port = address.rpartition(":")
        if not host or not port.isdigit():
            raise EngineError(f"--ray takes HOST:PORT (or ray://HOST:PORT), got {self.ray!r}")
        try:
            socket.create_connection((host, int(port)), timeout=CONNECT_TIMEOUT).close()
        except OSError as error:
            raise EngineError(f"no Ray cluster answers at {self.ray} ({error}): check the "
                              "address, or give --ray alone for a local instance") from None


CONNECT_TIMEOUT = 10.0  # s to wait for a Ray cluster's address to answer


class EngineError(TransGraspError, ConnectionError):
    """The engine asked for (a Ray cluster) cannot be reached."""


class WorkerError(RuntimeError):
    """A scene raised in a worker: its traceback, as text."""


def map_seeds(evaluate: Callable[[int], dict], seeds: Sequence[int], workers: Workers,
              on_record: Callable[[dict], None]) -> list[int]:
    """Evaluates every seed, calling `on_record(record)` here as each finishes; returns the
    seeds lost to a worker that died (they are not recorded; rerun to redo them)."""
    seeds = list(seeds)
    if not seeds:
        return []
    if workers.ray is not None:
        return _on_ray(evaluate, seeds, workers.ray, on_record)
    if workers.processes == 1:
        for seed in seeds:
            on_record(evaluate(seed))
        return []
    return _on_processes(evaluate, seeds, workers.processes, on_record)


def _serve(evaluate: Callable[[int], dict], connection: Connection) -> None:
    """A worker: evaluates the seeds sent to it, one at a time, until it is sent None; then
    it leaves at once: its records are sent and its files closed, and the interpreter's
    teardown (numba, trimesh, GL) would keep the caller waiting ≈ 0.6 s."""
    import os
    import sys
    import traceback

    while (seed := connection.recv()) is not None:
        try:
            connection.send(("done", seed, evaluate(seed)))
        except Exception:  # handed to the caller, which stops the run
            connection.send(("error", seed, traceback.format_exc()))
    connection.close()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


def _on_processes(evaluate: Callable[[int], dict], seeds: list[int], count: int,
                  on_record: Callable[[dict], None]) -> list[int]:
    """This process and `count - 1` spawned workers take seeds from one list. This process
    evaluates in its own thread (its renderers stay where they were made) while a helper
    thread serves the workers' pipes, so the first scenes are done while the workers start.
    One pipe per worker and one seed in flight on each: a worker's death (its pipe closes)
    names exactly the scene it was on, and a fresh worker takes its place."""
    context = mp.get_context("spawn")  # an EGL context must not cross a fork
    todo = list(reversed(seeds))
    lock = threading.Lock()  # guards `todo` and `on_record`
    busy: dict[Connection, tuple[mp.process.BaseProcess, int]] = {}
    started: list[mp.process.BaseProcess] = []
    lost: list[int] = []
    failure: list[BaseException] = []
    stop = threading.Event()

    def next_seed() -> int | None:
        with lock:
            return todo.pop() if todo and not stop.is_set() else None

    def hand_out(connection: Connection, process: mp.process.BaseProcess) -> bool:
        seed = next_seed()
        if seed is None:
            try:
                connection.send(None)
            except OSError:  # stopped by the caller meanwhile
                pass
            process.join()
            connection.close()
            return False
        connection.send(seed)
        busy[connection] = (process, seed)
        return True

    def start_worker() -> None:
        here, there = context.Pipe()
        process = context.Process(target=_serve, args=(evaluate, there), daemon=True)
        process.start()
        with lock:
            started.append(process)
        there.close()  # the worker holds the only other end: its death closes the pipe
        hand_out(here, process)

    def serve_workers() -> None:
        try:
            while busy:
                for connection in wait(list(busy)):
                    process, seed = busy.pop(connection)
                    try:
                        kind, _, payload = connection.recv()
                    except (EOFError, OSError):  # the worker died mid-scene (or was stopped)
                        process.join()
                        connection.close()
                        if not stop.is_set():
                            lost.append(seed)
                            with lock:
                                more = bool(todo)
                            if more:
                                start_worker()
                        continue
                    if kind == "error":
                        busy[connection] = (process, seed)  # stopped in `finally`
                        raise WorkerError(f"seed {seed} failed in a worker:\n{payload}")
                    with lock:
                        on_record(payload)
                    hand_out(connection, process)
        except BaseException as error:  # handed to the calling thread
            failure.append(error)
            stop.set()

    helper = None
    try:
        for _ in range(min(count - 1, len(todo) - 1)):
            start_worker()
        helper = threading.Thread(target=serve_workers, daemon=True)
        helper.start()
        while (seed := next_seed()) is not None:
            record = evaluate(seed)
            with lock:
                on_record(record)
        helper.join()
        if failure:
            raise failure[0]
    finally:
        # Once the helper runs, it alone closes pipes: a stopped worker's pipe reads as
        # closed there, and two threads closing one pipe would close another's descriptor.
        stop.set()
        with lock:
            workers_now = list(started)
        for process in workers_now:
            if process.is_alive():
                process.terminate()
        if helper is not None:
            helper.join(timeout=10)
        if helper is None or not helper.is_alive():
            for connection in list(busy):
                connection.close()
        for process in workers_now:
            process.join(timeout=5)
    return lost


def _call(evaluate: Callable[[int], dict], seed: int) -> dict:
    return evaluate(seed)


def _on_ray(evaluate: Callable[[int], dict], seeds: list[int], address: str,
            on_record: Callable[[dict], None]) -> list[int]:
    try:
        import ray
    except ImportError as exc:
        raise RuntimeError("--ray needs Ray: pip install 'transgrasp[ray]'") from exc
    from ray.exceptions import RayTaskError

    started_here = not ray.is_initialized()
    if started_here:
        try:
            ray.init(address=address or None, include_dashboard=False, log_to_driver=False)
        except Exception as error:  # Ray's own errors name tokens and sockets, not the address
            raise EngineError(f"Ray could not start or connect at {address or 'a local instance'}"
                              f": {error}") from error
    try:
        task = ray.remote(_call)
        futures = {task.remote(evaluate, seed): seed for seed in seeds}
        lost = []
        while futures:
            done, _ = ray.wait(list(futures), num_returns=1)
            seed = futures.pop(done[0])
            try:
                on_record(ray.get(done[0]))
            except RayTaskError as error:
                raise WorkerError(f"seed {seed} failed in a Ray task:\n{error}") from error
            except ray.exceptions.RayError:  # the worker died (crash, lost node)
                lost.append(seed)
        return lost
    finally:
        if started_here:
            ray.shutdown()
