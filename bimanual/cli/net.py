"""``bimanual net FILE [--pnml OUT] [--dot OUT] [--png OUT] [--svg OUT] [--segment N] [--json]
[--max-states N] [--check FORMULA]... [--properties FILE.xml|FILE.txt] [--mcc]``: verify a
Petri net, and the properties the user states.

FILE is a task file (``.yaml``/``.yml``/``.json``: its composed task net is verified once
the task passes its spatial checks) or a PNML net from another tool (``.pnml``, or
PIPE's ``.xml``: verified as it is). Dialects read: ISO ``ptnet`` and ``pnmlcoremodel``
(pm4py, ProM), PIPE, the attribute form of TAPAAL's untimed nets; see
:mod:`petrinet_bim.pnml`. A final marking (ours, or pm4py/ProM ``<finalmarkings>``)
enables ``completes``, ``proper_completion`` and the workflow-net verdict ``sound``.

Output: the verdict of each check and the method that gave it (``explicit``,
``reduced`` or ``compositional``), the state and edge counts, the time, the counterexample
(marking and firing sequence) of every failed check, and the reader's warnings (fields in
``docs/cli.md``).
``--check`` (repeatable) and ``--properties`` add properties in the language of
:mod:`petrinet_bim.properties` (CTL, LTL under one ``A``, bounds; a Contest XML or a text
file), checked after those the task file states (``properties``); ``--mcc`` prints the
Contest's answer lines instead of the report.
``--json`` prints exactly one object on stdout, in every case: a net too large to explore
(``states`` null with ``states_lower_bound`` and ``reason``), an invalid task file
(``valid`` false with its ``errors``), an unreadable or refused file, or a property that
does not parse (``error``).

Exit code 0 when every applicable check passes and every property holds; 1 when a check
or a property fails or is not decided (a check that applies, stopped by ``--max-states``
or an unbounded net: never 0), or the task file is invalid (its problems also go to
stderr, one line each); 2 when nothing at all is decided (no check got a verdict and no
property an answer: the cap stopped the exploration before it proved anything), when the
file is unreadable or refused (not a regular file, over the 32 MiB limit, ``DOCTYPE``/
``ENTITY`` declarations, executable ``object``/``declare`` content, a net class we do
not verify), a property does not parse, an output cannot be written (``--pnml`` of a net
whose PNML would exceed what the reader accepts), or on a usage error (``--max-states
0``, ``--mcc`` with ``--json``). With ``--json`` every one of these prints its one object.
Every output file is written atomically.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from bimanual.cli._common import positive_int, print_json, print_problems
from bimanual.cli._net_drawing import add_drawing_arguments
from petrinet_bim.limits import DEFAULT_MAX_STATES

if TYPE_CHECKING:
    from bimanual.nets import NetVerdict

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``net`` sub-command."""
    parser = subparsers.add_parser(
        "net",
        help="build or import a Petri net and verify it (safeness, deadlocks, soundness...)",
        description="Verify the Petri net of a task file (its composed task net) or of a "
        "foreign .pnml place/transition net: boundedness, safeness, deadlocks, completion, "
        "dead transitions, invariants and the category properties.",
    )
    parser.add_argument(
        "file", metavar="FILE", help="task file (.yaml/.yml/.json) or PNML net (.pnml/.xml)"
    )
    parser.add_argument("--pnml", metavar="OUT", help="write the net as ISO PNML")
    parser.add_argument("--dot", metavar="OUT", help="write the net as Graphviz DOT text")
    add_drawing_arguments(parser)  # --png, --svg, --segment (bimanual.cli._net_drawing)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--check",
        action="append",
        default=[],
        metavar="FORMULA",
        help="a property to check (CTL, or LTL under one A; see docs/properties.md), "
        "e.g. 'A G (paused(left, 3) -> F active(left, 3))'; repeatable",
    )
    parser.add_argument(
        "--properties",
        metavar="FILE.xml|FILE.txt",
        help="check the properties of a Model Checking Contest XML file or a text file "
        "(one formula a line, NAME: formula)",
    )
    parser.add_argument(
        "--mcc",
        action="store_true",
        help="print the Contest's answer lines (FORMULA ID TRUE|FALSE TECHNIQUES ...) "
        "instead of the report",
    )
    parser.add_argument(
        "--max-states",
        # read in run(), so that a bad value is a usage error that --json still reports
        # as one object
        default=str(DEFAULT_MAX_STATES),
        metavar="N",
        help=f"explore at most N markings explicitly (default {DEFAULT_MAX_STATES}); past it "
        "the reduced method decides deadlocks and safeness",
    )
    parser.set_defaults(func=run)


def _print_text(verdict: NetVerdict) -> None:
    report, loaded = verdict.report, verdict.loaded
    assert report is not None and loaded is not None  # a verified net
    if report.states is not None:
        size = f"{report.states} states, {report.edges} edges"
    elif report.states_lower_bound is not None:
        size = f"at least {report.states_lower_bound} states"
    else:
        size = "not explored"
    dialect = f" ({loaded.dialect})" if loaded.dialect else ""
    print(f"{verdict.file}: net {report.net!r}{dialect}, {size}")
    if report.reason:
        print(f"  stopped: {report.reason}")
    reduced = (
        "" if report.reduced_states is None else f", reduced search {report.reduced_states} states"
    )
    print(f"  method: {report.method}, {report.seconds * 1000:.1f} ms{reduced}")
    for c in report.checks:
        verdict_word = (
            "UNDECIDED" if c.undecided else {True: "pass", False: "FAIL", None: "n/a"}[c.holds]
        )
        how = report.methods.get(c.name)
        line = f"  {c.name:<20} {verdict_word}"
        if how is not None and how != report.method:
            line += f" [{how}]"
        if c.holds is not True and c.detail:
            line += f"  ({c.detail})" if c.holds is None else f"  {c.detail}"
        print(line)
    open_ = [c.name for c in report.undecided]
    if open_:
        what = "nothing decided" if verdict.decided_nothing else "not decided"
        print(f"  {what}: {', '.join(open_)} (a larger --max-states may decide them)")
    if report.workflow is not None:
        w = report.workflow
        word = {True: "yes", False: "no", None: "n/a"}[w.holds]
        print(f"  {'workflow_net':<20} {word}  ({w.detail})")
    if verdict.properties:
        from petrinet_bim.properties.task import describe_result

        names = loaded.segment_names or ()
        for p in verdict.properties:
            r = p.result
            if r.kind == "bound" and r.value is not None:
                print(f"  property {p.id}: {r.formula} = {r.value}")
                continue
            word = {True: "holds", False: "FAILS", None: "NOT DECIDED"}[r.holds]
            print(f"  property {p.id}: {word}  {r.formula}  [{r.method}]")
            if r.holds is not True:
                print(f"    {describe_result(r, loaded.net, tuple(names))}")


def _usage(args: argparse.Namespace, message: str) -> int:
    """A usage error: one line on stderr, the one JSON object with ``--json``; exit 2."""
    from bimanual.nets import NetRefused

    print(f"bimanual net: error: {message}", file=sys.stderr)
    if args.json:
        print_json(NetRefused(message, "usage").to_json(args.file), one_line=True)
    return 2


def run(args: argparse.Namespace) -> int:
    """Run ``bimanual net``; returns the exit code (:attr:`NetVerdict.exit_code
    <bimanual.nets.NetVerdict.exit_code>` for a verified net)."""
    from bimanual.nets import NetRefused, load_net, read_properties, verify
    from petrinet_bim.properties.syntax import PropertyError

    if args.mcc and args.json:
        return _usage(args, "give --mcc or --json, not both")
    try:
        max_states = positive_int(str(args.max_states))
    except argparse.ArgumentTypeError as exc:
        return _usage(args, f"argument --max-states: {exc}")
    try:
        wanted: list[object] = list(args.check)
        if args.properties is not None:
            loaded = load_net(args.file)
            wanted += read_properties(args.properties, loaded.net)
            verdict = verify(loaded, wanted, max_states=max_states)
            verdict = _with_file(verdict, args.file)
        else:
            verdict = verify(args.file, wanted, max_states=max_states)
    except PropertyError as exc:
        print(f"bimanual net: error: [{exc.code.value}] {exc.message}", file=sys.stderr)
        if args.json:
            refused = NetRefused(exc.message, exc.code.value)
            print_json(refused.to_json(args.file), one_line=True)
        return 2
    except NetRefused as exc:
        print(f"bimanual net: {exc.message}", file=sys.stderr)
        if args.json:
            print_json(exc.to_json(args.file), one_line=True)
        return 2
    if not verdict.valid:
        print_problems(verdict.problems, args.file)
        n = len(verdict.problems)
        print(
            f"bimanual net: {args.file}: TASK INVALID ({n} problem{'s' if n != 1 else ''}): "
            "its net is not verified; fix the task (see bimanual validate)",
            file=sys.stderr,
        )
        if args.json:
            print_json(verdict.to_json(), one_line=True)
        return 1
    try:
        _write_files(args, verdict)
    except (OSError, ValueError) as exc:
        # OSError: the file system; ValueError: a drawing that cannot be made or a PNML
        # file that could not be read back (their messages say why)
        message = f"cannot write output: {exc}" if isinstance(exc, OSError) else str(exc)
        print(f"bimanual net: {message}", file=sys.stderr)
        if args.json:
            out = verdict.to_json()
            out["error"] = {"code": "output", "element": None, "message": message}
            print_json(out, one_line=True)
        return 2
    assert verdict.report is not None  # a valid verdict has its report
    for w in verdict.report.warnings:
        print(f"bimanual net: {args.file}: warning: {w}", file=sys.stderr)
    if args.json:
        print_json(verdict.to_json(), one_line=True)
    elif args.mcc:
        from petrinet_bim.properties.mcc import mcc_lines

        for line in mcc_lines([(p.id, p.result) for p in verdict.properties]):
            print(line)
    else:
        _print_text(verdict)
    return verdict.exit_code


def _with_file(verdict: NetVerdict, file: str) -> NetVerdict:
    from dataclasses import replace

    return replace(verdict, file=file)


def _write_files(args: argparse.Namespace, verdict: NetVerdict) -> None:
    """``--pnml``, ``--dot``, ``--png`` and ``--svg``, each written atomically."""
    from petrinet_bim.draw import write_dot
    from petrinet_bim.pnml import write_pnml

    assert verdict.loaded is not None
    net = verdict.loaded.net
    drawings = [(p, s) for p, s in ((args.png, ".png"), (args.svg, ".svg")) if p]
    segment = None if args.segment is None else args.segment - 1
    for path, suffix in drawings:  # refuse a bad drawing before writing anything
        if Path(path).suffix.lower() != suffix:
            raise ValueError(f"{path}: the --{suffix[1:]} output must end in {suffix}")
        verdict.check_drawing(path, segment)
    if args.pnml:
        write_pnml(net, args.pnml)
    if args.dot:
        write_dot(net, args.dot)
    for path, _ in drawings:
        verdict.draw(path, segment)
