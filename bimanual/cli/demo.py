"""``bimanual demo [--out DIR] [--robot R] [--no-feasibility]``: the whole chain on the bundled
rolling-dough task (:func:`bimanual.demo.demo` says what it does), its steps printed.

Exit code 0 when everything validated, verified and both runs completed, 1 otherwise (a
demo task infeasible on the robot included, unless ``--no-feasibility``).
"""

from __future__ import annotations

import argparse
import sys

from bimanual.cli._common import print_problems, progress_bar
from bimanual.cli._robot import add_robot_arguments

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``demo`` sub-command."""
    parser = subparsers.add_parser(
        "demo",
        help="validate, verify and simulate the bundled rolling-dough task; write a report",
        description="Run the whole chain on the bundled rolling-dough task: validate every "
        "bundled task, verify the task net, simulate it on the robot (TALOS by default) with "
        "a push up on the left (leading) wrist while both hands hold the rolling pin (the pin "
        "makes the pair one body: both hands yield together, under the pause threshold, and "
        "the rolling goes on), simulate the same motion without the pin with a push on "
        "the right (following) wrist (the right hand becomes the leader, both pause and "
        "resume; files in DIR/leader-switch/), and write a report with both event logs and "
        "the plots.",
    )
    parser.add_argument("--out", metavar="DIR", default="bimanual-demo", help="report folder")
    add_robot_arguments(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the demo; see :mod:`bimanual.demo`."""
    from bimanual.demo import DEMO_TASK, demo
    from spatial_graph.errors import TaskInvalid

    try:
        with progress_bar(0.0, DEMO_TASK) as _:
            pass
        result = demo(args.out, robot=args.robot, feasibility=not args.no_feasibility, say=print)
    except TaskInvalid as exc:
        print_problems(exc.problems, DEMO_TASK)
        print(
            f"bimanual demo: the bundled task {DEMO_TASK} is invalid or not feasible on "
            f"{args.robot or 'the default robot'}",
            file=sys.stderr,
        )
        return 1
    for r in result.validations:
        print_problems(r.problems, r.file)
    print(f"report written to {result.report.resolve()}")
    return 0 if result.ok else 1
