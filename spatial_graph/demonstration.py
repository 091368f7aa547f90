"""From a demonstrated pair of hand trajectories to a task (file).

A *demonstration* is a time series of both hands' global poses (world = robot base frame,
metres and radians), as recorded by motion capture or kinesthetic teaching. Cutting it into
segments and labelling each with a taxonomy category gives a :class:`~spatial_graph.model.Task`:

* the start poses are the first sample (or the ``start`` given);
* segment ``k`` spans ``(t_end[k-1], t_end[k]]`` of the demonstration (the first one starts at
  the first sample), so its ``duration`` is ``t_end[k] - t_end[k-1]``;
* each acting hand gets waypoints every ``step`` seconds of the segment plus one at its end,
  interpolated from the samples (positions linearly, orientations by slerp);
* the spatial types come from the category's Table II defaults
  (:data:`~spatial_graph.vocabulary.DEFAULT_TYPES`) unless given; ``loosely`` has no
  defaults, so both hands' types must be given; a hand that is ``(unspecified, unspecified)``
  carries no waypoints;
* a ``sym`` segment gets the default grounding ``leader-switch``, a ``loosely`` one the sync
  mode ``none``, unless given.

The task is built, not validated: check it with :func:`spatial_graph.validate.spatial_problems`
or :func:`petrinet_bim.validation.validate_task` (a wrongly chosen category is a
``category-mismatch`` there). Bad input raises :class:`~spatial_graph.errors.TaskError`
with a code (``schema`` for the shape, ``numeric`` for numbers), and the segment (1-based)
and hand where they apply.

The CSV form (:func:`read_demonstration`) has a header row with the columns of
:data:`CSV_COLUMNS`: ``t`` [s], then ``left_x left_y left_z`` [m] ``left_roll left_pitch
left_yaw`` [rad, XYZ extrinsic], then the same for ``right``. Two optional columns,
:data:`OBJECT_COLUMNS` (``left_object``, ``right_object``), name the object each hand holds
at each sample (an empty field for nothing); they end up in :attr:`Demonstration.objects`.

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0.0, 2.0, 21)
>>> left = np.column_stack([0.40 + 0.05 * t / 2, np.full_like(t, 0.22), np.full_like(t, 0.10),
...                         np.zeros((21, 3))])
>>> right = left * [1, -1, 1, 1, 1, 1]
>>> demo = Demonstration(t, left, right)
>>> task = task_from_demonstration(demo, [(1.0, "uni_l"), (2.0, "uncoord_bi")], name="reach")
>>> [(s.category.value, s.duration) for s in task.segments]
[('uni_l', 1.0), ('uncoord_bi', 1.0)]
>>> [w.t for w in task.segments[0].left.waypoints], task.segments[0].right.waypoints
([0.5, 1.0], ())
>>> task.segments[1].left.waypoints[-1].pose.position
(0.45, 0.22, 0.1)
>>> try:
...     Demonstration(t[::-1], left, right)
... except TaskError as err:
...     print(err.code.value, "|", err.message)
numeric | row 2 (t=1.9 s): demonstration times must increase strictly, and row 1 has t=2
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from spatial_graph.errors import ErrorCode, TaskError
from spatial_graph.files import InputRefused, read_bounded_text, write_atomic
from spatial_graph.loader import dump_task
from spatial_graph.model import (
    HandSpec,
    Pose,
    Segment,
    Task,
    Thresholds,
    Waypoint,
    quat_to_matrix,
    rpy_to_quat,
)
from spatial_graph.units import MAX_POSITION_M
from spatial_graph.vocabulary import (
    DEFAULT_TYPES,
    Category,
    Grounding,
    Hand,
    SpatialType,
    Sync,
)

__all__ = [
    "CSV_COLUMNS",
    "JUMP_ALLOWANCE_M",
    "MAX_DEMONSTRATION_BYTES",
    "MAX_DEMONSTRATION_S",
    "MAX_HAND_SPEED_MPS",
    "MAX_HAND_TURN_RADPS",
    "MAX_SAMPLES",
    "OBJECT_COLUMNS",
    "TURN_ALLOWANCE_RAD",
    "Demonstration",
    "SegmentCut",
    "read_demonstration",
    "task_from_demonstration",
    "task_document",
    "write_task",
]

_POSE_FIELDS = ("x", "y", "z", "roll", "pitch", "yaw")
#: Columns of a demonstration CSV, in order.
CSV_COLUMNS: tuple[str, ...] = (
    "t",
    *(f"left_{f}" for f in _POSE_FIELDS),
    *(f"right_{f}" for f in _POSE_FIELDS),
)
#: Optional columns of a demonstration CSV: what each hand holds (empty: nothing).
OBJECT_COLUMNS: tuple[str, ...] = ("left_object", "right_object")
_HANDS = (Hand.LEFT, Hand.RIGHT)
_TIME_EPS = 1e-9  # [s] waypoint times closer than this to the segment end are merged into it

#: The finest waypoint spacing [s] a task is cut with: 10 ms, finer than any demonstration
#: needs, and a bound on the waypoints (and time) a tiny ``step`` would ask for.
MIN_STEP_S = 0.01


def _numeric(message: str, hand: Hand | None = None, segment: int | None = None) -> TaskError:
    return TaskError(ErrorCode.NUMERIC, message, segment=segment, hand=hand)


def _schema(message: str, hand: Hand | None = None, segment: int | None = None) -> TaskError:
    return TaskError(ErrorCode.SCHEMA, message, segment=segment, hand=hand)


#: Largest demonstration file read [bytes]: 160 MiB, room for :data:`MAX_SAMPLES` rows of
#: about 230 bytes (13 numbers at full precision and two object names). Counted while
#: reading, whatever the file system reports.
MAX_DEMONSTRATION_BYTES = 160 * 1024 * 1024
#: Most samples a demonstration may have: 720,000, twelve minutes at 1 kHz (an hour at
#: 200 Hz). Inference at this size took 0.78 GB of memory (resident) and 100-140 s.
MAX_SAMPLES = 720_000
#: Longest demonstration [s]: an hour, the longest task a simulation runs
#: (``sim.runner.MAX_SIMULATED_S``), so every task made from a demonstration can be run.
MAX_DEMONSTRATION_S = 3600.0
#: Fastest plausible hand [m/s]: a sample that moves faster than this from the one before
#: (plus :data:`JUMP_ALLOWANCE_M` of tracker noise) is a tracking glitch, not a motion.
MAX_HAND_SPEED_MPS = 10.0
#: Tracker noise allowed on top of :data:`MAX_HAND_SPEED_MPS` between two samples [m].
JUMP_ALLOWANCE_M = 0.005
#: Fastest plausible turn of a hand [rad/s]: about five turns a second.
MAX_HAND_TURN_RADPS = 30.0
#: Tracker noise allowed on top of :data:`MAX_HAND_TURN_RADPS` between two samples [rad].
TURN_ALLOWANCE_RAD = 0.05


def _num(value: float) -> str:
    """A number as a person reads it: 3 significant digits, from 100 to a million in whole
    units (0.447, 467, 1000, 1e+10)."""
    if value == 0:
        return "0"
    if 100 <= abs(value) < 1e6:
        return f"{value:.0f}"
    return f"{value:.3g}"


def _vector(values: Sequence[float]) -> str:
    return "[" + ", ".join(_num(float(v)) for v in values) + "]"


class _Rows:
    """How to name sample ``i`` in a message: by the line of the file it came from (with
    the file's name) or, for arrays, by its 1-based row."""

    def __init__(self, t: np.ndarray, source: str | None, lines: Sequence[int] | None) -> None:
        self.t, self.source, self.lines = t, source, lines

    def prefix(self) -> str:
        return f"demonstration {self.source}: " if self.source else ""

    def name(self, i: int) -> str:
        return f"line {self.lines[i]}" if self.lines is not None else f"row {i + 1}"

    def at(self, i: int) -> str:
        """``demonstration d.csv, line 42 (t=1.64 s)`` or ``row 41 (t=1.64 s)``."""
        where = self.name(i)
        if self.source:
            where = f"demonstration {self.source}, {where}"
        t = float(self.t[i]) if i < len(self.t) else math.nan
        return f"{where} (t={t:g} s)" if math.isfinite(t) else where

    @staticmethod
    def more(count: int) -> str:
        """`` (and 3 more lines like it)`` for ``count`` offending samples in all."""
        return f" (and {count - 1} more like it)" if count > 1 else ""


def _first(mask: np.ndarray) -> tuple[int, int] | None:
    """The first index where ``mask`` holds and how many do, or ``None``."""
    hits = np.flatnonzero(mask)
    return (int(hits[0]), len(hits)) if len(hits) else None


def _check_positions(hand: Hand, a: np.ndarray, rows: _Rows) -> None:
    """A hand farther than :data:`~spatial_graph.units.MAX_POSITION_M` from the robot's
    base (code ``units``): the robot's hands work within about a metre of it."""
    with np.errstate(over="ignore", invalid="ignore"):
        scale = np.max(np.abs(a[:, :3]), axis=1)
        # the norm without overflow: largest coordinate times the norm of the scaled vector
        safe = np.where(scale > 0, scale, 1.0)
        distance = scale * np.linalg.norm(a[:, :3] / safe[:, None], axis=1)
    found = _first(distance > MAX_POSITION_M)
    if found is None:
        return
    i, count = found
    p = a[i, :3]
    col = f"{hand.value}_{_POSE_FIELDS[int(np.argmax(np.abs(p)))]}"
    d = float(distance[i])
    far = f"{_num(d)} m" if math.isfinite(d) else "more than 1e308 m"
    text = (
        f"{rows.at(i)}: {col} is {_num(float(p[int(np.argmax(np.abs(p)))]))}: the "
        f"{hand.value} hand at {_vector(p)} is {far} from the robot's base, farther than "
        f"any arm reaches ({_num(MAX_POSITION_M)} m); positions are in metres in the "
        "robot's base frame"
    )
    if 2 * count < len(a):  # a few samples: not a unit, a tracker that lost the hand
        text += f"; {count} of {len(a)} samples are that far: a tracking glitch?"
        count = 1
    else:
        for unit, factor in (("centimetres", 1e-2), ("millimetres", 1e-3)):
            if unit == "centimetres" and d * factor > 1.5:
                continue  # beyond an arm's reach in cm: mm is the better guess
            if d * factor <= MAX_POSITION_M:
                text += f", so this looks like {unit} ({_vector(p * factor)} m)"
                break
    raise TaskError(ErrorCode.UNITS, text + rows.more(count), hand=hand)


def _check_angles(hand: Hand, a: np.ndarray, rows: _Rows) -> None:
    """An angle beyond 2 pi (code ``units``): probably degrees."""
    found = _first(np.any(np.abs(a[:, 3:]) > 2 * math.pi, axis=1))
    if found is None:
        return
    i, count = found
    j = int(np.argmax(np.abs(a[i, 3:])))
    value = float(a[i, 3 + j])
    raise TaskError(
        ErrorCode.UNITS,
        f"{rows.at(i)}: {hand.value}_{_POSE_FIELDS[3 + j]} is {_num(value)}, beyond 2 pi; "
        f"angles are in radians (within [-pi, pi] is enough), so this looks like degrees "
        f"({_num(math.radians(value))} rad){rows.more(count)}",
        hand=hand,
    )


def _check_jumps(hand: Hand, a: np.ndarray, quats: np.ndarray, rows: _Rows) -> None:
    """A move or turn between consecutive samples that no hand makes (code ``numeric``):
    faster than :data:`MAX_HAND_SPEED_MPS` (or :data:`MAX_HAND_TURN_RADPS`) plus the
    allowance for tracker noise, as a tracker that jumps to another marker leaves it."""
    dt = np.diff(rows.t)
    step = np.linalg.norm(np.diff(a[:, :3], axis=0), axis=1)
    found = _first(step > MAX_HAND_SPEED_MPS * dt + JUMP_ALLOWANCE_M)
    if found is not None:
        k, count = found
        delta = a[k + 1, :3] - a[k, :3]
        j = int(np.argmax(np.abs(delta)))
        col = f"{hand.value}_{_POSE_FIELDS[j]}"
        raise TaskError(
            ErrorCode.NUMERIC,
            f"{rows.at(k + 1)}: the {hand.value} hand moves {_num(float(step[k]))} m since "
            f"{rows.name(k)} ({_num(float(dt[k]))} s before), {_num(float(step[k] / dt[k]))} "
            f"m/s; no hand moves faster than {_num(MAX_HAND_SPEED_MPS)} m/s, so this is a "
            f"tracking glitch ({col} goes from {_num(float(a[k, j]))} to "
            f"{_num(float(a[k + 1, j]))}){rows.more(count)}",
            hand=hand,
        )
    dots = np.abs(np.einsum("ij,ij->i", quats[1:], quats[:-1]))
    turn = 2.0 * np.arccos(np.clip(dots, 0.0, 1.0))
    found = _first(turn > MAX_HAND_TURN_RADPS * dt + TURN_ALLOWANCE_RAD)
    if found is not None:
        k, count = found
        delta = a[k + 1, 3:] - a[k, 3:]
        j = 3 + int(np.argmax(np.abs(delta)))
        col = f"{hand.value}_{_POSE_FIELDS[j]}"
        raise TaskError(
            ErrorCode.NUMERIC,
            f"{rows.at(k + 1)}: the {hand.value} hand turns {_num(math.degrees(turn[k]))} deg "
            f"since {rows.name(k)} ({_num(float(dt[k]))} s before), "
            f"{_num(float(turn[k] / dt[k]))} rad/s; no hand turns faster than "
            f"{_num(MAX_HAND_TURN_RADPS)} rad/s, so this is a tracking glitch ({col} goes "
            f"from {_num(float(a[k, j]))} to {_num(float(a[k + 1, j]))}){rows.more(count)}",
            hand=hand,
        )


@dataclass(frozen=True, eq=False)
class Demonstration:
    """Both hands' demonstrated global poses over time.

    ``t`` (N,) [s], strictly increasing; ``left`` and ``right`` (N, 6): x, y, z [m], roll,
    pitch, yaw [rad] (XYZ extrinsic) of each hand's tool centre point in the world frame.
    ``objects`` optionally names what each hand holds at each sample: ``{Hand: (N,) tuple
    of names, None for nothing}``, ``None`` when the recording does not say (a hand left
    out of the mapping holds nothing). ``source`` names the file the samples come from and
    ``lines`` the 1-based line of each sample in it, so that a message names the line
    (``None``: a message names the 1-based row).

    The constructor copies and checks its inputs, and raises :class:`TaskError`:

    * ``schema``: shapes; fewer than 2 or more than :data:`MAX_SAMPLES` samples;
    * ``numeric``: non-finite values; times that do not increase; a span longer than
      :data:`MAX_DEMONSTRATION_S`; a move faster than :data:`MAX_HAND_SPEED_MPS` or a
      turn faster than :data:`MAX_HAND_TURN_RADPS` between consecutive samples;
    * ``units``: a hand farther than :data:`~spatial_graph.units.MAX_POSITION_M` from the
      robot's base, or an angle beyond 2 pi (the plausibility checks task files get).

    A message names the sample (line or row, and time), the column and the value.
    """

    t: np.ndarray
    left: np.ndarray
    right: np.ndarray
    objects: Mapping[Hand, Sequence[str | None]] | None = None
    source: str | None = None
    lines: Sequence[int] | None = field(default=None, repr=False)
    _quats: dict[Hand, np.ndarray] = field(default=None, repr=False)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        t = np.array(self.t, dtype=float)
        lines = None if self.lines is None else tuple(int(v) for v in self.lines)
        rows = _Rows(t, self.source, lines)
        if t.ndim != 1 or len(t) < 2:
            got = "no samples" if t.size == 0 else f"shape {t.shape}"
            raise _schema(
                f"{rows.prefix()}demonstration times must be a 1-D array of >= 2 samples, got {got}"
            )
        if len(t) > MAX_SAMPLES:
            raise _schema(
                f"{rows.prefix()}{len(t)} samples, more than the {MAX_SAMPLES} a "
                "demonstration may have; resample it to a lower rate"
            )
        if lines is not None and len(lines) != len(t):
            raise _schema(f"lines must give one line per sample: {len(t)}, got {len(lines)}")
        arrays: dict[Hand, np.ndarray] = {}
        for hand in _HANDS:
            a = np.array(getattr(self, hand.value), dtype=float)
            if a.shape != (len(t), 6):
                raise _schema(
                    f"{rows.prefix()}{hand.value} poses must have shape ({len(t)}, 6) "
                    f"(x, y, z, roll, pitch, yaw per sample), got {a.shape}",
                    hand,
                )
            found = _first(~np.all(np.isfinite(a), axis=1))
            if found is not None:
                row, count = found
                col = int(np.flatnonzero(~np.isfinite(a[row]))[0])
                raise _numeric(
                    f"{rows.at(row)}: {hand.value}_{_POSE_FIELDS[col]} is not finite "
                    f"({a[row, col]}){rows.more(count)}",
                    hand,
                )
            arrays[hand] = a
        found = _first(~np.isfinite(t))
        if found is not None:
            row, _ = found
            raise _numeric(f"{rows.at(row)}: the time t is not finite ({t[row]})")
        with np.errstate(over="ignore", invalid="ignore"):
            steps = np.diff(t)
        if np.any(~(steps > 0)):
            row = int(np.flatnonzero(~(steps > 0))[0]) + 1
            raise _numeric(
                f"{rows.at(row)}: demonstration times must increase strictly, and "
                f"{rows.name(row - 1)} has t={t[row - 1]:g}"
            )
        span = float(t[-1]) - float(t[0])
        if not span <= MAX_DEMONSTRATION_S:
            last = int(np.flatnonzero(t - t[0] > MAX_DEMONSTRATION_S)[0])
            raise _numeric(_too_long(rows, last, float(t[0])))
        for hand, a in arrays.items():
            _check_positions(hand, a, rows)
            _check_angles(hand, a, rows)
        if self.objects is not None:
            held: dict[Hand, tuple[str | None, ...]] = {}
            for hand in _HANDS:
                names = tuple(
                    (str(n).strip() or None) if n is not None else None
                    for n in self.objects.get(hand, (None,) * len(t))
                )
                if len(names) != len(t):
                    raise _schema(
                        f"{hand.value} objects must name one object (or None) per sample: "
                        f"{len(t)} expected, got {len(names)}",
                        hand,
                    )
                held[hand] = names
            object.__setattr__(self, "objects", held)
        quats = {}
        for hand, a in arrays.items():
            q = np.array([rpy_to_quat(r) for r in a[:, 3:]])
            # one hemisphere along the series, so slerp takes the short way
            for i in range(1, len(q)):
                if q[i] @ q[i - 1] < 0:
                    q[i] = -q[i]
            _check_jumps(hand, a, q, rows)
            quats[hand] = q
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "left", arrays[Hand.LEFT])
        object.__setattr__(self, "right", arrays[Hand.RIGHT])
        object.__setattr__(self, "lines", lines)
        object.__setattr__(self, "_quats", quats)

    @property
    def start_time(self) -> float:
        """Time of the first sample [s]."""
        return float(self.t[0])

    @property
    def end_time(self) -> float:
        """Time of the last sample [s]."""
        return float(self.t[-1])

    def pose(self, hand: Hand, time: float) -> Pose:
        """The pose of ``hand`` at ``time`` [s], interpolated between samples.

        Positions are interpolated linearly, orientations by slerp. ``time`` must lie within
        the demonstration (``numeric`` error otherwise).
        """
        if not (self.start_time - _TIME_EPS <= time <= self.end_time + _TIME_EPS):
            raise _numeric(
                f"time {time:g} s is outside the demonstration "
                f"[{self.start_time:g}, {self.end_time:g}] s",
                hand,
            )
        a = self.left if hand is Hand.LEFT else self.right
        i = int(np.clip(np.searchsorted(self.t, time, side="right") - 1, 0, len(self.t) - 2))
        u = float(np.clip((time - self.t[i]) / (self.t[i + 1] - self.t[i]), 0.0, 1.0))
        position = (1.0 - u) * a[i, :3] + u * a[i + 1, :3]
        q = _slerp(self._quats[hand][i], self._quats[hand][i + 1], u)
        m = np.eye(4)
        m[:3, :3] = quat_to_matrix(q)
        m[:3, 3] = position
        return Pose.from_matrix(m)


def _too_long(rows: _Rows, i: int, t0: float) -> str:
    """The message for sample ``i``, the first past :data:`MAX_DEMONSTRATION_S`."""
    return (
        f"{rows.at(i)}: the demonstration lasts more than {MAX_DEMONSTRATION_S:g} s from its "
        f"first sample (t={t0:g} s), the longest task a simulation runs; cut the "
        "recording into parts (or check that t is in seconds)"
    )


def _slerp(q0: np.ndarray, q1: np.ndarray, u: float) -> np.ndarray:
    """Spherical linear interpolation of unit quaternions (same hemisphere)."""
    dot = float(np.clip(q0 @ q1, -1.0, 1.0))
    if dot > 0.9995:  # nearly parallel: normalised lerp is exact enough
        q = (1.0 - u) * q0 + u * q1
        return q / np.linalg.norm(q)
    theta = math.acos(dot)
    return (math.sin((1.0 - u) * theta) * q0 + math.sin(u * theta) * q1) / math.sin(theta)


def _read_text(p: Path) -> str:
    """The text of the demonstration file ``p``: a regular file of at most
    :data:`MAX_DEMONSTRATION_BYTES`, UTF-8 (a byte-order mark, as Excel writes, is
    dropped); ``schema`` :class:`TaskError` otherwise, naming the file and the limit."""
    try:
        return read_bounded_text(p, MAX_DEMONSTRATION_BYTES, "demonstration")
    except InputRefused as exc:
        message = exc.message
        if exc.reason == "too-large":
            message += (
                f", the most a demonstration file may hold (room for {MAX_SAMPLES} samples); "
                "resample it to a lower rate or cut it into parts"
            )
        elif exc.reason == "unreadable":
            message = f"cannot read demonstration {p}: {message.split(': ', 1)[-1]}"
        raise _schema(message) from None


def read_demonstration(path: str | Path) -> Demonstration:
    """The :class:`Demonstration` in the CSV file at ``path`` (columns :data:`CSV_COLUMNS`).

    The header must name exactly those columns (in any order), optionally with the
    :data:`OBJECT_COLUMNS` (object names, empty for nothing); every other field holds a
    number. The file must be a regular file (not a device, FIFO or socket) of at most
    :data:`MAX_DEMONSTRATION_BYTES` in UTF-8 (a byte-order mark is accepted). Messages
    name the file and the 1-based line. Raises :class:`TaskError`: ``schema`` for a file
    that cannot be read or is refused, wrong columns, text that is not a number, no
    samples or more than :data:`MAX_SAMPLES`; ``numeric`` and ``units`` for the checks of
    :class:`Demonstration` (a demonstration longer than :data:`MAX_DEMONSTRATION_S` is
    refused at its first sample past the limit, before the rest is read).
    """
    p = Path(path)
    text = _read_text(p)
    # at most one sample per line: the arrays are allocated once
    capacity = min(text.count("\n") + text.count("\r") + 1, MAX_SAMPLES + 1)
    reader = csv.reader(io.StringIO(text, newline=""))
    header: list[str] | None = None
    order: list[int] = []
    object_index: dict[Hand, int] = {}
    values = np.empty((capacity, len(CSV_COLUMNS)))
    lines = np.empty(capacity, dtype=np.int64)
    names: dict[Hand, list[str | None]] = {}
    n = 0
    try:
        for row in reader:
            if not row or not any(c.strip() for c in row):
                continue
            if header is None:
                header = [c.strip() for c in row]
                order, object_index = _columns(p, header)
                names = {hand: [] for hand in object_index}
                continue
            line = reader.line_num
            if len(row) != len(header):
                raise _schema(
                    f"demonstration {p}, line {line}: has {len(row)} fields, expected {len(header)}"
                )
            if n == MAX_SAMPLES:
                raise _schema(
                    f"demonstration {p}, line {line}: more than {MAX_SAMPLES} samples, the "
                    "most a demonstration may have; resample it to a lower rate"
                )
            for j, k in enumerate(order):
                try:
                    values[n, j] = float(row[k])
                except ValueError:
                    raise _schema(
                        f"demonstration {p}, line {line}, column {CSV_COLUMNS[j]}: "
                        f"{_short(row[k])} is not a number"
                    ) from None
            if n and values[n, 0] - values[0, 0] > MAX_DEMONSTRATION_S:
                # refused here, before the rest of a long recording is read
                at = _Rows(values[n : n + 1, 0], str(p), (line,))
                raise _numeric(_too_long(at, 0, float(values[0, 0])))
            for hand, k in object_index.items():
                names[hand].append(row[k].strip() or None)
            lines[n] = line
            n += 1
    except csv.Error as exc:  # a field beyond the csv module's limit, a NUL byte...
        raise _schema(
            f"demonstration {p}, line {reader.line_num}: not a readable CSV file: {exc}"
        ) from None
    if header is None:
        raise _schema(f"demonstration {p} is empty; expected a header {', '.join(CSV_COLUMNS)}")
    if n == 0:
        raise _schema(
            f"demonstration {p}: no samples after the header; a demonstration needs at "
            "least 2 rows of numbers"
        )
    del text
    values = values[:n]
    objects = {hand: tuple(v) for hand, v in names.items()} if names else None
    return Demonstration(
        values[:, 0], values[:, 1:7], values[:, 7:13], objects, str(p), tuple(lines[:n].tolist())
    )


def _short(text: str, limit: int = 40) -> str:
    """``text`` quoted, cut to ``limit`` characters (a field may be megabytes long)."""
    return repr(text if len(text) <= limit else text[:limit] + "...")


def _columns(p: Path, header: list[str]) -> tuple[list[int], dict[Hand, int]]:
    """Where each of :data:`CSV_COLUMNS` and the object columns are in ``header``; a
    ``schema`` error naming what is missing, unknown or repeated."""
    missing = [c for c in CSV_COLUMNS if c not in header]
    unknown = [c for c in header if c not in CSV_COLUMNS and c not in OBJECT_COLUMNS]
    if missing or unknown or len(header) != len(set(header)):
        parts = []
        if missing:
            parts.append(f"missing {', '.join(missing)}")
        if unknown:
            parts.append(
                f"unknown {', '.join(c if len(c) <= 30 else c[:30] + '...' for c in unknown[:5])}"
            )
        if not parts:
            parts.append("duplicate column names")
        raise _schema(
            f"demonstration {p}: wrong columns ({'; '.join(parts)}); "
            f"expected {', '.join(CSV_COLUMNS)} (and optionally {', '.join(OBJECT_COLUMNS)})"
        )
    order = [header.index(c) for c in CSV_COLUMNS]
    object_index = {
        hand: header.index(c) for hand, c in zip(_HANDS, OBJECT_COLUMNS, strict=True) if c in header
    }
    return order, object_index


@dataclass(frozen=True)
class SegmentCut:
    """Where a segment of the demonstration ends and what it is.

    ``t_end`` [s] is a time of the demonstration; ``category`` a taxonomy category (or its
    name); ``left``/``right`` the hands' (trajectory, goal) spatial types, ``None`` for the
    category's Table II defaults; ``grounding`` (``sym``), ``sync`` (``loosely``) and
    ``thresholds`` as in a task file; ``name`` defaults to the category's name.
    """

    t_end: float
    category: Category | str
    name: str | None = None
    left: tuple[SpatialType | str, SpatialType | str] | None = None
    right: tuple[SpatialType | str, SpatialType | str] | None = None
    grounding: Grounding | str | None = None
    sync: Sync | str | None = None
    thresholds: Thresholds | None = None


#: What :func:`task_from_demonstration` accepts per segment.
CutLike = (
    SegmentCut | tuple[float, str | Category] | tuple[float, str | Category, Mapping[str, Any]]
)


def _as_cut(item: CutLike, index: int) -> SegmentCut:
    if isinstance(item, SegmentCut):
        return item
    if not isinstance(item, tuple | list) or len(item) not in (2, 3):
        raise _schema(
            f"a segment is a SegmentCut or (t_end, category[, options]), got {item!r}",
            segment=index,
        )
    options = dict(item[2]) if len(item) == 3 else {}
    allowed = {"name", "left", "right", "grounding", "sync", "thresholds"}
    unknown = sorted(set(options) - allowed)
    if unknown:
        raise _schema(
            f"unknown segment option(s) {', '.join(unknown)}; valid: {', '.join(sorted(allowed))}",
            segment=index,
        )
    return SegmentCut(float(item[0]), item[1], **options)


def _types(
    value: tuple[SpatialType | str, SpatialType | str], hand: Hand, index: int
) -> tuple[SpatialType, SpatialType]:
    try:
        trajectory, goal = value
        return SpatialType(trajectory), SpatialType(goal)
    except (TypeError, ValueError):
        names = ", ".join(s.value for s in SpatialType)
        raise _schema(
            f"spatial types must be a (trajectory, goal) pair of {names}; got {value!r}",
            hand,
            index,
        ) from None


def _waypoint_times(duration: float, step: float) -> list[float]:
    times = [round(k * step, 9) for k in range(1, int(duration / step) + 1)]
    times = [t for t in times if t < duration - _TIME_EPS]
    return [*times, duration]


def task_from_demonstration(
    demo: Demonstration,
    segments: Sequence[CutLike],
    *,
    name: str = "demonstration",
    step: float = 0.5,
    start: tuple[Pose, Pose] | None = None,
    thresholds: Thresholds | None = None,
) -> Task:
    """Cut ``demo`` at the segments' end times into a :class:`Task` (see module docstring).

    ``segments`` holds one :class:`SegmentCut` (or ``(t_end, category)`` or
    ``(t_end, category, options)`` with :class:`SegmentCut`'s fields as options) per
    segment, in order; the ``t_end`` must increase and lie within the demonstration.
    ``step`` [s] is the waypoint spacing, ``start`` the (left, right) start poses (default:
    the first sample), ``thresholds`` the default guard thresholds [m] of every segment
    that gives none.
    """
    if not (isinstance(step, int | float) and math.isfinite(step) and step > 0):
        raise _numeric(f"waypoint step must be a positive number of seconds, got {step!r}")
    if step < MIN_STEP_S:  # a finer spacing only multiplies the waypoints (and the time)
        raise _numeric(f"waypoint step must be at least {MIN_STEP_S:g} s, got {step!r}")
    if not segments:
        raise _schema("a task needs at least one segment")
    base = thresholds if thresholds is not None else Thresholds()
    t_prev = demo.start_time
    built: list[Segment] = []
    for index, item in enumerate(segments, start=1):
        cut = _as_cut(item, index)
        try:
            category = (
                cut.category if isinstance(cut.category, Category) else Category.parse(cut.category)
            )
        except ValueError as exc:
            raise _schema(str(exc), segment=index) from None
        t_end = float(cut.t_end)
        if not math.isfinite(t_end) or t_end <= t_prev + _TIME_EPS:
            raise _numeric(
                f"segment end t_end={t_end:g} s must come after the previous boundary {t_prev:g} s",
                segment=index,
            )
        if t_end > demo.end_time + _TIME_EPS:
            raise _numeric(
                f"segment end t_end={t_end:g} s is past the demonstration's end "
                f"{demo.end_time:g} s",
                segment=index,
            )
        t_end = min(t_end, demo.end_time)
        duration = round(t_end - t_prev, 9)
        hands: dict[Hand, HandSpec] = {}
        for hand in _HANDS:
            given = cut.left if hand is Hand.LEFT else cut.right
            if given is not None:
                types = _types(given, hand, index)
            elif category in DEFAULT_TYPES:
                types = DEFAULT_TYPES[category][hand]
            else:
                raise _schema(
                    f"category {category.value} has no default spatial types (Table II): "
                    f"give {hand.value}=(trajectory, goal)",
                    hand,
                    index,
                )
            waypoints: tuple[Waypoint, ...] = ()
            if types != (SpatialType.UNSPECIFIED, SpatialType.UNSPECIFIED):
                waypoints = tuple(
                    Waypoint(t, demo.pose(hand, min(t_prev + t, t_end)))
                    for t in _waypoint_times(duration, step)
                )
            hands[hand] = HandSpec(types[0], types[1], waypoints)
        grounding = sync = None
        try:
            if cut.grounding is not None:
                grounding = Grounding(cut.grounding)
            elif category is Category.SYM:
                grounding = Grounding.LEADER_SWITCH
        except ValueError:
            valid = ", ".join(g.value for g in Grounding)
            raise TaskError(
                ErrorCode.GROUNDING,
                f"unknown grounding {cut.grounding!r}; valid: {valid}",
                segment=index,
            ) from None
        try:
            if cut.sync is not None:
                sync = Sync(cut.sync)
            elif category is Category.LOOSELY:
                sync = Sync.NONE
        except ValueError:
            valid = ", ".join(s.value for s in Sync)
            raise TaskError(
                ErrorCode.SYNC, f"unknown sync {cut.sync!r}; valid: {valid}", segment=index
            ) from None
        built.append(
            Segment(
                name=cut.name or category.value,
                category=category,
                duration=duration,
                left=hands[Hand.LEFT],
                right=hands[Hand.RIGHT],
                thresholds=cut.thresholds if cut.thresholds is not None else base,
                grounding=grounding,
                sync=sync,
            )
        )
        t_prev = t_end
    if start is None:
        start = (demo.pose(Hand.LEFT, demo.start_time), demo.pose(Hand.RIGHT, demo.start_time))
    return Task(name, start[0], start[1], tuple(built))


def _rounded(value: object, digits: int) -> object:
    if isinstance(value, float):
        r = round(value, digits)
        return 0.0 if r == 0 else r
    if isinstance(value, dict):
        return {k: _rounded(v, digits) for k, v in value.items()}
    if isinstance(value, list):
        return [_rounded(v, digits) for v in value]
    return value


def task_document(task: Task, digits: int = 6) -> dict[str, object]:
    """:func:`~spatial_graph.loader.dump_task` of ``task`` with numbers rounded to
    ``digits`` decimals (micrometres, microradians), so the file reads well.

    >>> from spatial_graph.bundled import load_bundled
    >>> doc = task_document(load_bundled("uni-l"))
    >>> doc["version"], list(doc["start"]["left"])
    (1, ['position', 'quat'])
    """
    return _rounded(dump_task(task), digits)  # type: ignore[return-value]


def write_task(task: Task, path: str | Path, digits: int = 6) -> Path:
    """Write ``task`` as a format-version-1 YAML (or, for a ``.json`` path, JSON) file.

    Orientations are written as quaternions (w, x, y, z), or as rotation matrices where
    the quaternion of a near half turn would look (x, y, z, w) ordered; the file loads back
    with :func:`spatial_graph.loader.load_task`. The file is written atomically. Returns
    the path.
    """
    import json

    p = Path(path)
    doc = task_document(task, digits)
    if p.suffix.lower() == ".json":  # as the loader reads it
        text = json.dumps(doc, indent=2, allow_nan=False) + "\n"
    else:
        header = f"# task {task.name!r}, written by spatial_graph.demonstration\n"
        text = header + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=100)
    write_atomic(p, text)
    return p
