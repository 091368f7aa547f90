"""``bimanual.infer``: a task proposed from a two-handed demonstration, validated.

The demonstration is the CSV form (``t``, then each hand's ``x y z roll pitch yaw``, with
optional ``left_object`` / ``right_object`` columns) or a
:class:`~spatial_graph.demonstration.Demonstration`. The segments, categories, spatial
types, held objects, confidences, alternatives and evidence come from
:mod:`spatial_graph.infer`; the proposed task document gets the checks of
``bimanual validate`` (spatial, then temporal). :meth:`InferredTask.to_json` is what
``bimanual infer --json`` prints; :meth:`InferredTask.write` writes the task file, only
when it is valid. No simulator is involved.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from decimal import Decimal
from pathlib import Path
from typing import TYPE_CHECKING

from spatial_graph.errors import ErrorCode, Problem, TaskError, TaskInvalid

if TYPE_CHECKING:
    from spatial_graph.demonstration import Demonstration
    from spatial_graph.infer import Inference

__all__ = ["InferredTask", "check_document", "infer", "inference_problems"]


def check_document(doc: dict[str, object]) -> tuple[Problem, ...]:
    """Every problem ``bimanual validate`` would report on a file holding ``doc``."""
    from bimanual.validation import validate
    from spatial_graph.loader import parse_task

    try:
        task = parse_task(doc)
    except TaskInvalid as exc:
        return exc.problems
    return validate(task, feasibility=False).problems


def _is_json(suffix: str) -> bool:
    """Whether a task file with this suffix is JSON (as the loader reads it)."""
    return suffix.lower() == ".json"


#: Bytes a waypoint takes in a written task file, typically (measured on the lift-box
#: task: 96 in YAML, 276 in JSON): how the step that fits is estimated for a task too
#: large to build.
_TYPICAL_WAYPOINT_BYTES = {".yaml": 100, ".json": 280}


def _too_large(size: int, waypoints: int, step: float, suffix: str | None) -> Problem:
    """The problem of a task file over :data:`~spatial_graph.loader.MAX_FILE_BYTES`, with
    the waypoint step that would make it fit (the size grows with the waypoints).

    ``size`` is the file's size, or (``suffix`` given) the least size its waypoints take
    in a file of that form; the step is then estimated from the typical size of a
    waypoint, and may need a second try."""
    from spatial_graph.files import format_size
    from spatial_graph.loader import MAX_FILE_BYTES

    typical = size
    if suffix is not None:
        typical = waypoints * _TYPICAL_WAYPOINT_BYTES[".json" if _is_json(suffix) else ".yaml"]
    # in decimals: a step near the smallest float gives counts no float can hold
    fits = math.ceil(Decimal(step) * typical / (Decimal("0.9") * MAX_FILE_BYTES) * 100) / 100
    mib = Decimal(size) / 1024**2
    amount = f"{_number(mib, 1)} MiB" if mib >= 1 else f"{size / 1024:.1f} KiB"
    return Problem(
        ErrorCode.SCHEMA,
        f"the task file would be {'at least ' if suffix else ''}{amount} ({_number(waypoints)} "
        f"waypoints at a step of {step:g} s), over the {format_size(MAX_FILE_BYTES)} a task "
        f"file may have (bimanual validate refuses it); a waypoint step (--step) of "
        f"{fits:g} s or more {'should fit' if suffix else 'fits'}",
    )


def _number(value: int | Decimal, digits: int = 0) -> str:
    """``value`` with ``digits`` decimals, or in scientific notation beyond 10^15 (a count
    of waypoints at a step of 1e-300 s has 300 digits)."""
    if value >= 10**15:
        return f"{Decimal(value):.3e}"
    return f"{value:.{digits}f}"


def _header(name: str, file: str | None) -> tuple[str, ...]:
    """The comment lines on top of a YAML task file: what it is and where it comes from."""
    source = f" from {Path(file).name}" if file else ""
    return (f"task {name!r} inferred by bimanual infer{source}",)


def _file(
    inference: Inference, name: str, step: float, suffix: str, header: tuple[str, ...]
) -> tuple[dict[str, object] | None, str | None, tuple[str, ...], tuple[Problem, ...]]:
    """The task document, the text of its file (``suffix``: JSON or YAML), the notes and
    the problems ``bimanual validate`` would report on that file, read back from the text.

    A task whose file would exceed :data:`~spatial_graph.loader.MAX_FILE_BYTES` is one
    problem; when even its waypoints alone would (at least
    :data:`~spatial_graph.infer.task_file.MIN_WAYPOINT_BYTES` each), it is not built at all.
    """
    from spatial_graph.infer.task_file import (
        MIN_WAYPOINT_BYTES,
        document_text,
        inferred_document,
        waypoint_count,
    )
    from spatial_graph.loader import MAX_FILE_BYTES, parse_text

    count = waypoint_count(inference, step)
    if count * MIN_WAYPOINT_BYTES > MAX_FILE_BYTES:
        return None, None, (), (_too_large(count * MIN_WAYPOINT_BYTES, count, step, suffix),)
    doc, notes = inferred_document(inference, name=name, step=step)
    text = document_text(doc, suffix, (*header, *notes))
    size = len(text.encode("utf-8"))
    if size > MAX_FILE_BYTES:
        return doc, None, tuple(notes), (_too_large(size, count, step, None),)
    try:  # what validate reads: the file's text, not the document it was made from
        back = parse_text(text, suffix)
    except TaskInvalid as exc:
        return doc, None, tuple(notes), exc.problems
    return doc, text, tuple(notes), check_document(back)  # type: ignore[arg-type]


def inference_problems(
    inference: Inference, name: str = "inferred", step: float = 0.5, suffix: str = ".yaml"
) -> tuple[Problem, ...]:
    """Every problem ``bimanual validate`` (no robot: spatial and temporal checks) would
    report on the task file ``bimanual infer --out`` writes for ``inference``; empty when
    it is valid. The file's text is built and read back, as :func:`infer` does."""
    return _file(inference, name, step, suffix, _header(name, None))[3]


@dataclass(frozen=True)
class InferredTask:
    """What was inferred from one demonstration: ``file`` (the CSV path, ``None`` for a
    value), the ``inference``, the task ``document`` and ``notes`` on what it leaves out,
    the task's ``name``, the ``problems`` ``bimanual validate`` would report on its file
    (empty: valid), and that file's ``text`` in the form ``suffix`` names (JSON for
    ``.json``, else YAML). ``document`` is ``None`` when the file would be far over the
    size limit (the task is not built); ``text`` is ``None`` when the task is invalid."""

    file: str | None
    name: str
    inference: Inference
    document: dict[str, object] | None
    notes: tuple[str, ...]
    problems: tuple[Problem, ...]
    text: str | None = None
    suffix: str = ".yaml"
    step: float = 0.5

    @property
    def valid(self) -> bool:
        """The task file passes ``bimanual validate`` (spatial and temporal checks, the
        size limit of task files)."""
        return not self.problems

    def write(self, path: str | Path) -> Path:
        """Write the task file (YAML, or JSON for a ``.json`` path) atomically; raises
        :class:`~spatial_graph.errors.TaskInvalid` (nothing written) when it is invalid,
        or when its file in the form ``path`` asks for would be (checked again when that
        form is not :attr:`suffix`)."""
        from spatial_graph.files import write_text

        if not self.valid:
            raise TaskInvalid(self.problems)
        out = Path(path)
        text = self.text
        if _is_json(out.suffix) != _is_json(self.suffix):
            _, text, _, problems = _file(
                self.inference, self.name, self.step, out.suffix, _header(self.name, self.file)
            )
            if problems or text is None:
                raise TaskInvalid(problems)
        assert text is not None  # a valid result holds its text
        return write_text(out, text)

    def to_json(self, out: str | Path | None = None) -> dict[str, object]:
        """What ``bimanual infer --json`` prints; ``out`` is the task file written, if any."""
        return {
            "file": self.file,
            **self.inference.to_json(),
            "valid": self.valid,
            "problems": [p.to_json() for p in self.problems],
            "out": None if out is None else str(out),
            "notes": list(self.notes),
        }


def infer(
    demo: Demonstration | str | Path,
    *,
    min_segment_s: float = 0.5,
    prefer: str = "free",
    step: float = 0.5,
    name: str | None = None,
    suffix: str = ".yaml",
) -> InferredTask:
    """Infer a task from ``demo`` (module docs). ``min_segment_s`` [s] is the shortest
    segment kept, ``prefer`` (``free`` or ``coupled``) what an ambiguous segment becomes,
    ``step`` [s] the waypoint spacing of the written task, ``name`` its name (default:
    the file's stem) and ``suffix`` the form of its file (``.json``: JSON, else YAML),
    which is checked as ``bimanual validate`` reads it. Raises
    :class:`~spatial_graph.errors.TaskError` for a demonstration that cannot be read or
    inferred from (the line or row and column, and a code; see
    :class:`~spatial_graph.demonstration.Demonstration` for the limits)."""
    from spatial_graph.demonstration import Demonstration, read_demonstration
    from spatial_graph.infer import infer as infer_segments

    if prefer not in ("free", "coupled"):
        raise TaskError(ErrorCode.CONFIG, f"prefer must be 'free' or 'coupled', got {prefer!r}")
    file = None if isinstance(demo, Demonstration) else str(demo)
    recording = demo if isinstance(demo, Demonstration) else read_demonstration(demo)
    inference = infer_segments(recording, min_segment_s=min_segment_s, prefer=prefer)  # type: ignore[arg-type]
    task_name = name or (Path(file).stem if file else "inferred")
    header = _header(task_name, file)
    doc, text, notes, problems = _file(inference, task_name, step, suffix, header)
    return InferredTask(file, task_name, inference, doc, notes, problems, text, suffix, step)
