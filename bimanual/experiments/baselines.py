"""Sequencing against the fixed strategies of paper Sec. VI (beyond the paper's evaluation).

The bundled rolling-dough task (``uni_l``, ``uncoord_bi``, ``sym``, ``uncoord_bi``) runs
three ways, each with the same seeded pushes:

* ``categories`` (ours): the task as written, each segment with its category's controller;
* ``A``: every segment ``uncoord_bi`` (independent arms), both hands global/global;
* ``B``: every segment ``sym`` (permanent coupling, leader-switch grounding), both hands
  relative/relative.

The baselines keep every demonstrated waypoint; a hand the original leaves unspecified
(the right hand in ``uni_l``) gets one holding waypoint at the pose it reached before
(:func:`baseline_task`). Segment boundaries are unchanged, so segment ``i`` of a baseline
is segment ``i`` of the task.

Per strategy and seed we report the execution time (``completion_time_s``: when the final
marking was reached) and the relative error ``e_rel`` (max and mean, mm) over the
**original task's** tightly coupled segments: the rows where both hands are in a segment
whose category in the original task is ``asym_*`` / ``sym``. (``SimResult.coupled_mask``
uses the run's own categories, under which A has no coupled rows and B has all of them.)

The paper's claim under test: ours is close to A in time and close to B in constraint
satisfaction.

The robot (``robot=``: a profile, a bundled name or a profile path; default ``talos``) is
passed to every worker as a profile value; the push magnitude defaults to its profile's
``experiments.push_N`` (100 N on TALOS), and the results name the robot and the push.

Examples
--------
>>> from spatial_graph.bundled import load_bundled
>>> a = baseline_task(load_bundled("roll-dough"), "A")
>>> sorted({s.category.value for s in a.segments}), a.segments[0].right.waypoints[0].t
(['uncoord_bi'], 3.0)
>>> [p.hand.value for p in seeded_pushes(0, 15.0)] == [p.hand.value for p in seeded_pushes(0, 15.0)]
True
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from bimanual.experiments.parallel import Job, run_jobs
from bimanual.experiments.robot_push import ProfilePush
from controller.profile import DEFAULT_ROBOT, RobotProfile, resolve_profile
from petrinet_bim.validation import validate_task
from sim.perturbation import Perturbation
from sim.runner import simulate
from sim.specs import category_specs, violated
from spatial_graph.bundled import load_bundled
from spatial_graph.errors import ConfigurationError
from spatial_graph.model import HandSpec, Pose, Segment, Task, Waypoint
from spatial_graph.vocabulary import Category, Grounding, Hand, SpatialType, is_tightly_coupled

__all__ = [
    "STRATEGIES",
    "BaselinesConfig",
    "BaselineRun",
    "BaselinesResult",
    "baseline_task",
    "seeded_pushes",
    "run_one",
    "run_baselines",
    "claim_check",
    "format_table",
    "markdown_table",
    "csv_table",
    "to_json",
    "figure",
    "write_outputs",
]

#: The three strategies, in report order.
STRATEGIES: tuple[str, ...] = ("categories", "A", "B")

_G, _R = SpatialType.GLOBAL, SpatialType.RELATIVE


@dataclass(frozen=True)
class BaselinesConfig(ProfilePush):
    """``task``: bundled task name; ``seeds`` (0 .. seeds-1); per seed ``pushes`` pushes of
    ``push_force_n`` [N] (``None``: the robot profile's ``experiments.push_N``, see
    :meth:`for_robot`) for ``push_duration_s`` [s] each (see :func:`seeded_pushes`)."""

    task: str = "roll-dough"
    seeds: int = 5
    pushes: int = 3
    push_force_n: float | None = None
    push_duration_s: float = 1.0

    def __post_init__(self) -> None:
        if self.seeds < 1:
            raise ConfigurationError(f"seeds must be at least 1, got {self.seeds}")
        if self.pushes < 0:
            raise ConfigurationError(f"pushes must be non-negative, got {self.pushes}")
        push = self.push_force_n
        if push is not None and not (math.isfinite(push) and push >= 0):
            raise ConfigurationError(f"push_force_n must be finite and >= 0, got {push}")
        if not (math.isfinite(self.push_duration_s) and self.push_duration_s > 0):
            raise ConfigurationError(
                f"push_duration_s must be positive, got {self.push_duration_s}"
            )


def _hold(pose: Pose, duration: float) -> tuple[Waypoint, ...]:
    return (Waypoint(duration, pose),)


def baseline_task(task: Task, strategy: str) -> Task:
    """``task`` under ``strategy``: itself for ``categories``, else every segment
    ``uncoord_bi`` (``A``) or ``sym`` with leader-switch grounding (``B``)."""
    if strategy not in STRATEGIES:
        raise ConfigurationError(f"unknown strategy {strategy!r}; valid: {', '.join(STRATEGIES)}")
    if strategy == "categories":
        return task
    category, types, grounding = (
        (Category.UNCOORD_BI, (_G, _G), None)
        if strategy == "A"
        else (Category.SYM, (_R, _R), Grounding.LEADER_SWITCH)
    )
    held = {Hand.LEFT: task.start_left, Hand.RIGHT: task.start_right}
    segments = []
    for seg in task.segments:
        specs = {}
        for hand in (Hand.LEFT, Hand.RIGHT):
            wps = seg.hand(hand).waypoints or _hold(held[hand], seg.duration)
            specs[hand] = HandSpec(*types, waypoints=wps)
            held[hand] = wps[-1].pose
        segments.append(
            Segment(
                name=seg.name,
                category=category,
                duration=seg.duration,
                left=specs[Hand.LEFT],
                right=specs[Hand.RIGHT],
                thresholds=seg.thresholds,
                grounding=grounding,
            )
        )
    return replace(task, name=f"{task.name}-{strategy}", segments=tuple(segments))


def seeded_pushes(
    seed: int, duration_s: float, n: int = 3, force_n: float = 100.0, push_s: float = 1.0
) -> tuple[Perturbation, ...]:
    """``n`` pushes drawn from ``seed``: the nominal duration is cut into ``n`` equal slots
    and one push starts uniformly inside each (so they spread over the task), on a hand
    drawn fairly, ``force_n`` [N] along a direction uniform on the sphere, for ``push_s``."""
    rng = np.random.default_rng([seed, 0xD0])
    slot = duration_s / max(n, 1)
    pushes = []
    for k in range(n):
        t0 = k * slot + rng.uniform(0.0, max(slot - push_s, 0.0))
        hand = Hand.LEFT if rng.integers(2) == 0 else Hand.RIGHT
        d = rng.normal(size=3)
        d = force_n * d / np.linalg.norm(d)
        force = (float(d[0]), float(d[1]), float(d[2]))
        pushes.append(Perturbation(hand, round(float(t0), 3), round(float(t0) + push_s, 3), force))
    return tuple(pushes)


@dataclass(frozen=True)
class BaselineRun:
    """One (strategy, seed) run: time [s] (``nan`` if not completed), ``e_rel`` [mm] over
    the original coupled segments, the pushes, and scheduler facts."""

    strategy: str
    seed: int
    completed: bool
    seconds: float
    e_rel_max: float
    e_rel_mean: float
    coupled_rows: int
    pauses: int
    leader_switches: int
    pushes: tuple[Perturbation, ...]
    #: how many of the original task's category specs were checked on the run, and the
    #: names of those it violated
    specs_checked: int = 0
    specs_violated: tuple[str, ...] = ()

    def as_dict(self) -> dict[str, object]:
        """The row of ``experiment baselines --json``."""
        return {
            "strategy": self.strategy,
            "seed": self.seed,
            "seconds": self.seconds,
            "e_rel_max": self.e_rel_max,
            "e_rel_mean": self.e_rel_mean,
            "specs_checked": self.specs_checked,
            "specs_violated": list(self.specs_violated),
        }


def run_one(
    strategy: str,
    seed: int,
    config: BaselinesConfig,
    robot: RobotProfile | str | None = None,
) -> BaselineRun:
    """Simulate ``strategy`` for ``seed`` on ``robot`` (a pure function of its arguments)."""
    profile = resolve_profile(robot)
    cfg = config.for_robot(profile)
    original = load_bundled(cfg.task)
    coupled = np.array([is_tightly_coupled(s.category) for s in original.segments])
    pushes = seeded_pushes(seed, original.duration, cfg.pushes, cfg.push_n, cfg.push_duration_s)
    validated = validate_task(baseline_task(original, strategy))
    # every strategy is held to the original task's category specs (segments line up)
    specs = category_specs(original)
    result = simulate(
        validated, pushes, seed=seed, robot=profile, specs=specs, category_specs=False
    )
    seg = result.segment
    mask = (seg[:, 0] == seg[:, 1]) & coupled[seg[:, 0]]
    rel = 1e3 * result.e_rel[mask]
    names = [e.transition.split(".", 1)[-1] for e in result.events.events]
    return BaselineRun(
        strategy=strategy,
        seed=seed,
        completed=result.completed,
        seconds=float("nan") if result.completion_time_s is None else result.completion_time_s,
        e_rel_max=float(rel.max()) if rel.size else float("nan"),
        e_rel_mean=float(rel.mean()) if rel.size else float("nan"),
        coupled_rows=int(mask.sum()),
        pauses=sum(n.startswith("pause") for n in names),
        leader_switches=sum(n.startswith("switch") for n in names),
        pushes=pushes,
        specs_checked=len(result.specs),
        specs_violated=violated(result.specs),
    )


@dataclass(frozen=True)
class BaselinesResult:
    """Every run, sorted by (strategy order, seed), on the robot ``robot`` (its profile's
    name); ``config`` holds the push used."""

    config: BaselinesConfig
    runs: tuple[BaselineRun, ...]
    robot: str = DEFAULT_ROBOT

    def of(self, strategy: str) -> tuple[BaselineRun, ...]:
        """The runs of one strategy."""
        return tuple(r for r in self.runs if r.strategy == strategy)

    def mean(self, strategy: str, field_name: str) -> float:
        """Mean of ``field_name`` over the seeds of ``strategy`` (``nan`` if any is)."""
        return float(np.mean([getattr(r, field_name) for r in self.of(strategy)]))


def run_baselines(
    config: BaselinesConfig | None = None,
    *,
    strategies: Sequence[str] = STRATEGIES,
    workers: int | None = None,
    desc: str | None = "baselines",
    robot: RobotProfile | str | None = None,
) -> BaselinesResult:
    """Every (strategy, seed) on ``robot`` (default ``talos``) in parallel."""
    profile = resolve_profile(robot)
    cfg = (config if config is not None else BaselinesConfig()).for_robot(profile)
    for s in strategies:
        if s not in STRATEGIES:
            raise ConfigurationError(f"unknown strategy {s!r}; valid: {', '.join(STRATEGIES)}")
    order = {s: i for i, s in enumerate(STRATEGIES)}
    jobs = [
        Job((order[s], seed), run_one, (s, seed, cfg, profile))
        for s in strategies
        for seed in range(cfg.seeds)
    ]
    runs = tuple(r for _, r in run_jobs(jobs, workers, desc=desc))
    return BaselinesResult(cfg, runs, profile.name)


def claim_check(result: BaselinesResult) -> dict[str, object]:
    """The paper's claim as two comparisons of seed means: time of ours closer to A's than
    to B's, and ``e_rel_mean`` of ours closer to B's than to A's (``None`` if a strategy is
    missing or a mean is ``nan``)."""
    present = {r.strategy for r in result.runs}
    if not set(STRATEGIES) <= present:
        return {"time_close_to_A": None, "e_rel_close_to_B": None}
    t = {s: result.mean(s, "seconds") for s in STRATEGIES}
    e = {s: result.mean(s, "e_rel_mean") for s in STRATEGIES}

    def closer(v: dict[str, float], near: str, far: str) -> bool | None:
        if any(math.isnan(x) for x in v.values()):
            return None
        return abs(v["categories"] - v[near]) < abs(v["categories"] - v[far])

    return {
        "time_close_to_A": closer(t, "A", "B"),
        "e_rel_close_to_B": closer(e, "B", "A"),
        "mean_seconds": t,
        "mean_e_rel_mean": e,
        "mean_e_rel_max": {s: result.mean(s, "e_rel_max") for s in STRATEGIES},
    }


def _fmt(v: float) -> str:
    return "nan" if math.isnan(v) else f"{v:.2f}"


def format_table(result: BaselinesResult) -> str:
    """Per strategy and seed, then the means and the claim check, as printed text."""
    lines = [
        f"Baselines on {result.config.task} ({result.robot}): {result.config.pushes} seeded "
        f"push(es) of {result.config.push_n:g} N per run; e_rel [mm] over the original "
        "coupled segments",
        f"{'strategy':11}{'seed':>5}{'done':>6}{'time [s]':>10}{'e_rel max':>11}"
        f"{'e_rel mean':>12}{'pauses':>8}{'switches':>9}{'specs broken':>14}",
    ]
    for r in result.runs:
        lines.append(
            f"{r.strategy:11}{r.seed:>5}{'yes' if r.completed else 'NO':>6}{_fmt(r.seconds):>10}"
            f"{_fmt(r.e_rel_max):>11}{_fmt(r.e_rel_mean):>12}{r.pauses:>8}{r.leader_switches:>9}"
            f"{len(r.specs_violated):>8}/{r.specs_checked}"
        )
    for s in STRATEGIES:
        if result.of(s):
            lines.append(
                f"{s + ' mean':22}{_fmt(result.mean(s, 'seconds')):>10}"
                f"{_fmt(result.mean(s, 'e_rel_max')):>11}{_fmt(result.mean(s, 'e_rel_mean')):>12}"
            )
    check = claim_check(result)
    lines.append(
        f"claim: time of ours closer to A than to B: {check['time_close_to_A']}; "
        f"e_rel of ours closer to B than to A: {check['e_rel_close_to_B']}"
    )
    return "\n".join(lines)


def markdown_table(result: BaselinesResult) -> str:
    """The runs, the means and the claim check in Markdown."""
    lines = [
        f"# Baselines (paper Sec. VI) on `{result.config.task}`, simulated {result.robot}",
        "",
        f"{result.config.pushes} push(es) per run of {result.config.push_n:g} N for "
        f"{result.config.push_duration_s:g} s, times, hands and directions drawn from the seed "
        "(the same for every strategy). `e_rel` in mm over the segments that are tightly "
        "coupled in the original task. A: every segment uncoord_bi; B: every segment sym.",
        "",
        "| strategy | seed | completed | time [s] | e_rel max | e_rel mean | pauses | switches "
        "| specs broken | pushes (hand@t0) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in result.runs:
        pushes = ", ".join(f"{p.hand.value[0].upper()}@{p.t0:g}" for p in r.pushes)
        lines.append(
            f"| {r.strategy} | {r.seed} | {r.completed} | {_fmt(r.seconds)} | "
            f"{_fmt(r.e_rel_max)} | {_fmt(r.e_rel_mean)} | {r.pauses} | {r.leader_switches} "
            f"| {len(r.specs_violated)}/{r.specs_checked} | {pushes} |"
        )
    lines += [
        "",
        "| strategy | mean time [s] | mean e_rel max | mean e_rel mean |",
        "|---|---|---|---|",
    ]
    for s in STRATEGIES:
        if result.of(s):
            lines.append(
                f"| {s} | {_fmt(result.mean(s, 'seconds'))} | "
                f"{_fmt(result.mean(s, 'e_rel_max'))} | {_fmt(result.mean(s, 'e_rel_mean'))} |"
            )
    check = claim_check(result)
    lines += [
        "",
        f"Time of ours closer to A than to B: **{check['time_close_to_A']}**; mean e_rel of "
        f"ours closer to B than to A: **{check['e_rel_close_to_B']}**.",
    ]
    return "\n".join(lines) + "\n"


def csv_table(result: BaselinesResult) -> str:
    """One line per run."""
    buf = io.StringIO()
    buf.write("strategy,seed,completed,seconds,e_rel_max,e_rel_mean,coupled_rows,pauses,")
    buf.write("leader_switches,specs_checked,specs_violated\n")
    for r in result.runs:
        broken = "; ".join(r.specs_violated).replace('"', "'")
        buf.write(
            f"{r.strategy},{r.seed},{str(r.completed).lower()},{r.seconds:.3f},"
            f"{r.e_rel_max:.4f},{r.e_rel_mean:.4f},{r.coupled_rows},{r.pauses},"
            f'{r.leader_switches},{r.specs_checked},"{broken}"\n'
        )
    return buf.getvalue()


def to_json(result: BaselinesResult) -> dict[str, object]:
    """``experiment baselines --json``; ``nan`` becomes ``null``."""

    def clean(d: dict[str, object]) -> dict[str, object]:
        return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in d.items()}

    return {
        "robot": result.robot,
        "push_N": result.config.push_n,
        "rows": [clean(r.as_dict()) for r in result.runs],
    }


def figure(result: BaselinesResult):  # type: ignore[no-untyped-def]
    """Execution time and ``e_rel`` (max, mean) per strategy, one dot per seed."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 3.6), layout="constrained")
    axes = fig.subplots(1, 3)
    names = [s for s in STRATEGIES if result.of(s)]
    for ax, (field_name, label) in zip(
        axes,
        (
            ("seconds", "execution time [s]"),
            ("e_rel_max", "e_rel max [mm]"),
            ("e_rel_mean", "e_rel mean [mm]"),
        ),
        strict=True,
    ):
        for i, s in enumerate(names):
            vals = [getattr(r, field_name) for r in result.of(s)]
            ax.bar(i, float(np.nanmean(vals)), color="0.8", edgecolor="0.3")
            ax.plot(
                np.full(len(vals), i) + np.linspace(-0.15, 0.15, len(vals)),
                vals,
                "o",
                color="tab:blue",
                ms=4,
            )
        ax.set_xticks(range(len(names)), ["ours" if s == "categories" else s for s in names])
        ax.set_ylabel(label)
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle(
        f"{result.config.task} on {result.robot}: ours vs A (all uncoord_bi) vs B (all sym)"
    )
    return fig


def write_outputs(result: BaselinesResult, out: Path) -> list[Path]:
    """``baselines.md``, ``baselines.csv``, ``baselines.json`` and ``baselines.png``."""
    from spatial_graph.files import write_figure, write_json, write_text

    return [
        write_text(out / "baselines.md", markdown_table(result)),
        write_text(out / "baselines.csv", csv_table(result)),
        write_json(out / "baselines.json", to_json(result)),
        write_figure(out / "baselines.png", figure(result)),
    ]
