"""``bimanual experiment NAME [--robot NAME|PROFILE.yaml] [--seeds N] [--jobs N] [--out DIR]
[--json]``.

NAME is one of ``table5``, ``scenarios``, ``baselines``, ``robustness``:

* ``table5``: paper Sec. V-B / Table V with the paper's values beside ours, relevant cells
  marked (:mod:`bimanual.experiments.table5`); ``--seeds`` default 5.
* ``scenarios``: the four Sec. V-A scenarios, a Fig. 8-style plot each
  (:mod:`bimanual.experiments.scenarios`); ``--seeds`` is not used (one run each, seed 0).
* ``baselines``: the rolling-dough task against every-segment ``uncoord_bi`` (A) and
  every-segment ``sym`` (B) (:mod:`bimanual.experiments.baselines`); ``--seeds`` default 5.
* ``sweep STUDY.yaml``: every run of a study file, locally or on a Dask cluster
  (``--scheduler tcp://HOST:PORT``), with a results table (:func:`bimanual.sweep`).
* ``robustness``: pushes up to 300 N and impulses on either wrist in every category; the
  state stays finite, MuJoCo raises no warning, the scheduler's invariants hold
  (:mod:`bimanual.experiments.robustness`); ``--seeds`` is not used (seed 0).
* ``objects``: roll-dough with its rolling pin held in ``sym`` under the same three
  strategies and pushes as ``baselines``: internal force on the pin, slips and drops
  (:mod:`bimanual.experiments.objects`); ``--seeds`` default 5.
* ``falsify``: for each coupled bundled task and each strategy (ours, A, B), the least
  push on each wrist that breaks the task's relative spec, pushed or not: a CMA-ES search
  of where to push at three times the robot's push, then bisection on the force
  (:mod:`bimanual.experiments.falsify_claim`); ``--budget`` (default 16) the search's
  simulations per wrist; ``--seeds`` is not used (seed 0).

Every experiment runs on ``--robot`` (a bundled profile name or a profile YAML file; default
``talos``). The pushes come from the robot's profile (``experiments.push_N``: 100 N on
TALOS); the outputs name the robot and the push.

Independent simulations run in ``--jobs`` processes (default: the machine's cores); the
numbers do not depend on it. Files go to ``--out`` (default ``out/experiment-<name>``),
and the command prints where. ``--json`` prints the object described in ``docs/cli.md``
on stdout.

Exit codes: 0 done, 1 a run failed, 2 usage error (bad argument, output path not a folder).
"""

from __future__ import annotations

import argparse
import math
import sys

from bimanual.cli import _sweep
from bimanual.cli._common import positive_int, print_json, print_problems, print_refusal

__all__ = ["register", "run", "EXPERIMENTS"]

#: The names ``experiment`` takes: those of :func:`bimanual.studies`, and ``sweep``.
EXPERIMENTS: tuple[str, ...] = (
    "table5",
    "scenarios",
    "baselines",
    "robustness",
    "objects",
    "falsify",
    "sweep",
)


def _positive_seconds(text: str) -> float:
    """``--duration``: a finite number of seconds in (0, 600]."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of seconds, got {text!r}") from None
    if not (math.isfinite(value) and 0 < value <= 600):
        raise argparse.ArgumentTypeError(f"must be in (0, 600] s, got {text}")
    return value


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``experiment`` sub-command."""
    parser = subparsers.add_parser(
        "experiment",
        help="reproduce the paper's evaluation (Table V, Sec. V-A scenarios, Sec. VI baselines) "
        "and the robustness sweep",
        description="Run one of the paper's experiments on a simulated robot (default TALOS).",
    )
    parser.add_argument("name", choices=EXPERIMENTS, help="which experiment")
    parser.add_argument(
        "--robot",
        metavar="NAME|PROFILE.yaml",
        default=None,
        help="robot profile: a bundled name (talos, g1, pr2) or a profile file (default talos)",
    )
    parser.add_argument(
        "--no-feasibility",
        action="store_true",
        help="run even when the kinematic feasibility check finds problems in the "
        "experiment's tasks on this robot",
    )
    parser.add_argument(
        "--seeds", type=positive_int, default=None, help="number of seeds (default 5)"
    )
    parser.add_argument(
        "--duration",
        type=_positive_seconds,
        default=None,
        metavar="S",
        help="table5 only: the motion's duration [s] (default 10, the paper's), the push "
        "window scaled with it (from 30 %% to 70 %% of it); a short run for a quick look",
    )
    parser.add_argument(
        "--budget",
        type=positive_int,
        default=None,
        metavar="N",
        help="falsify only: simulations each (task, strategy, wrist) search spends on "
        "where to push (default 16), before the bisection on the force",
    )
    parser.add_argument(
        "--jobs",
        type=positive_int,
        default=None,
        help="worker processes (default: the machine's cores)",
    )
    parser.add_argument("--out", metavar="DIR", help="output folder (default out/experiment-NAME)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    _sweep.add_arguments(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the named experiment; exit code as in the module docstring."""
    from bimanual.experiments.parallel import JobError
    from bimanual.studies import ExperimentInfeasible, experiment
    from spatial_graph.errors import RobotError

    if args.name == "sweep":
        return _sweep.run(args)
    prog = f"bimanual experiment {args.name}"
    tls = (args.tls_ca_file, args.tls_cert, args.tls_key)
    if args.study is not None or args.scheduler is not None or any(t is not None for t in tls):
        print(
            f"{prog}: error: STUDY.yaml, --scheduler and --tls-* are for sweep only",
            file=sys.stderr,
        )
        return 2
    if args.duration is not None and args.name != "table5":
        print(f"{prog}: error: --duration is for table5 only", file=sys.stderr)
        return 2
    if args.budget is not None and args.name != "falsify":
        print(f"{prog}: error: --budget is for falsify only", file=sys.stderr)
        return 2
    if args.name in ("scenarios", "robustness", "falsify") and args.seeds is not None:
        print(f"{prog}: note: --seeds is not used by {args.name} (seed 0)", file=sys.stderr)
    try:
        result = experiment(
            args.name,
            robot=args.robot,
            seeds=args.seeds,
            duration=args.duration,
            jobs=args.jobs,
            out=args.out,
            feasibility=not args.no_feasibility,
            budget=args.budget,
        )
    except RobotError as exc:
        print(f"{prog}: error: --robot: {exc.message} [{exc.code.value}]", file=sys.stderr)
        return 2
    except ExperimentInfeasible as exc:
        print_refusal(prog, exc, "choose another --robot or pass --no-feasibility to run it anyway")
        return 1
    except JobError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    for label, problems in result.warnings:
        print_problems(problems, label, warning=True)
    if args.json:
        print_json(result.to_json())
    else:
        print(result.text)
        print(f"({result.seconds:.1f} s wall)")
    where = sys.stderr if args.json else sys.stdout
    print(f"wrote {len(result.paths)} files to {result.out}/", file=where)
    return 0
