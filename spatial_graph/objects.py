"""The rules a held object imposes on a task (code ``object``), and the checks of the
declared objects and scene themselves.

A rigid object held by both hands fixes the pose of one hand relative to the other, so:

* both hands may hold one object only in a segment whose category couples them
  (``sym``, ``asym_l_dom``, ``asym_r_dom``, or a one-handed category where the other hand
  follows along); in ``uncoord_bi`` and ``loosely`` the hands move independently and would
  tear or crush it;
* the demonstrated relative pose of the two hands must stay constant over the segment:
  it may change by at most :data:`MAX_RELATIVE_SHIFT_M` (5 mm) and
  :data:`MAX_RELATIVE_TURN_RAD` (0.05 rad) from the segment's first sample;
* a hand that holds one object cannot hold another in the next segment without a release
  (a segment where it holds nothing) in between;
* every name a ``hold`` uses must be a declared object.

The samples of a segment are its start (each hand's pose entering it: its last demonstrated
pose before, or its start pose) and every waypoint time of either hand; a hand is
interpolated between its own waypoints as the controller moves it (straight line in
position, geodesic in orientation, minimum-jerk timing) and rests at its entry pose when
it has none. We compare every sample, not only the last, to
the first: a rigid object forbids a change in the middle as much as one at the end.

Examples
--------
>>> from spatial_graph.bundled import load_bundled
>>> task = load_bundled("roll-dough-objects")
>>> [o.name for o in task.objects], task.segments[2].hold.both
(['rolling-pin', 'bowl'], 'rolling-pin')
>>> task_object_problems(task)
()
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from spatial_graph.errors import ErrorCode, Problem
from spatial_graph.model import (
    TABLE_NAME,
    HeldObject,
    ObjectShape,
    Pose,
    Scene,
    SceneBox,
    Segment,
    Task,
    Waypoint,
)
from spatial_graph.units import length_finding, mass_finding, position_finding
from spatial_graph.vocabulary import Category, Hand

__all__ = [
    "GRASP_TOLERANCE_M",
    "GRASP_TOLERANCE_RAD",
    "grasp_offset",
    "grasp_point",
    "brought_pose",
    "two_handed",
    "MAX_RELATIVE_SHIFT_M",
    "MAX_RELATIVE_TURN_RAD",
    "INDEPENDENT_CATEGORIES",
    "entry_poses",
    "relative_pose_change",
    "declared_object_problems",
    "scene_problems",
    "hold_problems",
    "force_problems",
    "MAX_GRASP_OFFSET_M",
    "MAX_BOX_PENETRATION_M",
    "RESERVED_BOX_NAMES",
    "box_penetration",
    "placement_problems",
    "task_object_problems",
]

#: Largest change [m] of the hands' demonstrated relative position while both hold one object.
MAX_RELATIVE_SHIFT_M = 0.005
#: Largest change [rad] of the hands' demonstrated relative orientation while both hold one.
MAX_RELATIVE_TURN_RAD = 0.05
#: Categories whose hands move independently: both hands may not hold one object there.
INDEPENDENT_CATEGORIES = frozenset({Category.UNCOORD_BI, Category.LOOSELY})

_HANDS = (Hand.LEFT, Hand.RIGHT)

#: Farthest a grasp offset's position may lie from its object's centre [m]: a grasp further
#: away is not on the object (a slip of units or of frames, world instead of object).
MAX_GRASP_OFFSET_M = 0.5
#: Deepest a resting object may sink into a fixed box [m]: deeper, the physics would push
#: it out at the first step (a contact's usual few millimetres are allowed).
MAX_BOX_PENETRATION_M = 0.005
#: Names a scene box may not take: the table's (:data:`~spatial_graph.model.TABLE_NAME`,
#: which :meth:`~spatial_graph.model.Scene.fixed_boxes` gives it) and the simulation's floor.
RESERVED_BOX_NAMES = frozenset({TABLE_NAME, "floor"})

#: Largest distance [m] between a hand's TCP and its grasp point on a resting object for
#: the hand to take it: the validation demands it of the demonstrated pose a first holder
#: arrives at, the simulation of the pose the hand really reaches.
GRASP_TOLERANCE_M = 0.02
#: Largest angle [rad] between a hand's orientation and its grasp's, checked only for a
#: grasp offset the file gives (a default grasp fixes no orientation).
GRASP_TOLERANCE_RAD = 0.35


def two_handed(segments: Iterable[Segment | None], name: str) -> bool:
    """True when some segment of ``segments`` (a task's, in order; ``None`` for one that
    could not be built) holds object ``name`` in both hands: every grasp of it then takes
    the two-handed default offsets of :func:`grasp_offset`, a first one-handed grasp
    included (the other hand joins later at the other end). The simulation, the
    feasibility check and the arrival rule all use this definition.

    >>> from spatial_graph.bundled import load_bundled
    >>> task = load_bundled("roll-dough-objects")
    >>> two_handed(task.segments, "rolling-pin"), two_handed(task.segments, "bowl")
    (True, False)
    """
    return any(seg is not None and seg.hold.both == name for seg in segments)


def brought_pose(tcp_positions: np.ndarray) -> np.ndarray:
    """The 4x4 pose an object without a resting pose takes when its first grasp is made,
    from the (k, 3) TCP positions [m] of the k hands (1 or 2, left first) that grasp it:
    centred between them, its local z axis (the grip axis) from the left TCP to the right
    one, its x axis horizontal (identity orientation for one hand). The simulation brings
    the object there and the feasibility check places it there.

    >>> brought_pose(np.array([[0.4, 0.2, 0.0], [0.4, -0.2, 0.0]]))[:3, 2].round(6).tolist()
    [0.0, -1.0, 0.0]
    """
    tcp = np.asarray(tcp_positions, dtype=float)
    out = np.eye(4)
    out[:3, 3] = tcp.mean(axis=0)
    if len(tcp) == 2:
        z = tcp[1] - tcp[0]
        if np.linalg.norm(z) > 1e-9:
            z = z / np.linalg.norm(z)
            ref = np.array([0.0, 0.0, 1.0]) if abs(z[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
            x = np.cross(ref, z)
            x /= np.linalg.norm(x)
            out[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    return out


def grasp_offset(obj: HeldObject, hand: Hand, two_handed: bool) -> Pose:
    """Where ``hand`` grasps ``obj``: its TCP pose in the object's frame.

    The offset the file gives in ``grasp``, else the default: for an object held in both
    hands (``two_handed``) the left TCP at (0, 0, -h) and the right at (0, 0, +h), ``h``
    :attr:`~spatial_graph.model.HeldObject.grip_half_length` (the object's local z axis,
    a cylinder's axis, runs from the left grasp to the right one); for one hand the
    object's origin. Default offsets have the identity orientation, which means "any": only
    their position is checked.

    >>> from spatial_graph.model import ObjectShape
    >>> pin = HeldObject("pin", ObjectShape.CYLINDER, (0.025, 0.2), 0.8, 40.0)
    >>> grasp_offset(pin, Hand.LEFT, True).position, grasp_offset(pin, Hand.RIGHT, True).position
    ((0.0, 0.0, -0.2), (0.0, 0.0, 0.2))
    >>> grasp_offset(pin, Hand.RIGHT, False).position
    (0.0, 0.0, 0.0)
    """
    given = obj.grasp.of(hand)
    if given is not None:
        return given
    if not two_handed:
        return Pose((0.0, 0.0, 0.0))
    h = obj.grip_half_length
    return Pose((0.0, 0.0, -h if hand is Hand.LEFT else h))


def grasp_point(obj: HeldObject, hand: Hand, two_handed: bool, object_pose: Pose) -> Pose:
    """The world pose of ``hand``'s grasp on ``obj`` when the object is at ``object_pose``:
    ``object_pose`` times :func:`grasp_offset`.

    A flat tray 0.5 m wide in y, turned so that its local z axis (its 0.25 m half-extent)
    runs along the world's -y, from the left hand to the right one:

    >>> from spatial_graph.model import ObjectShape
    >>> tray = HeldObject("tray", ObjectShape.BOX, (0.15, 0.01, 0.25), 0.5, 30.0)
    >>> at = Pose.from_rpy((0.4, 0.0, 0.0), (math.pi / 2, 0.0, 0.0))
    >>> [round(v, 3) + 0.0 for v in grasp_point(tray, Hand.LEFT, True, at).position]
    [0.4, 0.25, 0.0]
    """
    m = object_pose.matrix() @ grasp_offset(obj, hand, two_handed).matrix()
    return Pose.from_matrix(m)


def _finite(pose: Pose) -> bool:
    return all(math.isfinite(v) for v in (*pose.position, *pose.quat))


def entry_poses(
    start: Mapping[Hand, Pose | None], segments: Sequence[Segment | None]
) -> list[dict[Hand, Pose | None]]:
    """Each hand's demonstrated pose entering each segment (None where unknown: a segment
    before it could not be built)."""
    current: dict[Hand, Pose | None] = {h: start.get(h) for h in _HANDS}
    out = []
    for seg in segments:
        out.append(dict(current))
        for hand in _HANDS:
            if seg is None:
                current[hand] = None
            elif seg.hand(hand).waypoints:
                current[hand] = seg.hand(hand).waypoints[-1].pose
    return out


def _slerp(q0: np.ndarray, q1: np.ndarray, s: float) -> np.ndarray:
    dot = float(np.dot(q0, q1))
    if dot < 0:
        q1, dot = -q1, -dot
    if dot > 0.9995:
        q = q0 + s * (q1 - q0)
        return q / np.linalg.norm(q)
    theta = math.acos(dot)
    return (math.sin((1 - s) * theta) * q0 + math.sin(s * theta) * q1) / math.sin(theta)


def _pose_at(entry: Pose, waypoints: Sequence[Waypoint], t: float) -> np.ndarray:
    """The 4x4 pose at ``t`` of a hand that enters at ``entry`` and passes its waypoints."""
    times = [0.0] + [w.t for w in waypoints]
    poses = [entry] + [w.pose for w in waypoints]
    if t >= times[-1]:
        return poses[-1].matrix()
    i = max(k for k in range(len(times)) if times[k] <= t)
    u = (t - times[i]) / (times[i + 1] - times[i])
    s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)  # the controller's minimum-jerk timing
    a, b = poses[i], poses[i + 1]
    p = (1 - s) * np.asarray(a.position) + s * np.asarray(b.position)
    q = _slerp(np.asarray(a.quat), np.asarray(b.quat), s)
    return Pose((float(p[0]), float(p[1]), float(p[2])), tuple(float(v) for v in q)).matrix()  # type: ignore[arg-type]


def relative_pose_change(
    segment: Segment, entry_left: Pose, entry_right: Pose
) -> tuple[float, float, float] | None:
    """(largest shift [m], largest turn [rad], time [s] of the worst sample) of the right
    hand in the left hand's frame, against the segment's first sample; None when the
    segment's numbers are not usable (reported as ``numeric`` elsewhere)."""
    wps = (*segment.left.waypoints, *segment.right.waypoints)
    if not (math.isfinite(segment.duration) and _finite(entry_left) and _finite(entry_right)):
        return None
    if not all(math.isfinite(w.t) and _finite(w.pose) for w in wps):
        return None
    for spec in (segment.left, segment.right):
        times = [w.t for w in spec.waypoints]
        if any(b <= a for a, b in zip([0.0, *times], times, strict=False)):
            return None  # times not increasing: a numeric problem

    def relative(t: float) -> np.ndarray:
        left = _pose_at(entry_left, segment.left.waypoints, t)
        right = _pose_at(entry_right, segment.right.waypoints, t)
        return np.linalg.inv(left) @ right

    first = relative(0.0)
    worst = (0.0, 0.0, 0.0)
    for t in sorted({w.t for w in wps}):
        rel = relative(t)
        shift = float(np.linalg.norm(rel[:3, 3] - first[:3, 3]))
        cos = (float(np.trace(first[:3, :3].T @ rel[:3, :3])) - 1.0) / 2.0
        turn = math.acos(max(-1.0, min(1.0, cos)))
        if shift / MAX_RELATIVE_SHIFT_M + turn / MAX_RELATIVE_TURN_RAD > (
            worst[0] / MAX_RELATIVE_SHIFT_M + worst[1] / MAX_RELATIVE_TURN_RAD
        ):
            worst = (shift, turn, t)
    return worst


def declared_object_problems(objects: Sequence[HeldObject]) -> tuple[Problem, ...]:
    """Problems of the declared objects themselves: a repeated name (``object``), a size
    that does not fit the shape (``schema``), numbers not finite and positive
    (``numeric``), numbers probably in the wrong unit (``units``)."""
    out: list[Problem] = []
    seen: set[str] = set()
    for i, obj in enumerate(objects, start=1):
        where = f"objects[{i}] {obj.name!r}"
        if obj.name in seen:
            out.append(Problem(ErrorCode.OBJECT, f"{where}: the name is declared twice"))
        seen.add(obj.name)
        names = obj.shape.size_names
        if len(obj.size) != len(names):
            out.append(
                Problem(
                    ErrorCode.SCHEMA,
                    f"{where}: a {obj.shape.value}'s size is [{', '.join(names)}] "
                    f"({len(names)} number{'s' if len(names) > 1 else ''}), got {len(obj.size)}",
                )
            )
        else:
            for name, value in zip(names, obj.size, strict=True):
                if not math.isfinite(value) or value <= 0:
                    out.append(
                        Problem(
                            ErrorCode.NUMERIC,
                            f"{where}: {name} must be a finite length > 0 [m], got {value}",
                        )
                    )
                elif (sentence := length_finding(f"{where}: {name}", value)) is not None:
                    out.append(Problem(ErrorCode.UNITS, sentence))
        for key, unit in (("mass", "kg"), ("max_force", "N")):
            value = getattr(obj, key)
            if not math.isfinite(value) or value <= 0:
                out.append(
                    Problem(
                        ErrorCode.NUMERIC,
                        f"{where}: {key} must be a finite number > 0 [{unit}], got {value}",
                    )
                )
        if (sentence := mass_finding(obj.mass)) is not None:
            out.append(Problem(ErrorCode.UNITS, f"{where}: {sentence}"))
        out.extend(_resting_problems(obj, where))
    return tuple(out)


def force_problems(objects: Sequence[HeldObject]) -> tuple[Problem, ...]:
    """Problems (code ``force``) of the declared objects' squeeze: a ``squeeze_N`` not
    below the object's ``max_force`` (the grasp would slip under its own squeeze). Numbers
    that are not finite are ``numeric`` problems of :func:`declared_object_problems`.

    >>> from spatial_graph.model import ObjectShape
    >>> box = HeldObject("box", ObjectShape.BOX, (0.1, 0.1, 0.1), 1.0, 40.0, squeeze_N=50.0)
    >>> print(force_problems([box])[0].message)  # doctest: +NORMALIZE_WHITESPACE
    objects[1] 'box': squeeze_N 50 N is not below max_force 40 N (the grasp would slip
    under its own squeeze)
    """
    out: list[Problem] = []
    for i, obj in enumerate(objects, start=1):
        squeeze, limit = obj.squeeze_N, obj.max_force
        if squeeze is None or not (math.isfinite(squeeze) and math.isfinite(limit)):
            continue
        if limit > 0 and squeeze >= limit:
            out.append(
                Problem(
                    ErrorCode.FORCE,
                    f"objects[{i}] {obj.name!r}: squeeze_N {squeeze:g} N is not below "
                    f"max_force {limit:g} N (the grasp would slip under its own squeeze)",
                )
            )
    return tuple(out)


def _resting_problems(obj: HeldObject, where: str) -> list[Problem]:
    """Problems of an object's ``at``, ``squeeze_N`` and ``grasp`` on their own."""
    out: list[Problem] = []
    if obj.at is not None:
        if not _finite(obj.at):
            out.append(Problem(ErrorCode.NUMERIC, f"{where}: at holds a non-finite number"))
        elif (sentence := position_finding(obj.at.position)) is not None:
            out.append(Problem(ErrorCode.UNITS, f"{where}: at: {sentence}"))
    squeeze = obj.squeeze_N
    if squeeze is not None and (not math.isfinite(squeeze) or squeeze < 0):
        out.append(
            Problem(
                ErrorCode.NUMERIC,
                f"{where}: squeeze_N must be a finite number >= 0 [N], got {squeeze}",
            )
        )
    for hand in _HANDS:
        offset = obj.grasp.of(hand)
        if offset is None:
            continue
        what = f"{where}: grasp.{hand.value}"
        if not _finite(offset):
            out.append(
                Problem(ErrorCode.NUMERIC, f"{what} holds a non-finite number", None, None, hand)
            )
            continue
        distance = float(np.linalg.norm(offset.position))
        if distance > MAX_GRASP_OFFSET_M:
            out.append(
                Problem(
                    ErrorCode.OBJECT,
                    f"{what} lies {distance:.3g} m from the object's centre, more than "
                    f"{MAX_GRASP_OFFSET_M} m: a grasp offset is in the object's frame, in "
                    "metres",
                    None,
                    None,
                    hand,
                )
            )
    return out


def scene_problems(scene: Scene) -> tuple[Problem, ...]:
    """Problems of the scene's table and boxes: sizes finite and positive (``numeric``),
    position and sizes plausible in metres (``units``); box names unique and not
    ``table`` or ``floor`` (``object``)."""
    out: list[Problem] = []
    if scene.table is not None:
        out.extend(_box_problems("scene.table", scene.table.position, scene.table.size))
    seen: set[str] = set()
    for i, box in enumerate(scene.boxes, start=1):
        where = f"scene.boxes[{i}] {box.name!r}"
        if box.name in RESERVED_BOX_NAMES:
            out.append(
                Problem(
                    ErrorCode.OBJECT,
                    f"{where}: the name {box.name!r} is reserved (the scene's "
                    f"{'table block' if box.name == TABLE_NAME else 'floor'}); name the box "
                    "after what it is, such as 'shelf'",
                )
            )
        elif box.name in seen:
            out.append(Problem(ErrorCode.OBJECT, f"{where}: the name is used by another box"))
        seen.add(box.name)
        out.extend(_box_problems(where, box.position, box.size))
    return tuple(out)


def _box_problems(where: str, position: Sequence[float], size: Sequence[float]) -> list[Problem]:
    """A fixed box's position finite and in metres, half-extents finite, > 0 and in metres."""
    out: list[Problem] = []
    if not all(math.isfinite(v) for v in position):
        out.append(Problem(ErrorCode.NUMERIC, f"{where}: position holds a non-finite number"))
    elif (sentence := position_finding(position)) is not None:
        out.append(Problem(ErrorCode.UNITS, f"{where}: {sentence}"))
    for axis, value in zip("xyz", size, strict=True):
        what = f"{where}: half-extent {axis}"
        if not math.isfinite(value) or value <= 0:
            out.append(
                Problem(ErrorCode.NUMERIC, f"{what} must be a finite length > 0 [m], got {value}")
            )
        elif (sentence := length_finding(what, value)) is not None:
            out.append(Problem(ErrorCode.UNITS, sentence))
    return out


def _support(obj: HeldObject, pose: Pose, n: np.ndarray) -> float:
    """The support function of ``obj`` at ``pose``: its farthest extent along unit ``n``."""
    rotation = pose.matrix()[:3, :3]
    centre = float(np.dot(pose.position, n))
    local = rotation.T @ n
    if obj.shape is ObjectShape.BOX:
        return centre + float(np.dot(np.abs(local), obj.size))
    if obj.shape is ObjectShape.SPHERE:
        return centre + float(obj.size[0])
    radius, half = obj.size
    along = abs(float(local[2]))
    return centre + half * along + radius * math.sqrt(max(0.0, 1.0 - along * along))


def _directions() -> np.ndarray:
    """Unit directions spread over a half sphere (a Fibonacci lattice, 400 of them)."""
    k = np.arange(400) + 0.5
    z = k / 400.0
    phi = math.pi * (3.0 - math.sqrt(5.0)) * k
    r = np.sqrt(1.0 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


_DIRECTIONS = _directions()


def box_penetration(obj: HeldObject, pose: Pose, box: SceneBox) -> float:
    """How deep [m] ``obj`` at ``pose`` sinks into the fixed ``box`` (0 when apart): the
    least overlap of the two along any direction, that is the shortest push that
    separates them.

    The directions tried are the box's and the object's axes, their cross products and 400
    spread over the sphere, so the depth is exact for faces against faces (an object lying
    on a table) and at most a little too deep otherwise.

    >>> cup = HeldObject("cup", ObjectShape.CYLINDER, (0.04, 0.05), 0.2, 20.0)
    >>> table = SceneBox("table", (0.5, 0.0, -0.1), (0.3, 0.4, 0.05))
    >>> box_penetration(cup, Pose((0.45, 0.0, 0.0)), table)  # standing on the top face
    0.0
    >>> round(box_penetration(cup, Pose((0.45, 0.0, -0.01)), table), 6)
    0.01
    """
    if not (_finite(pose) and all(math.isfinite(v) for v in (*box.position, *box.size))):
        return 0.0
    rotation = pose.matrix()[:3, :3]
    axes = [np.eye(3)[i] for i in range(3)] + [rotation[:, i] for i in range(3)]
    crosses = [np.cross(a, b) for a in axes[:3] for b in axes[3:]]
    candidates = [v / np.linalg.norm(v) for v in (*axes, *crosses) if np.linalg.norm(v) > 1e-9]
    depth = math.inf
    centre = np.asarray(box.position, dtype=float)
    half = np.asarray(box.size, dtype=float)
    for n in (*candidates, *_DIRECTIONS):
        box_extent = float(np.dot(np.abs(n), half))
        box_hi, box_lo = float(centre @ n) + box_extent, float(centre @ n) - box_extent
        obj_hi, obj_lo = _support(obj, pose, n), -_support(obj, pose, -n)
        overlap = min(obj_hi - box_lo, box_hi - obj_lo)
        if overlap <= 0:
            return 0.0
        depth = min(depth, overlap)
    return float(depth)


def _angle(a: Pose, b: Pose) -> float:
    """The angle [rad] of the rotation between two orientations."""
    dot = abs(float(np.dot(a.quat, b.quat)))
    return 2.0 * math.acos(min(1.0, dot))


def placement_problems(
    objects: Sequence[HeldObject],
    scene: Scene | None,
    start: Mapping[Hand, Pose | None],
    segments: Sequence[Segment | None],
) -> tuple[Problem, ...]:
    """Problems (code ``object``) of where objects rest and where the hands grasp them:

    * a grasp offset is given for a hand that never holds that object;
    * a resting object (with ``at``) is not where its first holder arrives: each hand
      holding it in its first holding segment must enter that segment within
      :data:`GRASP_TOLERANCE_M` of its :func:`grasp_point`, and within
      :data:`GRASP_TOLERANCE_RAD` of its orientation when the file gives that hand's
      offset;
    * a resting object sinks more than :data:`MAX_BOX_PENETRATION_M` into a fixed box.

    ``segments[k]`` is segment ``k + 1``, None where it could not be built: a hand whose
    entry pose is unknown there is not checked."""
    out: list[Problem] = []
    entries = entry_poses(start, segments)
    for i, obj in enumerate(objects, start=1):
        where = f"objects[{i}] {obj.name!r}"
        holders = {
            hand
            for seg in segments
            if seg is not None
            for hand in _HANDS
            if seg.hold.of(hand) == obj.name
        }
        for hand in _HANDS:
            if obj.grasp.of(hand) is not None and hand not in holders and None not in segments:
                out.append(
                    Problem(
                        ErrorCode.OBJECT,
                        f"{where}: grasp.{hand.value} is given, but the {hand.value} hand "
                        "never holds the object",
                        None,
                        None,
                        hand,
                    )
                )
        if obj.at is None or not _finite(obj.at):
            continue
        for box in scene.fixed_boxes() if scene is not None else ():
            depth = box_penetration(obj, obj.at, box)
            if depth > MAX_BOX_PENETRATION_M:
                out.append(
                    Problem(
                        ErrorCode.OBJECT,
                        f"{where}: resting at its 'at' pose it sinks {_fmt_mm(depth)} into "
                        f"the fixed box {box.name!r} (at most "
                        f"{_fmt_mm(MAX_BOX_PENETRATION_M)}: the physics would push it out); "
                        "raise it onto the box's surface",
                    )
                )
        out.extend(_arrival_problems(obj, where, entries, segments))
    return tuple(out)


def _arrival_problems(
    obj: HeldObject,
    where: str,
    entries: Sequence[Mapping[Hand, Pose | None]],
    segments: Sequence[Segment | None],
) -> list[Problem]:
    """The hands of ``obj``'s first holding segment that do not arrive at their grasp."""
    out: list[Problem] = []
    for k, seg in enumerate(segments, start=1):
        if seg is None:
            return out  # the first holding segment is unknown: nothing to check
        hands = [h for h in _HANDS if seg.hold.of(h) == obj.name]
        if not hands:
            continue
        both = two_handed(segments, obj.name)
        advice = (
            "start the hand at the grasp point"
            if k == 1
            else "end the hand's previous segment at the grasp point"
        ) + ", or move the object"
        for hand in hands:
            entry = entries[k - 1][hand]
            if entry is None or not _finite(entry):
                continue
            target = grasp_point(obj, hand, both, obj.at)  # type: ignore[arg-type]
            distance = float(np.linalg.norm(np.subtract(entry.position, target.position)))
            turn = _angle(entry, target) if obj.grasp.of(hand) is not None else 0.0
            if distance > GRASP_TOLERANCE_M:
                out.append(
                    Problem(
                        ErrorCode.OBJECT,
                        f"holds {obj.name!r} ({where}), which rests at its 'at' pose, but "
                        f"the hand enters the segment {_fmt_mm(distance)} from its grasp "
                        f"point {_vector(target.position)} (at most "
                        f"{_fmt_mm(GRASP_TOLERANCE_M)}); {advice}",
                        k,
                        seg.name,
                        hand,
                    )
                )
            elif turn > GRASP_TOLERANCE_RAD:
                out.append(
                    Problem(
                        ErrorCode.OBJECT,
                        f"holds {obj.name!r} ({where}), which rests at its 'at' pose, but "
                        f"the hand enters the segment turned {turn:.3f} rad from its grasp "
                        f"orientation (at most {GRASP_TOLERANCE_RAD} rad)",
                        k,
                        seg.name,
                        hand,
                    )
                )
        return out
    return out


def _vector(values: Sequence[float]) -> str:
    return "[" + ", ".join(f"{round(v, 6) + 0.0:.3g}" for v in values) + "]"


def _fmt_mm(metres: float) -> str:
    return f"{1e3 * metres:.1f} mm"


def hold_problems(
    names: Sequence[str] | None,
    start: Mapping[Hand, Pose | None],
    segments: Sequence[Segment | None],
) -> tuple[Problem, ...]:
    """Problems (code ``object``) of the segments' holds. ``names`` are the declared
    objects' names (None when they are unknown, as in a broken ``objects`` block: that skips
    the unknown-name rule); ``segments[k]`` is segment ``k + 1``, None where it could not be
    built."""
    out: list[Problem] = []
    entries = entry_poses(start, segments)
    for k, seg in enumerate(segments, start=1):
        if seg is None:
            continue

        def add(message: str, hand: Hand | None = None, seg: Segment = seg, k: int = k) -> None:
            out.append(Problem(ErrorCode.OBJECT, message, k, seg.name, hand))

        for hand in _HANDS:
            held = seg.hold.of(hand)
            if held is None or names is None or held in names:
                continue
            known = f"declared objects: {', '.join(names)}" if names else "none are declared"
            add(f"holds unknown object {held!r} ({known})", hand)
        both = seg.hold.both
        if both is not None:
            if seg.category in INDEPENDENT_CATEGORIES:
                cat = seg.category.value
                article = "an" if cat[0] in "aeiou" else "a"
                add(
                    f"both hands hold {both!r} in {article} {cat} segment, where the "
                    "hands move independently and would tear or crush it; make the segment "
                    "sym or asym_*, or let one hand hold it"
                )
            else:
                left, right = entries[k - 1][Hand.LEFT], entries[k - 1][Hand.RIGHT]
                change = None
                if left is not None and right is not None:
                    change = relative_pose_change(seg, left, right)
                if change is not None and (
                    change[0] > MAX_RELATIVE_SHIFT_M or change[1] > MAX_RELATIVE_TURN_RAD
                ):
                    shift, turn, t = change
                    add(
                        f"both hands hold {both!r}, but their demonstrated relative pose "
                        f"changes by {_fmt_mm(shift)} and {turn:.3f} rad between the "
                        f"segment's first sample and t = {t:g} s (a rigid object allows at "
                        f"most {_fmt_mm(MAX_RELATIVE_SHIFT_M)} and {MAX_RELATIVE_TURN_RAD} rad)"
                    )
        previous = segments[k - 2] if k >= 2 else None
        if previous is None:
            continue
        for hand in _HANDS:
            before, now = previous.hold.of(hand), seg.hold.of(hand)
            if before is not None and now is not None and before != now:
                add(
                    f"holds {now!r} right after holding {before!r} in segment {k - 1} "
                    f"{previous.name!r}, without a release; add a segment where the hand "
                    "holds nothing in between",
                    hand,
                )
    return tuple(out)


def task_object_problems(task: Task) -> tuple[Problem, ...]:
    """Every object and scene problem of ``task`` (declared objects and their squeeze,
    scene, holds, resting poses and grasps)."""
    out = list(declared_object_problems(task.objects))
    out.extend(force_problems(task.objects))
    if task.scene is not None:
        out.extend(scene_problems(task.scene))
    start = {Hand.LEFT: task.start_left, Hand.RIGHT: task.start_right}
    out.extend(hold_problems([o.name for o in task.objects], start, task.segments))
    out.extend(placement_problems(task.objects, task.scene, start, task.segments))
    return tuple(out)
