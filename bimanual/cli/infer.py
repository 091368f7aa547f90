"""``bimanual infer DEMO.csv [--out TASK.yaml] [--json] [--min-segment S] [--prefer free|coupled]``.

Reads a demonstration (the CSV form of :mod:`spatial_graph.demonstration`, optionally with
``left_object`` / ``right_object`` columns), proposes segments with their categories,
spatial types, grounding or sync, held objects, confidence, alternatives and evidence
(:func:`bimanual.infer`), builds the task, and runs the checks of ``bimanual validate``
on it (spatial, then temporal). ``--out`` writes the task file (atomically, and only when
it is valid).

Output: a table of the segments on stdout and the verdict; with ``--json`` stdout holds only
``{"file", "segments": [...], "objects_given", "prefer", "valid", "problems": [...],
"out", "notes"}`` (strict JSON: never NaN or infinity). Exit code 0 when the task is valid
(and written), 1 when it is not (a problem ``bimanual validate`` would report on the file it
would write, a file over the 4 MiB of a task file included: nothing is written), 2 on bad
input (a demonstration that cannot be read, is refused by its limits and plausibility checks
(:class:`~spatial_graph.demonstration.Demonstration`) or cannot be inferred from: one line
naming the file, line and column and a code) or a usage error.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from bimanual.cli._common import print_json, print_problems
from spatial_graph.vocabulary import Hand

if TYPE_CHECKING:
    from spatial_graph.infer import Inference
    from spatial_graph.infer.decision import InferredSegment

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``infer`` sub-command."""
    parser = subparsers.add_parser(
        "infer",
        help="infer segments, categories and spatial types from a demonstration CSV",
        description="Cut a two-handed demonstration into segments and propose each one's "
        "category, spatial types and held objects, with confidences, alternatives and the "
        "evidence; the task is validated and can be written with --out.",
    )
    parser.add_argument("demo", metavar="DEMO.csv", help="demonstration CSV")
    parser.add_argument("--out", metavar="TASK.yaml", help="write the task file (.yaml or .json)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument(
        "--min-segment",
        type=float,
        default=0.5,
        metavar="SECONDS",
        help="shortest segment kept [s] (default 0.5)",
    )
    parser.add_argument(
        "--prefer",
        choices=("free", "coupled"),
        default="free",
        help="what an ambiguous segment becomes: the least coupled category (free, default) "
        "or the most coupled one (coupled)",
    )
    parser.add_argument(
        "--step", type=float, default=0.5, metavar="SECONDS", help="waypoint spacing [s]"
    )
    parser.add_argument("--name", help="task name (default: the file's stem)")
    parser.set_defaults(func=run)


def _types(pair: tuple[object, object]) -> str:
    return f"({pair[0].value}, {pair[1].value})"  # type: ignore[attr-defined]


def _line(k: int, seg: InferredSegment) -> str:
    extra = ""
    if seg.grounding is not None:
        extra = f" [{seg.grounding.value}]"
    elif seg.sync is not None:
        extra = f" [sync {seg.sync.value}]"
    hold = ""
    if any(v is not None for v in seg.hold.values()):
        hold = f"  hold {seg.hold.get(Hand.LEFT) or '-'}/{seg.hold.get(Hand.RIGHT) or '-'}"
    mark = "?" if seg.ambiguous else " "
    text = (
        f"{k:3d}  {seg.start_s:6.2f}-{seg.end_s:6.2f} s  {seg.category.value + extra:24s} "
        f"{seg.confidence:4.2f}{mark} left {_types(seg.left)} right {_types(seg.right)}{hold}"
    )
    if seg.ambiguous:
        # the readings, kinematic best first, why they tie and what chose: a chosen
        # category with a low confidence is never left unexplained
        text += f"\n       ambiguous: {seg.evidence.get('ambiguity')}"
    elif seg.alternatives:
        alts = ", ".join(f"{c.value} {p:.2f}" for c, p in seg.alternatives[:3])
        text += f"\n       alternatives: {alts}"
    for key in ("release", "shared_hold"):
        if key in seg.evidence:
            text += f"\n       {key.replace('_', ' ')}: {seg.evidence[key]}"
    e = seg.evidence
    rel = e["relative_pose_variation"]
    text += (
        f"\n       speed left {e['left_speed_mps']:.3f} right {e['right_speed_mps']:.3f} m/s, "
        f"coupling {e['coupling_speed_mps']:.3f} m/s, relative pose varies "
        f"{rel['position_mm']:.1f} mm / {rel['angle_deg']:.1f} deg, "  # type: ignore[index]
        f"hands end {e['end_gap_m']:.2f} m apart"
    )
    return text


def _report(path: str, inference: Inference) -> None:
    n = len(inference.segments)
    given = "objects given" if inference.objects_given else "no objects in the recording"
    print(f"{path}: {n} segment{'s' if n != 1 else ''} ({given}, prefer {inference.prefer})")
    print("  #   time                  category                 conf   spatial types")
    for k, seg in enumerate(inference.segments, 1):
        print(_line(k, seg))


def run(args: argparse.Namespace) -> int:
    """Infer, validate and (with ``--out``) write; the exit code of the module docstring."""
    from pathlib import Path

    from bimanual.inference import infer

    result = infer(
        args.demo, min_segment_s=args.min_segment, prefer=args.prefer, step=args.step,
        name=args.name, suffix=Path(args.out).suffix if args.out is not None else ".yaml",
    )  # fmt: skip
    written = result.write(args.out) if args.out is not None and result.valid else None
    print_problems(result.problems, args.out or result.name)
    if args.json:
        print_json(result.to_json(out=written))
    else:
        _report(args.demo, result.inference)
        if any(seg.ambiguous for seg in result.inference.segments):
            print("? ambiguous: the kinematics fit the readings listed below it (see docs)")
        for note in result.notes:
            print(f"note: {note}")
        verdict = (
            "valid (spatial and temporal checks)"
            if result.valid
            else f"invalid ({len(result.problems)} problems)"
        )
        print(f"task: {verdict}")
        if written:
            print(f"wrote {written}")
        elif args.out is not None:
            print(f"not written: {args.out} (the task is invalid)")
    return 0 if result.valid else 1
