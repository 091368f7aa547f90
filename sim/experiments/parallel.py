"""Independent simulations in a process pool, with one progress bar and ordered results.

An experiment is a set of :class:`Job` values: a sortable ``key`` (e.g. ``(category,
perturbed, seed)``), a module-level function and its arguments. Each job must be a pure
function of its arguments (the seed among them), so the results do not depend on how many
worker processes run them, in what order they finish, or whether they run in this process:
:func:`run_jobs` returns them sorted by key.

Workers are started with ``spawn`` (not ``fork``): a fresh interpreter per worker inherits
no MuJoCo or BLAS thread state from the parent, and behaves the same on every platform.
With ``jobs=1`` everything runs in this process (no pool, same results).

Examples
--------
>>> run_jobs([Job(("b",), pow, (2, 3)), Job(("a",), pow, (3, 2))], workers=1, desc=None)
[(('a',), 9), (('b',), 8)]
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from collections.abc import Callable, Hashable, Sequence
from concurrent.futures import FIRST_EXCEPTION, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from typing import Any

from tqdm import tqdm

__all__ = ["Job", "JobError", "default_jobs", "run_jobs"]


class JobError(RuntimeError):
    """A job raised; carries the job's ``key`` and the original exception as ``__cause__``."""

    def __init__(self, key: Hashable, exc: BaseException) -> None:
        super().__init__(f"job {key!r} failed: {type(exc).__name__}: {exc}")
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


def run_jobs(
    jobs: Sequence[Job], workers: int | None = None, *, desc: str | None = "jobs"
) -> list[tuple[Any, Any]]:
    """Run every job in at most ``workers`` processes (``None``: :func:`default_jobs`).

    Returns ``[(key, result), ...]`` sorted by key. ``desc`` labels a tqdm bar over the
    number of finished jobs on stderr (hidden when stderr is not a terminal; ``None``: no
    bar). The first failing job stops the rest and raises :class:`JobError`.
    """
    n = default_jobs() if workers is None else int(workers)
    if n < 1:
        raise ValueError(f"the number of workers must be at least 1, got {workers}")
    keys = [j.key for j in jobs]
    if len(set(keys)) != len(keys):
        raise ValueError("job keys must be unique")
    bar = tqdm(
        total=len(jobs),
        desc=desc,
        unit="run",
        file=sys.stderr,
        disable=True if desc is None else None,
    )
    results: dict[Any, Any] = {}
    try:
        if n == 1 or len(jobs) <= 1:
            for job in jobs:
                try:
                    results[job.key] = job()
                except Exception as exc:
                    raise JobError(job.key, exc) from exc
                bar.update(1)
        else:
            _run_pool(jobs, min(n, len(jobs)), results, bar)
    finally:
        bar.close()
    return sorted(results.items(), key=lambda kv: kv[0])


def _run_pool(jobs: Sequence[Job], workers: int, results: dict[Any, Any], bar: tqdm) -> None:
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        pending: dict[Future[Any], Job] = {pool.submit(_run, job): job for job in jobs}
        try:
            while pending:
                done, _ = wait(pending, return_when=FIRST_EXCEPTION)
                for fut in done:
                    job = pending.pop(fut)
                    exc = fut.exception()
                    if exc is not None:
                        raise JobError(job.key, exc) from exc
                    results[job.key] = fut.result()
                    bar.update(1)
        except BaseException:
            for fut in pending:
                fut.cancel()
            pool.shutdown(wait=True, cancel_futures=True)
            raise
