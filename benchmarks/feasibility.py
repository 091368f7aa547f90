"""Checking first against finding out by simulation: ``validate --robot`` versus ``simulate``.

``python -m benchmarks.feasibility [--json] [--robots A,B] [--long-repeats N]`` runs, for
every bundled task on every robot (default: every bundled profile) and for the rolling-dough
task repeated ``N`` times (default 60: 240 segments) on TALOS, in one process:

* ``validate_seconds``: the whole ``validate --robot`` check of the file (schema, spatial,
  temporal and kinematic feasibility along the nominal plan), median of ``--repeats`` runs;
* ``simulate_seconds``: one unperturbed ``simulate`` of the same task on the same robot;
* ``ratio`` = validate / simulate. The goal: at most 1/20 (0.05);
* ``cpu_ratio``: the same ratio of the process's CPU time (``time.process_time``), which a
  shared machine disturbs less than the wall clock (a process waiting for a core is not
  charged); a check on the goal, not a replacement for ``ratio``.

Models are loaded and both paths run once before timing (both keep their models cached
per process); the one-time load is reported separately as ``load_seconds`` per robot.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

import yaml

from bimanual import validate
from controller.defaults import DEFAULT_ROBOT
from controller.feasibility import collision_model
from controller.profile import bundled_profile_names, load_profile
from controller.robot_model import load_arm_model
from petrinet_bim.validation import validate_task
from sim.robot import load_robot
from sim.runner import simulate
from spatial_graph.bundled import bundled_task_names, bundled_task_path
from spatial_graph.loader import load_task


def long_task_file(repeats: int, folder: Path) -> Path:
    """The rolling-dough task with its segments repeated ``repeats`` times."""
    data = yaml.safe_load(bundled_task_path("roll-dough").read_text())
    data["segments"] = [dict(s) for _ in range(repeats) for s in data["segments"]]
    data["name"] = f"roll-dough-x{repeats}"
    path = folder / f"roll-dough-x{repeats}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def measure(path: Path, robot: str, repeats: int) -> dict[str, object]:
    """One row: validate (median of ``repeats``) and simulate times of the file."""
    times, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        result = validate(path, robot)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    task = load_task(path)
    row: dict[str, object] = {
        "task": task.name,
        "robot": robot,
        "segments": len(task.segments),
        "feasible": result.valid,
        "validate_seconds": statistics.median(times),
    }
    t0, c0 = time.perf_counter(), time.process_time()
    sim = simulate(validate_task(task), robot=robot)
    row["simulate_seconds"] = time.perf_counter() - t0
    simulate_cpu = time.process_time() - c0
    row["outcome"] = sim.outcome
    row["ratio"] = row["validate_seconds"] / row["simulate_seconds"]  # type: ignore[operator]
    row["cpu_ratio"] = statistics.median(cpu) / simulate_cpu
    return row


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--robots", default=",".join(bundled_profile_names()))
    parser.add_argument("--long-repeats", type=int, default=60, help="0: skip the long task")
    parser.add_argument("--repeats", type=int, default=3, help="validate runs per row")
    args = parser.parse_args(argv)
    robots = [r for r in args.robots.split(",") if r]
    load: dict[str, float] = {}
    for robot in robots:
        t0 = time.perf_counter()
        load_profile(robot)
        load_arm_model(robot)
        collision_model(robot)
        load_robot(robot)
        load[robot] = time.perf_counter() - t0
        # warm the code paths (imports, the net verification's first build) untimed
        warm = bundled_task_path("uni-l")
        validate(warm, robot)
        simulate(validate_task(load_task(warm)), robot=robot)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        files = [bundled_task_path(n) for n in bundled_task_names()]
        if args.long_repeats > 0:
            files.append(long_task_file(args.long_repeats, Path(tmp)))
        for robot in robots:
            for path in files:
                if path.stem.startswith("roll-dough-x") and robot != DEFAULT_ROBOT:
                    continue
                rows.append(measure(path, robot, args.repeats))
                if not args.json:
                    r = rows[-1]
                    print(
                        f"{r['robot']:6} {r['task']:28} {r['segments']:4} "
                        f"{'feasible' if r['feasible'] else 'NOT feasible':12} "
                        f"validate {r['validate_seconds']:8.3f} s  simulate "
                        f"{r['simulate_seconds']:8.2f} s ({r['outcome']})  ratio {r['ratio']:.3f}"
                        f"  cpu {r['cpu_ratio']:.3f}",
                        flush=True,
                    )
    if args.json:
        print(json.dumps({"rows": rows, "load_seconds": load}))
    else:
        print("model load [s]: " + ", ".join(f"{k} {v:.2f}" for k, v in load.items()))
        worst = max(rows, key=lambda r: r["ratio"])  # type: ignore[arg-type,return-value]
        print(f"worst ratio {worst['ratio']:.3f} ({worst['robot']}, {worst['task']}); goal 0.05")
        within = sum(1 for r in rows if r["ratio"] <= 0.05)  # type: ignore[operator]
        cpu_within = sum(1 for r in rows if r["cpu_ratio"] <= 0.05)  # type: ignore[operator]
        print(f"rows within 0.05: {within} of {len(rows)} (cpu time: {cpu_within})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
