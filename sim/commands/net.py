"""``bimanual net FILE [--pnml OUT] [--dot OUT] [--png OUT] [--json]``: verify a Petri net.

FILE is a task file (``.yaml``/``.yml``/``.json``: its composed task net is verified) or an
ISO PNML place/transition net (``.pnml``: verified as it is; without our final marking,
``completes`` and the category checks are ``null``).

Output (see ``docs/cli.md``): the verdict of each check, state and edge counts, the method
(``explicit`` or ``compositional``: the latter for composed nets whose estimated state
space exceeds :data:`EXPLICIT_LIMIT`), the time, and the counterexample (marking and firing
sequence) of every failed check. ``--json`` prints exactly one object on stdout.

Exit code 0 when every applicable check passes, 1 when one fails (or the task file is
invalid: its problems go to stderr), 2 when the file is unreadable or refused (a PNML file
with ``DOCTYPE``/``ENTITY`` declarations or executable ``object``/``declare`` content), its
state space exceeds the cap, or on a usage error. Every output file is written atomically.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from petrinet_bim.compose import task_net
from petrinet_bim.draw import draw_png, write_dot
from petrinet_bim.net import PetriNet
from petrinet_bim.pnml import PnmlError, PnmlRefused, read_pnml, write_pnml
from petrinet_bim.reachability import StateSpaceTooLarge
from petrinet_bim.soundness import SoundnessReport, check_soundness
from spatial_graph.errors import TaskInvalid, TaskUnreadable

__all__ = ["register", "run", "EXPLICIT_LIMIT", "MAX_STATES", "load_net"]

#: Estimated states up to which a composed task net is explored explicitly.
EXPLICIT_LIMIT = 250_000
#: Cap on explicitly explored states (foreign nets).
MAX_STATES = 2_000_000
_TASK_SUFFIXES = (".yaml", ".yml", ".json")


class _Refused(Exception):
    """FILE cannot be verified: exit code 2 with this message."""


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``net`` sub-command."""
    parser = subparsers.add_parser(
        "net",
        help="build or import a Petri net and verify it (safeness, deadlocks, soundness...)",
        description="Verify the Petri net of a task file (its composed task net) or of a "
        "foreign .pnml place/transition net: boundedness, safeness, deadlocks, completion, "
        "dead transitions, invariants and the category properties.",
    )
    parser.add_argument("file", metavar="FILE", help="task file (.yaml/.yml/.json) or .pnml net")
    parser.add_argument("--pnml", metavar="OUT", help="write the net as ISO PNML")
    parser.add_argument("--dot", metavar="OUT", help="write the net as Graphviz DOT text")
    parser.add_argument("--png", metavar="OUT", help="write a PNG drawing of the net")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def load_net(path: str) -> PetriNet:
    """The net of FILE: the composed net of a task file, or an imported PNML net.

    Raises :class:`~spatial_graph.errors.TaskInvalid` for an invalid task file and
    ``_Refused`` for anything unreadable or refused.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == ".pnml":
        try:
            return read_pnml(p)
        except PnmlRefused as exc:
            raise _Refused(str(exc)) from None
        except PnmlError as exc:
            raise _Refused(f"unreadable PNML: {exc}") from None
        except OSError as exc:
            raise _Refused(f"cannot read {path}: {exc.strerror or exc}") from None
    if suffix in _TASK_SUFFIXES:
        from spatial_graph.loader import load_task

        try:
            task = load_task(p)
        except TaskUnreadable as exc:
            raise _Refused(exc.message) from None
        return task_net(task)
    raise _Refused(f"{path}: expected a .yaml, .yml, .json or .pnml file")


def _print_text(file: str, report: SoundnessReport) -> None:
    states = "not explored" if report.states is None else f"{report.states} states"
    edges = "" if report.edges is None else f", {report.edges} edges"
    print(f"{file}: net {report.net!r}, {states}{edges}")
    print(f"  method: {report.method}, {report.seconds * 1000:.1f} ms")
    for c in report.checks:
        verdict = {True: "pass", False: "FAIL", None: "n/a"}[c.holds]
        line = f"  {c.name:<20} {verdict}"
        if c.holds is not True and c.detail:
            line += f"  ({c.detail})" if c.holds is None else f"  {c.detail}"
        print(line)


def run(args: argparse.Namespace) -> int:
    """Run ``bimanual net``; returns the exit code."""
    try:
        net = load_net(args.file)
        report = check_soundness(net, explicit_limit=EXPLICIT_LIMIT, max_states=MAX_STATES)
    except _Refused as exc:
        print(f"bimanual net: {exc}", file=sys.stderr)
        return 2
    except TaskInvalid as exc:
        for problem in exc.problems:
            print(problem.describe(args.file), file=sys.stderr)
        return 1
    except StateSpaceTooLarge as exc:
        print(f"bimanual net: {args.file}: {exc}; not verified", file=sys.stderr)
        return 2
    try:
        if args.pnml:
            write_pnml(net, args.pnml)
        if args.dot:
            write_dot(net, args.dot)
        if args.png:
            draw_png(net, args.png)
    except OSError as exc:
        print(f"bimanual net: cannot write output: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps({"file": args.file, **report.to_json()}))
    else:
        _print_text(args.file, report)
    failed = [c for c in report.checks if c.holds is False]
    return 1 if failed else 0
