"""``bimanual.studies`` and ``bimanual.sweep``: the paper's evaluation and studies.

:func:`experiment` runs one named experiment (:data:`EXPERIMENTS`: ``table5``,
``scenarios``, ``baselines``, ``robustness``, ``objects``) on a robot, after the
feasibility check of every task it runs; :func:`sweep` runs every run of a study file on a
process pool or a Dask cluster, after the same check of every (task, robot) pair it
names. An infeasible task is refused with :class:`ExperimentInfeasible` unless
``feasibility=False``. Results carry ``to_json()``, what ``bimanual experiment NAME
--json`` prints.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from spatial_graph.errors import BimanualError, ConfigurationError, ErrorCode, Problem
from spatial_graph.files import output_folder

if TYPE_CHECKING:
    from controller.profile import RobotProfile
    from spatial_graph.model import Task

__all__ = [
    "EXPERIMENTS",
    "ExperimentInfeasible",
    "ExperimentResult",
    "experiment",
    "experiment_tasks",
    "feasibility_of",
    "sweep",
]

#: The named experiments of :func:`experiment` (``sweep`` is :func:`sweep`).
EXPERIMENTS: tuple[str, ...] = (
    "table5",
    "scenarios",
    "baselines",
    "robustness",
    "objects",
    "falsify",
)


class ExperimentInfeasible(BimanualError):
    """Some task of an experiment or study is not feasible on its robot; ``reports``
    holds ``(label, problems)`` for each such task."""

    def __init__(self, what: str, robot: str, reports: tuple[tuple[str, tuple[Problem, ...]], ...]):
        n = len(reports)
        super().__init__(
            ErrorCode.UNREACHABLE if not reports else reports[0][1][0].code,
            f"{what}: {n} of its tasks {'is' if n == 1 else 'are'} not feasible on {robot}",
        )
        self.reports = reports

    def describe(self) -> list[str]:
        """One line per problem, labelled with the task it belongs to."""
        return [p.describe(label) for label, problems in self.reports for p in problems]


def experiment_tasks(name: str) -> list[tuple[str, Task]]:
    """(label, task) of every task the experiment ``name`` runs."""
    from spatial_graph.bundled import load_bundled

    if name == "table5":
        from bimanual.experiments import table5

        return [(f"table5 {c}", table5.reference_task(c)) for c in table5.CATEGORIES]
    if name == "baselines":
        from bimanual.experiments import baselines

        task = load_bundled(baselines.BaselinesConfig().task)
        return [
            (f"baselines {s}", task if s == "categories" else baselines.baseline_task(task, s))
            for s in ("categories", "B")  # A has B's poses (only its categories differ)
        ]
    if name == "scenarios":
        from bimanual.experiments import scenarios

        return [(f"scenario {n}", load_bundled(s.task)) for n, s in scenarios.SCENARIOS.items()]
    if name == "robustness":
        from bimanual.experiments import robustness

        return [(f"robustness {t}", load_bundled(t)) for t in robustness.DEFAULT_TASKS]
    if name == "objects":
        from bimanual.experiments import objects

        task = load_bundled(objects.ObjectsConfig().task)
        return [(f"objects {s}", objects.strategy_task(task, s)) for s in ("categories", "B")]
    if name == "falsify":
        from bimanual.experiments import falsify_claim, objects

        return [
            (f"falsify {t} {s}", objects.strategy_task(load_bundled(t), s))
            for t in falsify_claim.TASKS
            for s in ("categories", "B")  # A has B's poses (only its categories differ)
        ]
    raise ConfigurationError(f"unknown experiment {name!r}; choose one of {', '.join(EXPERIMENTS)}")


def feasibility_of(
    tasks: list[tuple[str, Task]], profile: RobotProfile
) -> tuple[tuple[str, tuple[Problem, ...]], ...]:
    """``(label, problems)`` of each task of ``tasks`` the robot cannot do."""
    from bimanual.validation import feasibility_report

    out = []
    for label, task in tasks:
        problems = feasibility_report(task, profile).problems
        if problems:
            out.append((label, problems))
    return tuple(out)


@dataclass(frozen=True)
class ExperimentResult:
    """One experiment's outcome: its ``name``, the ``robot``, the ``data`` its ``--json``
    prints, the files written to ``out``, the table as ``text``, the feasibility problems
    run past (``warnings``, with ``feasibility=False``) and the wall time [s]."""

    name: str
    robot: str
    data: dict[str, Any]
    paths: tuple[Path, ...]
    text: str
    out: Path
    warnings: tuple[tuple[str, tuple[Problem, ...]], ...] = ()
    seconds: float = 0.0

    def to_json(self) -> dict[str, Any]:
        """What ``bimanual experiment NAME --json`` prints."""
        return self.data


def _run(name: str, profile: RobotProfile, seeds: int | None, duration: float | None,
         jobs: int | None, out: Path, budget: int | None = None,
         ) -> tuple[dict[str, Any], list[Path], str]:  # fmt: skip
    if name == "falsify":
        from bimanual.experiments import falsify_claim as fc

        cfg_f = fc.FalsifyClaimConfig() if budget is None else fc.FalsifyClaimConfig(budget=budget)
        rf = fc.run_falsify_claim(cfg_f, workers=jobs, robot=profile)
        return fc.to_json(rf), fc.write_outputs(rf, out), fc.format_table(rf)
    if name == "table5":
        from bimanual.experiments import table5

        cfg = table5.Table5Config(seeds=seeds or 5)
        if duration is not None:
            d = duration
            cfg = table5.Table5Config(
                seeds=cfg.seeds, duration_s=d, push_t0=0.3 * d, push_t1=0.7 * d
            )
        r5 = table5.run_table5(cfg, workers=jobs, robot=profile)
        return table5.to_json(r5), table5.write_outputs(r5, out), table5.format_table(r5)
    if name == "baselines":
        from bimanual.experiments import baselines

        cfg_b = baselines.BaselinesConfig(seeds=seeds or 5)
        rb = baselines.run_baselines(cfg_b, workers=jobs, robot=profile)
        return baselines.to_json(rb), baselines.write_outputs(rb, out), baselines.format_table(rb)
    if name == "scenarios":
        from bimanual.experiments import scenarios

        runs = scenarios.run_scenarios(workers=jobs, robot=profile)
        data = {
            "robot": profile.name,
            "scenarios": [
                {"scenario": r.scenario.name, "task": r.scenario.task, **r.numbers} for r in runs
            ],
        }
        text = "\n".join(scenarios.format_summary(r) for r in runs)
        return data, scenarios.write_outputs(runs, out), text
    if name == "robustness":
        from bimanual.experiments import robustness

        rr = robustness.run_sweep(workers=jobs, robot=profile)
        return (
            robustness.to_json(rr),
            robustness.write_outputs(rr, out),
            robustness.format_table(rr),
        )
    from bimanual.experiments import objects

    ro = objects.run_objects(objects.ObjectsConfig(seeds=seeds or 5), workers=jobs, robot=profile)
    return objects.to_json(ro), objects.write_outputs(ro, out), objects.format_table(ro)


def experiment(
    name: str,
    *,
    robot: str | Path | RobotProfile | None = None,
    seeds: int | None = None,
    duration: float | None = None,
    jobs: int | None = None,
    out: str | Path | None = None,
    feasibility: bool = True,
    budget: int | None = None,
) -> ExperimentResult:
    """Run the experiment ``name`` (module docs) on ``robot`` (default talos) with
    ``seeds`` seeds (default 5; scenarios and robustness use seed 0), ``duration`` [s]
    of table5's motion (default the paper's 10 s, the push window scaled with it),
    ``jobs`` worker processes (default: the machine's cores; the numbers do not depend
    on it), writing its files to ``out`` (default ``out/experiment-NAME``). ``budget``
    (falsify only) is the simulations each cell's search spends on where to push
    per wrist (default 16)."""
    from bimanual.profiles import choose_robot

    if name not in EXPERIMENTS:
        raise ConfigurationError(
            f"unknown experiment {name!r}; choose one of {', '.join(EXPERIMENTS)}"
        )
    if duration is not None and name != "table5":
        raise ConfigurationError("duration is for table5 only")
    if budget is not None and name != "falsify":
        raise ConfigurationError("budget is for falsify only")
    profile = choose_robot(robot)
    problems = feasibility_of(experiment_tasks(name), profile)
    if problems and feasibility:
        raise ExperimentInfeasible(f"experiment {name}", profile.name, problems)
    folder = output_folder(out or f"out/experiment-{name}")
    wall0 = time.perf_counter()
    data, paths, text = _run(name, profile, seeds, duration, jobs, folder, budget)
    return ExperimentResult(
        name, profile.name, data, tuple(paths), text, folder, problems,
        time.perf_counter() - wall0,
    )  # fmt: skip


def study_feasibility(study: Any) -> tuple[tuple[str, tuple[Problem, ...]], ...]:
    """``(label, problems)`` of each (task, robot) pair of a loaded study that is not
    feasible; the label names the task and the robot."""
    from bimanual.profiles import choose_robot
    from spatial_graph.loader import load_task

    out = []
    for robot_name, robot_file in study.robot_files.items():
        profile = choose_robot(robot_file)
        tasks = [
            (f"{name} on {robot_name}", load_task(path)) for name, path in study.task_files.items()
        ]
        out.extend(feasibility_of(tasks, profile))
    return tuple(out)


def sweep(
    study: str | Path,
    *,
    out: str | Path | None = None,
    jobs: int | None = None,
    scheduler: str | None = None,
    feasibility: bool = True,
    progress: str | None = "sweep",
    tls: Any = None,
    on_warning: Any = None,
) -> Any:
    """Run every run of the study file ``study`` on ``jobs`` local processes (default:
    the machine's cores) or, with ``scheduler`` (``tcp://HOST:PORT``, or ``tls://HOST:PORT``
    with ``tls``, a :class:`~bimanual.experiments.cluster.TLSFiles`, or the Dask
    configuration's certificates), on that Dask cluster, writing ``results.csv`` and
    ``results.parquet`` to ``out`` (default ``out/study-NAME``); a rerun with the same
    ``out`` skips finished runs. ``on_warning(line)`` hears what resuming did not reuse,
    before any run. Returns the :class:`~bimanual.experiments.sweep.SweepResult`."""
    from bimanual.experiments.parallel import Job, local_executor
    from bimanual.experiments.study import load_study, warm_worker
    from bimanual.experiments.sweep import run_study

    if scheduler is not None and jobs is not None:
        raise ConfigurationError("give jobs or scheduler, not both")
    if tls is not None and tls.given() and scheduler is None:
        raise ConfigurationError("--tls-ca-file, --tls-cert and --tls-key need --scheduler")
    executor: Any
    if scheduler is not None:
        from bimanual.experiments.cluster import ClusterExecutor, security_for

        security_for(scheduler, tls)  # a bad address or certificate: before any work
    spec = load_study(study)
    problems = study_feasibility(spec)
    if problems and feasibility:
        raise ExperimentInfeasible(f"study {spec.spec.study}", "its robots", problems)
    if scheduler is None:  # workers warmed as they start; short runs sent in batches
        warm = Job("warm", warm_worker, (spec.warm_args(),))
        executor = local_executor(jobs, spec.spec.size, warm=warm, batch=spec.batch_size())
    else:
        executor = ClusterExecutor(scheduler, tls=tls, batch=spec.batch_size())
    folder = output_folder(out or f"out/study-{spec.spec.study}")
    return run_study(spec, folder, executor, desc=progress or None, on_warning=on_warning)
