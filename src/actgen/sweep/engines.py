"""Where samples run: local worker processes (default) or an existing Ray cluster.

Neither engine schedules anything itself: ``local`` is the standard library's
``ProcessPoolExecutor`` (spawned workers, one pybullet DIRECT world each at a time, ``jobs`` of
them), ``ray`` hands each sample to Ray as a task (``ray.remote``), which places and retries it.
Both deliver every finished sample to ``on_result`` as soon as it is done, so a sweep that is
interrupted or loses a worker keeps everything finished so far.

A local worker that dies (killed, out of memory, a crash in C) breaks the pool; the samples that
were running in it are run again, each by itself (so a second death is that sample's own), up to
``MAX_ATTEMPTS`` runs in all; every retry is reported (``Outcome.retried``), a sample that kills
every worker is reported lost, and the others go on in a new pool. Only ``jobs`` samples are in
flight at a time, so the samples a broken pool takes down are exactly those that were running.
A ``LocalPool`` keeps its workers between sweeps (the ``--envelope`` probes), so a search pays
the workers' start-up once.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any

from actgen.errors import InputError

MAX_ATTEMPTS = 3
Task = Callable[[Any], dict]
OnResult = Callable[[int, dict], None]


@dataclass
class Outcome:
    """What an engine reports beside the results: retries and samples it gave up on."""

    retried: list[dict[str, Any]] = field(default_factory=list)  # {index, attempt, reason}
    lost: list[dict[str, Any]] = field(default_factory=list)  # {index, reason}: no result after MAX_ATTEMPTS


def _ignore_sigint() -> None:
    """Workers leave Ctrl-C to the parent, which stops them and keeps what is finished."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class LocalPool:
    """``workers`` spawned worker processes kept for several sweeps (the main sweep and the
    ``--envelope`` probes run on the same seeds and files): each worker pays its interpreter, its
    imports and the library load once, not once per probe. A broken pool is replaced on next use."""

    def __init__(self, workers: int):
        self.workers = workers
        self._executor: ProcessPoolExecutor | None = None

    def executor(self) -> ProcessPoolExecutor:
        if self._executor is None:
            self._executor = ProcessPoolExecutor(
                max_workers=self.workers, mp_context=multiprocessing.get_context("spawn"), initializer=_ignore_sigint
            )
        return self._executor

    def close(self, stop: bool = False) -> None:
        """Shut the workers down (``stop``: end them now, for Ctrl-C); the next use starts new ones."""
        executor, self._executor = self._executor, None
        if executor is None:
            return
        if stop:
            _stop(executor)
        executor.shutdown(wait=True, cancel_futures=True)


def run_local(
    task: Task, jobs: Sequence[Any], workers: int, on_result: OnResult, pool: LocalPool | None = None
) -> Outcome:
    """Run ``task(job)`` for every job on ``workers`` processes (``pool``'s, kept open, when given);
    results go to ``on_result(i, result)``."""
    outcome = Outcome()
    pending = list(range(len(jobs)))
    own = pool is None or pool.workers != workers
    pool = LocalPool(workers) if own else pool
    try:
        while pending:
            casualties, pending = _one_pool(task, jobs, pending, pool, on_result)
            for index in casualties:
                _alone(task, jobs, index, on_result, outcome)
    finally:
        if own:
            pool.close()
    return outcome


def _alone(task: Task, jobs: Sequence[Any], index: int, on_result: OnResult, outcome: Outcome) -> None:
    """A sample that was running when its pool broke runs again by itself, so that a death is its
    own and not a neighbour's; it is lost when it has taken its worker down ``MAX_ATTEMPTS`` times."""
    for attempt in range(2, MAX_ATTEMPTS + 1):
        outcome.retried.append({"index": index, "attempt": attempt, "reason": "a worker process died while it ran"})
        single = LocalPool(1)
        try:
            died, _ = _one_pool(task, jobs, [index], single, on_result)
        finally:
            single.close()
        if not died:
            return
    outcome.lost.append({"index": index, "reason": f"its worker process died {MAX_ATTEMPTS} times"})


def _one_pool(
    task: Task, jobs: Sequence[Any], pending: list[int], pool: LocalPool, on_result: OnResult
) -> tuple[list[int], list[int]]:
    """Run ``pending`` on ``pool`` until done or the pool breaks; return the samples it took down
    (they were running) and those it had not started."""
    queue = list(pending)
    running: dict[Future, int] = {}
    executor = pool.executor()
    try:
        while queue or running:
            while queue and len(running) < pool.workers:
                index = queue.pop(0)
                running[executor.submit(task, jobs[index])] = index
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in done:
                index = running.pop(future)
                try:
                    result = future.result()
                except BrokenProcessPool:
                    pool.close()
                    return sorted([index, *running.values()]), queue
                on_result(index, result)
        return [], []
    except BaseException:
        pool.close(stop=True)
        raise


def _stop(executor: ProcessPoolExecutor) -> None:
    """End the workers now (Ctrl-C): the executor has no public call for it before Python 3.14."""
    for process in list((getattr(executor, "_processes", None) or {}).values()):
        if process.is_alive():
            process.terminate()


def run_ray(task: Task, jobs: Sequence[Any], address: str | None, on_result: OnResult) -> Outcome:
    """Each sample is a Ray task on the cluster at ``address`` (or an already started local Ray);
    Ray retries a task whose worker died (``max_retries``); one that still fails is reported lost."""
    # Ray reports usage statistics to its vendor unless told not to; actgen never phones home
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    try:
        import ray
    except ImportError:
        raise InputError("--engine ray needs Ray: pip install 'actgen[cluster]'") from None
    if not ray.is_initialized():
        ray.init(address=address, log_to_driver=False, include_dashboard=False, configure_logging=False)
    remote = ray.remote(max_retries=MAX_ATTEMPTS - 1, num_cpus=1)(task)
    refs = {remote.remote(job): index for index, job in enumerate(jobs)}
    outcome = Outcome()
    try:
        while refs:
            done, _ = ray.wait(list(refs), num_returns=1)
            for ref in done:
                index = refs.pop(ref)
                try:
                    on_result(index, ray.get(ref))
                except (ray.exceptions.WorkerCrashedError, ray.exceptions.NodeDiedError) as exc:
                    outcome.lost.append(
                        {"index": index, "reason": f"Ray gave up after {MAX_ATTEMPTS} attempts: {type(exc).__name__}"}
                    )
    except BaseException:
        for ref in refs:
            ray.cancel(ref, force=True)
        raise
    return outcome
