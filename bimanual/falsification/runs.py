"""One simulation of a falsification, and where the simulations run.

:func:`evaluate` is the job: one run of the task with one push, checked against one spec
(and the task file's own ``specs:``, which every run checks; the category specs are left
out), returning an :class:`Evaluation`. It is a module-level function of picklable
arguments (the task file's path, the robot as a name, a path or a profile, the spec, the
seed and the push), so it runs in this process, in spawned worker processes or on a Dask
cluster alike. Each process validates a task once per (file, robot) and keeps it
(:func:`prepared`).

:func:`executor` gives what runs the batches: this process (``jobs=1``), a pool of worker
processes kept for the whole search (so that each worker imports the simulator and
validates the task once, not once per batch), or the Dask cluster at ``scheduler``.
"""

from __future__ import annotations

import contextlib
import math
import multiprocessing
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from bimanual.experiments.parallel import Executor, InProcess, Job, run_on

if TYPE_CHECKING:
    from controller.profile import RobotProfile
    from petrinet_bim.validation import ValidatedTask
    from sim.perturbation import Perturbation
    from sim.specs import Spec

__all__ = ["HORIZON", "Evaluation", "evaluate", "executor", "prepared", "remember"]

#: The outcome of a run stopped just past the spec's horizon (it was neither stalled,
#: diverged nor dropped by then; what comes later cannot change the robustness).
HORIZON = "horizon"


_PREPARED: dict[tuple[str, str | None], tuple[ValidatedTask, RobotProfile]] = {}
_KEEP = 8  # (task, robot) pairs a process keeps


@dataclass(frozen=True)
class Evaluation:
    """One simulation: the spec's ``robustness`` on the run (``inf`` when vacuous), the
    run's ``outcome`` (``completed``, ``stalled``, ``diverged``), the time [s] of the first
    violation (``None`` when the spec holds) and the run's ``wall_s`` [s]."""

    robustness: float
    outcome: str
    first_violation_s: float | None
    wall_s: float


def _robot_key(robot: str | RobotProfile | None) -> str | None:
    return robot if robot is None or isinstance(robot, str) else robot.model_dump_json()


def prepared(
    task_file: str, robot: str | RobotProfile | None
) -> tuple[ValidatedTask, RobotProfile]:
    """The validated task of ``task_file`` and the profile it runs on, as ``bimanual
    simulate`` prepares them (:func:`bimanual.simulation.prepare`, without the feasibility
    gate: the search checked it once), kept per process."""
    key = (task_file, _robot_key(robot))
    hit = _PREPARED.get(key)
    if hit is None:
        from bimanual.simulation import prepare

        v = prepare(task_file, robot, feasibility=False)
        assert v.profile is not None and v._validated is not None  # prepare chose them
        if len(_PREPARED) >= _KEEP:
            _PREPARED.clear()
        hit = _PREPARED[key] = (v._validated, v.profile)
    return hit


def remember(
    task_file: str,
    robot: str | RobotProfile | None,
    validated: ValidatedTask,
    profile: RobotProfile,
) -> None:
    """Keep a task this process has prepared already (the search's own, for ``jobs=1``)."""
    if len(_PREPARED) >= _KEEP:
        _PREPARED.clear()
    _PREPARED[(task_file, _robot_key(robot))] = (validated, profile)


def evaluate(
    task_file: str,
    robot: str | RobotProfile | None,
    spec: Spec,
    seed: int,
    push: Perturbation,
    stop_s: float | None = None,
) -> Evaluation:
    """Run ``task_file`` on ``robot`` with ``push`` and ``seed``, and check ``spec`` on the
    run (module docs). With ``stop_s`` [s] (just past the spec's horizon) the run stops
    there at the latest, with the outcome :data:`HORIZON` if it was still going: every
    sample the spec reads is in the trace, and the steps are the same as in a whole run, so
    the robustness is the one of the whole run."""
    from controller.loop import default_time_budget
    from sim.runner import DT_S, SimConfig, simulate

    validated, profile = prepared(task_file, robot)
    config = None
    stops_at_horizon = False
    if stop_s is not None:
        budget = default_time_budget(validated.task.duration, ((push.t0, push.t1),))
        stops_at_horizon = stop_s < budget
        config = SimConfig(max_time_s=min(stop_s, budget))
    wall0 = time.perf_counter()
    result = simulate(
        validated,
        [push],
        seed=seed,
        robot=profile,
        specs=[spec],
        category_specs=False,
        config=config,
    )
    verdict = result.specs[-1]
    rho = float(verdict.robustness)
    outcome = result.outcome
    # a run cut at the horizon ends "stalled" at its time budget: it went past the horizon,
    # and nothing after it counts
    if stops_at_horizon and outcome == "stalled" and float(result.t[-1]) >= stop_s - DT_S:
        outcome = HORIZON
    return Evaluation(
        rho if not math.isnan(rho) else -math.inf,
        outcome,
        verdict.first_violation_s,
        time.perf_counter() - wall0,
    )


def _warm(task_file: str, robot: str | RobotProfile | None) -> None:
    """A worker's first act: import the simulator and validate the task."""
    prepared(task_file, robot)


class _Pool:
    """Worker processes (spawned) kept for every batch of one search."""

    def __init__(self, workers: int, task_file: str, robot: str | RobotProfile | None) -> None:
        self._pool = ProcessPoolExecutor(
            max_workers=workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_warm,
            initargs=(task_file, robot),
        )

    def run(self, jobs: Sequence[Job]) -> Iterator[tuple[Job, BaseException | None, Any]]:
        """Run ``jobs`` on the pool; yields as they finish."""
        return run_on(self._pool, jobs)

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


@contextlib.contextmanager
def executor(
    jobs: int, scheduler: str | None, task_file: str, robot: str | RobotProfile | None
) -> Iterator[Executor]:
    """What runs a search's batches (module docs); closed when the search ends."""
    if scheduler is not None:
        from bimanual.experiments.dask_executor import DaskExecutor

        yield DaskExecutor(scheduler)
        return
    if jobs == 1:
        yield InProcess()
        return
    pool = _Pool(jobs, task_file, robot)
    try:
        yield pool
    finally:
        pool.close()
