"""Pydantic models of the task file format, version 1 (see ``docs/task-format.md``).

These models describe the *shape* of a file: keys, types and the choices a key allows. They
are strict (no string-to-number coercion, no booleans for numbers) and forbid unknown keys.
What they deliberately leave to later stages, so that the right error code is reported:

* ``grounding`` and ``sync`` are plain strings here; an unknown value is reported by the
  loader with code ``grounding`` / ``sync``, not ``schema``.
* ``category`` is a plain string checked by :meth:`Category.parse` in the loader (an unknown
  category is a ``schema`` problem, the paper's alias ``uncoord_bim`` is accepted).
* Numbers may be NaN or infinite here; those are ``numeric`` problems (or ``threshold``
  problems inside a ``thresholds`` block), found by :mod:`spatial_graph.validate`.
* "Exactly one of ``rpy`` / ``quat`` / ``rotation``" and the validity of a rotation are
  checked by the loader when it turns a :class:`PoseSpec` into a :class:`~spatial_graph.model.Pose`.
* An object's ``size`` is one to three numbers here; how many a ``shape`` needs (box 3,
  cylinder 2, sphere 1) is checked by the loader (``schema``), and whether a ``hold`` names a
  declared object by :mod:`spatial_graph.objects` (code ``object``).

Examples
--------
>>> spec = PoseSpec.model_validate({"position": [0.4, 0.22, 0.1], "rpy": [0, 0, 0]})
>>> spec.position
[0.4, 0.22, 0.1]
>>> HandBlock.model_validate({"trajectory": "global"}).goal is None
True
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

__all__ = [
    "FORMAT_VERSION",
    "Vector3",
    "PoseSpec",
    "WaypointSpec",
    "HandBlock",
    "ThresholdsSpec",
    "SegmentSpec",
    "StartSpec",
    "DefaultsSpec",
    "HoldSpec",
    "TableSpec",
    "BoxSpec",
    "SceneSpec",
    "GraspSpec",
    "ObjectSpec",
    "TaskHeader",
    "TaskFile",
]

#: The only file format version this toolkit reads.
FORMAT_VERSION = 1

#: Three numbers (a position [m] or roll-pitch-yaw [rad]).
Vector3 = Annotated[list[float], Field(min_length=3, max_length=3)]
#: Four numbers, a quaternion (w, x, y, z).
Vector4 = Annotated[list[float], Field(min_length=4, max_length=4)]
#: A 3x3 matrix, row by row.
Matrix3 = Annotated[list[Vector3], Field(min_length=3, max_length=3)]

SpatialTypeName = Literal["unspecified", "global", "relative"]


class _Strict(BaseModel):
    """Base of every file model: strict types, unknown keys are errors, immutable."""

    model_config = ConfigDict(strict=True, extra="forbid", frozen=True)


class PoseSpec(_Strict):
    """A pose in the world (robot base) frame: position [m] and one orientation form.

    ``rpy`` is roll-pitch-yaw [rad], XYZ extrinsic; ``quat`` is (w, x, y, z) and must be
    unit; ``rotation`` is a 3x3 matrix, orthonormal with determinant +1. Exactly one of the
    three is required (checked by the loader, code ``schema``).
    """

    position: Vector3
    rpy: Vector3 | None = None
    quat: Vector4 | None = None
    rotation: Matrix3 | None = None


class WaypointSpec(PoseSpec):
    """A demonstrated global pose at time ``t`` [s] since the start of its segment."""

    t: float


class HandBlock(_Strict):
    """One hand's part of a segment; missing spatial types take the category's defaults."""

    trajectory: SpatialTypeName | None = None
    goal: SpatialTypeName | None = None
    waypoints: list[WaypointSpec] = Field(default_factory=list)


class ThresholdsSpec(_Strict):
    """Guard thresholds [m]; a missing one is inherited (segment <- defaults <- built-in)."""

    pause: float | None = None
    resume: float | None = None
    margin: float | None = None


class HoldSpec(_Strict):
    """Which declared object each hand holds during a segment; a missing hand holds none."""

    left: str | None = None
    right: str | None = None


class SegmentSpec(_Strict):
    """One segment: a taxonomy category, a duration [s] and both hands' blocks.

    A missing hand block is the same as an empty one (types from Table II, no waypoints).
    A missing ``name`` defaults to the category's name; a missing ``hold``: no hand holds
    an object.
    """

    name: str | None = None
    category: str
    duration: float
    left: HandBlock | None = None
    right: HandBlock | None = None
    thresholds: ThresholdsSpec | None = None
    grounding: str | None = None
    sync: str | None = None
    hold: HoldSpec | None = None


class StartSpec(_Strict):
    """Initial global poses of both hands."""

    left: PoseSpec
    right: PoseSpec


class DefaultsSpec(_Strict):
    """Task-wide defaults, currently only the guard thresholds."""

    thresholds: ThresholdsSpec | None = None


class TableSpec(_Strict):
    """A table: a static box, ``position`` its centre [m] and ``size`` its half-extents [m]
    along the world axes."""

    position: Vector3
    size: Vector3


class BoxSpec(_Strict):
    """A named fixed box of the scene (a shelf, a second table): ``position`` its centre [m]
    and ``size`` its half-extents [m] along the world axes. Its name must be unique and not
    ``table`` or ``floor`` (checked by :mod:`spatial_graph.objects`, code ``object``)."""

    name: str
    position: Vector3
    size: Vector3


class SceneSpec(_Strict):
    """What stands around the robot: at most one table and any number of named fixed
    boxes."""

    table: TableSpec | None = None
    boxes: list[BoxSpec] | None = None


class GraspSpec(_Strict):
    """Where each hand grasps an object: the hand's TCP pose in the object's frame. A hand
    left out takes the default grasp (see ``docs/objects.md``)."""

    left: PoseSpec | None = None
    right: PoseSpec | None = None


ShapeName = Literal["box", "cylinder", "sphere"]
#: One to three numbers: the dimensions of an object's shape [m].
SizeVector = Annotated[list[float], Field(min_length=1, max_length=3)]


class ObjectSpec(_Strict):
    """An object the hands may hold.

    ``size`` [m]: a box's three half-extents, a cylinder's radius and half-length (its axis
    along the object's z), a sphere's radius. ``mass`` [kg]. ``max_force`` [N]: the internal
    load (squeeze, stretch, twist) a grasp withstands before it slips.

    ``at``: the object's resting pose in the world frame before its first grasp (left
    out: it starts in the hands of its first holding segment). ``squeeze_N`` [N]: the
    internal force the hands keep on it while both hold it (left out: the default, 2 N or
    a quarter of ``max_force``). ``grasp``: the hands' grasp offsets in the object's frame.
    """

    name: str
    shape: ShapeName
    size: SizeVector
    mass: float
    max_force: float
    at: PoseSpec | None = None
    squeeze_N: float | None = None
    grasp: GraspSpec | None = None


class PropertySpec(_Strict):
    """A property of the task's Petri net the user states: a ``name`` and a ``formula`` in
    the property language (CTL, or LTL under one ``A``; see docs/properties.md), checked by
    ``bimanual validate`` and ``bimanual net``."""

    name: Annotated[str, Field(min_length=1, max_length=200)]
    formula: Annotated[str, Field(min_length=1, max_length=10_000)]


class RunSpecSpec(_Strict):
    """A specification of a run the user states: a ``name`` and a ``formula`` in Signal
    Temporal Logic over the trace's columns (see docs/specs.md), checked on every
    ``bimanual simulate`` of the task."""

    name: Annotated[str, Field(min_length=1, max_length=200)]
    formula: Annotated[str, Field(min_length=1, max_length=10_000)]


class TaskHeader(_Strict):
    """A task file with its segments left raw: the loader checks each segment on its own,
    so that one broken segment does not hide the problems of the others."""

    version: int
    name: str
    robot: str | None = None
    start: StartSpec
    defaults: DefaultsSpec | None = None
    scene: SceneSpec | None = None
    objects: list[ObjectSpec] | None = None
    properties: list[PropertySpec] | None = None
    specs: list[RunSpecSpec] | None = None
    segments: Annotated[list[Any], Field(min_length=1)]

    @field_validator("version")
    @classmethod
    def _known_version(cls, value: int) -> int:
        if value != FORMAT_VERSION:
            raise ValueError(f"unsupported version {value}; this toolkit reads version 1")
        return value


class TaskFile(TaskHeader):
    """A whole task file, format version 1."""

    segments: Annotated[list[SegmentSpec], Field(min_length=1)]
