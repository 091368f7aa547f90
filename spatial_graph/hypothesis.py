"""Hypothesis strategies for tasks and task documents, shipped with the package.

Like py-aiger's ``aiger/hypothesis.py``: other packages' tests (Petri nets, motion, the
CLI) can draw tasks that the spatial checks accept, and the loader's tests can draw raw
documents, valid or not.

* :func:`tasks`: :class:`~spatial_graph.model.Task` values that pass every spatial check.
  Each segment's category is drawn first, then spatial types from a Table III cell that
  allows it, waypoints on exactly the acting hands (times strictly increasing, the last at
  the duration) and poses within reach of TALOS (0.35-0.5 m ahead, 0.2-0.25 m to the side,
  0-0.2 m up). A ``sym`` segment always gets a grounding, a ``loosely`` one a sync.
* :func:`task_documents`: the file-format documents (plain dicts) of such tasks.
* :func:`yaml_like`: arbitrary values of the kind a YAML or JSON parser returns.
* :func:`corrupted_documents`: a valid document with one subtree replaced or removed.

Examples
--------
>>> from hypothesis import given, settings
>>> from spatial_graph.validate import spatial_problems
>>> @settings(max_examples=5, deadline=None)
... @given(tasks(max_segments=3))
... def check(task):
...     assert spatial_problems(task) == ()
>>> check()
"""

from __future__ import annotations

from typing import Any

from hypothesis import strategies as st

from spatial_graph.loader import dump_task
from spatial_graph.model import HandSpec, Pose, Segment, Task, Thresholds, Waypoint
from spatial_graph.vocabulary import (
    CONTRADICTORY,
    PERMUTATIONS,
    TABLE_III,
    Category,
    Grounding,
    Group,
    Hand,
    SpatialType,
    Sync,
    group_of,
)

__all__ = [
    "TYPE_CHOICES",
    "positions",
    "poses",
    "thresholds",
    "segments",
    "tasks",
    "task_documents",
    "yaml_like",
    "corrupted_documents",
]

Types = tuple[SpatialType, SpatialType]


def _type_choices() -> dict[Category, tuple[tuple[Types, Types], ...]]:
    """Category -> every (left types, right types) that Table III allows for it."""
    consistent = [p for p in PERMUTATIONS if p not in CONTRADICTORY]
    out: dict[Category, list[tuple[Types, Types]]] = {c: [] for c in Category}
    for left in consistent:
        for right in consistent:
            cell = (group_of(*right), group_of(*left))
            for category in TABLE_III[cell]:  # type: ignore[index]
                if cell == (Group.D, Group.D) and category is not Category.SYM:
                    continue
                out[category].append((left, right))
    return {c: tuple(v) for c, v in out.items()}


#: Category -> the (left, right) spatial types a valid segment of that category may have.
TYPE_CHOICES = _type_choices()


def positions(hand: Hand) -> st.SearchStrategy[tuple[float, float, float]]:
    """Hand positions [m] within TALOS's comfortable reach, on ``hand``'s side."""
    side = 1.0 if hand is Hand.LEFT else -1.0
    return st.tuples(
        st.floats(0.35, 0.5),
        st.floats(0.2, 0.25).map(lambda y: side * y),
        st.floats(0.0, 0.2),
    )


def poses(hand: Hand) -> st.SearchStrategy[Pose]:
    """Reachable poses with a small orientation offset (|rpy| <= 0.3 rad)."""
    angle = st.floats(-0.3, 0.3)
    return st.builds(Pose.from_rpy, positions(hand), st.tuples(angle, angle, angle))


def thresholds() -> st.SearchStrategy[Thresholds]:
    """Sound guard thresholds [m]: positive, resume < pause."""
    return st.builds(
        Thresholds,
        pause=st.floats(0.02, 0.05),
        resume=st.floats(0.002, 0.015),
        margin=st.floats(0.005, 0.03),
    )


@st.composite
def _hand(draw: st.DrawFn, hand: Hand, types: Types, duration: float) -> HandSpec:
    trajectory, goal = types
    if trajectory is SpatialType.UNSPECIFIED and goal is SpatialType.UNSPECIFIED:
        return HandSpec(trajectory, goal)
    steps = draw(st.lists(st.integers(1, 19), max_size=2, unique=True))
    times = [duration * k / 20 for k in sorted(steps)] + [duration]
    waypoints = tuple(Waypoint(t, draw(poses(hand))) for t in times)
    return HandSpec(trajectory, goal, waypoints)


@st.composite
def segments(draw: st.DrawFn, category: Category | None = None) -> Segment:
    """A segment that passes every spatial check (of ``category`` when given)."""
    cat = category if category is not None else draw(st.sampled_from(list(Category)))
    left_types, right_types = draw(st.sampled_from(TYPE_CHOICES[cat]))
    duration = draw(st.floats(0.5, 6.0))
    return Segment(
        name=draw(st.one_of(st.just(cat.value), st.text(min_size=1, max_size=12))),
        category=cat,
        duration=duration,
        left=draw(_hand(Hand.LEFT, left_types, duration)),
        right=draw(_hand(Hand.RIGHT, right_types, duration)),
        thresholds=draw(thresholds()),
        grounding=draw(st.sampled_from(list(Grounding))) if cat is Category.SYM else None,
        sync=draw(st.sampled_from(list(Sync))) if cat is Category.LOOSELY else None,
    )


@st.composite
def tasks(draw: st.DrawFn, min_segments: int = 1, max_segments: int = 6) -> Task:
    """A task whose every segment passes the spatial checks."""
    return Task(
        name=draw(st.text(min_size=1, max_size=16)),
        start_left=draw(poses(Hand.LEFT)),
        start_right=draw(poses(Hand.RIGHT)),
        segments=tuple(draw(st.lists(segments(), min_size=min_segments, max_size=max_segments))),
    )


def task_documents(max_segments: int = 4) -> st.SearchStrategy[dict[str, Any]]:
    """File-format documents (plain dicts, as a YAML parser returns them) of valid tasks."""
    return tasks(max_segments=max_segments).map(dump_task)


_SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
    st.sampled_from(["global", "relative", "unspecified", "sym", "loosely", "uncoord_bim"]),
)


def yaml_like(max_leaves: int = 30) -> st.SearchStrategy[Any]:
    """Arbitrary values of the kind ``yaml.safe_load`` or ``json.loads`` returns."""
    return st.recursive(
        _SCALARS,
        lambda children: st.one_of(
            st.lists(children, max_size=4),
            st.dictionaries(st.one_of(st.text(max_size=10), st.integers()), children, max_size=4),
        ),
        max_leaves=max_leaves,
    )


@st.composite
def corrupted_documents(draw: st.DrawFn) -> Any:
    """A valid task document with one subtree replaced by an arbitrary value or removed."""
    doc = draw(task_documents(max_segments=3))
    node: Any = doc
    path_len = draw(st.integers(0, 6))
    for _ in range(path_len):
        keys = list(node.keys()) if isinstance(node, dict) else list(range(len(node)))
        if not keys:
            break
        key = draw(st.sampled_from(keys))
        child = node[key]
        if not isinstance(child, dict | list) or not child:
            break
        node = child
    keys = list(node.keys()) if isinstance(node, dict) else list(range(len(node)))
    if not keys:
        return doc
    key = draw(st.sampled_from(keys))
    if isinstance(node, dict) and draw(st.booleans()):
        del node[key]
    else:
        node[key] = draw(yaml_like(max_leaves=8))
    return doc
