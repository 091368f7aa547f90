"""The paper's claim, falsified: the least push that breaks a coupled task's relative pose.

For each coupled bundled task (:data:`TASKS`) and each strategy (``categories``, ``A``:
every segment ``uncoord_bi``, ``B``: every segment ``sym``, as in
:mod:`bimanual.experiments.baselines`, holds kept), the **relative spec** of the original
task (:func:`relative_spec`): in every tightly coupled segment, while both hands are in
it, the relative pose stays within the segment's pause threshold, *pushed or not*. (The
category spec of the same name leaves out the pushed samples; here the push is the
point.)

The least force that violates it is searched for each wrist on its own (which hand is
pushed decides the most: the leader, the follower, one of two independent arms), in two
steps, in one process per (task, strategy, hand) cell:

1. **Where to push**: with the norm fixed at ``force_max`` (default three times the
   robot's experiment push: 300 N on TALOS), CMA-ES (:func:`bimanual.falsification.search`)
   searches the start (inside the coupled segments' nominal span) and the direction of a
   push of ``duration_s`` (1 s) on that wrist for the least robust run, spending all of
   its ``budget`` simulations (it does not stop at the first violation: the least robust
   push at full force is the one likeliest to break the spec with the least);
2. **How hard**: along the least robust push found, bisection on the norm in
   ``[0, force_max]`` (``steps`` halvings) for the least force whose run breaks it.

The result is the least violating force found: an upper bound on the least one (another
direction or time might break it with less). A cell whose search breaks nothing at
``force_max`` reports that the spec held up to ``force_max``.

Examples
--------
>>> from spatial_graph.bundled import load_bundled
>>> relative_spec(load_bundled("sym-leader-switch")).formula
'always((abs(segment_L - 1) < 0.5 and abs(segment_R - 1) < 0.5) implies e_rel < 0.03)'
>>> direction([1.0, 0.0])
(0.0, 0.0, -1.0)
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bimanual.experiments.baselines import STRATEGIES
from bimanual.experiments.parallel import Job, run_jobs
from controller.profile import DEFAULT_ROBOT, RobotProfile, resolve_profile
from sim.perturbation import Perturbation
from sim.specs import Spec
from spatial_graph.errors import ConfigurationError
from spatial_graph.model import Task
from spatial_graph.vocabulary import Hand, is_tightly_coupled

__all__ = [
    "TASKS",
    "FalsifyClaimConfig",
    "FalsifyClaimResult",
    "FalsifyClaimRow",
    "direction",
    "format_table",
    "least",
    "markdown_table",
    "relative_spec",
    "run_cell",
    "run_falsify_claim",
    "to_json",
    "write_outputs",
]

#: The coupled bundled tasks of the experiment.
TASKS: tuple[str, ...] = ("sym-leader-switch", "asym-l-dom", "asym-r-dom", "roll-dough-objects")


#: CMA-ES's population here: two generations of 8 in the budget of 16 the table was measured
#: with (the falsify command's default population is smaller; docs/results.md).
CLAIM_POPSIZE = 8


@dataclass(frozen=True)
class FalsifyClaimConfig:
    """The search: ``tasks`` and ``strategies``, ``force_max`` [N] (``None``: three times
    the robot's ``experiments.push_N``), pushes of ``duration_s`` [s], ``budget``
    simulations for where to push, ``steps`` bisection halvings of the norm, ``seed``
    (of the search and of every run)."""

    tasks: tuple[str, ...] = TASKS
    strategies: tuple[str, ...] = STRATEGIES
    force_max: float | None = None
    duration_s: float = 1.0
    budget: int = 16
    steps: int = 7
    seed: int = 0

    def __post_init__(self) -> None:
        from spatial_graph.bundled import bundled_task_names

        for t in self.tasks:
            if t not in bundled_task_names():
                raise ConfigurationError(f"unknown bundled task {t!r}")
        for s in self.strategies:
            if s not in STRATEGIES:
                raise ConfigurationError(f"unknown strategy {s!r}; valid: {', '.join(STRATEGIES)}")
        if self.force_max is not None and not (
            math.isfinite(self.force_max) and self.force_max > 0
        ):
            raise ConfigurationError(f"force_max must be > 0 N, got {self.force_max!r}")
        if not (math.isfinite(self.duration_s) and self.duration_s > 0):
            raise ConfigurationError(f"duration_s must be > 0 s, got {self.duration_s!r}")
        for name in ("budget", "steps"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ConfigurationError(f"{name} must be an integer >= 1, got {value!r}")

    def limit(self, profile: RobotProfile) -> float:
        """The largest norm searched [N] on ``profile``."""
        return self.force_max if self.force_max is not None else 3.0 * profile.experiments.push_N


def relative_spec(task: Task) -> Spec:
    """The relative spec of ``task``: the relative pose within each tightly coupled
    segment's pause threshold while both hands are in it, pushed or not."""
    parts = [
        f"((abs(segment_L - {k}) < 0.5 and abs(segment_R - {k}) < 0.5) implies "
        f"e_rel < {seg.thresholds.pause:g})"
        for k, seg in enumerate(task.segments, start=1)
        if is_tightly_coupled(seg.category)
    ]
    if not parts:
        raise ConfigurationError(f"task {task.name!r} has no tightly coupled segment")
    body = parts[0][1:-1] if len(parts) == 1 else " and ".join(parts)
    return Spec(
        "relative pose within the pause threshold in the coupled segments, pushed or not",
        f"always({body})",
        "cli",
    )


def direction(u: Sequence[float]) -> tuple[float, float, float]:
    """The unit vector of two box coordinates: ``u[0]`` the cosine of the polar angle
    mapped from [0, 1] to [1, -1] (so uniform ``u`` is uniform on the sphere), ``u[1]``
    the azimuth over a turn."""
    z = 1.0 - 2.0 * float(u[0])
    r = math.sqrt(max(0.0, 1.0 - z * z))
    phi = 2.0 * math.pi * float(u[1])
    return (round(r * math.cos(phi), 12) + 0.0, round(r * math.sin(phi), 12) + 0.0, z)


def _coupled_span(task: Task, push_s: float) -> tuple[float, float]:
    """The nominal start times [s] a push may take to act inside the coupled segments."""
    t, starts, ends = 0.0, [], []
    for seg in task.segments:
        if is_tightly_coupled(seg.category):
            starts.append(t)
            ends.append(t + seg.duration)
        t += seg.duration
    lo, hi = min(starts), max(ends) - push_s
    return lo, max(lo, hi)


@dataclass(frozen=True)
class FalsifyClaimRow:
    """One (task, strategy, hand) cell: the least violating force found [N] on the wrist
    ``hand`` (``None``: the spec held up to ``force_max``), the push that breaks it there,
    the robustness of the least robust run at ``force_max`` [m], the simulations spent,
    and the strategy task's validation (``valid`` or ``rejected`` by the object rules)."""

    task: str
    strategy: str
    hand: str
    force_max_n: float
    least_force_n: float | None
    push: Perturbation | None
    robustness_at_max: float
    simulations: int
    validation: str

    def as_dict(self) -> dict[str, object]:
        """The row of ``experiment falsify --json``."""
        p = self.push
        return {
            "task": self.task,
            "strategy": self.strategy,
            "hand": self.hand,
            "force_max_N": self.force_max_n,
            "least_force_N": None if self.least_force_n is None else round(self.least_force_n, 2),
            "held_up_to_max": self.least_force_n is None,
            "perturbation": None
            if p is None
            else {"hand": p.hand.value, "t0": p.t0, "t1": p.t1, "force": list(p.force)},
            "robustness_at_max": self.robustness_at_max
            if math.isfinite(self.robustness_at_max)
            else None,
            "simulations": self.simulations,
            "validation": self.validation,
        }


def run_cell(
    task_name: str,
    strategy: str,
    hand: str,
    config: FalsifyClaimConfig,
    robot: RobotProfile | str | None,
) -> FalsifyClaimRow:
    """Search one (task, strategy, hand) cell (module docs; a pure function of its
    arguments)."""
    from bimanual.experiments.objects import validated_strategy_task
    from bimanual.falsification.search import search
    from sim.runner import simulate
    from spatial_graph.bundled import load_bundled

    profile = resolve_profile(robot)
    original = load_bundled(task_name)
    spec = relative_spec(original)
    validated, verdict = validated_strategy_task(original, strategy)
    limit = config.limit(profile)
    lo_t, hi_t = _coupled_span(original, config.duration_s)

    wrist = Hand(hand)

    def push_of(x: Sequence[float], norm: float) -> Perturbation:
        t0 = round(lo_t + float(x[0]) * (hi_t - lo_t), 6)
        force = tuple(norm * c for c in direction(x[1:3]))
        return Perturbation(wrist, t0, t0 + config.duration_s, force)  # type: ignore[arg-type]

    def rho(push: Perturbation) -> float:
        run = simulate(
            validated, [push], seed=config.seed, robot=profile, specs=[spec], category_specs=False
        )
        value = run.specs[-1].robustness
        return -math.inf if math.isnan(value) else float(value)

    def objective(points: list[np.ndarray]) -> list[float]:
        return [rho(push_of(x, limit)) for x in points]

    found = search(
        objective,
        3,
        budget=config.budget,
        method="cmaes",
        seed=config.seed,
        stop=False,
        popsize=CLAIM_POPSIZE,
    )
    best_x, best = min(found, key=lambda xv: xv[1])
    sims = len(found)
    if best >= 0:
        return FalsifyClaimRow(
            task_name, strategy, hand, limit, None, None, best, sims, verdict
        )  # fmt: skip
    lo, hi = 0.0, limit  # the spec holds at lo (no push), breaks at hi
    for _ in range(config.steps):
        mid = 0.5 * (lo + hi)
        sims += 1
        if rho(push_of(best_x, mid)) < 0:
            hi = mid
        else:
            lo = mid
    return FalsifyClaimRow(
        task_name, strategy, hand, limit, hi, push_of(best_x, hi), best, sims, verdict
    )  # fmt: skip


@dataclass(frozen=True)
class FalsifyClaimResult:
    """Every cell, in (task, strategy) order, on the robot ``robot``."""

    config: FalsifyClaimConfig
    rows: tuple[FalsifyClaimRow, ...]
    robot: str = DEFAULT_ROBOT


def run_falsify_claim(
    config: FalsifyClaimConfig | None = None,
    *,
    workers: int | None = None,
    desc: str | None = "falsify",
    robot: RobotProfile | str | None = None,
) -> FalsifyClaimResult:
    """Every (task, strategy) cell on ``robot`` (default ``talos``), cells in parallel."""
    profile = resolve_profile(robot)
    cfg = config if config is not None else FalsifyClaimConfig()
    t_order = {t: i for i, t in enumerate(cfg.tasks)}
    s_order = {s: i for i, s in enumerate(STRATEGIES)}
    jobs = [
        Job((t_order[t], s_order[s], h), run_cell, (t, s, h, cfg, profile))
        for t in cfg.tasks
        for s in cfg.strategies
        for h in ("left", "right")
    ]
    rows = tuple(r for _, r in run_jobs(jobs, workers, desc=desc))
    return FalsifyClaimResult(cfg, rows, profile.name)


def _force(row: FalsifyClaimRow) -> str:
    if row.least_force_n is None:
        return f"> {row.force_max_n:g}"
    return f"{row.least_force_n:.1f}"


def _push(row: FalsifyClaimRow) -> str:
    p = row.push
    if p is None:
        return "none breaks it"
    d = np.array(p.force) / max(1e-12, float(np.linalg.norm(p.force)))
    return f"{p.hand.value} at {p.t0:.2f} s, direction ({d[0]:+.2f}, {d[1]:+.2f}, {d[2]:+.2f})"


def _cells(result: FalsifyClaimResult) -> list[tuple[str, str, dict[str, FalsifyClaimRow]]]:
    """(task, strategy, {hand: row}) in the result's order."""
    out: list[tuple[str, str, dict[str, FalsifyClaimRow]]] = []
    for r in result.rows:
        if not out or out[-1][:2] != (r.task, r.strategy):
            out.append((r.task, r.strategy, {}))
        out[-1][2][r.hand] = r
    return out


def least(rows: dict[str, FalsifyClaimRow]) -> float | None:
    """The least violating force [N] over the hands of one (task, strategy), ``None`` when
    no push up to ``force_max`` broke the spec."""
    found = [r.least_force_n for r in rows.values() if r.least_force_n is not None]
    return min(found) if found else None


def _n(value: float | None, limit: float) -> str:
    return f"> {limit:g}" if value is None else f"{value:.1f}"


def format_table(result: FalsifyClaimResult) -> str:
    """The cells as printed text: per task and strategy the least violating force on each
    wrist and the least of both."""
    cfg = result.config
    limit = result.rows[0].force_max_n if result.rows else 0.0
    lines = [
        f"Least push [N] that breaks the relative spec ({result.robot}; pushes of "
        f"{cfg.duration_s:g} s, norms up to {limit:g} N, search budget {cfg.budget} per "
        f"wrist, {cfg.steps} halvings)",
        f"{'task':22}{'strategy':>11}{'left':>10}{'right':>10}{'least':>10}  least robust push",
    ]
    for task, strategy, rows in _cells(result):
        hands = [_n(rows[h].least_force_n, limit) if h in rows else "-" for h in ("left", "right")]
        worst = min(rows.values(), key=lambda r: r.least_force_n or math.inf)
        lines.append(
            f"{task:22}{strategy:>11}{hands[0]:>10}{hands[1]:>10}"
            f"{_n(least(rows), limit):>10}  {_push(worst)}"
        )
    return "\n".join(lines)


def markdown_table(result: FalsifyClaimResult) -> str:
    """The cells as a Markdown table (for the results docs)."""
    limit = result.rows[0].force_max_n if result.rows else 0.0
    lines = [
        "| task | strategy | pushing the left wrist [N] | pushing the right wrist [N] | "
        "least [N] | the push that breaks it with the least |",
        "|---|---|---:|---:|---:|---|",
    ]
    for task, strategy, rows in _cells(result):
        hands = [_n(rows[h].least_force_n, limit) if h in rows else "-" for h in ("left", "right")]
        worst = min(rows.values(), key=lambda r: r.least_force_n or math.inf)
        lines.append(
            f"| {task} | {strategy} | {hands[0]} | {hands[1]} | {_n(least(rows), limit)} | "
            f"{_push(worst)} |"
        )
    return "\n".join(lines) + "\n"


def to_json(result: FalsifyClaimResult) -> dict[str, object]:
    """``experiment falsify --json``."""
    cfg = result.config
    return {
        "robot": result.robot,
        "duration_s": cfg.duration_s,
        "budget": cfg.budget,
        "steps": cfg.steps,
        "seed": cfg.seed,
        "rows": [r.as_dict() for r in result.rows],
    }


def csv_table(result: FalsifyClaimResult) -> str:
    """One line per cell."""
    buf = io.StringIO()
    buf.write("task,strategy,hand,force_max_N,least_force_N,t0,fx,fy,fz,robustness_at_max,")
    buf.write("simulations,validation\n")
    for r in result.rows:
        p = r.push
        push = ",,," if p is None else ",".join(str(v) for v in (p.t0, *p.force))
        force = "" if r.least_force_n is None else f"{r.least_force_n:.3f}"
        buf.write(
            f"{r.task},{r.strategy},{r.hand},{r.force_max_n:g},{force},{push},"
            f"{r.robustness_at_max:.6g},"
            if math.isfinite(r.robustness_at_max)
            else f",{r.simulations},{r.validation}\n"
        )
    return buf.getvalue()


def write_outputs(result: FalsifyClaimResult, out: Path) -> list[Path]:
    """``falsify.md``, ``falsify.csv`` and ``falsify.json`` into ``out``."""
    from spatial_graph.files import write_json, write_text

    return [
        write_text(out / "falsify.md", markdown_table(result)),
        write_text(out / "falsify.csv", csv_table(result)),
        write_json(out / "falsify.json", to_json(result)),
    ]
