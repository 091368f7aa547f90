"""Independent simulations in a process pool, with one progress bar and ordered results.

An experiment is a set of :class:`Job` values: a sortable ``key`` (e.g. ``(category,
perturbed, seed)``), a module-level function and its arguments. Each job must be a pure
function of its arguments (the seed among them), so the results do not depend on how many
worker processes run them, in what order they finish, or whether they run in this process:
:func:`run_jobs` returns them sorted by key.

Workers are started with ``spawn`` (not ``fork``): a fresh interpreter per worker inherits
no MuJoCo or BLAS thread state from the parent, and behaves the same on every platform.
With ``jobs=1`` everything runs in this process (no pool, same results). The same jobs run
on a Dask cluster through :class:`bimanual.experiments.cluster.ClusterExecutor` (handshake
timeout, a stop when the cluster has no worker, ``tls://``; what ``experiment sweep
--scheduler`` uses) or :class:`bimanual.experiments.dask_executor.DaskExecutor`, passed as
``executor``: every experiment goes through :func:`run_jobs`, whichever executor runs it.

Examples
--------
>>> run_jobs([Job(("b",), pow, (2, 3)), Job(("a",), pow, (3, 2))], workers=1, desc=None)
[(('a',), 9), (('b',), 8)]
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from collections.abc import Callable, Hashable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from typing import Any, Protocol

from tqdm import tqdm

from spatial_graph.errors import BimanualError, ConfigurationError, ErrorCode

__all__ = [
    "Executor",
    "InProcess",
    "Job",
    "JobError",
    "ProcessPool",
    "default_jobs",
    "local_executor",
    "run_jobs",
    "run_on",
]


class JobError(BimanualError, RuntimeError):
    """A job raised (code ``job``; still a ``RuntimeError``); carries the job's ``key`` and
    the original exception as ``__cause__``."""

    def __init__(self, key: Hashable, exc: BaseException) -> None:
        super().__init__(ErrorCode.JOB, f"job {key!r} failed: {type(exc).__name__}: {exc}")
        self.key = key


@dataclass(frozen=True)
class Job:
    """One independent unit of work: ``fn(*args, **kwargs)``, identified by ``key``.

    ``fn`` must be importable by a worker (a module-level function) and the arguments and
    result picklable. Keys must be unique within one :func:`run_jobs` call and mutually
    comparable (they fix the order of the results).
    """

    key: Any
    fn: Callable[..., Any]
    args: tuple[Any, ...] = ()
    kwargs: dict[str, Any] = field(default_factory=dict)

    def __call__(self) -> Any:
        return self.fn(*self.args, **self.kwargs)


def default_jobs() -> int:
    """The default number of worker processes: the machine's cores (at least 1)."""
    return max(1, os.cpu_count() or 1)


def _run(job: Job) -> Any:
    return job()


class Executor(Protocol):
    """Where jobs run: yields ``(job, exception_or_None, result)`` as each job finishes.

    Implementations: :class:`InProcess`, :class:`ProcessPool` and, for a cluster of
    machines, :class:`bimanual.experiments.cluster.ClusterExecutor` (or the older
    :class:`bimanual.experiments.dask_executor.DaskExecutor`). Closing the iterator
    early (an error, Ctrl-C) cancels the jobs not yet started.
    """

    def run(self, jobs: Sequence[Job]) -> Iterator[tuple[Job, BaseException | None, Any]]:
        """Run ``jobs``; one tuple per job, in the order they finish."""
        ...


@dataclass(frozen=True)
class InProcess:
    """Every job in this process, one after the other (no pool, same results)."""

    def run(self, jobs: Sequence[Job]) -> Iterator[tuple[Job, BaseException | None, Any]]:
        """Run ``jobs`` in order."""
        for job in jobs:
            try:
                result = job()
            except Exception as exc:
                yield job, exc, None
            else:
                yield job, None, result


@dataclass(frozen=True)
class ProcessPool:
    """Up to ``workers`` spawned worker processes on this machine."""

    workers: int

    def __post_init__(self) -> None:
        if int(self.workers) < 1:
            raise ConfigurationError(
                f"the number of workers must be at least 1, got {self.workers}"
            )

    def run(self, jobs: Sequence[Job]) -> Iterator[tuple[Job, BaseException | None, Any]]:
        """Run ``jobs`` in the pool; yields as they finish."""
        if not jobs:
            return
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(self.workers, len(jobs)), mp_context=ctx) as pool:
            try:
                yield from run_on(pool, jobs)
            finally:
                pool.shutdown(wait=True, cancel_futures=True)


def run_on(
    pool: ProcessPoolExecutor, jobs: Sequence[Job]
) -> Iterator[tuple[Job, BaseException | None, Any]]:
    """Submit ``jobs`` to ``pool`` (kept open by the caller) and yield ``(job, exception or
    None, result)`` as each finishes; closing the iterator early cancels the jobs not yet
    started."""
    pending: dict[Future[Any], Job] = {pool.submit(_run, job): job for job in jobs}
    try:
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                job = pending.pop(fut)
                exc = fut.exception()
                yield job, exc, None if exc is not None else fut.result()
    finally:
        for fut in pending:
            fut.cancel()


def local_executor(workers: int | None, n_jobs: int) -> Executor:
    """The executor :func:`run_jobs` uses without one: this process for ``workers == 1`` or
    a single job, a :class:`ProcessPool` otherwise (``None``: :func:`default_jobs`)."""
    n = default_jobs() if workers is None else int(workers)
    if n < 1:
        raise ConfigurationError(f"the number of workers must be at least 1, got {workers}")
    return InProcess() if n == 1 or n_jobs <= 1 else ProcessPool(min(n, n_jobs))


def run_jobs(
    jobs: Sequence[Job],
    workers: int | None = None,
    *,
    desc: str | None = "jobs",
    executor: Executor | None = None,
    on_result: Callable[[Any, Any], None] | None = None,
) -> list[tuple[Any, Any]]:
    """Run every job on ``executor`` (default: :func:`local_executor` with at most
    ``workers`` processes, ``None``: :func:`default_jobs`).

    Returns ``[(key, result), ...]`` sorted by key. ``desc`` labels a tqdm bar over the
    number of finished jobs on stderr (hidden when stderr is not a terminal; ``None``: no
    bar). ``on_result(key, result)``, when given, is called in this process as each job
    finishes (e.g. to journal it). The first failing job stops the rest and raises
    :class:`JobError`.
    """
    keys = [j.key for j in jobs]
    if len(set(keys)) != len(keys):
        raise ConfigurationError("job keys must be unique")
    chosen = local_executor(workers, len(jobs)) if executor is None else executor
    bar = tqdm(
        total=len(jobs),
        desc=desc,
        unit="run",
        file=sys.stderr,
        disable=True if desc is None else None,
    )
    results: dict[Any, Any] = {}
    stream = chosen.run(jobs)
    try:
        for job, exc, result in stream:
            if exc is not None:
                raise JobError(job.key, exc) from exc
            results[job.key] = result
            if on_result is not None:
                on_result(job.key, result)
            bar.update(1)
    finally:
        close = getattr(stream, "close", None)
        if close is not None:
            close()
        bar.close()
    return sorted(results.items(), key=lambda kv: kv[0])
