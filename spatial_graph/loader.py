"""Reading task files (YAML or JSON, format version 1) into :class:`~spatial_graph.model.Task`.

A task file is untrusted input. The loader

* refuses paths it cannot read and files over :data:`MAX_FILE_BYTES` (:class:`TaskUnreadable`,
  exit code 2 on the command line);
* parses YAML with a *safe* constructor only (``!!python/...`` tags are a ``schema``
  problem and nothing is ever constructed from them), using libyaml's parser when PyYAML
  has it (the pure-Python one otherwise); it bounds nesting depth (:data:`MAX_DEPTH`, from
  the event stream before composing) and the alias-expanded size (:data:`MAX_NODES`, on
  the composed node graph before constructing), so alias bombs and deep nesting are
  refused in milliseconds; duplicate mapping keys are refused;
* parses ``.json`` files with :mod:`json` (``NaN``/``Infinity`` are read and then reported
  as ``numeric``);
* checks the shape with the strict pydantic models of :mod:`spatial_graph.schema`, one
  segment at a time, so a broken segment does not hide the problems of the others; an
  unknown key gets a did-you-mean (``catgory`` -> ``category``);
* keeps checking past a ``schema`` problem: the broken value is set aside (a misspelt key
  is read under the name it was probably meant to have), and every rule that does not read
  the broken value still runs, so ``duration: "3.0"`` does not hide the file's other
  problems;
* fills in Table II defaults, the default ``sym`` grounding (``leader-switch``), segment
  names (the category's name) and thresholds (segment <- ``defaults`` <- built-in
  :class:`~spatial_graph.model.Thresholds`), then runs the rules of
  :mod:`spatial_graph.validate` on every segment it could build, and the object rules of
  :mod:`spatial_graph.objects`;
* flags numbers that are probably in the wrong unit (code ``units``, see
  :mod:`spatial_graph.units`), including what only the file shows: ``rpy`` angles beyond
  2 pi and quaternions in x, y, z, w order.

:func:`analyse` returns everything found. :func:`parse_task` and :func:`load_task` return the
:class:`Task` when the file has no ``schema``, ``numeric`` or ``units`` problem (the task may
still be spatially inconsistent: :func:`spatial_graph.validate.spatial_problems` says how),
and raise :class:`TaskInvalid` with *all* problems of the file otherwise.

Decisions:

* A hand block may give only one of ``trajectory`` / ``goal``; the other comes from the
  category's Table II default (so ``uni_l`` with ``right: {trajectory: global}`` is a
  ``contradiction``). For ``loosely`` both must be written for both hands (``schema``).
* A missing hand block is an empty one. A pose needs exactly one of ``rpy`` / ``quat`` /
  ``rotation`` (``schema`` otherwise); a quaternion must have norm 1 within
  :data:`UNIT_TOLERANCE`, a rotation matrix must satisfy ``|R^T R - I| <= UNIT_TOLERANCE``
  and ``det R > 0`` (``numeric`` otherwise); both are then normalised.
* A bad ``defaults.thresholds`` is reported once (no segment), not on every segment
  inheriting it.
* An unknown ``grounding`` / ``sync`` value has code ``grounding`` / ``sync``; an unknown
  category is ``schema``. Non-UTF-8 text, a YAML or JSON syntax error, several YAML
  documents in one file, or an empty file are ``schema`` problems.

Examples
--------
>>> doc = {"version": 1, "name": "wave", "start": {
...     "left": {"position": [0.4, 0.22, 0.1], "rpy": [0, 0, 0]},
...     "right": {"position": [0.4, -0.22, 0.1], "rpy": [0, 0, 0]}},
...     "segments": [{"category": "uni_l", "duration": 2.0, "left": {"waypoints": [
...         {"t": 2.0, "position": [0.45, 0.22, 0.1], "rpy": [0, 0, 0]}]}}]}
>>> task = parse_task(doc)
>>> seg = task.segments[0]
>>> seg.name, seg.left.trajectory.value, seg.right.goal.value
('uni_l', 'global', 'unspecified')
>>> doc["segments"][0]["duration"] = -1.0
>>> try:
...     parse_task(doc)
... except TaskInvalid as exc:
...     print([(p.code.value, p.segment) for p in exc.problems])
[('numeric', 1)]
"""

from __future__ import annotations

import copy
import difflib
import json
import math
import os
import stat
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, get_args

import numpy as np
import yaml
from pydantic import BaseModel, ValidationError
from yaml.constructor import SafeConstructor
from yaml.events import AliasEvent, CollectionEndEvent, CollectionStartEvent, StreamEndEvent
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode
from yaml.resolver import Resolver

from spatial_graph.errors import ErrorCode, Problem, TaskInvalid, TaskUnreadable
from spatial_graph.files import InputRefused, read_bounded
from spatial_graph.model import (
    GraspOffsets,
    HandSpec,
    HeldObject,
    Hold,
    ObjectShape,
    Pose,
    Scene,
    SceneBox,
    Segment,
    Table,
    Task,
    TaskProperty,
    TaskSpec,
    Thresholds,
    Waypoint,
)
from spatial_graph.objects import (
    declared_object_problems,
    force_problems,
    hold_problems,
    placement_problems,
    scene_problems,
)
from spatial_graph.schema import (
    DefaultsSpec,
    HandBlock,
    ObjectSpec,
    PoseSpec,
    SceneSpec,
    SegmentSpec,
    TaskHeader,
    ThresholdsSpec,
)
from spatial_graph.units import angles_finding, position_finding, quat_order_finding
from spatial_graph.validate import (
    TYPE_RULES,
    RuleSkip,
    segment_problems,
    start_pose_findings,
    threshold_findings,
    threshold_unit_findings,
)
from spatial_graph.vocabulary import (
    DEFAULT_TYPES,
    Category,
    Grounding,
    Hand,
    SpatialType,
    Sync,
    did_you_mean,
)

__all__ = [
    "MAX_FILE_BYTES",
    "MAX_DEPTH",
    "MAX_NODES",
    "UNIT_TOLERANCE",
    "Analysis",
    "read_document",
    "parse_text",
    "analyse",
    "analyse_file",
    "parse_task",
    "load_task",
    "dump_task",
]

#: Largest task file read [bytes]; larger ones are refused as unreadable.
MAX_FILE_BYTES = 4 * 1024 * 1024
#: Deepest nesting of collections accepted (a task file needs 6).
MAX_DEPTH = 64
#: Most collection and scalar nodes a document may expand to once aliases are followed.
MAX_NODES = 1_000_000
#: Tolerance on the unit norm of a quaternion and the orthonormality of a rotation matrix.
UNIT_TOLERANCE = 1e-3

_HANDS = (Hand.LEFT, Hand.RIGHT)

try:  # libyaml's parser when PyYAML was built with it; the pure-Python one otherwise
    from yaml.cyaml import CParser as _CParser
except ImportError:  # pragma: no cover - depends on the PyYAML build
    _CParser = None


# --- reading ---------------------------------------------------------------------------


def _schema(message: str) -> TaskInvalid:
    return TaskInvalid((Problem(ErrorCode.SCHEMA, message),))


class _NoDuplicateKeys(SafeConstructor):
    """Safe construction that refuses a mapping naming the same key twice."""

    def construct_mapping(self, node: MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[tuple[str, str]] = set()
        for key_node, _ in node.value:
            if isinstance(key_node, ScalarNode) and key_node.tag != "tag:yaml.org,2002:merge":
                key = (key_node.tag, key_node.value)
                if key in seen:
                    raise yaml.YAMLError(f"duplicate key {_short(key_node.value)}")
                seen.add(key)
        return super().construct_mapping(node, deep=deep)


class _PyLoader(_NoDuplicateKeys, yaml.SafeLoader):
    """Pure-Python safe loader that bounds nesting depth while composing."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent: Node | None, index: object) -> Node | None:
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise yaml.YAMLError(f"nesting deeper than {MAX_DEPTH} levels")
        try:
            return super().compose_node(parent, index)  # type: ignore[arg-type]
        finally:
            self._depth -= 1


if _CParser is not None:

    class _CLoader(_NoDuplicateKeys, _CParser, Resolver):  # type: ignore[misc, valid-type]
        """libyaml parsing and composing (about 7x faster), then the same safe construction."""

        def __init__(self, stream: str) -> None:
            _CParser.__init__(self, stream)
            SafeConstructor.__init__(self)
            Resolver.__init__(self)


def _check_event_depth(text: str) -> bool:
    """Refuse nesting deeper than :data:`MAX_DEPTH` from libyaml's (non-recursive) event
    stream, before the recursive composer ever sees the document; True if it has aliases."""
    parser = _CParser(text)  # type: ignore[misc]
    depth = 0
    aliases = False
    try:
        while True:
            event = parser.get_event()
            if isinstance(event, CollectionStartEvent):
                depth += 1
                if depth > MAX_DEPTH:
                    raise yaml.YAMLError(f"nesting deeper than {MAX_DEPTH} levels")
            elif isinstance(event, CollectionEndEvent):
                depth -= 1
            elif isinstance(event, AliasEvent):
                aliases = True
            elif isinstance(event, StreamEndEvent):
                return aliases
    finally:
        parser.dispose()


def _check_expansion(root: Node) -> None:
    """Refuse documents whose alias-expanded size or depth is too large, or that are cyclic.

    Works on the composed node graph (aliases are shared nodes there), iteratively and with
    memoisation, so a billion-laughs document is measured without being expanded.
    """
    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    active: set[int] = set()
    stack: list[tuple[Node, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            children = _children(node)
            size[key] = 1 + sum(size[id(c)] for c in children)
            depth[key] = 1 + max((depth[id(c)] for c in children), default=0)
            active.discard(key)
            if size[key] > MAX_NODES:
                raise yaml.YAMLError(f"document expands to more than {MAX_NODES} nodes")
            if depth[key] > MAX_DEPTH:
                raise yaml.YAMLError(f"nesting deeper than {MAX_DEPTH} levels")
            continue
        if key in size:
            continue
        if key in active:
            raise yaml.YAMLError("recursive alias (a collection that contains itself)")
        active.add(key)
        stack.append((node, True))
        for child in _children(node):
            if id(child) in active:
                raise yaml.YAMLError("recursive alias (a collection that contains itself)")
            if id(child) not in size:
                stack.append((child, False))


def _children(node: Node) -> list[Node]:
    if isinstance(node, SequenceNode):
        return list(node.value)
    if isinstance(node, MappingNode):
        return [n for pair in node.value for n in pair]
    return []


def _check_depth(data: object) -> None:
    """Refuse parsed JSON nested deeper than :data:`MAX_DEPTH` (iteratively)."""
    stack = [(data, 1)]
    while stack:
        value, level = stack.pop()
        if isinstance(value, dict | list):
            if level > MAX_DEPTH:
                raise ValueError(f"nesting deeper than {MAX_DEPTH} levels")
            items = value.values() if isinstance(value, dict) else value
            stack.extend((v, level + 1) for v in items)


def _parse_yaml(text: str) -> object:
    loader: Any
    aliases = True
    if _CParser is not None:
        aliases = _check_event_depth(text)
        loader = _CLoader(text)
    else:
        loader = _PyLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        if aliases:  # without aliases the size is bounded by the file's
            _check_expansion(node)
        return loader.construct_document(node)
    finally:
        loader.dispose()


def _unique_pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise ValueError(f"duplicate key {_short(key)}")
        out[key] = value
    return out


def parse_text(text: str, suffix: str = ".yaml") -> object:
    """The document in ``text``; JSON for a ``.json`` suffix, YAML otherwise.

    Raises :class:`TaskInvalid` (code ``schema``) for text that is not valid, or too deeply
    nested, or expands too far through aliases.
    """
    try:
        if suffix.lower() == ".json":
            data = json.loads(text, object_pairs_hook=_unique_pairs)
            _check_depth(data)
            return data
        return _parse_yaml(text)
    except yaml.YAMLError as exc:
        raise _schema(f"not valid YAML: {_one_line(exc)}") from None
    except (ValueError, RecursionError) as exc:
        raise _schema(f"not valid JSON: {_one_line(exc)}") from None


def read_document(path: str | Path) -> object:
    """The parsed (untyped) document of the task file at ``path``.

    Raises :class:`TaskUnreadable` when the path cannot be read or the file is larger than
    :data:`MAX_FILE_BYTES`, and :class:`TaskInvalid` (code ``schema``) when it is not valid
    UTF-8 YAML or JSON.
    """
    p = Path(path)
    too_large = TaskUnreadable(
        f"refusing {p}: larger than {MAX_FILE_BYTES // (1024 * 1024)} MiB, which no task file needs"
    )
    try:
        mode = os.stat(p).st_mode
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise TaskUnreadable(f"cannot read {p}: {reason}") from None
    if stat.S_ISDIR(mode):
        raise TaskUnreadable(f"cannot read {p}: it is a directory")
    try:
        # a regular file only (a FIFO would block, a device never ends), the limit
        # counted while reading
        raw = read_bounded(p, MAX_FILE_BYTES, "task file")
    except InputRefused as exc:
        raise (too_large if exc.reason == "too-large" else TaskUnreadable(str(exc))) from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise _schema(f"not UTF-8 text (byte {exc.start})") from None
    return parse_text(text, p.suffix)


# --- pydantic errors as problems ---------------------------------------------------------


def _short(value: object, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())[:300]


def _path(loc: Sequence[object]) -> str:
    """A readable key path; list positions are 1-based like segment and waypoint numbers."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part + 1}]"
        else:
            out += ("." if out else "") + (part if isinstance(part, str) else _short(part))
    return out or "document"


def _hand_of(loc: Sequence[object]) -> Hand | None:
    """The hand a location's first key names (or the key after ``hold``), if it names one."""
    if loc[:1] == ("hold",):
        loc = loc[1:]
    if loc and isinstance(loc[0], str) and loc[0] in ("left", "right"):
        return Hand(loc[0])
    return None


def _inner_model(annotation: object) -> type[BaseModel] | None:
    """The pydantic model an annotation holds (through ``list``, ``Optional``, ...)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in get_args(annotation):
        found = _inner_model(arg)
        if found is not None:
            return found
    return None


def _model_at(model: type[BaseModel] | None, loc: Sequence[object]) -> type[BaseModel] | None:
    """The model that describes the mapping at ``loc`` below ``model`` (None if unknown)."""
    for part in loc:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part) if model is not None else None  # type: ignore[arg-type]
        if field is None:
            return None
        model = _inner_model(field.annotation)
    return model


def _suggestion(model: type[BaseModel] | None, loc: Sequence[object]) -> str | None:
    """The known key the unknown key at ``loc`` was probably meant to be."""
    known = _model_at(model, loc[:-1])
    if known is None or not isinstance(loc[-1], str):
        return None
    close = difflib.get_close_matches(loc[-1], list(known.model_fields), n=1, cutoff=0.6)
    return close[0] if close else None


def _misspellings(
    error: ValidationError, model: type[BaseModel] | None
) -> dict[tuple[object, ...], str]:
    """Unknown keys (by location) whose probable meaning is a key reported missing in the
    same mapping: ``catgory`` where ``category`` is missing."""
    errors = error.errors(include_url=False)
    missing = {tuple(e["loc"]) for e in errors if e["type"] == "missing"}
    out = {}
    for err in errors:
        loc = tuple(err["loc"])
        if err["type"] == "extra_forbidden":
            meant = _suggestion(model, loc)
            if meant is not None and loc[:-1] + (meant,) in missing:
                out[loc] = meant
    return out


def _schema_problems(
    error: ValidationError,
    prefix: tuple[object, ...] = (),
    segment: int | None = None,
    segment_name: str | None = None,
    model: type[BaseModel] | None = None,
) -> list[Problem]:
    """One ``schema`` problem per pydantic error; unknown keys get a did-you-mean from
    ``model`` (the model validated), and a key reported missing because it was misspelt is
    not reported a second time."""
    out = []
    misspelt = _misspellings(error, model)
    explained = {loc[:-1] + (meant,) for loc, meant in misspelt.items()}
    for err in error.errors(include_url=False):
        loc = tuple(err["loc"])
        full = prefix + loc
        kind = err["type"]
        where = f" in {_path(full[:-1])}" if full[:-1] else ""
        if kind == "extra_forbidden":
            meant = _suggestion(model, loc)
            hint = f" (did you mean {meant!r}?)" if meant is not None else ""
            message = f"unknown key {_short(loc[-1])}{where}{hint}"
        elif kind == "missing":
            if loc in explained:
                continue
            message = f"missing key {_short(loc[-1])}{where}"
        elif kind == "value_error":
            message = f"{_path(full)}: {err['msg'].removeprefix('Value error, ')}"
        else:
            message = f"{_path(full)}: {err['msg']}{_quoted_number_hint(err.get('input'))}"
        if segment is None:
            hand = _hand_of(loc[1:]) if loc[:1] == ("start",) else None
        else:
            hand = _hand_of(loc)
        out.append(Problem(ErrorCode.SCHEMA, message, segment, segment_name, hand))
    return out


def _renamed(doc: Any, renames: dict[tuple[object, ...], str]) -> Any:
    """A deep copy of ``doc`` with each misspelt key (by location) renamed as meant."""
    doc = copy.deepcopy(doc)
    for loc, meant in renames.items():
        parent = doc
        for part in loc[:-1]:
            parent = parent[part]
        parent[meant] = parent.pop(loc[-1])
    return doc


def _quoted_number_hint(value: object) -> str:
    """A hint for a number written as text (``duration: "3.0"``)."""
    if not isinstance(value, str):
        return ""
    try:
        float(value)
    except ValueError:
        return ""
    return f" (got the text {_short(value)}: write the number without quotes)"


def _delete(doc: Any, loc: Sequence[object]) -> None:
    """Remove the value at ``loc`` from a nested dict/list document, if it is there."""
    node = doc
    for part in loc[:-1]:
        try:
            node = node[part]
        except (KeyError, IndexError, TypeError):
            return
    if isinstance(node, dict):
        node.pop(loc[-1], None)


def _salvage_segment(
    raw: object, error: ValidationError
) -> tuple[SegmentSpec, frozenset[str | tuple[str, Hand]]] | None:
    """A :class:`SegmentSpec` of what is still usable in a segment with schema problems,
    and the rules that must not run on it because they would read a value set aside.

    Unknown keys are dropped (a misspelt one is read under its probable name); a broken
    ``duration`` becomes NaN with the duration rule skipped; broken ``thresholds``,
    ``grounding``, ``sync`` or ``hold`` are dropped with their rules skipped; a broken hand
    type skips the Table III rules, a broken waypoint list that hand's waypoint rules. A
    broken or missing ``category`` leaves nothing to check (None).
    """
    if not isinstance(raw, dict):
        return None
    doc = copy.deepcopy(raw)
    taint: set[str | tuple[str, Hand]] = set()
    misspelt = _misspellings(error, SegmentSpec)
    explained = {loc[:-1] + (meant,) for loc, meant in misspelt.items()}
    doc = _renamed(doc, misspelt)
    for err in error.errors(include_url=False):
        loc = tuple(err["loc"])
        if loc in misspelt or loc in explained:
            continue
        if err["type"] == "extra_forbidden":
            _delete(doc, loc)
            continue
        top = loc[0] if loc else None
        if top == "category":
            return None
        if top == "duration":
            doc["duration"] = math.nan
            taint.add("duration")
        elif top in ("thresholds",):
            doc.pop("thresholds", None)
            taint.update({"thresholds", "threshold-units"})
        elif top in ("grounding", "sync", "name", "hold"):
            doc.pop(top, None)
            taint.add(str(top))
        elif top in ("left", "right"):
            hand = Hand(top)
            if len(loc) >= 2 and loc[1] == "waypoints":
                if isinstance(doc.get(top), dict):
                    doc[top].pop("waypoints", None)
                taint.update({(k, hand) for k in ("waypoint-numbers", "positions", "waypoints")})
            elif len(loc) >= 2 and loc[1] in ("trajectory", "goal"):
                doc[top].pop(loc[1], None)
                taint.update(TYPE_RULES)
            else:  # the block itself is not a mapping
                doc.pop(top, None)
                taint.update(TYPE_RULES)
                taint.update({(k, hand) for k in ("waypoint-numbers", "positions")})
        else:
            return None
    try:
        return SegmentSpec.model_validate(doc), frozenset(taint)
    except ValidationError:
        return None


# --- building the model ------------------------------------------------------------------


class _Collector:
    """Problems found while turning validated specs into model values."""

    def __init__(self, segment: int | None = None, name: str | None = None) -> None:
        self.segment = segment
        self.name = name
        self.problems: list[Problem] = []

    def add(self, code: ErrorCode, message: str, hand: Hand | None = None) -> None:
        self.problems.append(Problem(code, message, self.segment, self.name, hand))


_NAN_QUAT = (math.nan, math.nan, math.nan, math.nan)


def _pose(spec: PoseSpec, what: str, hand: Hand | None, out: _Collector) -> Pose | None:
    """The :class:`Pose` of a spec, or None (with a problem) if its orientation is unusable."""
    given = [k for k in ("rpy", "quat", "rotation") if getattr(spec, k) is not None]
    if len(given) != 1:
        found = ", ".join(given) if given else "none"
        out.add(
            ErrorCode.SCHEMA, f"{what}: give exactly one of rpy, quat, rotation ({found})", hand
        )
        return None
    position = (spec.position[0], spec.position[1], spec.position[2])
    if spec.rpy is not None:
        if (sentence := angles_finding(spec.rpy)) is not None:
            out.add(ErrorCode.UNITS, f"{what}: {sentence}", hand)
        return Pose.from_rpy(position, spec.rpy)
    if spec.quat is not None and (sentence := quat_order_finding(spec.quat)) is not None:
        out.add(ErrorCode.UNITS, f"{what}: {sentence}", hand)
    numbers = (
        spec.quat if spec.quat is not None else [v for row in spec.rotation or [] for v in row]
    )
    if not all(math.isfinite(v) for v in numbers):
        return Pose(position, _NAN_QUAT)  # reported as numeric by the rules
    if spec.quat is not None:
        q = np.asarray(spec.quat, dtype=float)
        norm = float(np.linalg.norm(q))
        if abs(norm - 1.0) > UNIT_TOLERANCE:
            out.add(ErrorCode.NUMERIC, f"{what}: quat has norm {norm:.6g}, not 1", hand)
            return None
        q = q / norm if q[0] >= 0 else -q / norm
        return Pose(position, (float(q[0]), float(q[1]), float(q[2]), float(q[3])))
    r = np.asarray(spec.rotation, dtype=float)
    off = float(np.max(np.abs(r.T @ r - np.eye(3))))
    det = float(np.linalg.det(r))
    if off > UNIT_TOLERANCE or det <= 0:
        out.add(
            ErrorCode.NUMERIC,
            f"{what}: rotation is not orthonormal with det +1 "
            f"(max |R^T R - I| = {off:.3g}, det = {det:.3g})",
            hand,
        )
        return None
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = position
    return Pose(position, Pose.from_matrix(m).quat)


def _merge(base: Thresholds, spec: ThresholdsSpec | None) -> Thresholds:
    if spec is None:
        return base
    return Thresholds(
        pause=base.pause if spec.pause is None else spec.pause,
        resume=base.resume if spec.resume is None else spec.resume,
        margin=base.margin if spec.margin is None else spec.margin,
    )


def _hand_spec(
    block: HandBlock | None, category: Category, hand: Hand, out: _Collector
) -> HandSpec | None:
    block = block or HandBlock()
    defaults = DEFAULT_TYPES.get(category)
    if defaults is None and (block.trajectory is None or block.goal is None):
        out.add(
            ErrorCode.SCHEMA,
            f"{category.value} has no default spatial types (Table II): "
            f"write {hand.value}.trajectory and {hand.value}.goal",
            hand,
        )
        return None
    traj = SpatialType(block.trajectory) if block.trajectory else defaults[hand][0]  # type: ignore[index]
    goal = SpatialType(block.goal) if block.goal else defaults[hand][1]  # type: ignore[index]
    waypoints = []
    ok = True
    for i, wp in enumerate(block.waypoints, start=1):
        pose = _pose(wp, f"waypoint {i}", hand, out)
        if pose is None:
            ok = False
        else:
            waypoints.append(Waypoint(wp.t, pose))
    return HandSpec(traj, goal, tuple(waypoints)) if ok else None


def _segment(spec: SegmentSpec, base: Thresholds, out: _Collector) -> Segment | None:
    try:
        category = Category.parse(spec.category)
    except ValueError as exc:
        out.add(ErrorCode.SCHEMA, str(exc))
        return None
    out.name = spec.name or category.value
    left = _hand_spec(spec.left, category, Hand.LEFT, out)
    right = _hand_spec(spec.right, category, Hand.RIGHT, out)
    grounding: Grounding | None = Grounding.LEADER_SWITCH if category is Category.SYM else None
    if spec.grounding is not None:
        try:
            grounding = Grounding(spec.grounding)
        except ValueError:
            valid = ", ".join(g.value for g in Grounding)
            out.add(
                ErrorCode.GROUNDING,
                f"unknown grounding {_short(spec.grounding)}"
                f"{did_you_mean(spec.grounding, [g.value for g in Grounding])}; valid: {valid}",
            )
    sync: Sync | None = None
    if spec.sync is not None:
        try:
            sync = Sync(spec.sync)
        except ValueError:
            valid = ", ".join(s.value for s in Sync)
            hint = did_you_mean(spec.sync, [s.value for s in Sync])
            out.add(ErrorCode.SYNC, f"unknown sync {_short(spec.sync)}{hint}; valid: {valid}")
            sync = Sync.NONE if category is Category.LOOSELY else None
    if left is None or right is None:
        return None
    hold = Hold(spec.hold.left, spec.hold.right) if spec.hold is not None else Hold()
    return Segment(
        name=out.name,
        category=category,
        duration=spec.duration,
        left=left,
        right=right,
        thresholds=_merge(base, spec.thresholds),
        grounding=grounding,
        sync=sync,
        hold=hold,
    )


# --- the analysis ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Analysis:
    """What the loader found in a document: the task (None if it could not be built) and
    every problem (schema, numeric and spatial; the temporal check is not part of it)."""

    task: Task | None
    problems: tuple[Problem, ...]

    @property
    def valid(self) -> bool:
        """True when a task was built and no problem was found."""
        return self.task is not None and not self.problems

    @property
    def refused(self) -> bool:
        """True when :func:`parse_task` refuses the document (schema, numeric or units
        problems: numbers that cannot be read as the format means them)."""
        return self.task is None or any(p.code in _REFUSING for p in self.problems)


_REFUSING = frozenset({ErrorCode.SCHEMA, ErrorCode.NUMERIC, ErrorCode.UNITS})


def _part(model: type[BaseModel], value: object) -> Any:
    """``value`` validated as ``model``, or None (its problems are reported elsewhere)."""
    try:
        return model.model_validate(value)
    except ValidationError:
        return None


def _objects(raw: object, out: _Collector) -> tuple[tuple[HeldObject, ...], list[str] | None]:
    """The usable declared objects, and every declared name (None if a name is unknown).
    Problems of their poses (``at``, ``grasp``: orientation forms, unit checks) go to
    ``out``; an object whose pose cannot be built is left out (its problem is reported)."""
    if raw is None:
        return (), []
    if not isinstance(raw, list):
        return (), None
    objects = []
    names: list[str] | None = []
    for i, item in enumerate(raw, start=1):
        spec = _part(ObjectSpec, item)
        if spec is not None and (obj := _object(spec, f"objects[{i}]", out)) is not None:
            objects.append(obj)
        name = item.get("name") if isinstance(item, dict) else None
        if isinstance(name, str) and names is not None:
            names.append(name)
        else:
            names = None
    return tuple(objects), names


def _object(spec: ObjectSpec, where: str, out: _Collector) -> HeldObject | None:
    """The :class:`HeldObject` of a validated spec, or None when a pose of it is unusable."""
    at = None
    if spec.at is not None and (at := _pose(spec.at, f"{where}.at", None, out)) is None:
        return None
    offsets: dict[Hand, Pose | None] = {Hand.LEFT: None, Hand.RIGHT: None}
    for hand in _HANDS if spec.grasp is not None else ():
        given = getattr(spec.grasp, hand.value)
        if given is not None:
            offsets[hand] = _pose(given, f"{where}.grasp.{hand.value}", None, out)
            if offsets[hand] is None:
                return None
    return HeldObject(
        spec.name,
        ObjectShape(spec.shape),
        tuple(spec.size),
        spec.mass,
        spec.max_force,
        at=at,
        squeeze_N=spec.squeeze_N,
        grasp=GraspOffsets(offsets[Hand.LEFT], offsets[Hand.RIGHT]),
    )


def _scene(raw: object) -> Scene | None:
    spec = _part(SceneSpec, raw) if raw is not None else None
    if spec is None:
        return None
    table = spec.table
    boxes = tuple(SceneBox(b.name, _vec(b.position), _vec(b.size)) for b in spec.boxes or ())
    if table is None:
        return Scene(boxes=boxes)
    return Scene(Table(_vec(table.position), _vec(table.size)), boxes)


def _vec(v: Sequence[float]) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def analyse(data: object) -> Analysis:
    """Every problem of a parsed document, and the task if one can be built from it."""
    if not isinstance(data, dict):
        message = (
            "a task file must be a mapping with keys version, name, start, segments; "
            f"got {type(data).__name__}"
        )
        return Analysis(None, (Problem(ErrorCode.SCHEMA, message),))
    problems: list[Problem] = []
    header: TaskHeader | None = None
    try:
        header = TaskHeader.model_validate(data)
    except ValidationError as exc:
        problems.extend(_schema_problems(exc, model=TaskHeader))
        # a misspelt key (``segmnts``, ``start.left.postion``) is read under its probable name
        data = _renamed(data, _misspellings(exc, TaskHeader))

    # each part on its own, so that one broken part does not hide the others' problems
    top = _Collector()
    base = Thresholds()
    inherit_skip: RuleSkip = frozenset()
    raw_defaults = data.get("defaults")
    defaults = _part(DefaultsSpec, raw_defaults) if raw_defaults is not None else None
    if raw_defaults is not None and defaults is None:
        inherit_skip = frozenset({"thresholds", "threshold-units"})  # unknown: do not guess
    elif defaults is not None and defaults.thresholds is not None:
        base = _merge(base, defaults.thresholds)
        findings = threshold_findings(base)
        for sentence in findings:
            top.add(ErrorCode.THRESHOLD, f"defaults: {sentence}")
        units = threshold_unit_findings(base)
        for sentence in units:
            top.add(ErrorCode.UNITS, f"defaults: {sentence}")
        inherit_skip = frozenset(
            ({"thresholds"} if findings else set()) | ({"threshold-units"} if units else set())
        )
    start: dict[Hand, Pose | None] = {}
    raw_start = data.get("start")
    for hand in _HANDS:
        raw_pose = raw_start.get(hand.value) if isinstance(raw_start, dict) else None
        spec = _part(PoseSpec, raw_pose)
        pose = _pose(spec, "start pose", hand, top) if spec is not None else None
        start[hand] = pose
        if pose is None:
            continue
        for sentence in start_pose_findings(pose):
            top.add(ErrorCode.NUMERIC, sentence, hand)
        if (sentence := position_finding(pose.position)) is not None:
            top.add(ErrorCode.UNITS, f"start pose: {sentence}", hand)
    objects, names = _objects(data.get("objects"), top)
    scene = _scene(data.get("scene"))
    problems.extend(top.problems)
    problems.extend(declared_object_problems(objects))
    problems.extend(force_problems(objects))
    if scene is not None:
        problems.extend(scene_problems(scene))

    raw_segments = data.get("segments")
    segments: list[Segment | None] = []
    for index, raw in enumerate(raw_segments if isinstance(raw_segments, list) else (), 1):
        segments.append(_analyse_segment(raw, index, base, inherit_skip, problems))
    problems.extend(hold_problems(names, start, segments))
    problems.extend(placement_problems(objects, scene, start, segments))

    left, right = start.get(Hand.LEFT), start.get(Hand.RIGHT)
    task = None
    built = [s for s in segments if s is not None]
    if (
        header is not None
        and left is not None
        and right is not None
        and len(built) == len(segments)
    ):
        task = Task(
            header.name,
            left,
            right,
            tuple(built),
            header.version,
            header.robot,
            scene=scene,
            objects=objects,
            properties=tuple(TaskProperty(p.name, p.formula) for p in header.properties or ()),
            specs=tuple(TaskSpec(s.name, s.formula) for s in header.specs or ()),
        )
    return Analysis(task, tuple(_ordered(problems)))


def _analyse_segment(
    raw: object, index: int, base: Thresholds, inherit_skip: RuleSkip, problems: list[Problem]
) -> Segment | None:
    name = None
    if isinstance(raw, dict):  # best guess for messages: the name, else the category
        name = next((v for v in (raw.get("name"), raw.get("category")) if isinstance(v, str)), None)
    skip_rules: set[str | tuple[str, Hand]] = set()
    salvaged = False
    try:
        spec = SegmentSpec.model_validate(raw)
    except ValidationError as exc:
        problems.extend(_schema_problems(exc, (), index, name, model=SegmentSpec))
        rescued = _salvage_segment(raw, exc)
        if rescued is None:
            return None
        spec, taint = rescued
        skip_rules |= taint
        salvaged = True
    out = _Collector(index, name)
    segment = _segment(spec, base, out)
    problems.extend(out.problems)
    if segment is None:
        return None
    if spec.thresholds is None:
        skip_rules |= inherit_skip
    problems.extend(segment_problems(segment, index, skip_rules=frozenset(skip_rules)))
    return None if salvaged else segment


def _ordered(problems: Iterable[Problem]) -> list[Problem]:
    """Task-wide problems first, then by segment, each group in the order found."""
    return sorted(problems, key=lambda p: 0 if p.segment is None else p.segment)


def parse_task(data: object) -> Task:
    """The :class:`Task` of a parsed document.

    Raises :class:`TaskInvalid` with every problem of the document when it has a ``schema``
    or ``numeric`` problem. A returned task can still be spatially inconsistent.
    """
    result = analyse(data)
    if result.refused or result.task is None:
        raise TaskInvalid(result.problems)
    return result.task


def analyse_file(path: str | Path) -> Analysis:
    """:func:`analyse` of the file at ``path``; raises :class:`TaskUnreadable` only."""
    try:
        data = read_document(path)
    except TaskInvalid as exc:
        return Analysis(None, exc.problems)
    return analyse(data)


def load_task(path: str | Path) -> Task:
    """The :class:`Task` in the YAML or JSON file at ``path`` (see :func:`parse_task`)."""
    return parse_task(read_document(path))


# --- writing ----------------------------------------------------------------------------


def _pose_doc(pose: Pose) -> dict[str, object]:
    """A pose as a quaternion, or as a rotation matrix where the quaternion would read as
    one in x, y, z, w order (a turn near a half turn), so that the document reloads."""
    if quat_order_finding(pose.quat) is None:
        return {"position": list(pose.position), "quat": list(pose.quat)}
    return {"position": list(pose.position), "rotation": pose.matrix()[:3, :3].tolist()}


def _scene_doc(scene: Scene) -> dict[str, object]:
    """The ``scene`` block of a scene: its table and boxes, each only where it has them."""
    doc: dict[str, object] = {}
    if scene.table is not None:
        doc["table"] = {"position": list(scene.table.position), "size": list(scene.table.size)}
    if scene.boxes:
        doc["boxes"] = [
            {"name": b.name, "position": list(b.position), "size": list(b.size)}
            for b in scene.boxes
        ]
    return doc


def _object_doc(obj: HeldObject) -> dict[str, object]:
    """An ``objects`` entry; ``at``, ``squeeze_N`` and ``grasp`` only where the object has
    them (so an object-free or pose-free task's document does not change)."""
    doc: dict[str, object] = {
        "name": obj.name,
        "shape": obj.shape.value,
        "size": list(obj.size),
        "mass": obj.mass,
        "max_force": obj.max_force,
    }
    if obj.at is not None:
        doc["at"] = _pose_doc(obj.at)
    if obj.squeeze_N is not None:
        doc["squeeze_N"] = obj.squeeze_N
    grasp = {h.value: _pose_doc(p) for h in _HANDS if (p := obj.grasp.of(h)) is not None}
    if grasp:
        doc["grasp"] = grasp
    return doc


def dump_task(task: Task) -> dict[str, object]:
    """A format-version-1 document of ``task`` (orientations as quaternions).

    Spatial types, groundings, syncs and thresholds are written out in full, so
    ``parse_task(dump_task(task))`` rebuilds the same task. The scene, the objects and the
    holds are written only where the task has them.
    """

    def hand_doc(spec: HandSpec) -> dict[str, object]:
        return {
            "trajectory": spec.trajectory.value,
            "goal": spec.goal.value,
            "waypoints": [{"t": w.t, **_pose_doc(w.pose)} for w in spec.waypoints],
        }

    segments = []
    for s in task.segments:
        doc: dict[str, object] = {
            "name": s.name,
            "category": s.category.value,
            "duration": s.duration,
            "left": hand_doc(s.left),
            "right": hand_doc(s.right),
            "thresholds": {
                "pause": s.thresholds.pause,
                "resume": s.thresholds.resume,
                "margin": s.thresholds.margin,
            },
        }
        if s.grounding is not None:
            doc["grounding"] = s.grounding.value
        if s.sync is not None:
            doc["sync"] = s.sync.value
        if not s.hold.empty:
            doc["hold"] = {h.value: s.hold.of(h) for h in _HANDS if s.hold.of(h) is not None}
        segments.append(doc)
    out: dict[str, object] = {
        "version": task.version,
        "name": task.name,
        "start": {"left": _pose_doc(task.start_left), "right": _pose_doc(task.start_right)},
    }
    if task.scene is not None:
        out["scene"] = _scene_doc(task.scene)
    if task.objects:
        out["objects"] = [_object_doc(o) for o in task.objects]
    out["segments"] = segments
    if task.properties:
        out["properties"] = [{"name": p.name, "formula": p.formula} for p in task.properties]
    if task.specs:
        out["specs"] = [{"name": s.name, "formula": s.formula} for s in task.specs]
    return out
