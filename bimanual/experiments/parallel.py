"""Independent simulations in a process pool, with one progress bar and ordered results.

An experiment is a set of :class:`Job` values: a sortable ``key`` (e.g. ``(category,
perturbed, seed)``), a module-level function and its arguments. Each job must be a pure
function of its arguments (the seed among them), so the results do not depend on how many
worker processes run them, in what order they finish, or whether they run in this process:
:func:`run_jobs` returns them sorted by key.

Workers are started with ``spawn`` (not ``fork``): a fresh interpreter per worker inherits
no MuJoCo or BLAS thread state from the parent, and behaves the same on every platform.
With ``jobs=1`` everything runs in this process (no pool, same results).

Short jobs go to workers in batches (``batch``: at most that many per task, the sizes from
:func:`batch_sizes`: large first, single jobs last, so no worker waits long at the end), so
that scheduling and pickling are paid per batch, not per job; each job still yields its own
result. A pool can be opened once and warmed (:meth:`ProcessPool.open`, ``warm``: a job
each worker runs as it starts, e.g. to import the simulator and compile the robots), then
reused for any number of :func:`run_jobs` calls. The same jobs run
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
import queue
import sys
import time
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
    "OpenPool",
    "ProcessPool",
    "batch_sizes",
    "batched",
    "default_jobs",
    "jobs_in",
    "local_executor",
    "run_jobs",
    "run_on",
    "unbatched",
]

#: Seconds :meth:`OpenPool.wait_ready` waits, by default, for every worker to be warm.
READY_TIMEOUT_S = 300.0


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


def batch_sizes(n: int, workers: int, cap: int) -> list[int]:
    """Sizes of the batches ``n`` jobs go to ``workers`` in, at most ``cap`` jobs each.

    Guided: each batch is a quarter of a worker's share of the jobs still left
    (``ceil(left / (4 workers))``, at most ``cap``, at least 1), so the first batches are
    large (few tasks to schedule) and the last ones single jobs (no worker idles long at
    the end while another finishes a large batch).

    >>> batch_sizes(10, 1, 4)
    [3, 2, 2, 1, 1, 1]
    """
    if n < 0 or workers < 1 or cap < 1:
        raise ConfigurationError(
            f"batch sizes need n >= 0, workers >= 1 and cap >= 1, got {n}, {workers}, {cap}"
        )
    sizes: list[int] = []
    left = n
    while left > 0:
        size = max(1, min(cap, -(-left // (4 * workers))))
        sizes.append(size)
        left -= size
    return sizes


def _run_batch(jobs: tuple[Job, ...]) -> list[tuple[BaseException | None, Any]]:
    """Run ``jobs`` in order in this worker: ``(exception or None, result)`` for each,
    up to and including the first that raises (the rest are not run)."""
    out: list[tuple[BaseException | None, Any]] = []
    for job in jobs:
        try:
            out.append((None, job()))
        except Exception as exc:
            out.append((exc, None))
            break
    return out


def batched(jobs: Sequence[Job], workers: int, cap: int) -> list[Job]:
    """``jobs`` as batch jobs (sizes: :func:`batch_sizes`; keys ``("batch", i)``), each
    running its jobs in order in one worker; ``cap == 1``: the jobs themselves."""
    if cap == 1:
        return list(jobs)
    out: list[Job] = []
    start = 0
    for i, size in enumerate(batch_sizes(len(jobs), workers, cap)):
        out.append(Job(("batch", i), _run_batch, (tuple(jobs[start : start + size]),)))
        start += size
    return out


def jobs_in(job: Job) -> int:
    """How many jobs ``job`` stands for: its members for a batch job, else 1."""
    return len(job.args[0]) if job.fn is _run_batch else 1


def unbatched(
    stream: Iterator[tuple[Job, BaseException | None, Any]],
) -> Iterator[tuple[Job, BaseException | None, Any]]:
    """The ``(job, exception, result)`` of every job of the batch jobs in ``stream`` (jobs
    that are not batches pass through). A batch that failed as a whole (its worker died)
    is a failure of its first job; closing this iterator closes ``stream``."""
    try:
        for job, exc, result in stream:
            if job.fn is not _run_batch:
                yield job, exc, result
                continue
            members: tuple[Job, ...] = job.args[0]
            if exc is not None:
                yield members[0], exc, None
                continue
            for member, (member_exc, member_result) in zip(members, result, strict=False):
                yield member, member_exc, member_result
    finally:
        close = getattr(stream, "close", None)
        if close is not None:
            close()


def _start_worker(warm: Job | None, ready: Any) -> None:
    """A pool worker's first act: run ``warm`` (imports, model caches; an exception is
    ignored: the job that needs what failed reports it) and put ``(pid, seconds)`` on
    ``ready``."""
    t0 = time.perf_counter()
    if warm is not None:
        try:
            warm()
        except Exception:  # noqa: BLE001 - the runs that need it fail with the reason
            pass
    ready.put((os.getpid(), time.perf_counter() - t0))


def _pid() -> int:
    return os.getpid()


@dataclass(frozen=True)
class ProcessPool:
    """Up to ``workers`` spawned worker processes on this machine; each runs ``warm``
    (a :class:`Job`, or ``None``) once as it starts; jobs go to them in batches of at most
    ``batch`` (:func:`batch_sizes`). :meth:`run` starts a pool for its jobs;
    :meth:`open` starts one to keep for several calls."""

    workers: int
    warm: Job | None = None
    batch: int = 1

    def __post_init__(self) -> None:
        if int(self.workers) < 1:
            raise ConfigurationError(
                f"the number of workers must be at least 1, got {self.workers}"
            )
        if int(self.batch) < 1:
            raise ConfigurationError(f"the batch size must be at least 1, got {self.batch}")

    def open(self) -> OpenPool:
        """A started pool of ``workers`` processes, kept until it is closed (a context
        manager)."""
        return OpenPool(self)

    def run(self, jobs: Sequence[Job]) -> Iterator[tuple[Job, BaseException | None, Any]]:
        """Run ``jobs`` in a pool started for them; yields as they finish."""
        if not jobs:
            return
        workers = min(self.workers, len(jobs))
        with OpenPool(ProcessPool(workers, self.warm, self.batch)) as pool:
            yield from pool.run(jobs)


class OpenPool:
    """A started :class:`ProcessPool` (an :class:`Executor`), reused by every
    :meth:`run` until :meth:`close` (or the end of its ``with`` block)."""

    def __init__(self, config: ProcessPool) -> None:
        ctx = multiprocessing.get_context("spawn")
        self.config = config
        self._ready: Any = ctx.Queue()
        self._pool = ProcessPoolExecutor(
            max_workers=config.workers,
            mp_context=ctx,
            initializer=_start_worker,
            initargs=(config.warm, self._ready),
        )

    def wait_ready(self, timeout_s: float = READY_TIMEOUT_S) -> dict[int, float]:
        """Start every worker and wait until each has run ``warm``: the seconds each
        took, by process id. Raises :class:`JobError` when one does not within
        ``timeout_s``."""
        for fut in [self._pool.submit(_pid) for _ in range(self.config.workers)]:
            fut.result(timeout=timeout_s)  # a submission starts a worker while below max
        warmed: dict[int, float] = {}
        deadline = time.monotonic() + timeout_s
        while len(warmed) < self.config.workers:
            try:
                pid, seconds = self._ready.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                raise JobError(
                    "start",
                    TimeoutError(
                        f"{len(warmed)} of {self.config.workers} workers warm after {timeout_s:g} s"
                    ),
                ) from None
            warmed[pid] = seconds
        return warmed

    def run(self, jobs: Sequence[Job]) -> Iterator[tuple[Job, BaseException | None, Any]]:
        """Run ``jobs`` on this pool in batches (:func:`batched`); yields each job as its
        batch finishes."""
        if not jobs:
            return
        tasks = batched(jobs, self.config.workers, self.config.batch)
        yield from unbatched(run_on(self._pool, tasks))

    def close(self) -> None:
        """Stop the workers (jobs not yet started are cancelled)."""
        self._pool.shutdown(wait=True, cancel_futures=True)
        self._ready.close()

    def __enter__(self) -> OpenPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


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
            # jobs that finished together are reported in the order they were given, so a
            # failure is seen before the results of jobs submitted after it
            for fut in [f for f in pending if f in done]:
                job = pending.pop(fut)
                exc = fut.exception()
                yield job, exc, None if exc is not None else fut.result()
    finally:
        for fut in pending:
            fut.cancel()


def local_executor(
    workers: int | None, n_jobs: int, *, warm: Job | None = None, batch: int = 1
) -> Executor:
    """The executor :func:`run_jobs` uses without one: this process for ``workers == 1`` or
    a single job, a :class:`ProcessPool` otherwise (``None``: :func:`default_jobs`), whose
    workers run ``warm`` as they start and get jobs in batches of at most ``batch``."""
    n = default_jobs() if workers is None else int(workers)
    if n < 1:
        raise ConfigurationError(f"the number of workers must be at least 1, got {workers}")
    if n == 1 or n_jobs <= 1:
        return InProcess()
    return ProcessPool(min(n, n_jobs), warm=warm, batch=batch)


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
