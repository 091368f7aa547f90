"""``bimanual experiment NAME [--seeds N] [--jobs N] [--out DIR] [--json]``.

NAME is one of ``table5``, ``scenarios``, ``baselines``, ``robustness``:

* ``table5``: paper Sec. V-B / Table V with the paper's values beside ours, relevant cells
  marked (:mod:`sim.experiments.table5`); ``--seeds`` default 5.
* ``scenarios``: the four Sec. V-A scenarios, a Fig. 8-style plot each
  (:mod:`sim.experiments.scenarios`); ``--seeds`` is not used (one run each, seed 0).
* ``baselines``: the rolling-dough task against every-segment ``uncoord_bi`` (A) and
  every-segment ``sym`` (B) (:mod:`sim.experiments.baselines`); ``--seeds`` default 5.
* ``sweep STUDY.yaml``: every run of a study file, locally or on a Dask cluster
  (``--scheduler tcp://HOST:PORT``), with a results table (:mod:`sim.commands._sweep`).
* ``robustness``: pushes up to 300 N and impulses on either wrist in every category; the
  state stays finite, MuJoCo raises no warning, the scheduler's invariants hold
  (:mod:`sim.experiments.robustness`); ``--seeds`` is not used (seed 0).

Independent simulations run in ``--jobs`` processes (default: the machine's cores); the
numbers do not depend on it. Files go to ``--out`` (default ``out/experiment-<name>``),
and the command prints where. ``--json`` prints the object described in ``docs/cli.md``
on stdout.

Exit codes: 0 done, 1 a run failed, 2 usage error (bad argument, output path not a folder).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from sim.commands import _sweep
from sim.commands._common import output_dir

__all__ = ["register", "run"]

EXPERIMENTS: tuple[str, ...] = ("table5", "scenarios", "baselines", "robustness", "sweep")


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``experiment`` sub-command."""
    parser = subparsers.add_parser(
        "experiment",
        help="reproduce the paper's evaluation (Table V, Sec. V-A scenarios, Sec. VI baselines) "
        "and the robustness sweep",
        description="Run one of the paper's experiments on the simulated TALOS.",
    )
    parser.add_argument("name", choices=EXPERIMENTS, help="which experiment")
    parser.add_argument("--seeds", type=_positive, default=None, help="number of seeds (default 5)")
    parser.add_argument(
        "--jobs",
        type=_positive,
        default=None,
        help="worker processes (default: the machine's cores)",
    )
    parser.add_argument("--out", metavar="DIR", help="output folder (default out/experiment-NAME)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    _sweep.add_arguments(parser)
    parser.set_defaults(func=run)


def _table5(args: argparse.Namespace, out: Path) -> tuple[object, list[Path], str]:
    from sim.experiments import table5

    cfg = table5.Table5Config(seeds=args.seeds or 5)
    result = table5.run_table5(cfg, workers=args.jobs)
    return table5.to_json(result), table5.write_outputs(result, out), table5.format_table(result)


def _baselines(args: argparse.Namespace, out: Path) -> tuple[object, list[Path], str]:
    from sim.experiments import baselines

    cfg = baselines.BaselinesConfig(seeds=args.seeds or 5)
    result = baselines.run_baselines(cfg, workers=args.jobs)
    return (
        baselines.to_json(result),
        baselines.write_outputs(result, out),
        baselines.format_table(result),
    )


def _scenarios(args: argparse.Namespace, out: Path) -> tuple[object, list[Path], str]:
    from sim.experiments import scenarios

    runs = scenarios.run_scenarios(workers=args.jobs)
    data = {
        "scenarios": [
            {"scenario": r.scenario.name, "task": r.scenario.task, **r.numbers} for r in runs
        ]
    }
    text = "\n".join(scenarios.format_summary(r) for r in runs)
    return data, scenarios.write_outputs(runs, out), text


def _robustness(args: argparse.Namespace, out: Path) -> tuple[object, list[Path], str]:
    from sim.experiments import robustness

    results = robustness.run_sweep(workers=args.jobs)
    return (
        robustness.to_json(results),
        robustness.write_outputs(results, out),
        robustness.format_table(results),
    )


def run(args: argparse.Namespace) -> int:
    """Run the named experiment; exit code as in the module docstring."""
    from sim.experiments.parallel import JobError

    if args.name == "sweep":
        return _sweep.run(args)
    prog = f"bimanual experiment {args.name}"
    if args.study is not None or args.scheduler is not None:
        print(f"{prog}: error: STUDY.yaml and --scheduler are for sweep only", file=sys.stderr)
        return 2
    if args.name in ("scenarios", "robustness") and args.seeds is not None:
        print(f"{prog}: note: --seeds is not used by scenarios (seed 0)", file=sys.stderr)
    try:
        out = output_dir(args.out or f"out/experiment-{args.name}")
    except OSError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    runner = {
        "table5": _table5,
        "scenarios": _scenarios,
        "baselines": _baselines,
        "robustness": _robustness,
    }[args.name]
    wall0 = time.perf_counter()
    try:
        data, paths, text = runner(args, out)
    except JobError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 1
    wall = time.perf_counter() - wall0
    if args.json:
        json.dump(data, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        print(text)
        print(f"({wall:.1f} s wall)")
    print(f"wrote {len(paths)} files to {out}/", file=sys.stderr if args.json else sys.stdout)
    return 0
