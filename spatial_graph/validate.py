"""Spatial and numeric checks of a task: every problem code except ``temporal``.

The rules live in one table, :data:`SEGMENT_RULES` (plus :data:`TASK_RULES` for the
task-wide ones). Each rule has its stable :class:`~spatial_graph.errors.ErrorCode`, a one-line
summary, a key (its name, so that a caller can skip it) and a check that yields
``(hand, sentence)`` findings; :func:`spatial_problems` runs the whole table and returns
every problem, not just the first. The object rules (code ``object``) live in
:mod:`spatial_graph.objects`, the unit plausibility checks (code ``units``) in
:mod:`spatial_graph.units`; both run from here too.

Decisions:

* A hand whose (trajectory, goal) is contradictory is reported as ``contradiction`` only;
  the Table III rules (``no-action``, ``underspecified``, ``category-mismatch``) are skipped
  for that segment, since the hand has no group.
* Table III is read with precedence: A/A is ``no-action``; C/C, C/D, D/C and D/D outside
  ``sym`` are ``underspecified``; any other cell whose categories do not include the
  declared one is ``category-mismatch``.
* ``sym`` must carry a grounding (the loader fills in ``leader-switch``); ``loosely`` must
  carry a ``sync`` (no default: the paper gives no template, so the author must choose).
* The time checks against the duration are skipped when the duration itself is bad, so one
  mistake is reported once. Times must increase strictly; the last waypoint must be at the
  duration within :data:`TIME_TOLERANCE`.
* ``threshold``: every threshold finite and > 0, and resume < pause (hysteresis). The margin
  has no ordering constraint against the other two.
* ``units``: a waypoint or start position more than 3 m from the origin, a threshold above
  0.1 m. (Angles beyond 2 pi and quaternions in x, y, z, w order are visible only in the file
  as written, so the loader checks those.)

Examples
--------
>>> from spatial_graph.model import HandSpec, Segment, Task, Pose, Waypoint
>>> from spatial_graph.vocabulary import Category, SpatialType as T
>>> p = Pose((0.4, 0.22, 0.1))
>>> bad = Segment("s", Category.UNI_L, 2.0, HandSpec(T.GLOBAL, T.UNSPECIFIED,
...     (Waypoint(2.0, p),)), HandSpec(T.UNSPECIFIED, T.UNSPECIFIED))
>>> task = Task("t", p, p.mirrored(), (bad,))
>>> [(q.code.value, q.segment, q.hand.value) for q in spatial_problems(task)]
[('contradiction', 1, 'left')]
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass

from spatial_graph.errors import ErrorCode, Problem
from spatial_graph.model import HandSpec, Pose, Segment, Task, Thresholds
from spatial_graph.objects import (
    declared_object_problems,
    force_problems,
    hold_problems,
    placement_problems,
    scene_problems,
)
from spatial_graph.units import position_finding, threshold_finding
from spatial_graph.vocabulary import (
    CONTRADICTORY,
    TABLE_III,
    Category,
    Group,
    Hand,
    group_of,
)

__all__ = [
    "TIME_TOLERANCE",
    "QUAT_TOLERANCE",
    "Rule",
    "TaskRule",
    "ProblemRule",
    "SEGMENT_RULES",
    "TASK_RULES",
    "spatial_problems",
    "segment_problems",
    "task_problems",
    "threshold_findings",
    "threshold_unit_findings",
    "start_pose_findings",
    "pose_is_finite",
]

#: How far [s] the last waypoint may be from the segment's duration.
TIME_TOLERANCE = 1e-6
#: How far from 1 the norm of a model quaternion may be.
QUAT_TOLERANCE = 1e-6

Finding = tuple[Hand | None, str]
HANDS = (Hand.LEFT, Hand.RIGHT)
#: What :func:`segment_problems` may skip beyond whole codes: a rule by key, or one hand's
#: findings of a rule as ``(key, hand)``.
RuleSkip = frozenset[str | tuple[str, Hand]]


@dataclass(frozen=True)
class Rule:
    """One per-segment rule: its code, what it checks, the check itself and its key."""

    code: ErrorCode
    summary: str
    check: Callable[[Segment], Iterable[Finding]]
    key: str = ""


@dataclass(frozen=True)
class TaskRule:
    """One task-wide rule; its findings carry no segment."""

    code: ErrorCode
    summary: str
    check: Callable[[Task], Iterable[Finding]]


@dataclass(frozen=True)
class ProblemRule:
    """A task-wide rule whose findings are located problems of their own (they name
    segments); ``code`` is its main code, the problems may carry related ones."""

    code: ErrorCode
    summary: str
    check: Callable[[Task], Iterable[Problem]]


# --- helpers ---------------------------------------------------------------------------


def pose_is_finite(pose: Pose) -> bool:
    """True when every position and quaternion component is a finite number."""
    return all(math.isfinite(v) for v in (*pose.position, *pose.quat))


def _quat_is_unit(pose: Pose) -> bool:
    return abs(math.sqrt(sum(v * v for v in pose.quat)) - 1.0) <= QUAT_TOLERANCE


def _groups(segment: Segment) -> tuple[Group, Group] | None:
    """(right group, left group) of a segment, or None if a hand is contradictory."""
    right = group_of(segment.right.trajectory, segment.right.goal)
    left = group_of(segment.left.trajectory, segment.left.goal)
    if right is None or left is None:
        return None
    return right, left


def _types(spec: HandSpec) -> str:
    return f"(trajectory {spec.trajectory.value}, goal {spec.goal.value})"


def threshold_findings(th: Thresholds) -> list[str]:
    """Sentences describing what is wrong with a set of thresholds (empty when sound)."""
    out = []
    for name in ("pause", "resume", "margin"):
        value = getattr(th, name)
        if not math.isfinite(value) or value <= 0:
            out.append(f"threshold {name} must be a finite positive distance [m], got {value}")
    if math.isfinite(th.pause) and math.isfinite(th.resume) and th.resume >= th.pause:
        out.append(
            f"threshold resume ({th.resume}) must be below pause ({th.pause}) "
            "so that pausing and resuming have hysteresis"
        )
    return out


def threshold_unit_findings(th: Thresholds) -> list[str]:
    """Sentences for thresholds probably not in metres (empty when plausible)."""
    found = (threshold_finding(name, getattr(th, name)) for name in ("pause", "resume", "margin"))
    return [sentence for sentence in found if sentence is not None]


# --- per-segment checks ----------------------------------------------------------------


def _check_duration(seg: Segment) -> Iterator[Finding]:
    if not math.isfinite(seg.duration) or seg.duration <= 0:
        yield None, f"duration must be a finite number of seconds > 0, got {seg.duration}"


def _check_waypoint_numbers(seg: Segment) -> Iterator[Finding]:
    duration_ok = math.isfinite(seg.duration) and seg.duration > 0
    for hand in HANDS:
        wps = seg.hand(hand).waypoints
        previous = None
        for i, wp in enumerate(wps, start=1):
            if not math.isfinite(wp.t):
                yield hand, f"waypoint {i}: time must be finite, got {wp.t}"
            elif duration_ok and not 0 < wp.t <= seg.duration + TIME_TOLERANCE:
                yield (
                    hand,
                    (
                        f"waypoint {i}: time {wp.t} s is outside (0, {seg.duration}], "
                        "the segment's duration"
                    ),
                )
            elif previous is not None and math.isfinite(previous) and wp.t <= previous:
                yield (
                    hand,
                    (
                        f"waypoint {i}: time {wp.t} s does not come after the previous "
                        f"waypoint's {previous} s; times must increase"
                    ),
                )
            previous = wp.t
            if not pose_is_finite(wp.pose):
                yield hand, f"waypoint {i}: pose holds a non-finite number (NaN or infinity)"
            elif not _quat_is_unit(wp.pose):
                yield hand, f"waypoint {i}: orientation is not a unit quaternion"
        if wps and duration_ok and math.isfinite(wps[-1].t):
            last = wps[-1].t
            if abs(last - seg.duration) > TIME_TOLERANCE and 0 < last <= seg.duration:
                yield (
                    hand,
                    (
                        f"the last waypoint is at {last} s but must be at the segment's "
                        f"end, t = duration = {seg.duration} s"
                    ),
                )


def _check_contradiction(seg: Segment) -> Iterator[Finding]:
    for hand in HANDS:
        spec = seg.hand(hand)
        if (spec.trajectory, spec.goal) in CONTRADICTORY:
            yield (
                hand,
                (
                    f"{_types(spec)} is contradictory: a global trajectory needs a specified "
                    "goal, and a relative trajectory needs a relative goal"
                ),
            )


_UNDERSPECIFIED = frozenset(
    {(Group.C, Group.C), (Group.C, Group.D), (Group.D, Group.C), (Group.D, Group.D)}
)


def _check_no_action(seg: Segment) -> Iterator[Finding]:
    if _groups(seg) == (Group.A, Group.A):
        yield (
            None,
            (
                f"neither hand acts (both unspecified, group A/A) in a {seg.category.value} "
                "segment; give at least one hand a global or relative goal"
            ),
        )


def _check_underspecified(seg: Segment) -> Iterator[Finding]:
    groups = _groups(seg)
    if groups not in _UNDERSPECIFIED:
        return
    if groups == (Group.D, Group.D) and seg.category is Category.SYM:
        return
    right, left = groups
    if groups == (Group.D, Group.D):
        why = "both hands relative to each other is only meaningful for sym (with a grounding)"
    else:
        why = "both goals are relative to the other hand, so neither is anchored in the world"
    yield (
        None,
        (
            f"underspecified: left is group {left.value}, right is group {right.value} "
            f"(Table III); {why}"
        ),
    )


def _check_category(seg: Segment) -> Iterator[Finding]:
    groups = _groups(seg)
    if groups is None or groups == (Group.A, Group.A) or groups in _UNDERSPECIFIED:
        return
    allowed = TABLE_III[groups]
    if seg.category not in allowed:
        right, left = groups
        names = " or ".join(sorted(c.value for c in allowed))
        yield (
            None,
            (
                f"category {seg.category.value} does not match the hands' spatial types: "
                f"left {_types(seg.left)} is group {left.value}, right {_types(seg.right)} is "
                f"group {right.value}, which Table III assigns to {names}"
            ),
        )


def _check_grounding(seg: Segment) -> Iterator[Finding]:
    if seg.category is Category.SYM and seg.grounding is None:
        yield None, "a sym segment needs a grounding: shared or leader-switch"
    elif seg.category is not Category.SYM and seg.grounding is not None:
        yield (
            None,
            (
                f"grounding {seg.grounding.value!r} only applies to sym segments, "
                f"not to {seg.category.value}"
            ),
        )


def _check_sync(seg: Segment) -> Iterator[Finding]:
    if seg.category is Category.LOOSELY and seg.sync is None:
        yield None, "a loosely segment needs sync: one of none, start, end, both"
    elif seg.category is not Category.LOOSELY and seg.sync is not None:
        yield (
            None,
            (
                f"sync {seg.sync.value!r} only applies to loosely segments, "
                f"not to {seg.category.value}"
            ),
        )


def _check_thresholds(seg: Segment) -> Iterator[Finding]:
    for sentence in threshold_findings(seg.thresholds):
        yield None, sentence


def _check_waypoints(seg: Segment) -> Iterator[Finding]:
    for hand in HANDS:
        spec = seg.hand(hand)
        if not spec.acts and spec.waypoints:
            yield (
                hand,
                (
                    f"the hand is unspecified (no trajectory, no goal) but carries "
                    f"{len(spec.waypoints)} waypoint(s); drop them or give it spatial types"
                ),
            )
        elif spec.acts and not spec.waypoints:
            yield (
                hand,
                (
                    f"the hand acts {_types(spec)} but carries no waypoints; give at least "
                    "one, the last at t = duration"
                ),
            )


def _check_positions(seg: Segment) -> Iterator[Finding]:
    for hand in HANDS:
        for i, wp in enumerate(seg.hand(hand).waypoints, start=1):
            sentence = position_finding(wp.pose.position)
            if sentence is not None:
                yield hand, f"waypoint {i}: {sentence}"


def _check_threshold_units(seg: Segment) -> Iterator[Finding]:
    for sentence in threshold_unit_findings(seg.thresholds):
        yield None, sentence


#: Every per-segment rule, in the order its problems are reported.
SEGMENT_RULES: tuple[Rule, ...] = (
    Rule(ErrorCode.NUMERIC, "duration finite and > 0", _check_duration, "duration"),
    Rule(
        ErrorCode.NUMERIC,
        "waypoint times and poses finite and ordered",
        _check_waypoint_numbers,
        "waypoint-numbers",
    ),
    Rule(ErrorCode.UNITS, "waypoint positions in metres", _check_positions, "positions"),
    Rule(
        ErrorCode.CONTRADICTION,
        "no contradictory (trajectory, goal)",
        _check_contradiction,
        "contradiction",
    ),
    Rule(ErrorCode.NO_ACTION, "at least one hand acts", _check_no_action, "no-action"),
    Rule(
        ErrorCode.UNDERSPECIFIED,
        "not both goals relative (except sym)",
        _check_underspecified,
        "underspecified",
    ),
    Rule(ErrorCode.CATEGORY_MISMATCH, "category allowed by Table III", _check_category, "table"),
    Rule(ErrorCode.GROUNDING, "grounding on sym and only there", _check_grounding, "grounding"),
    Rule(ErrorCode.SYNC, "sync on loosely and only there", _check_sync, "sync"),
    Rule(
        ErrorCode.THRESHOLD,
        "thresholds positive, resume < pause",
        _check_thresholds,
        "thresholds",
    ),
    Rule(ErrorCode.UNITS, "thresholds in metres", _check_threshold_units, "threshold-units"),
    Rule(ErrorCode.WAYPOINTS, "waypoints exactly on acting hands", _check_waypoints, "waypoints"),
)

#: Keys of the rules that read the hands' spatial types.
TYPE_RULES = frozenset({"contradiction", "no-action", "underspecified", "table", "waypoints"})


# --- task-wide checks ------------------------------------------------------------------


def _check_version(task: Task) -> Iterator[Finding]:
    if task.version != 1:
        yield None, f"unsupported version {task.version}; this toolkit reads version 1"


def _check_has_segments(task: Task) -> Iterator[Finding]:
    if not task.segments:
        yield None, "a task needs at least one segment"


def start_pose_findings(pose: Pose) -> list[str]:
    """Sentences describing what is numerically wrong with a start pose (empty when sound)."""
    if not pose_is_finite(pose):
        return ["start pose holds a non-finite number (NaN or infinity)"]
    if not _quat_is_unit(pose):
        return ["start orientation is not a unit quaternion"]
    return []


def _check_start(task: Task) -> Iterator[Finding]:
    for hand in HANDS:
        for sentence in start_pose_findings(task.start(hand)):
            yield hand, sentence


def _check_start_units(task: Task) -> Iterator[Finding]:
    for hand in HANDS:
        sentence = position_finding(task.start(hand).position)
        if sentence is not None:
            yield hand, f"start pose: {sentence}"


def _check_objects(task: Task) -> Iterator[Problem]:
    yield from declared_object_problems(task.objects)
    if task.scene is not None:
        yield from scene_problems(task.scene)


def _check_force(task: Task) -> Iterator[Problem]:
    yield from force_problems(task.objects)


def _check_holds(task: Task) -> Iterator[Problem]:
    start = {Hand.LEFT: task.start_left, Hand.RIGHT: task.start_right}
    yield from hold_problems([o.name for o in task.objects], start, task.segments)
    yield from placement_problems(task.objects, task.scene, start, task.segments)


#: Task-wide rules.
TASK_RULES: tuple[TaskRule | ProblemRule, ...] = (
    TaskRule(ErrorCode.SCHEMA, "format version 1", _check_version),
    TaskRule(ErrorCode.SCHEMA, "at least one segment", _check_has_segments),
    TaskRule(ErrorCode.NUMERIC, "start poses finite", _check_start),
    TaskRule(ErrorCode.UNITS, "start positions in metres", _check_start_units),
    ProblemRule(
        ErrorCode.NUMERIC,
        "objects and table: sizes fit the shape, finite, positive, in metres",
        _check_objects,
    ),
    ProblemRule(ErrorCode.FORCE, "objects: squeeze_N below max_force", _check_force),
    ProblemRule(
        ErrorCode.OBJECT,
        "holds name declared objects; one object in both hands only while they stay rigid; "
        "a resting object where its first holder arrives, clear of the fixed boxes",
        _check_holds,
    ),
)


def segment_problems(
    segment: Segment,
    index: int,
    skip: frozenset[ErrorCode] = frozenset(),
    skip_rules: RuleSkip = frozenset(),
) -> tuple[Problem, ...]:
    """Problems of one segment; ``index`` is its 1-based position, ``skip`` codes to omit,
    ``skip_rules`` rule keys (or ``(key, hand)`` pairs) to omit."""
    return tuple(
        Problem(rule.code, message, index, segment.name, hand)
        for rule in SEGMENT_RULES
        if rule.code not in skip and rule.key not in skip_rules
        for hand, message in rule.check(segment)
        if hand is None or (rule.key, hand) not in skip_rules
    )


def task_problems(task: Task, skip: frozenset[ErrorCode] = frozenset()) -> tuple[Problem, ...]:
    """Problems of the task-wide rules (located where the rule says); ``skip`` codes to omit."""
    out: list[Problem] = []
    for rule in TASK_RULES:
        if rule.code in skip:
            continue
        if isinstance(rule, ProblemRule):
            out.extend(rule.check(task))
        else:
            out.extend(Problem(rule.code, m, None, None, hand) for hand, m in rule.check(task))
    return tuple(out)


def spatial_problems(task: Task) -> tuple[Problem, ...]:
    """Every spatial, numeric and schema-level problem of ``task`` (all rules but temporal),
    task-wide ones first, then by segment."""
    problems = list(task_problems(task))
    for index, segment in enumerate(task.segments, start=1):
        problems.extend(segment_problems(segment, index))
    return tuple(sorted(problems, key=lambda p: 0 if p.segment is None else p.segment))
