"""The reference experiment of paper Sec. V-B: Table V and Fig. 10, on a simulated robot.

Setup (built here as :class:`~spatial_graph.model.Task` values, not read from files): both
hands move downwards for ``duration_s`` (10 s) with a constant offset between them, from
``z_start`` to ``z_end`` in the task frame (the robot profile's workspace frame; TALOS's
``base_link``), left at ``y = +y_offset``, right at ``-y_offset``, identity orientation, in
one segment of each category ``uncoord_bi``, ``asym_l_dom``, ``asym_r_dom`` and ``sym``
(leader-switch grounding); spatial types are the category's Table II defaults. Each category
runs unperturbed and perturbed, the perturbation being ``push_force_n`` in -z on the left
wrist for ``push_t0 <= t < push_t1`` ([3, 7] s), once per seed. The push defaults to the
robot profile's ``experiments.push_N``: 100 N (the paper's) on TALOS, less on robots whose
arms cannot resist 100 N within their torque limits.

The robot (``robot=``: a profile, a bundled name or a profile path; default ``talos``) is
passed to every worker as a profile value, and the results name it and the push used.

Metrics, means over the whole run in mm: ``e_a,h = |p(xi_h,d) -
p(xi_h,c)|`` per hand and ``e_rel = |p(inv(xi_L,c) xi_R,c) - p(xi_rel)|``, as recorded by
:func:`sim.runner.simulate`; per (category, perturbed) the mean over the seeds.

Category-relevant cells (grey in the paper's table, whose text does not list them): the
constraints each category imposes by Table II: the absolute error of every hand with a
global goal and the relative error wherever a hand is relative, i.e. ``uncoord_bi``:
``e_a,L``, ``e_a,R``; ``asym_l_dom``: ``e_a,R``, ``e_rel``; ``asym_r_dom``: ``e_a,L``,
``e_rel``; ``sym``: ``e_rel``.

Examples
--------
>>> task = reference_task("asym_r_dom")
>>> [s.category.value for s in task.segments], task.duration
(['asym_r_dom'], 10.0)
>>> task.segments[0].right.trajectory.value
'relative'
>>> relevant_cells("sym")
('e_rel',)
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bimanual.experiments.parallel import Job, run_jobs
from bimanual.experiments.robot_push import ProfilePush
from controller.profile import DEFAULT_ROBOT, RobotProfile, resolve_profile
from petrinet_bim.validation import validate_task
from sim.perturbation import Perturbation
from sim.runner import SimResult, simulate
from sim.specs import violated
from spatial_graph.errors import ConfigurationError, UnknownCategory, UnknownKey
from spatial_graph.model import HandSpec, Pose, Segment, Task, Waypoint
from spatial_graph.vocabulary import DEFAULT_TYPES, Category, Grounding, Hand

__all__ = [
    "CATEGORIES",
    "METRICS",
    "PAPER_TABLE_V",
    "Table5Config",
    "Table5Row",
    "Table5Run",
    "Table5Result",
    "reference_task",
    "left_push",
    "relevant_cells",
    "run_one",
    "run_table5",
    "format_table",
    "markdown_table",
    "csv_table",
    "to_json",
    "write_outputs",
]

#: The four categories of Table V, in the paper's order.
CATEGORIES: tuple[str, ...] = ("uncoord_bi", "asym_l_dom", "asym_r_dom", "sym")
#: The three error columns, in the paper's order.
METRICS: tuple[str, ...] = ("e_a_L", "e_a_R", "e_rel")

_RELEVANT: dict[str, tuple[str, ...]] = {
    "uncoord_bi": ("e_a_L", "e_a_R"),
    "asym_l_dom": ("e_a_R", "e_rel"),
    "asym_r_dom": ("e_a_L", "e_rel"),
    "sym": ("e_rel",),
}


@dataclass(frozen=True)
class Table5Row:
    """Mean errors [mm] of one (category, perturbed) cell row."""

    category: str
    perturbed: bool
    e_a_L: float
    e_a_R: float
    e_rel: float

    def as_dict(self) -> dict[str, object]:
        """The row as in ``experiment table5 --json``."""
        return {
            "category": self.category,
            "perturbed": self.perturbed,
            "e_a_L": self.e_a_L,
            "e_a_R": self.e_a_R,
            "e_rel": self.e_rel,
        }


def _paper(cat: str, u: tuple[float, float, float], p: tuple[float, float, float]) -> tuple:
    return (Table5Row(cat, False, *u), Table5Row(cat, True, *p))


#: Paper Table V (ARMAR-6 in MuJoCo, mean of 5 seeds, mm); ``uncoord_bim`` there.
PAPER_TABLE_V: tuple[Table5Row, ...] = (
    *_paper("uncoord_bi", (1.93, 1.93, 0.30), (37.99, 1.46, 78.35)),
    *_paper("asym_l_dom", (3.69, 1.93, 1.77), (50.02, 1.48, 35.45)),
    *_paper("asym_r_dom", (1.93, 3.69, 1.94), (37.94, 78.96, 3.40)),
    *_paper("sym", (1.93, 3.69, 1.94), (37.94, 51.68, 3.40)),
)


@dataclass(frozen=True)
class Table5Config(ProfilePush):
    """The experiment's setup.

    ``duration_s`` [s] of the downward motion; ``x`` [m], ``y_offset`` [m] (left at +y,
    right at -y), ``z_start`` / ``z_end`` [m] in the task frame; the push on the left wrist:
    ``push_force_n`` [N] in -z for ``push_t0 <= t < push_t1`` [s] (``None``: the robot
    profile's ``experiments.push_N``, see :meth:`for_robot`); ``seeds`` (0 .. seeds-1).
    """

    duration_s: float = 10.0
    x: float = 0.42
    y_offset: float = 0.22
    z_start: float = 0.15
    z_end: float = 0.0
    push_t0: float = 3.0
    push_t1: float = 7.0
    push_force_n: float | None = None
    seeds: int = 5

    def __post_init__(self) -> None:
        for name in ("duration_s", "x", "y_offset", "z_start", "z_end"):
            if not math.isfinite(getattr(self, name)):
                raise ConfigurationError(f"{name} must be finite")
        push = self.push_force_n
        if push is not None and not (math.isfinite(push) and push >= 0):
            raise ConfigurationError(f"push_force_n must be finite and >= 0, got {push}")
        if self.duration_s <= 0:
            raise ConfigurationError(f"duration_s must be positive, got {self.duration_s}")
        if not 0 <= self.push_t0 < self.push_t1:
            raise ConfigurationError(
                f"need 0 <= push_t0 < push_t1, got {self.push_t0}, {self.push_t1}"
            )
        if self.seeds < 1:
            raise ConfigurationError(f"seeds must be at least 1, got {self.seeds}")


def reference_task(category: str, config: Table5Config | None = None) -> Task:
    """The Sec. V-B motion as a one-segment task of ``category`` (Table II types)."""
    cfg = config if config is not None else Table5Config()
    try:
        cat = Category.parse(category)
    except UnknownCategory as exc:  # an argument, not a task file: code config
        raise ConfigurationError(exc.message) from None
    if category not in CATEGORIES:
        raise ConfigurationError(
            f"unknown Table V category {category!r}; valid: {', '.join(CATEGORIES)}"
        )
    start = {h: Pose((cfg.x, s * cfg.y_offset, cfg.z_start)) for h, s in _SIDES}
    end = {h: Pose((cfg.x, s * cfg.y_offset, cfg.z_end)) for h, s in _SIDES}
    types = DEFAULT_TYPES[cat]
    specs = {
        h: HandSpec(*types[h], waypoints=(Waypoint(cfg.duration_s, end[h]),)) for h, _ in _SIDES
    }
    segment = Segment(
        name=f"move down, {cat.value}",
        category=cat,
        duration=cfg.duration_s,
        left=specs[Hand.LEFT],
        right=specs[Hand.RIGHT],
        grounding=Grounding.LEADER_SWITCH if cat is Category.SYM else None,
    )
    return Task(f"table5-{cat.value}", start[Hand.LEFT], start[Hand.RIGHT], (segment,))


_SIDES = ((Hand.LEFT, 1.0), (Hand.RIGHT, -1.0))


def left_push(
    config: Table5Config | None = None, robot: RobotProfile | str | None = None
) -> Perturbation:
    """The Sec. V-B perturbation: ``push_force_n`` (default: ``robot``'s push) in -z on the
    left wrist."""
    cfg = (config if config is not None else Table5Config()).for_robot(robot)
    return Perturbation(Hand.LEFT, cfg.push_t0, cfg.push_t1, (0.0, 0.0, -cfg.push_n))


def relevant_cells(category: str) -> tuple[str, ...]:
    """The metrics the category constrains (marked in the printed table)."""
    return _RELEVANT[category]


@dataclass(frozen=True)
class Table5Run:
    """One run's mean errors [mm], scheduler facts, and (if kept) its trace."""

    category: str
    perturbed: bool
    seed: int
    e_a_L: float
    e_a_R: float
    e_rel: float
    completed: bool
    completion_time_s: float | None
    leader_switches: int
    pauses: int
    result: SimResult | None = None
    #: how many category specs were checked on the run, and the names of those violated
    specs_checked: int = 0
    specs_violated: tuple[str, ...] = ()


def run_one(
    category: str,
    perturbed: bool,
    seed: int,
    config: Table5Config,
    keep_trace: bool = False,
    robot: RobotProfile | str | None = None,
) -> Table5Run:
    """Simulate one cell for one seed on ``robot`` (a pure function of its arguments)."""
    profile = resolve_profile(robot)
    validated = validate_task(reference_task(category, config))
    pushes = (left_push(config, profile),) if perturbed else ()
    result = simulate(validated, pushes, seed=seed, robot=profile)
    names = [e.transition.split(".", 1)[-1] for e in result.events.events]
    return Table5Run(
        category=category,
        perturbed=perturbed,
        seed=seed,
        e_a_L=float(1e3 * result.e_abs[:, 0].mean()),
        e_a_R=float(1e3 * result.e_abs[:, 1].mean()),
        e_rel=float(1e3 * result.e_rel.mean()),
        completed=result.completed,
        completion_time_s=result.completion_time_s,
        leader_switches=sum(n.startswith("switch") for n in names),
        pauses=sum(n.startswith("pause") for n in names),
        result=result if keep_trace else None,
        specs_checked=len(result.specs),
        specs_violated=violated(result.specs),
    )


@dataclass(frozen=True)
class Table5Result:
    """Means over seeds (``rows``, Table V order) and every run (``runs``, sorted) on the
    robot ``robot`` (its profile's name); ``config`` holds the push used."""

    config: Table5Config
    rows: tuple[Table5Row, ...]
    runs: tuple[Table5Run, ...]
    robot: str = DEFAULT_ROBOT

    def row(self, category: str, perturbed: bool) -> Table5Row:
        """The mean row of one cell."""
        for r in self.rows:
            if r.category == category and r.perturbed == perturbed:
                return r
        raise UnknownKey(repr((category, perturbed)))  # str() as the KeyError it was


def run_table5(
    config: Table5Config | None = None,
    *,
    categories: Sequence[str] = CATEGORIES,
    workers: int | None = None,
    desc: str | None = "table5",
    robot: RobotProfile | str | None = None,
) -> Table5Result:
    """Every (category, perturbed, seed) run on ``robot`` (default ``talos``) in parallel;
    traces kept for perturbed seed 0."""
    profile = resolve_profile(robot)
    cfg = (config if config is not None else Table5Config()).for_robot(profile)
    for c in categories:
        if c not in CATEGORIES:
            raise ConfigurationError(
                f"unknown Table V category {c!r}; valid: {', '.join(CATEGORIES)}"
            )
    order = {c: i for i, c in enumerate(CATEGORIES)}
    jobs = [
        Job((order[c], p, s), run_one, (c, p, s, cfg, p and s == 0, profile))
        for c in categories
        for p in (False, True)
        for s in range(cfg.seeds)
    ]
    runs = tuple(r for _, r in run_jobs(jobs, workers, desc=desc))
    rows = []
    for c in sorted(categories, key=order.__getitem__):
        for p in (False, True):
            cell = [r for r in runs if r.category == c and r.perturbed == p]
            means = {m: float(np.mean([getattr(r, m) for r in cell])) for m in METRICS}
            rows.append(Table5Row(c, p, **means))
    return Table5Result(cfg, tuple(rows), runs, profile.name)


def _paper_row(category: str, perturbed: bool) -> Table5Row:
    return next(r for r in PAPER_TABLE_V if r.category == category and r.perturbed == perturbed)


def _cells(category: str, row: Table5Row, markdown: bool) -> list[str]:
    rel = relevant_cells(category)
    out = []
    for m in METRICS:
        v = getattr(row, m)
        if markdown:
            out.append(f"**{v:.2f}**" if m in rel else f"{v:.2f}")
        else:
            out.append(f"{v:8.2f}{'*' if m in rel else ' '}")
    return out


def _table_lines(result: Table5Result, markdown: bool) -> list[str]:
    cats = sorted({r.category for r in result.rows}, key=CATEGORIES.index)
    lines = []
    if markdown:
        head = ["category", "source"]
        for state in ("unperturbed", "perturbed"):
            head += [f"{m} ({state})" for m in METRICS]
        lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    else:
        cols = "".join(f"{m:>9}" for m in METRICS)
        lines += [
            f"{'':19}{'unperturbed':^27}  {'perturbed':^27}",
            f"{'category':12} {'':6}{cols}  {cols}",
        ]
    for cat in cats:
        for source in ("ours", "paper"):
            pick = result.row if source == "ours" else _paper_row
            u = _cells(cat, pick(cat, False), markdown)
            p = _cells(cat, pick(cat, True), markdown)
            if markdown:
                lines.append(f"| {cat} | {source} | " + " | ".join(u + p) + " |")
            else:
                name = cat if source == "ours" else ""
                lines.append(f"{name:12} {source:6}" + "".join(u) + "  " + "".join(p))
    return lines


def format_table(result: Table5Result) -> str:
    """Table V as printed text: ours and the paper's per category, relevant cells ``*``."""
    title = (
        f"Table V: mean errors [mm] over {result.config.seeds} seed(s), simulated "
        f"{result.robot}, {result.config.push_n:g} N push (paper: ARMAR-6, 100 N); "
        "* = category-relevant"
    )
    return "\n".join([title, *_table_lines(result, markdown=False)])


def markdown_table(result: Table5Result) -> str:
    """Table V in Markdown, relevant cells in bold, with the runs' scheduler facts."""
    lines = [
        f"# Table V (simulated {result.robot}), mean over {result.config.seeds} seed(s)",
        "",
        f"Both hands move down {result.config.z_start:.2f} -> {result.config.z_end:.2f} m in "
        f"{result.config.duration_s:g} s; perturbed: {result.config.push_n:g} N in -z on "
        f"the left wrist for t in [{result.config.push_t0:g}, {result.config.push_t1:g}] s. "
        "Errors in mm; category-relevant cells in bold; `paper` is ARMAR-6 (paper Table V, "
        "100 N).",
        "",
        *_table_lines(result, markdown=True),
        "",
        "| category | perturbed | seed | completed | completion [s] | pauses | leader switches |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in result.runs:
        t = "-" if r.completion_time_s is None else f"{r.completion_time_s:.3f}"
        lines.append(
            f"| {r.category} | {r.perturbed} | {r.seed} | {r.completed} | {t} | {r.pauses} | "
            f"{r.leader_switches} |"
        )
    return "\n".join(lines) + "\n"


def csv_table(result: Table5Result) -> str:
    """One line per (source, category, perturbed): the three means [mm]."""
    buf = io.StringIO()
    buf.write("source,category,perturbed,e_a_L,e_a_R,e_rel\n")
    for source, rows in (("ours", result.rows), ("paper", PAPER_TABLE_V)):
        for r in rows:
            if source == "paper" and r.category not in {x.category for x in result.rows}:
                continue
            buf.write(
                f"{source},{r.category},{str(r.perturbed).lower()},"
                f"{r.e_a_L:.4f},{r.e_a_R:.4f},{r.e_rel:.4f}\n"
            )
    return buf.getvalue()


def to_json(result: Table5Result) -> dict[str, object]:
    """``experiment table5 --json`` (fields in docs/cli.md); each of our rows also says in
    how many of its seeds a category spec was violated (``specs_broken``)."""

    def broken(row: Table5Row) -> int:
        return sum(
            bool(r.specs_violated)
            for r in result.runs
            if r.category == row.category and r.perturbed == row.perturbed
        )

    return {
        "robot": result.robot,
        "push_N": result.config.push_n,
        "seeds": result.config.seeds,
        "rows": [{**r.as_dict(), "specs_broken": broken(r)} for r in result.rows],
        "paper": [r.as_dict() for r in PAPER_TABLE_V],
    }


def write_outputs(result: Table5Result, out: Path) -> list[Path]:
    """``table5.md``, ``table5.csv``, ``table5.json``, ``runs.csv`` and, per category, the
    Fig. 10-style plot of the perturbed seed-0 run (``fig10-<category>.png``)."""
    from bimanual.plots import computed_figure
    from spatial_graph.files import write_figure, write_json, write_text

    paths = [
        write_text(out / "table5.md", markdown_table(result)),
        write_text(out / "table5.csv", csv_table(result)),
        write_json(out / "table5.json", to_json(result)),
    ]
    buf = io.StringIO()
    buf.write("category,perturbed,seed,e_a_L,e_a_R,e_rel,completed,completion_time_s,")
    buf.write("pauses,leader_switches,specs_checked,specs_violated\n")
    for r in result.runs:
        t = "" if r.completion_time_s is None else f"{r.completion_time_s:.3f}"
        broken = "; ".join(r.specs_violated).replace('"', "'")
        buf.write(
            f"{r.category},{str(r.perturbed).lower()},{r.seed},{r.e_a_L:.4f},{r.e_a_R:.4f},"
            f"{r.e_rel:.4f},{str(r.completed).lower()},{t},{r.pauses},{r.leader_switches},"
            f'{r.specs_checked},"{broken}"\n'
        )
    paths.append(write_text(out / "runs.csv", buf.getvalue()))
    for r in result.runs:
        if r.result is not None:
            title = (
                f"{r.category} on {result.robot}, {result.config.push_n:g} N push on the left "
                "wrist: actual vs computed"
            )
            fig = computed_figure(r.result, title=title)
            paths.append(write_figure(out / f"fig10-{r.category}.png", fig))
    return paths
