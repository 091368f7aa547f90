"""``bimanual validate FILE... [--robot R] [--json] [--draw OUT.png]``: check task files
before anything moves.

For every file: the schema, numeric and spatial rules (:mod:`spatial_graph.loader`,
:mod:`spatial_graph.validate`), when those found nothing the temporal soundness check of the
composed Petri net (:func:`petrinet_bim.validation.temporal_problems`), and when that passes
and a robot is named (``--robot``, or the file's ``robot:`` key) the kinematic feasibility
check along the nominal plan (:func:`bimanual.validate` does all of it: codes
``unreachable``, ``too-fast``, ``collision`` (the arms, and the held objects against the
scene's boxes), ``object`` (a resting object out of reach of the hand that takes it) and
``force`` (held weight and squeeze beyond the torque limits), each with the time ``t``).
Without a robot the verdict line says that kinematics were not checked.

Output: one line per problem on stderr naming file, segment (1-based index and name), hand
(and for feasibility problems the time) and code, followed by a sentence; without
``--json`` one verdict line per file on stdout; with ``--json`` stdout holds only the JSON
list ``[{"file", "valid", "robot", "errors": [{"segment", "hand", "code", "message",
"time"}]}]`` (``robot`` null when kinematics were not checked).

Exit code 0 when every file is valid, 1 when some file is invalid (a file that is not valid
YAML/JSON included, code ``schema``), 2 when a file is unreadable or refused as too large,
or on a usage error. Decisions: an unreadable file still gets its JSON entry (``valid``
false, one ``schema`` error with no segment); ``--draw`` needs exactly one FILE and draws
the spatial graph whenever the task could be built, even if it is spatially invalid.
"""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from bimanual.cli._common import print_json, print_problems
from bimanual.cli._robot import add_robot_arguments

if TYPE_CHECKING:
    from bimanual.validation import Validation

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``validate`` sub-command."""
    parser = subparsers.add_parser(
        "validate",
        help="check task files (schema, spatial and temporal consistency)",
        description="Check task files: schema, numbers and their units, spatial types "
        "(Tables II, III), held objects, and the temporal soundness of the composed Petri net.",
    )
    parser.add_argument("files", nargs="+", metavar="FILE", help="task file (.yaml, .yml, .json)")
    parser.add_argument("--json", action="store_true", help="print the verdicts as JSON")
    parser.add_argument(
        "--draw", metavar="OUT.png", help="draw the spatial graph of the (single) FILE"
    )
    add_robot_arguments(parser, gate=False)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Validate every FILE; exit 0 all valid, 1 some invalid, 2 unreadable or usage."""
    from bimanual.validation import validate
    from spatial_graph.errors import BimanualError

    if args.draw is not None and len(args.files) != 1:
        print("bimanual validate: error: --draw takes exactly one FILE", file=sys.stderr)
        return 2
    try:
        results = [validate(path, args.robot) for path in args.files]
    except BimanualError as exc:  # an unreadable or broken robot profile
        print(f"bimanual validate: error: [{exc.code.value}] {exc.message}", file=sys.stderr)
        return 2
    for result in results:
        print_problems(result.problems, result.file)
        if not args.json:
            print(_verdict(result))
    if args.json:
        print_json([r.to_json() for r in results])
    code = 2 if any(r.unreadable for r in results) else 0 if all(r.valid for r in results) else 1
    if args.draw is not None:
        code = max(code, _draw(results[0], args.draw))
    return code


def _verdict(r: Validation) -> str:
    """The verdict line of one file."""
    if r.unreadable:
        return f"{r.file}: unreadable"
    if r.valid and r.task is not None:
        n = len(r.task.segments)
        kin = (
            f", feasible on {r.robot}"
            if r.robot
            else "; kinematics not checked (name a robot with --robot)"
        )
        return f"{r.file}: valid ({n} segment{'s' if n != 1 else ''}{kin})"
    k = len(r.problems)
    return f"{r.file}: invalid ({k} problem{'s' if k != 1 else ''})"


def _draw(result: Validation, out: str) -> int:
    if result.task is None:
        print(f"bimanual validate: cannot draw {result.file}: no task was built", file=sys.stderr)
        return 0
    from spatial_graph.draw import draw_spatial_graph

    try:
        draw_spatial_graph(result.task, out)
    except (OSError, ValueError) as exc:
        print(f"bimanual validate: error: cannot write {out}: {exc}", file=sys.stderr)
        return 2
    return 0
