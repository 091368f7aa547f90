"""The task model: immutable values for poses, waypoints, hand blocks, segments and tasks.

A :class:`Task` is what the loader builds from a file after the schema and numeric checks;
it can still be spatially inconsistent (that is what :mod:`spatial_graph.validate` finds).
Spatial types are always resolved: where a file leaves them out the category's Table II
defaults were filled in by the loader. A task may also carry a :class:`Scene` (a table) and
the :class:`HeldObject` s its segments' :class:`Hold` s name; a task without them has
``scene=None``, no ``objects`` and empty holds, and no object rule applies to it.

Examples
--------
>>> p = Pose.from_rpy((0.35, 0.22, 0.05), (0.0, 0.0, 0.0))
>>> p.matrix()[:3, 3].tolist()
[0.35, 0.22, 0.05]
>>> p.mirrored().position
(0.35, -0.22, 0.05)
>>> Hold(left="pin", right="pin").both
'pin'
>>> HeldObject("pin", ObjectShape.CYLINDER, (0.025, 0.3), 0.8, 40.0).mass
0.8
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from enum import Enum

import numpy as np

from spatial_graph.vocabulary import Category, Grounding, Hand, SpatialType, Sync

__all__ = [
    "Pose",
    "Waypoint",
    "HandSpec",
    "Thresholds",
    "Hold",
    "ObjectShape",
    "HeldObject",
    "GraspOffsets",
    "DEFAULT_SQUEEZE_N",
    "TaskProperty",
    "TaskSpec",
    "Table",
    "Scene",
    "SceneBox",
    "TABLE_NAME",
    "Segment",
    "Task",
    "rpy_to_quat",
    "quat_to_matrix",
    "matrix_to_quat",
]

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


def rpy_to_quat(rpy: Sequence[float]) -> Quat:
    """Unit quaternion (w, x, y, z) of roll-pitch-yaw, XYZ extrinsic (R = Rz Ry Rx)."""
    r, p, y = (float(v) for v in rpy)
    cr, sr = np.cos(r / 2), np.sin(r / 2)
    cp, sp = np.cos(p / 2), np.sin(p / 2)
    cy, sy = np.cos(y / 2), np.sin(y / 2)
    w = cr * cp * cy + sr * sp * sy
    x = sr * cp * cy - cr * sp * sy
    yq = cr * sp * cy + sr * cp * sy
    z = cr * cp * sy - sr * sp * cy
    return _canonical((w, x, yq, z))


def _canonical(q: Sequence[float]) -> Quat:
    """Normalised quaternion with non-negative w (q and -q are the same rotation)."""
    a = np.asarray(q, dtype=float)
    a = a / np.linalg.norm(a)
    if a[0] < 0:
        a = -a
    return (float(a[0]), float(a[1]), float(a[2]), float(a[3]))


def quat_to_matrix(q: Sequence[float]) -> np.ndarray:
    """3x3 rotation matrix of a unit quaternion (w, x, y, z)."""
    w, x, y, z = (float(v) for v in q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_to_quat(rotation: np.ndarray) -> Quat:
    """Unit quaternion (w, x, y, z) of a 3x3 rotation matrix (Shepperd's method)."""
    m = np.asarray(rotation, dtype=float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = (0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s)
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = ((m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s)
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = ((m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s)
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = ((m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s)
    return _canonical(q)


@dataclass(frozen=True)
class Pose:
    """A pose in the world (robot base) frame: position [m] and unit quaternion (w, x, y, z)."""

    position: Vec3
    quat: Quat = (1.0, 0.0, 0.0, 0.0)

    @classmethod
    def from_rpy(cls, position: Sequence[float], rpy: Sequence[float]) -> Pose:
        """Pose from a position [m] and roll-pitch-yaw [rad], XYZ extrinsic."""
        return cls(_vec3(position), rpy_to_quat(rpy))

    @classmethod
    def from_matrix(cls, matrix: np.ndarray) -> Pose:
        """Pose of a 4x4 homogeneous matrix."""
        m = np.asarray(matrix, dtype=float)
        return cls(_vec3(m[:3, 3]), matrix_to_quat(m[:3, :3]))

    def matrix(self) -> np.ndarray:
        """The 4x4 homogeneous matrix ``xi`` of this pose."""
        m = np.eye(4)
        m[:3, :3] = quat_to_matrix(self.quat)
        m[:3, 3] = self.position
        return m

    def mirrored(self) -> Pose:
        """Mirror image in the x-z plane (y -> -y), the pose a mirrored task demands."""
        flip = np.diag([1.0, -1.0, 1.0])
        m = self.matrix()
        mm = np.eye(4)
        mm[:3, :3] = flip @ m[:3, :3] @ flip
        mm[:3, 3] = flip @ m[:3, 3]
        return Pose.from_matrix(mm)


def _vec3(v: Sequence[float]) -> Vec3:
    a, b, c = (float(x) for x in v)
    return (a, b, c)


@dataclass(frozen=True)
class Waypoint:
    """A demonstrated global pose at time ``t`` [s] since the start of its segment."""

    t: float
    pose: Pose


@dataclass(frozen=True)
class HandSpec:
    """One hand's part of a segment: spatial types of trajectory (edge) and goal (node)."""

    trajectory: SpatialType
    goal: SpatialType
    waypoints: tuple[Waypoint, ...] = ()

    @property
    def acts(self) -> bool:
        """False when both trajectory and goal are unspecified (the hand carries no task)."""
        return not (
            self.trajectory is SpatialType.UNSPECIFIED and self.goal is SpatialType.UNSPECIFIED
        )


@dataclass(frozen=True)
class Thresholds:
    """Guard thresholds [m]: pause above ``pause``, resume below ``resume``, leader ``margin``."""

    pause: float = 0.03
    resume: float = 0.01
    margin: float = 0.02


@dataclass(frozen=True)
class Hold:
    """The object each hand holds during a segment, by name (None: the hand holds nothing)."""

    left: str | None = None
    right: str | None = None

    def of(self, hand: Hand) -> str | None:
        """The name of the object ``hand`` holds, or None."""
        return self.left if hand is Hand.LEFT else self.right

    @property
    def both(self) -> str | None:
        """The name of the object both hands hold, or None when they hold no common one."""
        return self.left if self.left is not None and self.left == self.right else None

    @property
    def empty(self) -> bool:
        """True when neither hand holds anything."""
        return self.left is None and self.right is None

    def mirrored(self) -> Hold:
        """The same hold with the hands swapped."""
        return Hold(self.right, self.left)


class ObjectShape(str, Enum):
    """The shape of a held object; ``size`` means half-extents, (radius, half-length) or
    radius."""

    BOX = "box"
    CYLINDER = "cylinder"
    SPHERE = "sphere"

    @property
    def size_names(self) -> tuple[str, ...]:
        """What each number of ``size`` is, in order."""
        return _SIZE_NAMES[self]


_SIZE_NAMES = {
    ObjectShape.BOX: ("half-extent x", "half-extent y", "half-extent z"),
    ObjectShape.CYLINDER: ("radius", "half-length"),
    ObjectShape.SPHERE: ("radius",),
}


#: The internal force [N] the hands keep on an object held in both hands when its file sets
#: no ``squeeze_N`` (at most a quarter of its ``max_force``): enough to hold it, far from
#: crushing it.
DEFAULT_SQUEEZE_N = 2.0


@dataclass(frozen=True)
class GraspOffsets:
    """Where each hand grasps an object: the hand's TCP pose in the object's frame (``None``:
    the default grasp of :func:`spatial_graph.objects.grasp_offset`)."""

    left: Pose | None = None
    right: Pose | None = None

    def of(self, hand: Hand) -> Pose | None:
        """The offset of ``hand``, or None."""
        return self.left if hand is Hand.LEFT else self.right

    def mirrored(self) -> GraspOffsets:
        """The offsets of the mirrored task: the hands swapped, each offset mirrored and
        turned half a turn about x, as the mirrored object's frame is
        (:meth:`HeldObject.mirrored`), so that each grasp lands where the mirror image of
        the other hand's grasp is."""
        return GraspOffsets(_half_turn_x(self.right), _half_turn_x(self.left))


def _half_turn_x(offset: Pose | None, after: bool = False) -> Pose | None:
    """``Rx(pi) mirror(offset)`` (or ``mirror(offset) Rx(pi)`` with ``after``), None for None.

    A mirror (y -> -y) keeps an object's local z axis pointing the same way in x-z, so the
    axis that ran from the left grasp to the right one would run from right to left in the
    mirrored task, where the hands have swapped; the half turn about x turns it back (a
    box, cylinder or sphere is the same solid after it)."""
    if offset is None:
        return None
    turn = np.diag([1.0, -1.0, -1.0, 1.0])
    m = offset.mirrored().matrix()
    return Pose.from_matrix(m @ turn if after else turn @ m)


@dataclass(frozen=True)
class HeldObject:
    """An object the hands may hold: ``size`` [m] per :class:`ObjectShape`, ``mass`` [kg],
    ``max_force`` [N] (the internal load a grasp withstands before it slips).

    ``at`` is its resting pose in the world frame before its first grasp (``None``: it
    starts in the hand of its first holding segment); ``squeeze_N`` [N] the internal force
    the hands keep on it while both hold it (``None``: :attr:`squeeze`'s default);
    ``grasp`` the optional grasp offsets per hand."""

    name: str
    shape: ObjectShape
    size: tuple[float, ...]
    mass: float
    max_force: float
    at: Pose | None = None
    squeeze_N: float | None = None
    grasp: GraspOffsets = field(default_factory=GraspOffsets)

    @property
    def squeeze(self) -> float:
        """The internal force [N] to keep on the object in two hands: ``squeeze_N``, or
        :data:`DEFAULT_SQUEEZE_N` capped at a quarter of ``max_force``."""
        if self.squeeze_N is not None:
            return self.squeeze_N
        return min(DEFAULT_SQUEEZE_N, 0.25 * self.max_force)

    @property
    def grip_half_length(self) -> float:
        """Half the object's extent along its local z axis [m] (the default grip axis)."""
        return float(self.size[0] if self.shape is ObjectShape.SPHERE else self.size[-1])

    def mirrored(self) -> HeldObject:
        """The object of the mirrored task: its resting pose mirrored and turned half a turn
        about its x axis, its grasp offsets swapped and mirrored (:meth:`GraspOffsets.mirrored`),
        so that the left grasp of the mirrored task is the mirror image of the right one."""
        return replace(self, at=_half_turn_x(self.at, after=True), grasp=self.grasp.mirrored())


@dataclass(frozen=True)
class TaskProperty:
    """A property of the task's net, as the task file states it: its ``name`` and the
    ``formula`` text (parsed and checked against the composed net by the validation, which
    knows the net's places)."""

    name: str
    formula: str


@dataclass(frozen=True)
class TaskSpec:
    """A specification of the task's runs, as the task file states it (``specs:``): its
    ``name`` and the ``formula`` text in Signal Temporal Logic over the trace's signals
    (parsed against the run's signals by :mod:`sim.specs`, which knows them)."""

    name: str
    formula: str


@dataclass(frozen=True)
class Table:
    """A static table: ``position`` its centre [m], ``size`` its half-extents [m]."""

    position: Vec3
    size: Vec3


@dataclass(frozen=True)
class SceneBox:
    """A fixed box of the scene (a shelf, a second table): its ``name``, ``position`` its
    centre [m] and ``size`` its half-extents [m] along the world axes."""

    name: str
    position: Vec3
    size: Vec3


#: The name :meth:`Scene.fixed_boxes` gives the table.
TABLE_NAME = "table"


@dataclass(frozen=True)
class Scene:
    """What stands around the robot in the world frame: at most one ``table`` and any
    number of named fixed ``boxes``."""

    table: Table | None = None
    boxes: tuple[SceneBox, ...] = ()

    def fixed_boxes(self) -> tuple[SceneBox, ...]:
        """Every fixed box: the table first (named :data:`TABLE_NAME`), then ``boxes``."""
        table = () if self.table is None else (
            SceneBox(TABLE_NAME, self.table.position, self.table.size),
        )  # fmt: skip
        return (*table, *self.boxes)

    def mirrored(self) -> Scene:
        """The scene mirrored in the x-z plane (y -> -y)."""
        table = self.table
        if table is not None:
            x, y, z = table.position
            table = Table((x, -y, z), table.size)
        boxes = tuple(
            SceneBox(b.name, (b.position[0], -b.position[1], b.position[2]), b.size)
            for b in self.boxes
        )
        return Scene(table, boxes)


@dataclass(frozen=True)
class Segment:
    """One segment of a task: a taxonomy category with both hands' specifications and,
    optionally, the objects the hands hold (``hold``)."""

    name: str
    category: Category
    duration: float
    left: HandSpec
    right: HandSpec
    thresholds: Thresholds = field(default_factory=Thresholds)
    grounding: Grounding | None = None
    sync: Sync | None = None
    hold: Hold = field(default_factory=Hold)

    def hand(self, hand: Hand) -> HandSpec:
        """The specification of ``hand``."""
        return self.left if hand is Hand.LEFT else self.right


@dataclass(frozen=True)
class Task:
    """A bimanual task: start poses of both hands and a sequence of segments, optionally
    with a ``scene`` and the ``objects`` the segments' holds name."""

    name: str
    start_left: Pose
    start_right: Pose
    segments: tuple[Segment, ...]
    version: int = 1
    robot: str | None = None
    """The robot the file names (a bundled profile or a profile path), if any."""
    scene: Scene | None = None
    objects: tuple[HeldObject, ...] = ()
    properties: tuple[TaskProperty, ...] = ()
    """The properties of the task's net the file states (``properties:``), in order."""
    specs: tuple[TaskSpec, ...] = ()
    """The specifications of the task's runs the file states (``specs:``), in order."""

    def object(self, name: str) -> HeldObject | None:
        """The declared object called ``name``, or None."""
        return next((o for o in self.objects if o.name == name), None)

    def start(self, hand: Hand) -> Pose:
        """The initial pose of ``hand``."""
        return self.start_left if hand is Hand.LEFT else self.start_right

    @property
    def duration(self) -> float:
        """Sum of segment durations [s]: the unperturbed execution time."""
        return float(sum(s.duration for s in self.segments))

    def mirrored(self) -> Task:
        """The same task with the hands swapped, ``_l``/``_r`` categories swapped, y mirrored."""

        def mirror_spec(spec: HandSpec) -> HandSpec:
            wps = tuple(Waypoint(w.t, w.pose.mirrored()) for w in spec.waypoints)
            return replace(spec, waypoints=wps)

        segments = tuple(
            replace(
                s,
                category=s.category.mirrored(),
                left=mirror_spec(s.right),
                right=mirror_spec(s.left),
                hold=s.hold.mirrored(),
            )
            for s in self.segments
        )
        return replace(
            self,
            start_left=self.start_right.mirrored(),
            start_right=self.start_left.mirrored(),
            segments=segments,
            scene=self.scene.mirrored() if self.scene is not None else None,
            objects=tuple(o.mirrored() for o in self.objects),
        )
