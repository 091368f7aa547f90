"""What each strategy does to a held object: the rolling pin of roll-dough under pushes.

The bundled ``roll-dough-objects`` task (the left hand pushes a bowl aside holding it in
``uni_l``, both hands hold a 0.8 kg rolling pin in ``sym``) runs under the three strategies
of the baselines experiment (:mod:`bimanual.experiments.baselines`), with the same seeded pushes
(three 100 N pushes of 1 s per seed on a random wrist in a random direction) and with the
task's objects and holds kept. The pin's strength follows the robot's push
(:attr:`ObjectsConfig.max_force_per_push`, 0.4: 40 N on TALOS as the task file has it,
20 N on G1 pushed with 50 N, 16 N on PR2 pushed with 40 N):

* ``categories`` (ours): the task as written;
* ``A``: every segment ``uncoord_bi``. Validation rejects it (code ``object``: one object
  held by two hands that move independently), so it runs with the object rules bypassed
  (:func:`petrinet_bim.validation.validate_task_ignoring_objects`) and is reported as
  ``validation: rejected``;
* ``B``: every segment ``sym`` (leader-switch grounding).

All three run through the same controller. While both hands hold the pin in a coupled
segment the controller protects it (:mod:`controller.cooperative`: the relative target from
the grasp as made, the internal force regulated to the pin's squeeze): ours and ``B`` (the
pin's segment is ``sym`` in both) get that law, ``A`` does not (its hands are not coupled:
``uncoord_bi`` tracks each hand on its own). The comparison is about the categories.

Per strategy and seed: the execution time, the peak and mean internal force on the pin
(:mod:`sim.objects`: the part of the two grasps' forces that cancels between the hands,
squeezing, stretching or shearing the pin), and whether it slipped or was dropped.

Examples
--------
>>> from spatial_graph.bundled import load_bundled
>>> a = strategy_task(load_bundled("roll-dough-objects"), "A")
>>> [s.category.value for s in a.segments][2], a.segments[2].hold.both
('uncoord_bi', 'rolling-pin')
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from bimanual.experiments.baselines import STRATEGIES, BaselinesConfig, baseline_task, seeded_pushes
from bimanual.experiments.parallel import Job, run_jobs
from controller.profile import RobotProfile, resolve_profile
from petrinet_bim.validation import ValidatedTask, validate_task, validate_task_ignoring_objects
from sim.perturbation import Perturbation
from sim.runner import simulate
from sim.specs import category_specs, violated
from spatial_graph.bundled import load_bundled
from spatial_graph.errors import ConfigurationError, ErrorCode, TaskInvalid
from spatial_graph.model import Task

__all__ = [
    "ObjectsConfig",
    "ObjectsRun",
    "ObjectsResult",
    "experiment_task",
    "experiment_pushes",
    "held_window",
    "validated_strategy_task",
    "strategy_task",
    "run_one",
    "run_objects",
    "format_table",
    "markdown_table",
    "to_json",
    "figure",
    "write_outputs",
]


@dataclass(frozen=True)
class ObjectsConfig(BaselinesConfig):
    """The :class:`~bimanual.experiments.baselines.BaselinesConfig` setup (seeds, pushes and
    their force and duration, checked the same way) on a task with held objects: ``task``
    the bundled task name, ``obj`` the held object reported."""

    task: str = "roll-dough-objects"
    obj: str = "rolling-pin"
    #: the object's ``max_force`` in the experiment as a fraction of the robot's push [N]:
    #: the bundled pin gives at 40 N, 0.4 of TALOS's 100 N push, and a robot pushed with
    #: 40 N gets a pin that gives at 16 N, so that every robot's pushes load the pin alike
    #: (with a fixed 40 N pin a 40 N push cannot make any strategy slip it). ``None``: the
    #: task file's ``max_force`` whatever the push.
    max_force_per_push: float | None = 0.4
    #: where the seeded pushes fall: ``False`` (the default), over the whole task, as in
    #: the baselines experiment; ``True``, inside the nominal span in which both hands
    #: hold ``obj`` (:func:`held_window`), so that every push loads the held object (a
    #: stress test: the same hands, directions and forces as the baselines' pushes for the
    #: seed, three of them within the 6 s of the rolling pin's hold).
    pushes_while_held: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        ratio = self.max_force_per_push
        if ratio is not None and not (math.isfinite(ratio) and ratio > 0):
            raise ConfigurationError(f"max_force_per_push must be positive, got {ratio}")


def experiment_task(config: ObjectsConfig, profile: RobotProfile) -> Task:
    """The bundled task of ``config`` with its object's ``max_force`` set from the robot's
    push (:attr:`ObjectsConfig.max_force_per_push`); the rest of the task as written."""
    task = load_bundled(config.task)
    obj = task.object(config.obj)
    if obj is None:
        raise ConfigurationError(f"task {config.task!r} declares no object {config.obj!r}")
    if config.max_force_per_push is None:
        return task
    strength = round(config.max_force_per_push * float(config.for_robot(profile).push_n), 6)
    objects = tuple(replace(o, max_force=strength) if o is obj else o for o in task.objects)
    return replace(task, objects=objects)


def held_window(task: Task, obj: str) -> tuple[float, float]:
    """The nominal span [s] (start, end) of the first run of consecutive segments in which
    both hands hold ``obj``; :class:`ConfigurationError` when no segment does."""
    start = end = None
    t = 0.0
    for segment in task.segments:
        if segment.hold.both == obj:
            if start is None:
                start = t
            end = t + segment.duration
        elif start is not None:
            break
        t += segment.duration
    if start is None or end is None:
        raise ConfigurationError(f"task {task.name!r} has no segment where both hands hold {obj!r}")
    return start, end


def experiment_pushes(
    config: ObjectsConfig, task: Task, seed: int, push_n: float
) -> tuple[Perturbation, ...]:
    """The seeded pushes of ``seed`` (:func:`~bimanual.experiments.baselines.seeded_pushes`,
    ``push_n`` [N]): spread over the whole task, or, with
    :attr:`ObjectsConfig.pushes_while_held`, over :func:`held_window` (the same hands,
    directions and forces; their slots cut from the held span instead)."""
    if not config.pushes_while_held:
        return seeded_pushes(seed, task.duration, config.pushes, push_n, config.push_duration_s)
    start, end = held_window(task, config.obj)
    pushes = seeded_pushes(seed, end - start, config.pushes, push_n, config.push_duration_s)
    return tuple(replace(p, t0=round(start + p.t0, 3), t1=round(start + p.t1, 3)) for p in pushes)


def strategy_task(task: Task, strategy: str) -> Task:
    """``task`` under ``strategy`` (:func:`bimanual.experiments.baselines.baseline_task`) with
    every segment's ``hold`` kept (segment ``i`` of a baseline is segment ``i`` of the
    task)."""
    base = baseline_task(task, strategy)
    segments = tuple(
        replace(b, hold=o.hold) for b, o in zip(base.segments, task.segments, strict=True)
    )
    return replace(base, segments=segments)


def validated_strategy_task(task: Task, strategy: str) -> tuple[ValidatedTask, str]:
    """:func:`strategy_task` validated, and ``"valid"``; or, when only the object rules
    reject it (A holds one object in two independent hands), validated without them, and
    ``"rejected"``, so that it can still run and be compared."""
    built = strategy_task(task, strategy)
    try:
        return validate_task(built), "valid"
    except TaskInvalid as exc:
        if not any(p.code is ErrorCode.OBJECT for p in exc.problems):
            raise
        return validate_task_ignoring_objects(built), "rejected"


@dataclass(frozen=True)
class ObjectsRun:
    """One (strategy, seed) run: time [s] (``nan`` if not completed), internal force on the
    object [N] (peak over the run, mean while both hands hold it), slip and drop, whether
    validation accepted the strategy's task, the run's outcome and pushes."""

    strategy: str
    seed: int
    seconds: float
    internal_force_max_n: float
    internal_force_mean_n: float
    slipped: bool
    dropped: bool
    validation: str
    outcome: str
    pushes: tuple[Perturbation, ...]
    #: how many of the original task's category specs were checked, and those violated
    specs_checked: int = 0
    specs_violated: tuple[str, ...] = ()

    def as_dict(self) -> dict[str, object]:
        """The row of ``experiment objects --json``."""
        return {
            "strategy": self.strategy,
            "seed": self.seed,
            "seconds": None if math.isnan(self.seconds) else round(self.seconds, 3),
            "internal_force_max_N": round(self.internal_force_max_n, 2),
            "internal_force_mean_N": round(self.internal_force_mean_n, 2),
            "slipped": self.slipped,
            "dropped": self.dropped,
            "validation": self.validation,
            "specs_checked": self.specs_checked,
            "specs_violated": list(self.specs_violated),
        }


def run_one(
    strategy: str, seed: int, config: ObjectsConfig, robot: RobotProfile | str | None = None
) -> ObjectsRun:
    """Simulate ``strategy`` for ``seed`` on ``robot`` (default ``talos``; a pure function
    of its arguments)."""
    profile = resolve_profile(robot)
    push_n = float(config.for_robot(profile).push_n)
    original = experiment_task(config, profile)
    validated, verdict = validated_strategy_task(original, strategy)
    pushes = experiment_pushes(config, original, seed, push_n)
    # every strategy is held to the original task's category specs (segments line up)
    result = simulate(
        validated,
        pushes,
        seed=seed,
        robot=profile,
        specs=category_specs(original),
        category_specs=False,
    )
    trace = next(o for o in result.objects if o.obj.name == config.obj)
    summary = trace.summary()
    return ObjectsRun(
        strategy=strategy,
        seed=seed,
        seconds=float("nan") if result.completion_time_s is None else result.completion_time_s,
        internal_force_max_n=float(summary["internal_force_max_N"]),  # type: ignore[arg-type]
        internal_force_mean_n=float(summary["internal_force_mean_N"]),  # type: ignore[arg-type]
        slipped=trace.slipped,
        dropped=trace.dropped,
        validation=verdict,
        outcome=result.outcome,
        pushes=pushes,
        specs_checked=len(result.specs),
        specs_violated=violated(result.specs),
    )


@dataclass(frozen=True)
class ObjectsResult:
    """Every run, sorted by (strategy order, seed), and the object's ``max_force`` [N] in
    them (:func:`experiment_task`)."""

    config: ObjectsConfig
    runs: tuple[ObjectsRun, ...]
    max_force_n: float

    def of(self, strategy: str) -> tuple[ObjectsRun, ...]:
        """The runs of one strategy."""
        return tuple(r for r in self.runs if r.strategy == strategy)


def run_objects(
    config: ObjectsConfig | None = None,
    *,
    strategies: Sequence[str] = STRATEGIES,
    workers: int | None = None,
    desc: str | None = "objects",
    robot: RobotProfile | str | None = None,
) -> ObjectsResult:
    """Every (strategy, seed) in parallel, on ``robot`` (default ``talos``)."""
    cfg = config if config is not None else ObjectsConfig()
    for s in strategies:
        if s not in STRATEGIES:
            raise ConfigurationError(f"unknown strategy {s!r}; valid: {', '.join(STRATEGIES)}")
    order = {s: i for i, s in enumerate(STRATEGIES)}
    jobs = [
        Job((order[s], seed), run_one, (s, seed, cfg, robot))
        for s in strategies
        for seed in range(cfg.seeds)
    ]
    task = experiment_task(cfg, resolve_profile(robot))
    strength = task.object(cfg.obj).max_force  # type: ignore[union-attr]
    runs = tuple(r for _, r in run_jobs(jobs, workers, desc=desc))
    return ObjectsResult(cfg, runs, strength)


def _aggregate(runs: Sequence[ObjectsRun]) -> dict[str, object]:
    times = [r.seconds for r in runs if not math.isnan(r.seconds)]
    return {
        "seconds": float(np.mean(times)) if times else float("nan"),
        "completed": len(times),
        "f_max": float(np.mean([r.internal_force_max_n for r in runs])),
        "f_max_peak": float(np.max([r.internal_force_max_n for r in runs])),
        "f_mean": float(np.mean([r.internal_force_mean_n for r in runs])),
        "slipped": sum(r.slipped for r in runs),
        "dropped": sum(r.dropped for r in runs),
        "specs_broken": sum(bool(r.specs_violated) for r in runs),
        "validation": runs[0].validation,
    }


def _rows(result: ObjectsResult) -> list[tuple[str, dict[str, object], int]]:
    return [(s, _aggregate(result.of(s)), len(result.of(s))) for s in STRATEGIES if result.of(s)]


def _push_n(result: ObjectsResult) -> float:
    """The push magnitude [N] the runs used (the config's, else the robot profile's)."""
    if result.config.push_force_n is not None:
        return result.config.push_force_n
    pushes = [p for r in result.runs for p in r.pushes]
    return round(float(np.linalg.norm(pushes[0].force)), 3) if pushes else 0.0


def format_table(result: ObjectsResult) -> str:
    """The per-strategy summary as plain text (means over seeds)."""
    cfg = result.config
    out = io.StringIO()
    out.write(
        f"{cfg.task}, object {cfg.obj}: {cfg.seeds} seeds, {cfg.pushes} pushes of "
        f"{_push_n(result):g} N for {cfg.push_duration_s:g} s each; the object gives at "
        f"{result.max_force_n:g} N\n"
    )
    out.write(
        f"{'strategy':<11}{'validation':<11}{'time [s]':>9}{'F_int peak [N]':>16}"
        f"{'F_int mean [N]':>16}{'slipped':>9}{'dropped':>9}{'specs broken':>14}\n"
    )
    for s, a, n in _rows(result):
        out.write(
            f"{s:<11}{a['validation']!s:<11}{a['seconds']:>9.2f}{a['f_max']:>16.1f}"
            f"{a['f_mean']:>16.1f}{a['slipped']:>6}/{n}{a['dropped']:>6}/{n}"
            f"{a['specs_broken']:>11}/{n}\n"
        )
    out.write(
        "time: mean over completed runs; F_int peak: mean over seeds of each run's peak;\n"
        "F_int mean: mean over seeds of each run's mean while both hands hold the object\n"
    )
    return out.getvalue()


def markdown_table(result: ObjectsResult) -> str:
    """The per-strategy summary as a Markdown table (for the README)."""
    lines = [
        "| strategy | validation | time [s] | peak internal force [N] | mean internal "
        "force [N] | slipped | dropped | runs breaking a spec |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for s, a, n in _rows(result):
        lines.append(
            f"| {s} | {a['validation']} | {a['seconds']:.2f} | {a['f_max']:.1f} "
            f"(max {a['f_max_peak']:.1f}) | {a['f_mean']:.1f} | {a['slipped']}/{n} | "
            f"{a['dropped']}/{n} | {a['specs_broken']}/{n} |"
        )
    return "\n".join(lines) + "\n"


def to_json(result: ObjectsResult) -> dict[str, object]:
    """``{"max_force_N": ..., "rows": [...]}``: the object's ``max_force`` in these runs and
    one row per (strategy, seed) (:meth:`ObjectsRun.as_dict`)."""
    return {"max_force_N": result.max_force_n, "rows": [r.as_dict() for r in result.runs]}


def figure(result: ObjectsResult):  # type: ignore[no-untyped-def]
    """Peak internal force per seed and strategy, the object's ``max_force`` dashed."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 3.5), layout="constrained")
    ax = fig.subplots()
    width = 0.8 / len(STRATEGIES)
    for i, s in enumerate(STRATEGIES):
        runs = result.of(s)
        x = np.array([r.seed for r in runs]) + (i - 1) * width
        ax.bar(x, [r.internal_force_max_n for r in runs], width, label=s)
    ax.axhline(result.max_force_n, color="k", ls="--", lw=1, label="max_force")
    ax.set_xlabel("seed")
    ax.set_ylabel("peak internal force [N]")
    ax.set_title(f"{result.config.task}: internal force on the {result.config.obj}")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    return fig


def write_outputs(result: ObjectsResult, out: Path) -> list[Path]:
    """``objects.json``, ``objects.md``, ``objects.txt`` and ``objects.png`` in ``out``."""
    from spatial_graph.files import write_figure, write_json, write_text

    return [
        write_json(out / "objects.json", to_json(result)),
        write_text(out / "objects.md", markdown_table(result)),
        write_text(out / "objects.txt", format_table(result)),
        write_figure(out / "objects.png", figure(result)),
    ]
