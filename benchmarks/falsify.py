"""Benchmark: falsification by CMA-ES against uniform random search, in simulations.

``python -m benchmarks.falsify [--json] [--seeds N] [--budget B] [--tasks A,B] [--jobs J]
[--methods cmaes,random]`` searches, for each row of :data:`ROWS` (a bundled task, a spec
near its edge and the push box searched), the push that falsifies the spec with
:func:`bimanual.falsify`, once per method (``cmaes`` and ``random``) and search seed
(0 .. N-1, default 10 seeds), with the same budget for both methods (default 150
simulations). What it counts is simulations, not seconds:

* ``simulations``: the 1-based index, in evaluation order, of the first simulation whose
  robustness is below 0 (not the whole batch of 8 the search stops after), or the budget
  when no simulation falsifies the spec (``falsified`` false); a median over seeds that
  includes such rows is a lower bound;
* per task, the median of ``simulations`` over the seeds for each method, and ``ratio`` =
  median random / median cmaes; the overall ``ratio`` is the same over all rows.

**Goal: the ratio at least 3 in every row, and every spec falsified by CMA-ES within 150
simulations for every seed.** The specs' thresholds were chosen so that uniform random
pushes rarely break them (a median of at least 20 simulations for random search): see
``docs/benchmarks.md`` for how (a map of 60 random pushes per task).

``--json`` prints ``{"budget", "seeds", "rows": [{"task", "spec", "method", "seed",
"simulations", "falsified", "evaluated", "robustness", "seconds"}], "tasks": [...],
"ratios": {task: ratio}, "ratio", "goal_met"}`` (``evaluated``: the simulations the search
ran, its last batch included); the default is a table. Every search runs in ``--jobs``
worker processes (default 2); the results do not depend on it. Each finished search is
reported on stderr. The full run is about 3,200 simulations: 71 minutes on the project's
2-core machine while it was shared with another job (docs/benchmarks.md).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from dataclasses import dataclass

from bimanual.falsification import FalsificationResult, falsify
from spatial_graph.bundled import bundled_task_path

#: The budget of simulations of both methods.
BUDGET = 150
#: The search seeds: 0 .. SEEDS - 1.
SEEDS = 10
#: The methods, CMA-ES first.
METHODS: tuple[str, ...] = ("cmaes", "random")
#: The goal: median random / median cmaes at least this, in every row.
GOAL_RATIO = 3.0


@dataclass(frozen=True)
class Row:
    """One benchmark row: a bundled task, a spec and the pushes searched (the wrists in
    ``hands``, at most ``force_max`` [N], ``None``: the robot's push, 100 N on TALOS)."""

    task: str
    spec: str
    hands: tuple[str, ...] = ("left", "right")
    force_max: float | None = None


#: The rows (docs/benchmarks.md says how each threshold was chosen).
ROWS: tuple[Row, ...] = (
    # the right hand's own tracking error under a push on it: about 0.41 mm per newton,
    # whatever the direction, so only the strongest pushes on the right wrist break it
    Row("uni-r", "always(e_a_R < 0.0402)"),
    # the right hand dragged by a push on the left wrist (the pair moves together): most
    # for a push of full force along about (-0.55, 0.83, 0) or its opposite
    Row("sym-leader-switch", "always(e_a_R < 0.065)", hands=("left",)),
    # the held tube (1 kg, a 10 s lift), its first 4 s: the relative pose of the hands
    # under a push on the right wrist (the force law lets the pair yield together, so it
    # is the push along the tube that moves one grasp against the other), smooth in the
    # force (a quadratic form explains it: R^2 0.95), most along about +-y; the threshold
    # breaks 2 of 131 uniform random pushes of a calibration map (its own random points)
    Row("scenario-symmetric-objects", "always[0:4](e_rel < 0.0145)", hands=("right",)),
)


def first_violation(result: FalsificationResult) -> int | None:
    """The 1-based index, in evaluation order, of the first simulation of ``result`` whose
    robustness is below 0; ``None`` when none is."""
    broken = [r.index for r in result.runs if r.robustness < 0]
    return min(broken) + 1 if broken else None


def search_row(row: Row, method: str, seed: int, budget: int, jobs: int) -> FalsificationResult:
    """One search of ``row`` by ``method`` from ``seed`` with ``budget`` simulations."""
    return falsify(
        bundled_task_path(row.task),
        row.spec,
        hands=row.hands,
        force_max=row.force_max,
        budget=budget,
        method=method,
        seed=seed,
        jobs=jobs,
        progress=None,
    )


def row_of(row: Row, found: FalsificationResult) -> dict[str, object]:
    """The benchmark row (module docs) of the search ``found`` of ``row``."""
    first = first_violation(found)
    rho = found.robustness
    return {
        "task": row.task,
        "spec": row.spec,
        "method": found.method,
        "seed": found.seed,
        "simulations": found.budget if first is None else first,
        "falsified": first is not None,
        "evaluated": found.simulations,
        "robustness": rho if math.isfinite(rho) else None,
        "seconds": round(found.seconds, 3),
    }


def run_row(row: Row, method: str, seed: int, budget: int, jobs: int) -> dict[str, object]:
    """One search of ``row`` by ``method`` from ``seed``: its benchmark row."""
    return row_of(row, search_row(row, method, seed, budget, jobs))


def _ratio(rows: list[dict[str, object]]) -> tuple[float | None, float | None, float | None]:
    """Median simulations of cmaes and of random over ``rows``, and random / cmaes."""
    med = {}
    for m in METHODS:
        sims = [int(r["simulations"]) for r in rows if r["method"] == m]  # type: ignore[call-overload]
        med[m] = statistics.median(sims) if sims else None
    c, r = med["cmaes"], med["random"]
    return c, r, (r / c if c and r is not None else None)


def summarise(rows: list[dict[str, object]], budget: int) -> dict[str, object]:
    """Per task the medians, the ratio and the falsified counts; the overall ratio and
    whether the goal is met (module docs)."""
    tasks = []
    for task in dict.fromkeys(str(r["task"]) for r in rows):
        mine = [r for r in rows if r["task"] == task]
        cmaes, rand, ratio = _ratio(mine)
        counts = {m: sum(bool(r["falsified"]) for r in mine if r["method"] == m) for m in METHODS}
        runs = {m: sum(1 for r in mine if r["method"] == m) for m in METHODS}
        tasks.append(
            {
                "task": task,
                "spec": mine[0]["spec"],
                "median_cmaes": cmaes,
                "median_random": rand,
                "ratio": ratio,
                "falsified_cmaes": counts["cmaes"],
                "falsified_random": counts["random"],
                "seeds": runs["cmaes"],
                # a random search that never falsified counts as the budget
                "random_median_is_lower_bound": counts["random"] < runs["random"],
                "goal_met": ratio is not None
                and ratio >= GOAL_RATIO
                and counts["cmaes"] == runs["cmaes"],
            }
        )
    _, _, overall = _ratio(rows)
    return {
        "tasks": tasks,
        "ratios": {t["task"]: t["ratio"] for t in tasks},
        "ratio": overall,
        "goal_met": bool(tasks) and all(t["goal_met"] for t in tasks),
        "budget": budget,
    }


def _table(summary: dict[str, object]) -> str:
    lines = [
        f"{'task':<27} {'spec':<24} {'cmaes':>6} {'random':>7} {'ratio':>6} "
        f"{'falsified c/r':>13} goal"
    ]
    for t in summary["tasks"]:  # type: ignore[attr-defined]
        ratio = "-" if t["ratio"] is None else f"{t['ratio']:.2f}"
        bound = ">=" if t["random_median_is_lower_bound"] else ""
        lines.append(
            f"{t['task']:<27} {t['spec']:<24} {t['median_cmaes']:>6} "
            f"{bound + str(t['median_random']):>7} {ratio:>6} "
            f"{t['falsified_cmaes']:>4}/{t['falsified_random']}, of {t['seeds']:<3} "
            f"{'met' if t['goal_met'] else 'missed'}"
        )
    ratio = summary["ratio"]
    lines.append(f"overall ratio {'-' if ratio is None else f'{ratio:.2f}'}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; print a table or (``--json``) one JSON object."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--seeds", type=int, default=SEEDS, metavar="N", help="seeds 0 .. N-1")
    ap.add_argument("--budget", type=int, default=BUDGET, metavar="B")
    ap.add_argument("--tasks", metavar="A,B", help="these rows' tasks only")
    ap.add_argument("--jobs", type=int, default=2, metavar="J")
    ap.add_argument("--methods", default=",".join(METHODS), metavar="M,M")
    args = ap.parse_args(argv)
    rows = list(ROWS)
    if args.tasks:
        wanted = args.tasks.split(",")
        unknown = [t for t in wanted if t not in {r.task for r in ROWS}]
        if unknown:
            ap.error(f"unknown tasks {unknown}: choose from {', '.join(r.task for r in ROWS)}")
        rows = [r for r in rows if r.task in wanted]
    methods = args.methods.split(",")
    if any(m not in METHODS for m in methods):
        ap.error(f"methods are {', '.join(METHODS)}")
    out = []
    wall0 = time.perf_counter()
    for row in rows:
        for method in methods:
            for seed in range(args.seeds):
                got = run_row(row, method, seed, args.budget, args.jobs)
                out.append(got)
                print(
                    f"[{time.perf_counter() - wall0:7.0f} s] {row.task} {method} seed {seed}: "
                    f"{got['simulations']} simulations, falsified {got['falsified']} "
                    f"(ran {got['evaluated']}, {got['seconds']} s)",
                    file=sys.stderr,
                    flush=True,
                )
    summary = summarise(out, args.budget)
    seconds = round(time.perf_counter() - wall0, 1)
    if args.json:
        print(json.dumps({"seeds": args.seeds, "rows": out, **summary, "seconds": seconds}))
    else:
        print(_table(summary))
        print(f"wall time {seconds} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
