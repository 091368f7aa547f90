"""Runs per second of a study on one worker, a local process pool and a Dask cluster.

    python -m benchmarks.sweep [--json] [--workers 2] [--runs 64] [--large-runs 200]
                               [--max-time 2] [--batch auto] [--repeat 1]

The same small study (at least ``--runs`` short runs: bundled single-category tasks, pushes
of 0-150 N on either wrist, seeds; every run stopped after ``--max-time`` simulated
seconds) runs four ways from this process:

* ``one``: in this process, one run after the other (the baseline: ``run_study`` with
  :class:`~bimanual.experiments.parallel.InProcess`, the same per-run work as a worker's);
* ``pool``: a ``--workers`` process pool (:class:`~bimanual.experiments.parallel.ProcessPool`
  as ``experiment sweep`` makes it: spawned workers, each warmed with the study's tasks and
  robots as it starts, short runs sent in batches);
* ``dask``: a ``distributed.LocalCluster`` of ``--workers`` single-threaded worker
  processes on loopback, configured for sweeps
  (:data:`~bimanual.experiments.cluster.SWEEP_WORKER_CONFIG`: no statistical profiler,
  health checks every second), and
* ``dask-defaults``: the same cluster with Dask's default configuration (the profiler
  samples each task's thread every 10 ms, event-loop checks every 20 ms), for comparison.

Start costs are excluded from the clock for every executor alike: this process is warmed
(:func:`~bimanual.experiments.study.warm_worker`: imports, each robot compiled, each task's
first run) before the baseline's clock starts; the pool is opened and every worker warmed
the same way, and the cluster started and every worker warmed, before theirs. Each start
is measured and printed (``start_s``; the baseline's is a fresh interpreter doing the same
warm-up), and ``speedup_with_start`` counts it for every executor: (one + its start) /
(executor + its start), what a single study pays that starts its own executor.

Goal on a 2-core machine: at least 1.7x one worker (``speedup``) with the pool and with
Dask. The speedups need the cores to themselves: the load average is printed at the start
and the end, and CPU time per run (workers, and this process: journal, results, and for
Dask the scheduler and nannies) says where the rest went: ``ceiling`` is the speedup the
CPU time allows on an otherwise idle machine (``workers`` x one-worker CPU per run /
(worker + this process's CPU per run)), ``idle`` the share of ``workers`` x wall the
workers did not compute (waiting for a task, the last batches, or other processes on the
cores). ``--repeat N`` runs the four N times, interleaved, and keeps each one's fastest.

Then a larger study (``--large-runs``, at least 200) runs through the cluster and through
the pool; the two tables must be equal (``large.equal``), as must the four tables of the
small study (``small_tables_equal``); exit 1 otherwise.

``--json`` fields: ``runs``, ``workers``, ``cpus``, ``batch``, ``tasks``, ``load``
``{"start", "end"}`` (1, 5, 15 minute load averages), ``runs_per_s``, ``start_s``,
``files_s`` (seconds after the last run: writing the table, summary and plot),
``cpu_per_run_s`` ``{"workers", "this_process"}`` and ``idle`` by executor (``one``,
``pool``, ``dask``, ``dask-defaults``), ``speedup``, ``speedup_with_start`` and
``ceiling`` by parallel executor, ``goal`` ``{"pool", "dask"}`` (met), ``row_bytes``
(a result row pickled), ``small_tables_equal``, ``large`` ``{"runs", "dask_s", "pool_s",
"equal"}``.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import os
import pickle
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bimanual.experiments.cluster import SWEEP_WORKER_CONFIG
from bimanual.experiments.dask_executor import DaskExecutor
from bimanual.experiments.parallel import Executor, InProcess, Job, ProcessPool, batch_sizes
from bimanual.experiments.study import Study, load_study, warm_worker
from bimanual.experiments.sweep import run_study

_TASKS = ("uni-r", "uni-l", "asym-r-dom", "sym-shared")
_FORCES = (0, 50, 100, 150)
GOAL = 1.7
#: The Dask configuration of the ``dask`` row's cluster (``dask-defaults``: none).
QUIET_DASK = SWEEP_WORKER_CONFIG
_NAMES = ("one", "pool", "dask", "dask-defaults")


def write_study(folder: Path, name: str, runs: int, max_time_s: float) -> Path:
    """A study file of at least ``runs`` runs: tasks x hands x forces (32), times seeds."""
    per_seed = len(_TASKS) * 2 * len(_FORCES)
    text = (
        f"study: {name}\n"
        f"tasks: [{', '.join(_TASKS)}]\n"
        f"pushes: {{hand: [left, right], force_N: [{', '.join(map(str, _FORCES))}], "
        f"window_s: [[0.1, 0.4]]}}\n"
        f"seeds: {max(1, -(-runs // per_seed))}\n"
        f"max_time_s: {max_time_s}\n"
    )
    path = folder / f"{name}.yaml"
    path.write_text(text)
    return path


@dataclass(frozen=True)
class Timing:
    """One study on one executor: wall seconds (``files_s`` of them after the last run
    finished: the table, summary and plot), CPU seconds of its workers and of this
    process, and the rows."""

    wall_s: float
    files_s: float
    worker_cpu_s: float
    own_cpu_s: float
    rows: tuple[dict[str, Any], ...]


def _own_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _children_cpu() -> dict[int, float]:
    """CPU seconds so far of every live descendant of this process, by process id."""
    import psutil

    out: dict[int, float] = {}
    for child in psutil.Process().children(recursive=True):
        with contextlib.suppress(psutil.Error):
            times = child.cpu_times()
            out[child.pid] = times.user + times.system
    return out


def timed(study: Study, out: Path, executor: Executor) -> Timing:
    """Run ``study`` into ``out`` on ``executor`` (started and warm), clocked."""
    last = [0.0]

    def finished(_key: object, _row: object) -> None:
        last[0] = time.perf_counter()

    before, own0 = _children_cpu(), _own_cpu()
    t0 = time.perf_counter()
    result = run_study(study, out, executor, desc=None, on_result=finished)
    end = time.perf_counter()
    own, after = _own_cpu() - own0, _children_cpu()
    workers = sum(cpu - before.get(pid, 0.0) for pid, cpu in after.items())
    return Timing(end - t0, end - last[0], workers, own, result.rows)


def fresh_start_s(study_path: Path) -> float:
    """Seconds a fresh interpreter takes to load the study and warm itself as a worker
    does: what one worker's study pays before its first run."""
    code = (
        "import sys\n"
        "from bimanual.experiments.study import load_study, warm_worker\n"
        "warm_worker(load_study(sys.argv[1]).warm_args())\n"
    )
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code, str(study_path)], check=True)
    return time.perf_counter() - t0


@contextlib.contextmanager
def warm_pool(study: Study, workers: int, batch: int) -> Iterator[tuple[Executor, float]]:
    """A pool of ``workers`` warmed with the study's tasks and robots, and the seconds
    its start took (spawn, imports, warm-up, in parallel)."""
    warm = Job("warm", warm_worker, (study.warm_args(),))
    t0 = time.perf_counter()
    with ProcessPool(workers, warm=warm, batch=batch).open() as pool:
        pool.wait_ready()
        yield pool, time.perf_counter() - t0


@contextlib.contextmanager
def warm_cluster(
    study: Study, workers: int, batch: int, config: dict[str, Any]
) -> Iterator[tuple[Executor, float]]:
    """A loopback Dask cluster of ``workers`` single-threaded workers under ``config``,
    every worker warmed as a pool worker is (``Client.run``), and the seconds that took."""
    import dask
    from distributed import Client, LocalCluster

    t0 = time.perf_counter()
    with (
        dask.config.set(config),
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster, set_as_default=False) as client,
    ):
        client.wait_for_workers(workers)
        client.run(warm_worker, study.warm_args())
        start = time.perf_counter() - t0
        yield DaskExecutor(cluster.scheduler_address, batch=batch), start


def _best(timings: list[Timing]) -> Timing:
    return min(timings, key=lambda t: t.wall_s)


def _measure_small(
    args: argparse.Namespace, folder: Path, small: Study, batch: int
) -> tuple[dict[str, Timing], dict[str, float]]:
    """The small study ``--repeat`` times on each executor (interleaved): the fastest
    timing of each, and each executor's start seconds."""
    starts = {"one": fresh_start_s(small.path)}
    warm_worker(small.warm_args())  # this process: as warm as the workers,
    warm = load_study(write_study(folder, "warm", 1, 0.02))  # and its writers imported
    run_study(warm, folder / "warm", InProcess(), desc=None)
    got: dict[str, list[Timing]] = {name: [] for name in _NAMES}
    makers: dict[str, Callable[[], Any]] = {
        "pool": lambda: warm_pool(small, args.workers, batch),
        "dask": lambda: warm_cluster(small, args.workers, batch, QUIET_DASK),
        "dask-defaults": lambda: warm_cluster(small, args.workers, batch, {}),
    }
    for k in range(args.repeat):
        got["one"].append(timed(small, folder / f"one-{k}", InProcess()))
        for name, make in makers.items():
            with make() as (executor, start):
                starts[name] = min(start, starts.get(name, start))
                got[name].append(timed(small, folder / f"{name}-{k}", executor))
    return {name: _best(t) for name, t in got.items()}, starts


def measure(args: argparse.Namespace, folder: Path) -> dict[str, object]:
    """Run the small study on every executor and the large one twice; the report."""
    load_start = os.getloadavg()
    small = load_study(write_study(folder, "small", args.runs, args.max_time))
    large = load_study(write_study(folder, "large", args.large_runs, min(args.max_time, 0.5)))
    batch = small.batch_size() if args.batch == "auto" else int(args.batch)
    n = small.spec.size
    best, starts = _measure_small(args, folder, small, batch)
    with warm_cluster(large, args.workers, large.batch_size(), QUIET_DASK) as (dask, _):
        large_dask = timed(large, folder / "large-dask", dask)
    with warm_pool(large, args.workers, large.batch_size()) as (pool, _):
        large_pool = timed(large, folder / "large-pool", pool)
    one = best["one"]
    one_cpu = one.own_cpu_s / n
    parallel = [name for name in _NAMES if name != "one"]
    rows = list(one.rows)
    return {
        "runs": n,
        "workers": args.workers,
        "cpus": os.cpu_count(),
        "batch": batch,
        "tasks": len(batch_sizes(n, args.workers, batch)),
        "load": {"start": list(load_start), "end": list(os.getloadavg())},
        "runs_per_s": {name: n / t.wall_s for name, t in best.items()},
        "files_s": {name: t.files_s for name, t in best.items()},
        "start_s": starts,
        "cpu_per_run_s": {
            name: {
                "workers": (t.worker_cpu_s if name != "one" else t.own_cpu_s) / n,
                "this_process": (t.own_cpu_s if name != "one" else 0.0) / n,
            }
            for name, t in best.items()
        },
        "idle": {
            name: 1.0
            - (t.worker_cpu_s if name != "one" else t.own_cpu_s)
            / ((args.workers if name != "one" else 1) * t.wall_s)
            for name, t in best.items()
        },
        "speedup": {name: one.wall_s / best[name].wall_s for name in parallel},
        "speedup_with_start": {
            name: (one.wall_s + starts["one"]) / (best[name].wall_s + starts[name])
            for name in parallel
        },
        "ceiling": {
            name: args.workers * one_cpu / ((best[name].worker_cpu_s + best[name].own_cpu_s) / n)
            for name in parallel
        },
        "goal": {
            "pool": one.wall_s / best["pool"].wall_s >= GOAL,
            "dask": one.wall_s / best["dask"].wall_s >= GOAL,
        },
        "row_bytes": sum(len(pickle.dumps(r)) for r in rows) / len(rows),
        "small_tables_equal": all(best[name].rows == one.rows for name in parallel),
        "large": {
            "runs": large.spec.size,
            "dask_s": large_dask.wall_s,
            "pool_s": large_pool.wall_s,
            "equal": large_dask.rows == large_pool.rows,
        },
    }


def _print(report: dict[str, Any], args: argparse.Namespace) -> None:
    """The report as text (the module docstring says what each number is)."""
    load = report["load"]
    print(
        f"machine: {report['cpus']} cpus; load average (1, 5, 15 min) "
        f"{' '.join(f'{v:.2f}' for v in load['start'])} at the start, "
        f"{' '.join(f'{v:.2f}' for v in load['end'])} at the end "
        "(above about 0.5, other processes share the cores and the speedups drop)"
    )
    print(
        f"small study: {report['runs']} runs of at most {args.max_time:g} s simulated, "
        f"{args.workers} workers, batches of at most {report['batch']} runs "
        f"({report['tasks']} tasks); fastest of {args.repeat}"
    )
    s = report["start_s"]
    print(
        "start, not on the clock of any executor: one worker "
        f"{s['one']:.2f} s (a fresh interpreter: imports, robots compiled, each task's "
        f"first run), pool {s['pool']:.2f} s (workers spawned and warmed alike, in "
        f"parallel), dask {s['dask']:.2f} s (cluster started, workers warmed)"
    )
    print(
        f"  {'executor':14s} {'runs/s':>7s} {'speedup':>8s} {'w/ start':>9s} "
        f"{'ceiling':>8s} {'CPU/run workers':>16s} {'this process':>13s} {'idle':>6s} "
        f"{'files':>6s}"
    )
    for name in _NAMES:
        cpu = report["cpu_per_run_s"][name]
        sp = report["speedup"].get(name)
        ws = report["speedup_with_start"].get(name)
        ce = report["ceiling"].get(name)
        speedup = "x1.00" if sp is None else f"x{sp:.2f}"
        with_start = "" if ws is None else f"x{ws:.2f}"
        ceiling = "" if ce is None else f"x{ce:.2f}"
        print(
            f"  {name:14s} {report['runs_per_s'][name]:7.2f} {speedup:>8s} {with_start:>9s} "
            f"{ceiling:>8s} {cpu['workers'] * 1e3:13.1f} ms "
            f"{cpu['this_process'] * 1e3:10.1f} ms {report['idle'][name] * 100:5.1f}% "
            f"{report['files_s'][name]:5.2f}s"
        )
    goal = report["goal"]
    print(
        f"goal: at least x{GOAL} one worker: pool {'met' if goal['pool'] else 'MISSED'}, "
        f"dask {'met' if goal['dask'] else 'MISSED'} (dask-defaults is shown, not a goal)"
    )
    print(
        f"a result row sent back: {report['row_bytes']:.0f} bytes pickled; "
        f"tables equal: {report['small_tables_equal']}"
    )
    big = report["large"]
    print(
        f"large study: {big['runs']} runs, dask {big['dask_s']:.1f} s, "
        f"pool {big['pool_s']:.1f} s, tables equal: {big['equal']}"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--workers", type=int, default=2, help="pool and cluster workers")
    parser.add_argument("--runs", type=int, default=64, help="runs of the small study")
    parser.add_argument("--large-runs", type=int, default=200, help="runs of the large one")
    parser.add_argument("--max-time", type=float, default=2.0, help="simulated seconds per run [s]")
    parser.add_argument(
        "--batch", default="auto", help="runs per task at most (auto: the study's batch_size)"
    )
    parser.add_argument("--repeat", type=int, default=1, help="rounds; each executor's fastest")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        report = measure(args, Path(tmp))
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        _print(report, args)
    ok = report["small_tables_equal"] and report["large"]["equal"]  # type: ignore[index]
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
