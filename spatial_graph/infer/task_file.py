"""Writing an inference as a task file, with ``objects`` and ``hold`` where the format has them.

The task format gains held objects (a top-level ``objects`` list and a per-segment ``hold``
mapping) in a later version of this toolkit; :func:`format_accepts_objects` asks the task
schema itself at run time, so the same code writes the keys exactly when the installed
format reads them. A demonstration names the objects but not their shape, mass or strength:
the written entries carry an estimate of the size (for an object in both hands: half the
hands' distance) and stated default mass and force limit, marked in the file's header so a
person checks them.

Examples
--------
>>> isinstance(format_accepts_objects(), bool)
True
"""

from __future__ import annotations

import json
import math
from decimal import Decimal

import numpy as np
import yaml

from spatial_graph.demonstration import task_document
from spatial_graph.errors import TaskError
from spatial_graph.infer.core import Inference
from spatial_graph.loader import parse_task
from spatial_graph.vocabulary import Hand

__all__ = [
    "DEFAULT_OBJECT_MASS_KG",
    "DEFAULT_OBJECT_MAX_FORCE_N",
    "MIN_WAYPOINT_BYTES",
    "waypoint_count",
    "format_accepts_objects",
    "object_entries",
    "inferred_document",
    "document_text",
]

#: Mass written for an object the demonstration only names [kg].
DEFAULT_OBJECT_MASS_KG = 0.5
#: Internal-force limit written for an object the demonstration only names [N].
DEFAULT_OBJECT_MAX_FORCE_N = 40.0
_SINGLE_HALF_EXTENT_M = 0.03  # [m] an object in one hand: a 6 cm cube
#: Fewest bytes a waypoint takes in a written task file (``- t: 1.0``, a position and a
#: quaternion, indented, in YAML; JSON takes more): how a task too large to write is
#: recognised before it is built.
MIN_WAYPOINT_BYTES = 70


def waypoint_count(inference: Inference, step: float = 0.5) -> int:
    """At least how many waypoints the task of ``inference`` has with waypoints every
    ``step`` seconds (see :func:`~spatial_graph.demonstration.task_from_demonstration`),
    without building it: each hand that acts in a segment gets one per ``step`` and one at
    its end (at most one more than counted here)."""
    from spatial_graph.vocabulary import SpatialType

    if not (isinstance(step, int | float) and math.isfinite(step) and step > 0):
        return 0  # the task's own check names the bad step
    idle = (SpatialType.UNSPECIFIED, SpatialType.UNSPECIFIED)
    count = 0
    for seg in inference.segments:
        span = seg.end_s - seg.start_s
        steps = span / step
        if not math.isfinite(steps):  # a step near the smallest float: count in decimals
            steps = Decimal(span) / Decimal(step)
        per_hand = max(1, int(steps))  # never more than it gets
        count += per_hand * sum(1 for types in (seg.left, seg.right) if tuple(types) != idle)
    return count


def format_accepts_objects() -> bool:
    """Whether the task schema of this installation has ``objects`` and per-segment ``hold``."""
    from spatial_graph import schema

    task_file = getattr(schema, "TaskFile", None)
    segment = getattr(schema, "SegmentSpec", None)
    if task_file is None or segment is None:
        return False
    return "objects" in task_file.model_fields and "hold" in segment.model_fields


def object_entries(inference: Inference) -> list[dict[str, object]]:
    """One ``objects`` entry per object a segment holds, in order of first use: a box whose
    half-extents come from the grasp (see the module docstring), default mass and limit."""
    demo = inference.demonstration
    if demo.objects is None:
        return []
    names: list[str] = []
    for seg in inference.segments:
        for hand in (Hand.LEFT, Hand.RIGHT):
            name = seg.hold.get(hand)
            if name is not None and name not in names:
                names.append(name)
    out = []
    for name in names:
        both = np.array(
            [
                a == name and b == name
                for a, b in zip(demo.objects[Hand.LEFT], demo.objects[Hand.RIGHT], strict=True)
            ]
        )
        if both.any():
            d = np.linalg.norm(demo.left[both, :3] - demo.right[both, :3], axis=1)
            half = [_SINGLE_HALF_EXTENT_M, round(float(np.median(d)) / 2, 4), _SINGLE_HALF_EXTENT_M]
        else:
            half = [_SINGLE_HALF_EXTENT_M] * 3
        out.append(
            {
                "name": name,
                "shape": "box",
                "size": half,
                "mass": DEFAULT_OBJECT_MASS_KG,
                "max_force": DEFAULT_OBJECT_MAX_FORCE_N,
            }
        )
    return out


def inferred_document(
    inference: Inference, name: str = "inferred", step: float = 0.5, digits: int = 6
) -> tuple[dict[str, object], tuple[str, ...]]:
    """The task document of ``inference`` and notes on what was left out.

    ``objects`` and each segment's ``hold`` are added when the recording names objects and
    :func:`format_accepts_objects`; if the format then refuses the document, they are
    dropped again and a note says why.
    """
    task = inference.task(name, step)
    doc = task_document(task, digits)
    notes: list[str] = [r.note() for r in inference.releases]
    held = any(v is not None for seg in inference.segments for v in seg.hold.values())
    if not held:
        return doc, tuple(notes)
    if not format_accepts_objects():
        notes.append("objects and hold not written: this version of the task format has no objects")
        return doc, tuple(notes)
    with_objects: dict[str, object] = {}
    for key, value in doc.items():
        if key == "objects":  # a format whose tasks carry objects: written below
            continue
        if key == "segments":
            with_objects["objects"] = doc.get("objects") or object_entries(inference)
            segments = []
            for seg_doc, seg in zip(value, inference.segments, strict=True):  # type: ignore[call-overload]
                hold = {h.value: n for h, n in seg.hold.items() if n is not None}
                segments.append({**seg_doc, "hold": hold} if hold else seg_doc)
            with_objects["segments"] = segments
        else:
            with_objects[key] = value
    try:
        parse_task(with_objects)
    except TaskError as exc:
        notes.append(f"objects and hold not written: the task format refused them ({exc.message})")
        return doc, tuple(notes)
    notes.append(
        "objects: shape and size estimated from the grasp, mass "
        f"{DEFAULT_OBJECT_MASS_KG:g} kg and max_force {DEFAULT_OBJECT_MAX_FORCE_N:g} N assumed: "
        "check them"
    )
    return with_objects, tuple(notes)


def document_text(
    doc: dict[str, object], suffix: str = ".yaml", header: tuple[str, ...] = ()
) -> str:
    """The text of a task file holding ``doc``: JSON for a ``.json`` suffix (any case, as
    the loader reads it), else YAML with ``header`` lines as comments on top (a line break
    inside one becomes a space, so no header line leaks out of its comment)."""
    if suffix.lower() == ".json":  # as the loader reads it
        return json.dumps(doc, indent=2, allow_nan=False) + "\n"
    # a header line is one comment line, whatever a name it quotes holds
    lines = "".join(f"# {' '.join(line.splitlines())}\n" for line in header)
    return lines + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=100)
