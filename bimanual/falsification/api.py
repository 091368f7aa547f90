"""``bimanual.falsify``: the least robust run of a spec under the pushes of a box.

The task is validated and checked on the robot once (:func:`bimanual.simulation.prepare`:
an invalid, unreadable or infeasible task is refused before anything runs), the spec is
resolved (:func:`resolve_spec`), then :func:`bimanual.falsification.search.search` runs
batches of simulations (:func:`bimanual.falsification.runs.evaluate`) until a push
falsifies the spec or the budget is spent.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from bimanual.falsification.result import FalsificationResult, Simulation, command
from bimanual.falsification.search import BATCH, METHODS, SIGMA0, check_search_options, search
from bimanual.falsification.space import DEFAULT_WINDOW, PushSpace
from bimanual.validation import Validation
from spatial_graph.errors import ArgumentTypeError, ConfigurationError

if TYPE_CHECKING:
    from controller.profile import RobotProfile
    from sim.specs import Spec
    from spatial_graph.model import Task

__all__ = ["HORIZON_MARGIN_S", "falsify", "horizon_stop", "resolve_spec"]


def resolve_spec(spec: str | Spec, task: Task) -> Spec:
    """``spec`` as a :class:`sim.specs.Spec` of ``task``: a spec as it is, the name of one of
    the task file's ``specs:`` or of a category spec of the task, else a formula (named by
    its text). Raises :class:`sim.stl.SpecError` for text that is neither, listing the
    task's spec names and where the formula stops parsing."""
    from sim.specs import Spec, category_specs, parse_specs, task_specs
    from sim.stl import SpecError

    if isinstance(spec, Spec):
        parse_specs([spec], task)
        return spec
    if not isinstance(spec, str):
        raise ArgumentTypeError(f"a spec is a name, a formula or a Spec, got {type(spec).__name__}")
    named: dict[str, Spec] = {}
    for s in task_specs(task) + category_specs(task):
        named.setdefault(s.name, s)
    for key in (spec, spec.strip()):
        if key in named:
            return named[key]
    if not spec.strip():
        raise SpecError("the spec is empty: give a formula or the name of a spec of the task")
    candidate = Spec(spec.strip(), spec, "cli")
    try:
        parse_specs([candidate], task)
    except SpecError as exc:
        names = "; ".join(repr(n) for n in named) or "none"
        reason = str(exc).removeprefix(f"spec {candidate.name!r}: ")
        raise SpecError(
            f"{spec!r} is neither the name of a spec of the task (its specs: {names}) "
            f"nor a formula: {reason}"
        ) from None
    return candidate


#: How far past a bounded spec's horizon [s] a run goes before it is stopped: a few
#: control periods, so that the sample at the horizon itself is in the trace.
HORIZON_MARGIN_S = 0.05


def horizon_stop(spec: Spec, task: Task) -> tuple[float, float | None]:
    """Where the pushes of a search may act and where its runs stop, from the spec's
    horizon ``h`` (:func:`sim.stl.horizon`): a push that starts after ``h`` cannot change
    the robustness at the start of the run, and neither can the run after it. With
    ``0 < h < T`` (the task's nominal duration) the pushes lie inside ``[0, h]`` and each
    run stops :data:`HORIZON_MARGIN_S` after ``h``; otherwise ``(T, None)``: the whole
    task, whole runs."""
    from sim.specs import signal_names
    from sim.stl import horizon, parse_spec

    h = horizon(parse_spec(spec.formula, signal_names(task)))
    if 0.0 < h < task.duration:
        return h, h + HORIZON_MARGIN_S
    return task.duration, None


def _worker_robot(
    robot: str | Path | RobotProfile | None, profile: RobotProfile
) -> str | RobotProfile:
    """The robot as the jobs carry it: a profile file as an absolute path (workers may run
    elsewhere), a name as it is, else the profile the task was checked on."""
    if isinstance(robot, str | Path):
        path = Path(robot)
        return str(path.resolve()) if path.is_file() else str(robot)
    return profile


def _command_robot(robot: str | Path | RobotProfile | None, checked: Validation) -> str | None:
    """The ``--robot`` of the reproducing command: the one given as a name or a file, none
    where the task file's ``robot:`` names the profile of the runs, else the profile's
    name."""
    from bimanual.profiles import choose_robot
    from spatial_graph.errors import BimanualError

    if isinstance(robot, str | Path):
        return str(robot)
    assert checked.task is not None and checked.profile is not None
    if checked.task.robot:
        try:
            own = choose_robot(None, checked.task, checked.file)
        except BimanualError:
            own = None
        if own == checked.profile:
            return None
    return checked.profile.name


def _check(budget: int, method: str, seed: int, jobs: int, scheduler: str | None) -> None:
    """Refuse bad options before anything runs."""
    if method not in METHODS:
        raise ConfigurationError(f"unknown search method {method!r}; choose one of {METHODS}")
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise ConfigurationError(f"the budget is a number of simulations >= 1, got {budget!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise ConfigurationError(f"the seed is an integer in [0, 2^63), got {seed!r}")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ConfigurationError(f"jobs is a number of processes >= 1, got {jobs!r}")
    if scheduler is not None and jobs != 1:
        raise ConfigurationError("give jobs or scheduler, not both")


def falsify(
    task: str | Path | Validation,
    spec: str | Spec,
    *,
    robot: str | Path | RobotProfile | None = None,
    hands: Sequence[str] = ("left", "right"),
    force_max: float | None = None,
    window: tuple[float, float] = DEFAULT_WINDOW,
    budget: int = 100,
    method: str = "cmaes",
    seed: int = 0,
    jobs: int = 1,
    scheduler: str | None = None,
    progress: str | None = "falsify",
    popsize: int = BATCH,
    sigma0: float = SIGMA0,
    start: str = "centre",
) -> FalsificationResult:
    """Search the pushes on the wrists for the least robust run of ``spec`` on the task
    file ``task`` (or its :class:`~bimanual.validation.Validation`; see
    :mod:`bimanual.falsification`).

    ``spec`` is a formula, the name of a spec of the task (its file's ``specs:`` or a
    category spec) or a :class:`sim.specs.Spec`. The pushes act on the wrists in
    ``hands``, with a force of at most ``force_max`` [N] (default: the robot profile's
    ``experiments.push_N``), for a duration within ``window`` [s] (min, max), inside the
    task's nominal duration; for a bounded spec that looks less far than that (its
    horizon, as ``always[0:4](...)``: 4 s), inside the horizon, and each run stops just
    after it (:func:`horizon_stop`; the outcome of such a run is ``horizon``).
    ``method`` (``cmaes`` or ``random``) proposes batches of
    pushes from ``seed``; the search stops after the batch that holds the first
    falsifying run, or after ``budget`` simulations. Every run uses the same ``seed``
    (initial posture and sensor noise). The batches run in ``jobs`` processes or on the
    Dask cluster at ``scheduler``; the result does not depend on which. ``progress``
    labels a bar over the simulations on stderr (hidden when stderr is not a terminal;
    ``None``: no bar). ``popsize``, ``sigma0`` and ``start`` (``centre`` or ``sample``)
    tune CMA-ES (:func:`bimanual.falsification.search.search`).

    Raises :class:`~spatial_graph.errors.TaskUnreadable`,
    :class:`~spatial_graph.errors.TaskInvalid`,
    :class:`~bimanual.validation.TaskInfeasible` for a task that cannot run,
    :class:`sim.stl.SpecError` for a spec that is neither a name nor a formula and
    :class:`~spatial_graph.errors.ConfigurationError` for bad options, all before the
    first simulation."""
    from tqdm import tqdm

    from bimanual.experiments.parallel import Job, run_jobs
    from bimanual.falsification import runs
    from bimanual.simulation import prepare

    if not isinstance(task, str | Path | Validation) or (
        isinstance(task, Validation) and task.file is None
    ):
        raise ArgumentTypeError(
            f"task is a task file (or its validation), got {type(task).__name__}"
        )
    if isinstance(hands, str):
        hands = tuple(h.strip() for h in hands.split(","))
    _check(budget, method, seed, jobs, scheduler)
    check_search_options(popsize, sigma0, start)
    wall0 = time.perf_counter()
    checked = prepare(task, robot)
    model, profile = checked.task, checked.profile
    assert model is not None and profile is not None and checked._validated is not None
    chosen = resolve_spec(spec, model)
    limit = profile.experiments.push_N if force_max is None else force_max
    pushed_until, stop_s = horizon_stop(chosen, model)
    space = PushSpace(pushed_until, limit, tuple(hands), window)
    given = str(checked.file)
    task_file = str(Path(given).resolve())
    carried = _worker_robot(robot, profile)
    runs.remember(task_file, carried, checked._validated, profile)

    evaluated: list[Simulation] = []
    bar = tqdm(
        total=budget,
        desc=progress,
        unit="sim",
        file=sys.stderr,
        disable=True if progress is None else None,
    )

    with runs.executor(jobs, scheduler, task_file, carried) as where:

        def objective(points: list[np.ndarray]) -> list[float]:
            pushes = [space.push(x) for x in points]
            base = len(evaluated)
            batch = [
                Job(base + i, runs.evaluate, (task_file, carried, chosen, seed, p, stop_s))
                for i, p in enumerate(pushes)
            ]
            done = run_jobs(batch, desc=None, executor=where, on_result=lambda k, r: bar.update(1))
            for (i, e), p in zip(done, pushes, strict=True):
                evaluated.append(
                    Simulation(i, p, e.robustness, e.outcome, e.first_violation_s, e.wall_s)
                )
            return [e.robustness for _, e in done]

        try:
            search(
                objective,
                space.dim,
                budget=budget,
                method=method,
                seed=seed,
                popsize=popsize,
                sigma0=sigma0,
                start=start,
            )
        finally:
            bar.close()
    best = min(evaluated, key=lambda r: r.robustness)
    return FalsificationResult(
        task=model.name,
        task_file=given,
        spec=chosen,
        robot=profile.name,
        seed=seed,
        method=method,
        budget=budget,
        space=space,
        runs=tuple(evaluated),
        seconds=time.perf_counter() - wall0,
        command=command(given, best.push, chosen.formula, seed, _command_robot(robot, checked)),
        popsize=popsize,
        sigma0=float(sigma0),
        start=start,
    )
