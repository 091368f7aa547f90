"""Kinematic feasibility of a task on a robot, before anything moves (no simulator needed).

A task that is logically valid may still be impossible for a given robot: a target out of
reach, a motion faster than the joints allow, an arm passing through the other. This check
follows the task's **nominal plan** (:func:`nominal_plan`: both hands at their demonstrated
targets, timed as an unperturbed run would time them) and reports, per segment, hand and
code, the first time each problem happens:

* ``unreachable``: inverse kinematics within the joint limits, warm-started from the
  previous sample, leaves a TCP more than 1 mm (or 0.01 rad) from its target;
* ``too-fast``: following the targets needs a joint speed above the joint's limit;
* ``collision``: the configuration collides with itself or the other arm (collision meshes
  through Pinocchio and ``coal``), excluding adjacent links, pairs the profile's SRDF
  disables and pairs that already touch at the nominal posture (or, within the upper body,
  at the zero posture: the same rule the MuJoCo scene uses).

A task with a scene or objects also gets :mod:`controller.feasibility_scene` along the same
plan: arms and held objects against the scene's boxes (``collision``), resting objects
within reach (``object``), held weight and squeeze against the torque limits (``force``);
a task with neither takes the arms-only path alone.

The start poses are checked too (segment ``None``). Samples are taken at least every 20 ms
and at every waypoint and segment boundary.

Cost: one sample is a few damped least-squares steps (Pinocchio kinematics of both arms and
one 12 x n solve) and one collision query over the active pairs; samples whose joint motion
since the last collision query cannot close the smallest clearance found then skip the query
(conservative advancement: a link point moves at most ``sum |dq_i| * r_i``, ``r_i`` the
distance of the joint's axis to the farthest collision geometry it carries). The parts one
arm joint carries rigidly (the welded gripper parts of TALOS and PR2) are also merged into
one convex hull, whose distance bounds every pair of its parts from below: such a group
costs one query until its hull comes within 0.1 mm of the other body. Neither shortcut
changes the answer: every colliding pair is queried at the sample it collides
(``exhaustive=True`` queries every pair at every sample, the reference of the tests).

Examples
--------
>>> from spatial_graph.bundled import bundled_task_path
>>> from spatial_graph.loader import load_task
>>> check_feasibility(load_task(bundled_task_path("uni-l")), "talos").problems
()
"""

from __future__ import annotations

import math
import time as _time
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import pinocchio as pin

from controller.model_source import read_description, read_srdf_text
from controller.profile import RobotProfile, resolve_profile
from controller.robot_model import (
    HANDS,
    ArmModel,
    build_reduced_model,
    inverse_kinematics,
    load_arm_model,
)
from controller.trajectory import TaskPlan
from spatial_graph.errors import ConfigurationError, ErrorCode, Problem, RobotError
from spatial_graph.model import Task
from spatial_graph.vocabulary import Category, Hand, Sync

__all__ = [
    "POSITION_TOLERANCE_M",
    "ROTATION_TOLERANCE_RAD",
    "MAX_PLAN_S",
    "SAMPLE_PERIOD_S",
    "FeasibilityReport",
    "NominalPlan",
    "check_feasibility",
    "collision_model",
    "nominal_plan",
    "srdf_disabled_pairs",
    "timeline",
]

SAMPLE_PERIOD_S = 0.02
"""Longest time [s] between two samples of the nominal plan."""
POSITION_TOLERANCE_M = 1e-3
"""A TCP farther than this [m] from its target at the best IK solution is ``unreachable``."""
ROTATION_TOLERANCE_RAD = 0.01
"""A TCP turned more than this [rad] from its target is ``unreachable``."""
_MIN_DT = 1e-3  # samples closer than this [s] are merged (joint speeds need a real interval)
MAX_PLAN_S = 3600.0
"""Longest task [s] the check follows (an hour: 180,000 samples); longer is an error."""


def timeline(task: Task) -> tuple[tuple[tuple[float, float], tuple[float, float]], ...]:
    """Per segment, each hand's (start, end) time [s] in an unperturbed run.

    The token game without pushes: an independent hand starts when its previous segment
    ends; a joint start waits for both hands; a joint completion for both phases; the
    unspecified hand of ``uni_l`` / ``uni_r`` passes at once (start = end).
    """
    ready = [0.0, 0.0]
    out = []
    for seg in task.segments:
        d = seg.duration
        c = seg.category
        if c in (Category.UNI_L, Category.UNI_R):
            acting = 0 if c is Category.UNI_L else 1
            spans = [(ready[0], ready[0]), (ready[1], ready[1])]
            spans[acting] = (ready[acting], ready[acting] + d)
        elif c is Category.UNCOORD_BI or (c is Category.LOOSELY and seg.sync in (None, Sync.NONE)):
            spans = [(ready[0], ready[0] + d), (ready[1], ready[1] + d)]
        elif c is Category.LOOSELY and seg.sync is Sync.END:
            # each hand moves for d from its own start, then waits for the other
            end = max(ready) + d
            spans = [(ready[0], end), (ready[1], end)]
        else:  # sym, asymmetric, loosely start/both: joint start and a common end
            start = max(ready)
            spans = [(start, start + d), (start, start + d)]
        out.append((spans[0], spans[1]))
        ready = [spans[0][1], spans[1][1]]
    return tuple(out)


@dataclass(frozen=True, eq=False)
class NominalPlan:
    """Sampled nominal plan: ``t`` (S,) [s]; ``targets`` (S, 2, 4, 4) TCP targets (left,
    right) in the task frame; ``segment`` (S, 2) 0-based segment each hand is in (or waits
    for); ``at_waypoint`` (S,) whether a sample is a waypoint or segment boundary."""

    t: np.ndarray
    targets: np.ndarray
    segment: np.ndarray
    at_waypoint: np.ndarray


def _hand_pose(
    plan: TaskPlan, spans, hand: int, seg_index: np.ndarray, t: np.ndarray, out: np.ndarray
) -> None:
    h = HANDS[hand]
    flat = out.reshape(len(out), 2, 16)[:, hand]  # views: each row a (16,) pose
    times = t.tolist()
    for k in range(len(spans)):
        rows = np.flatnonzero(seg_index == k).tolist()
        if not rows:
            continue
        start, end = spans[k][hand]
        traj = plan.trajectory(k, h)
        duration = end - start
        seg_duration = plan.task.segments[k].duration
        for r in rows:
            tr = times[r]
            if tr <= start or duration <= 0:
                phi = 0.0 if tr <= start else 1.0
            else:
                phi = min(1.0, (tr - start) / seg_duration)
            traj.at_into(phi, flat[r])


def nominal_plan(task: Task, period_s: float = SAMPLE_PERIOD_S) -> NominalPlan:
    """The task's nominal plan sampled every ``period_s`` [s] and at every waypoint and
    segment boundary (see :func:`timeline` for the timing)."""
    if not (math.isfinite(period_s) and 1e-4 <= period_s <= SAMPLE_PERIOD_S):
        raise ConfigurationError(
            f"sample period must be in [1e-4, {SAMPLE_PERIOD_S}] s, got {period_s!r}"
        )
    plan = TaskPlan(task)
    spans = timeline(task)
    t_end = max(max(s[0][1], s[1][1]) for s in spans)
    if t_end > MAX_PLAN_S:
        raise ConfigurationError(
            f"task {task.name!r} lasts {t_end:g} s; the feasibility check and the simulation "
            f"cover at most {MAX_PLAN_S:g} s (split the task)"
        )
    special = {0.0, t_end}
    for k, seg in enumerate(task.segments):
        for hand in (0, 1):
            start, end = spans[k][hand]
            special.update((start, end))
            spec = seg.hand(HANDS[hand])
            for w in spec.waypoints:
                special.add(start + w.t)
    special_arr = np.array(sorted(special))
    grid = np.arange(0.0, t_end, period_s)
    # drop grid samples that crowd a waypoint sample
    if len(special_arr):
        idx = np.searchsorted(special_arr, grid)
        near = np.zeros(len(grid), dtype=bool)
        for off in (-1, 0):
            j = np.clip(idx + off, 0, len(special_arr) - 1)
            near |= np.abs(special_arr[j] - grid) < _MIN_DT
        grid = grid[~near]
    t = np.concatenate([grid, special_arr])
    flag = np.concatenate([np.zeros(len(grid), bool), np.ones(len(special_arr), bool)])
    order = np.argsort(t, kind="stable")
    t, flag = t[order], flag[order]
    keep = np.ones(len(t), dtype=bool)
    keep[1:] = np.diff(t) >= _MIN_DT * 0.999
    keep |= flag & ~np.concatenate([[False], flag[:-1] & (np.diff(t) < _MIN_DT)])
    t, flag = t[keep], flag[keep]
    # the segment each hand is in at each sample: the last whose start <= t (its end for
    # the final samples); a sample exactly at a boundary belongs to the segment that ends
    segment = np.zeros((len(t), 2), dtype=np.int64)
    for hand in (0, 1):
        ends = np.array([s[hand][1] for s in spans])
        segment[:, hand] = np.clip(np.searchsorted(ends, t, side="left"), 0, len(spans) - 1)
    targets = np.tile(np.eye(4), (len(t), 2, 1, 1))
    for hand in (0, 1):
        _hand_pose(plan, spans, hand, segment[:, hand], t, targets)
    return NominalPlan(t=t, targets=targets, segment=segment, at_waypoint=flag)


# --------------------------------------------------------------------------- collisions
@dataclass(frozen=True, eq=False)
class CollisionModel:
    """Collision geometry of the arm model (convex hulls of the collision meshes, as MuJoCo
    collides meshes) with its active pairs: ``pair_links`` / ``pair_hands`` per pair, and
    ``levers`` (pairs, n) [m per rad]: how far a point of either object of a pair can move
    per radian of each arm joint (arm-joint order), the bound of conservative advancement.

    The pairs come in ``groups`` too (:class:`PairGroups`): the parts an arm joint carries
    rigidly (the welded gripper parts) as one hull, whose distance bounds every pair of
    its parts from below."""

    model: pin.Model
    geometry: pin.GeometryModel
    data: pin.Data
    geometry_data: pin.GeometryData
    pair_links: tuple[tuple[str, str], ...]
    pair_hands: tuple[Hand | None, ...]
    levers: np.ndarray = field(repr=False)
    groups: PairGroups | None = field(default=None, repr=False)


@dataclass(frozen=True, eq=False)
class PairGroups:
    """The active pairs grouped by the rigid bodies they join: each arm joint's parts merged
    into one convex hull (in the joint's frame), every other part on its own.

    ``geometry`` / ``geometry_data`` hold one collision pair per group of two or more pairs
    (``members[g]``: the pair indices of group ``g``, its distance a lower bound of theirs:
    each part lies in the merged hull); ``levers`` (groups, n) the largest of its members'
    levers (a point of a hull is a mean of its parts' points, no farther from a joint than
    the farthest of them); ``single`` the pairs that are a group of their own."""

    geometry: pin.GeometryModel
    geometry_data: pin.GeometryData
    members: tuple[np.ndarray, ...]
    levers: np.ndarray = field(repr=False)
    single: np.ndarray = field(repr=False)


def srdf_disabled_pairs(profile: RobotProfile) -> set[frozenset[str]]:
    """The link pairs the profile's SRDF disables (empty without an SRDF); a one-line
    :class:`RobotError` for an SRDF that is missing, not a regular file, too large or not
    XML (``robot check`` calls it so that such a profile fails there)."""
    text = read_srdf_text(profile)  # bounded, a regular file only
    if text is None:
        return set()
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise RobotError(
            f"robot {profile.name!r}: cannot read the SRDF {profile.srdf_path} ({exc})"
        ) from None
    return {
        frozenset((e.get("link1", ""), e.get("link2", ""))) for e in root.iter("disable_collisions")
    }


def _upper_links(profile: RobotProfile) -> set[str]:
    """Links of the arms' subtrees and every link the arms hang from."""
    desc = read_description(profile)
    child_of = {c: desc.parent_link[j] for j, c in desc.child_link.items()}
    children: dict[str, list[str]] = {}
    for c, p in child_of.items():
        children.setdefault(p, []).append(c)
    out: set[str] = set()
    for joint in profile.arm_joints:
        link = desc.parent_link[joint]
        while link in child_of:
            out.add(link)
            link = child_of[link]
        out.add(link)
        stack = [desc.child_link[joint]]
        while stack:
            x = stack.pop()
            out.add(x)
            stack.extend(children.get(x, []))
    return out


def _convexify(geom: pin.GeometryModel) -> None:
    for obj in geom.geometryObjects:
        g = obj.geometry
        if hasattr(g, "buildConvexHull"):
            g.buildConvexHull(False, "Qt")
            obj.geometry = g.convex


def _object_levers(model: pin.Model, geom: pin.GeometryModel) -> np.ndarray:
    """(objects, nv): for each object and joint moving it, an upper bound [m] on the
    distance of the object's points from the joint's axis origin, whatever the posture
    (the chain's link lengths plus the object's extent)."""
    out = np.zeros((len(geom.geometryObjects), model.nv))
    for k, obj in enumerate(geom.geometryObjects):
        g = obj.geometry
        g.computeLocalAABB()
        extent = (
            float(np.linalg.norm(obj.placement.translation))
            + float(np.linalg.norm(g.aabb_center))
            + float(g.aabb_radius)
        )
        j = obj.parentJoint
        length = extent
        while j > 0:
            out[k, model.joints[j].idx_v] = length
            length += float(np.linalg.norm(model.jointPlacements[j].translation))
            j = model.parents[j]
    return out


@lru_cache(maxsize=8)
def collision_model(robot: RobotProfile | str | None = None) -> CollisionModel:
    """The collision model of ``robot`` with its active pairs (module docs)."""
    profile = resolve_profile(robot)
    arm = load_arm_model(profile)
    desc = read_description(profile)
    model, geom = build_reduced_model(profile, desc, with_geometry=True)
    if geom is None:  # pragma: no cover - with_geometry always builds one
        raise RobotError(f"robot {profile.name!r}: no collision geometry")
    _convexify(geom)
    objs = geom.geometryObjects
    link_of = [model.frames[o.parentFrame].name for o in objs]
    adjacent = {frozenset((desc.parent_link[j], desc.child_link[j])) for j in desc.child_link}
    disabled = srdf_disabled_pairs(profile)
    upper = _upper_links(profile)
    candidates = []
    for i in range(len(objs)):
        for j in range(i + 1, len(objs)):
            if objs[i].parentJoint == objs[j].parentJoint:
                continue  # rigidly connected: never move against each other
            pair = frozenset((link_of[i], link_of[j]))
            if len(pair) == 1 or pair in adjacent or pair in disabled:
                continue
            candidates.append((i, j))
    for i, j in candidates:
        geom.addCollisionPair(pin.CollisionPair(i, j))
    data = model.createData()
    gdata = pin.GeometryData(geom)

    def touching(q_pin: np.ndarray) -> set[int]:
        pin.computeCollisions(model, data, geom, gdata, q_pin, False)
        return {k for k, r in enumerate(gdata.collisionResults) if r.isCollision()}

    drop = touching(_to_pin(arm, arm.nominal_q))
    for k in touching(pin.neutral(model)):
        i, j = candidates[k]
        if link_of[i] in upper and link_of[j] in upper:
            drop.add(k)
    kept = [c for k, c in enumerate(candidates) if k not in drop]
    geom.removeAllCollisionPairs()
    for i, j in kept:
        geom.addCollisionPair(pin.CollisionPair(i, j))
    gdata = pin.GeometryData(geom)
    lever = _object_levers(model, geom)
    # a joint that carries both objects of a pair moves them rigidly together: no relative
    # motion, no lever
    levers = np.array(
        [np.where((lever[i] > 0) & (lever[j] > 0), 0.0, lever[i] + lever[j]) for i, j in kept]
    ).reshape(len(kept), model.nv)
    if arm.pin_index is not None:
        levers = levers[:, arm.pin_index]
    return CollisionModel(
        model=model,
        geometry=geom,
        data=data,
        geometry_data=gdata,
        pair_links=tuple((link_of[i], link_of[j]) for i, j in kept),
        pair_hands=tuple(
            _arm_of(model, profile, objs[i].parentJoint)
            or _arm_of(model, profile, objs[j].parentJoint)
            for i, j in kept
        ),
        levers=levers,
        groups=_pair_groups(model, geom, kept, levers),
    )


def _merged_hull(geom: pin.GeometryModel, parts: list[int]) -> object:
    """One convex hull of the hulls ``parts`` (which one joint carries), in that joint's
    frame; a primitive (a cylinder, a box) enters by the corners of its bounding box, so
    the hull contains every part."""
    import coal

    points = coal.StdVec_Vec3s()
    for k in parts:
        obj = geom.geometryObjects[k]
        g = obj.geometry
        if hasattr(g, "points"):
            local = np.asarray(g.points())
        else:
            g.computeLocalAABB()
            lo, hi = np.asarray(g.aabb_local.min_), np.asarray(g.aabb_local.max_)
            local = np.array([[(lo, hi)[c >> a & 1][a] for a in range(3)] for c in range(8)])
        rot, pos = obj.placement.rotation, obj.placement.translation
        for p in local @ rot.T + pos:
            points.append(p)
    return coal.ConvexBase.convexHull(points, False, "Qt")


def _pair_groups(
    model: pin.Model, geom: pin.GeometryModel, kept: list[tuple[int, int]], levers: np.ndarray
) -> PairGroups:
    """The pairs ``kept`` grouped by rigid body (:class:`PairGroups`)."""
    objs = geom.geometryObjects
    on_joint: dict[int, list[int]] = {}
    for k, obj in enumerate(objs):
        on_joint.setdefault(obj.parentJoint, []).append(k)
    merged = {j: parts for j, parts in on_joint.items() if j > 0 and len(parts) > 1}

    def body(k: int) -> tuple[int, int]:  # (joint, -1) for a merged joint, else (-1, part)
        j = objs[k].parentJoint
        return (j, -1) if j in merged else (-1, k)

    by_bodies: dict[tuple[tuple[int, int], tuple[int, int]], list[int]] = {}
    for p, (i, j) in enumerate(kept):
        by_bodies.setdefault((body(i), body(j)), []).append(p)
    grouped = pin.GeometryModel()
    index: dict[tuple[int, int], int] = {}

    def add(b: tuple[int, int]) -> int:
        if b not in index:
            if b[0] >= 0:
                shape = _merged_hull(geom, merged[b[0]])
                obj = pin.GeometryObject(f"joint-{b[0]}", b[0], pin.SE3.Identity(), shape)
            else:
                obj = pin.GeometryObject(objs[b[1]])
            index[b] = grouped.addGeometryObject(obj)
        return index[b]

    members, single = [], []
    for (a, b), pairs in by_bodies.items():
        if len(pairs) == 1:
            single.extend(pairs)
            continue
        grouped.addCollisionPair(pin.CollisionPair(add(a), add(b)))
        members.append(np.array(pairs, dtype=np.int64))
    group_levers = np.array([levers[m].max(axis=0) for m in members]).reshape(
        len(members), levers.shape[1]
    )
    return PairGroups(
        geometry=grouped,
        geometry_data=pin.GeometryData(grouped),
        members=tuple(members),
        levers=group_levers,
        single=np.array(sorted(single), dtype=np.int64),
    )


_REFRESH = 0.5  # a query also refreshes the pairs that have used this share of their budget


_GROUP_MARGIN_M = 1e-4
"""A merged hull nearer than this [m] to the other body of its group opens the group: its
pairs are queried one by one (far above the distance queries' own tolerance)."""


class _Clearance:
    """Conservative advancement: a pair is queried again only once the joint motion since
    its last query could have closed its clearance; the pairs of a group
    (:class:`PairGroups`) only once the motion could have closed the clearance of its
    merged hull and that one query finds the hull within :data:`_GROUP_MARGIN_M` (the
    group is open). Every pair that collides is queried at every sample: the answer (the
    first colliding pair by index, or None) is the one of querying every pair.
    ``exhaustive`` queries every pair at every sample (the reference for the tests).

    The motion is kept as the running sum ``D`` of ``|dq|``: what a pair (or group) with
    levers ``L`` has used since its query is ``L . D`` less ``L . D`` then (``base``), so a
    sample that queries nothing costs one product of the watched levers with ``D``: the
    single pairs, the open groups' pairs and the groups."""

    def __init__(self, coll: CollisionModel, exhaustive: bool = False) -> None:
        self.coll = coll
        self.exhaustive = exhaustive
        n = len(coll.pair_links)
        self.levers = coll.levers
        self.clearance = np.zeros(n)  # all pairs queried at the first call
        self.base = np.zeros(n)
        self.motion = np.zeros(coll.levers.shape[1])  # D: the running sum of |dq|
        groups = coll.groups
        self.groups = groups if groups is not None and len(groups.members) else None
        m = 0 if self.groups is None else len(self.groups.members)
        self.group_clearance = np.zeros(m)
        self.group_base = np.zeros(m)
        self.open = np.ones(m, dtype=bool)  # the first call queries every pair
        self.group_sizes = np.array(
            [len(k) for k in (self.groups.members if self.groups is not None else ())],
            dtype=np.int64,
        )
        self.single = np.arange(n) if self.groups is None else self.groups.single
        self.queries = 0
        self._watch()

    def _watch(self) -> None:
        """The units every sample looks at: the single pairs and the open groups' pairs,
        then the groups (their levers stacked once, as the open set changes)."""
        groups = self.groups
        if groups is None:
            self.watched = self.single
            self.watch_levers = self.levers
        else:
            open_members = [groups.members[k] for k in np.flatnonzero(self.open).tolist()]
            self.watched = np.concatenate([self.single, *open_members]).astype(np.int64)
            self.watch_levers = np.vstack([self.levers[self.watched], groups.levers])
        self._limits()

    def _limits(self) -> None:
        """Per watched unit the ``L . D`` at which its clearance is used up (a hair early,
        so that rounding in the products never lets a used-up budget pass)."""
        w = self.watched
        limit = np.concatenate(
            [self.clearance[w] + self.base[w], self.group_clearance + self.group_base]
        )
        self.watch_limit = limit * (1.0 - 1e-12) - 1e-9

    def check(self, q_pin: np.ndarray, dq_abs: np.ndarray | None) -> int | None:
        """The index of a colliding pair at ``q_pin`` (None: none), given the joint motion
        ``|dq|`` (arm-joint order) since the previous call."""
        c = self.coll
        m, d, g, gd = c.model, c.data, c.geometry, c.geometry_data
        if dq_abs is not None:
            self.motion += dq_abs
        if dq_abs is None or self.exhaustive:  # every pair, in one C++ loop
            pin.computeDistances(m, d, g, gd, q_pin)
            dists = np.array([r.min_distance for r in gd.distanceResults])
            self.queries += len(dists)
            self.clearance[:] = np.maximum(dists, 0.0)
            self.base[:] = self.levers @ self.motion
            if self.groups is not None:  # every pair has its own clearance now
                self.open[:] = True
                self.group_clearance[:] = 0.0
                self._watch()
            else:
                self._limits()
            touching = np.flatnonzero(dists <= 0.0)
            return int(touching[0]) if len(touching) else None
        motion = self.motion
        if not (self.watch_levers @ motion >= self.watch_limit).any():
            return None
        pin.forwardKinematics(m, d, q_pin)  # joint placements: all the geometry needs
        pin.updateGeometryPlacements(m, d, g, gd)
        if self.groups is not None and self._groups(m, d):
            self._watch()  # a group just opened: its pairs are watched from now on
        # the kinematics are paid for now: refresh every watched pair past half its
        # budget too, so that the next queries come in fewer, larger batches
        w = self.watched
        spent = self.levers[w] @ motion
        due = w[spent - self.base[w] >= _REFRESH * self.clearance[w] - 1e-9]
        due.sort()
        distance = pin.computeDistance
        dists = np.array([distance(g, gd, k).min_distance for k in due.tolist()])
        self.queries += len(due)
        self.clearance[due] = np.maximum(dists, 0.0)
        self.base[due] = self.levers[due] @ motion
        self._limits()
        touching = np.flatnonzero(dists <= 0.0)
        return int(due[touching[0]]) if len(touching) else None

    def _groups(self, m: pin.Model, d: pin.Data) -> bool:
        """Query the merged hulls past half their budget (the joint placements are
        current): a hull clear by more than :data:`_GROUP_MARGIN_M` closes its group (its
        pairs need no query while that clearance lasts), a nearer one opens it. Whether
        the open set changed."""
        groups = self.groups
        assert groups is not None
        motion = self.motion
        spent = groups.levers @ motion
        due = np.flatnonzero(spent - self.group_base >= _REFRESH * self.group_clearance - 1e-9)
        if not len(due):
            return False
        gg, ggd = groups.geometry, groups.geometry_data
        pin.updateGeometryPlacements(m, d, gg, ggd)
        distance = pin.computeDistance
        dists = np.array([distance(gg, ggd, k).min_distance for k in due.tolist()])
        self.queries += len(due)
        closed = dists > _GROUP_MARGIN_M
        self.group_clearance[due] = np.where(closed, dists, 0.0)
        self.group_base[due] = spent[due]
        before = self.open[due].copy()
        self.open[due] = ~closed
        # the pairs' own budgets stay valid (their base keeps the motion since their
        # query); a closed hull's distance is a fresh lower bound of each of its pairs'
        shut = due[closed]
        if len(shut):
            members = np.concatenate([groups.members[k] for k in shut.tolist()])
            dist = np.repeat(dists[closed], self.group_sizes[shut])
            now = self.levers[members] @ motion
            left = self.clearance[members] - (now - self.base[members])
            self.clearance[members] = np.maximum(left, dist)
            self.base[members] = now
        return bool((before != self.open[due]).any())


# --------------------------------------------------------------------------- the check
@dataclass(frozen=True)
class FeasibilityReport:
    """The result of :func:`check_feasibility`: the ``robot`` name, ``problems`` (codes
    ``unreachable``, ``too-fast``, ``collision``), the number of plan ``samples`` and the
    time taken [s]."""

    robot: str
    problems: tuple[Problem, ...]
    samples: int
    seconds: float

    @property
    def feasible(self) -> bool:
        """No problem found."""
        return not self.problems


class _Solver:
    """Damped least squares on both TCPs, warm-started along the plan.

    Along the plan one evaluation (kinematics, errors, Jacobians) per sample usually
    suffices: it gives the residual of the previous sample's solution against the new
    target, and one Newton step. :meth:`refine` iterates to the best solution where that
    is not enough (the target moved far, or is out of reach)."""

    def __init__(self, arm: ArmModel) -> None:
        self.arm = arm
        self.model = arm.model
        self.data = arm.model.createData()
        self.fids = arm.tcp_frame_ids
        self.lower = _to_pin(arm, arm.q_lower)
        self.upper = _to_pin(arm, arm.q_upper)
        self.err = np.zeros(12)
        self.jac = np.zeros((12, arm.nq))
        self.poses = np.zeros((2, 4, 4))
        self._poses_rt = self.poses[:, :3, :3].transpose(0, 2, 1)
        self._goals = np.zeros((2, 2, 4, 4))
        self.eye12 = np.eye(12)
        self.pinv = np.zeros((arm.nq, 12))
        #: errors against the ``other`` goal of the last :meth:`evaluate`
        self.other_errors: list[float] | None = None

    def evaluate(
        self,
        q: np.ndarray,
        goal: np.ndarray,
        jacobian: bool = True,
        other: np.ndarray | None = None,
    ) -> list[float]:
        """Errors (pos L [m], rot L [rad], pos R, rot R) at ``q`` (Pinocchio order) against
        ``goal``; fills the stacked error (and, with ``jacobian``, the Jacobian and its
        damped pseudo-inverse) for :meth:`newton` and keeps the TCP poses for
        :meth:`errors`."""
        m, d = self.model, self.data
        poses = self.poses
        fid_l, fid_r = self.fids
        # only the two TCP frames are placed (the same product as placing every frame)
        if jacobian:
            pin.computeJointJacobians(m, d, q)
            poses[0] = pin.updateFramePlacement(m, d, fid_l).homogeneous
            poses[1] = pin.updateFramePlacement(m, d, fid_r).homogeneous
            jac = self.jac
            jac[:6] = pin.getFrameJacobian(m, d, fid_l, _WORLD_ALIGNED)
            jac[6:] = pin.getFrameJacobian(m, d, fid_r, _WORLD_ALIGNED)
            errs, self.other_errors = self.errors2(goal, other, fill=True)
            # Levenberg-Marquardt damping: negligible near the target, strong far from it
            # (a far target otherwise gives huge steps that oscillate between the limits)
            err = self.err
            lam = 1e-6 + 1e-2 * float(err @ err)
            self.pinv = jac.T @ np.linalg.inv(jac @ jac.T + lam * self.eye12)
            return errs
        pin.forwardKinematics(m, d, q)
        poses[0] = pin.updateFramePlacement(m, d, fid_l).homogeneous
        poses[1] = pin.updateFramePlacement(m, d, fid_r).homogeneous
        errs, self.other_errors = self.errors2(goal, other, fill=True)
        return errs

    def errors(self, goal: np.ndarray, fill: bool = False) -> list[float]:
        """Errors of the last evaluated poses against ``goal`` (optionally kept for a step)."""
        return self.errors2(goal, None, fill)[0]

    def errors2(
        self, goal: np.ndarray, other: np.ndarray | None, fill: bool = False
    ) -> tuple[list[float], list[float] | None]:
        """Errors (pos L, rot L, pos R, rot R) of the last evaluated poses against ``goal``
        and, in the same pass, against ``other``; with ``fill`` the errors against ``goal``
        are kept for a step. The rotation error is the rotation vector of ``R_goal R^T``,
        from the skew part and the trace of that product."""
        poses = self.poses
        if other is None:
            ep = (goal[:, :3, 3] - poses[:, :3, 3]).tolist()
            mats = np.matmul(goal[:, :3, :3], self._poses_rt).reshape(2, 9).tolist()
            rows = 2
        else:
            g = self._goals
            g[0] = goal
            g[1] = other
            ep = (g[:, :, :3, 3] - poses[:, :3, 3]).reshape(4, 3).tolist()
            mats = np.matmul(g[:, :, :3, :3], self._poses_rt).reshape(4, 9).tolist()
            rows = 4
        errs: list[float] = []
        fill_values: list[float] = []
        sqrt, atan2 = math.sqrt, math.atan2
        for r in range(rows):
            e0, e1, e2, e3, e4, e5, e6, e7, e8 = mats[r]
            v0, v1, v2 = e7 - e5, e2 - e6, e3 - e1  # vee(E - E^T) = 2 sin(theta) axis
            s2 = sqrt(v0 * v0 + v1 * v1 + v2 * v2)
            theta = atan2(s2, e0 + e4 + e8 - 1.0)
            p0, p1, p2 = ep[r]
            errs.append(sqrt(p0 * p0 + p1 * p1 + p2 * p2))
            errs.append(theta)
            if fill and r < 2:
                k = theta / s2 if s2 > 1e-12 else 0.5
                fill_values += (p0, p1, p2, k * v0, k * v1, k * v2)
        if fill:
            self.err[:] = fill_values
        return errs[:4], (errs[4:] if rows == 4 else None)

    def newton(self, q: np.ndarray) -> np.ndarray:
        """One damped step from ``q`` on the last errors, with the pseudo-inverse of the
        last Jacobian evaluation (exact Newton right after one; a quasi-Newton step when
        the Jacobian is a few samples old), clipped to the limits."""
        step = self.pinv @ self.err
        big = float(np.abs(step).max())
        if big > _MAX_STEP_RAD:
            step *= _MAX_STEP_RAD / big
        step += q
        np.minimum(step, self.upper, out=step)
        np.maximum(step, self.lower, out=step)
        return step

    def refine(
        self,
        q: np.ndarray,
        goal: np.ndarray,
        iterations: int = 60,
        position_only: bool = False,
        enough: Callable[[list[float]], bool] | None = None,
    ) -> tuple[np.ndarray, list[float]]:
        """Iterate from ``q``: the best configuration found and its errors (with
        ``position_only`` the orientations are not pursued: how far is the point?). With
        ``enough``, the first iterate whose errors it accepts ends the search and is
        returned: a yes-or-no question needs no more digits."""
        best_q, best_score, best_errs = q, math.inf, [math.inf] * 4
        for _ in range(iterations):
            errs = self.evaluate(q, goal)
            if enough is not None and enough(errs):
                return q, errs
            if position_only:
                self.err[3:6] = 0.0
                self.err[9:12] = 0.0
            score = errs[0] + errs[2] + (0.0 if position_only else 0.1 * (errs[1] + errs[3]))
            if score < best_score:
                best_q, best_score, best_errs = q, score, errs
            if max(errs[0], errs[2]) < 1e-7 and max(errs[1], errs[3]) < 1e-6:
                break
            nxt = self.newton(q)
            if float(np.abs(nxt - q).max()) < 1e-10:
                break
            q = nxt
        return best_q, best_errs


def _to_pin(arm: ArmModel, q: np.ndarray) -> np.ndarray:
    if arm.pin_index is None:
        return np.array(q, dtype=float)
    out = np.empty(arm.nq)
    out[arm.pin_index] = q
    return out


def _from_pin(arm: ArmModel, q: np.ndarray) -> np.ndarray:
    return q if arm.pin_index is None else q[arm.pin_index]


def _fmt(p: np.ndarray) -> str:
    return f"({p[0]:.2f}, {p[1]:.2f}, {p[2]:.2f})"


_MAX_STEP_RAD = 0.2  # largest joint change of one IK step [rad]
_WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_JACOBIAN_EVERY = 4
"""Samples between two Jacobian evaluations of the plan's IK: in between, each sample's
step reuses the last pseudo-inverse (the Jacobian turns little in 80 ms of a smooth plan;
a sample left more than 1 mm off is refined with fresh Jacobians before it counts)."""


def _miss_size(errs: list[float], i: int) -> float:
    """How far hand ``i`` misses, in multiples of the tolerances: the larger of its position
    error over :data:`POSITION_TOLERANCE_M` and its rotation error over
    :data:`ROTATION_TOLERANCE_RAD` (one measure for the first and the worst miss)."""
    return max(errs[2 * i] / POSITION_TOLERANCE_M, errs[2 * i + 1] / ROTATION_TOLERANCE_RAD)


def _distance(metres: float) -> str:
    """A distance for a message: millimetres below 10 cm (a miss of 3 mm is not 0.00 m)."""
    return f"{1e3 * metres:.0f} mm" if metres < 0.1 else f"{metres:.2f} m"


def _miss(errs: list[float], i: int) -> str:
    """What hand ``i`` misses, in words: the larger miss in multiples of its tolerance
    first (the position, or the orientation with its angle), the other beside it when it
    is out of tolerance too."""
    pos, rot = errs[2 * i], errs[2 * i + 1]
    turned = f"{math.degrees(rot):.1f} deg ({rot:.3f} rad)"
    if pos > POSITION_TOLERANCE_M and pos / POSITION_TOLERANCE_M >= rot / ROTATION_TOLERANCE_RAD:
        also = f", and turned {turned} from it" if rot > ROTATION_TOLERANCE_RAD else ""
        return f"is {_distance(pos)} beyond reach{also}"
    also = f", and {_distance(pos)} from it in position" if pos > POSITION_TOLERANCE_M else ""
    return (
        f"cannot be reached in orientation within the joint limits: the hand stays "
        f"{turned} from it{also}"
    )


def _bad(errs: list[float], i: int) -> bool:
    return errs[2 * i] > POSITION_TOLERANCE_M or errs[2 * i + 1] > ROTATION_TOLERANCE_RAD


def check_feasibility(
    task: Task,
    robot: RobotProfile | str | None = None,
    *,
    period_s: float = SAMPLE_PERIOD_S,
    collisions: bool = True,
    exhaustive: bool = False,
) -> FeasibilityReport:
    """Check ``task`` along its nominal plan on ``robot`` (module docs). ``exhaustive``
    queries every collision pair (and, with a scene, every geometry against every box) at
    every sample instead of skipping the queries the motion bound proves clear: the same
    problems, slower (the reference of the tests)."""
    t0 = _time.perf_counter()
    profile = resolve_profile(robot)
    arm = load_arm_model(profile)
    plan = nominal_plan(task, period_s)
    solver = _Solver(arm)
    clearance = _Clearance(collision_model(profile), exhaustive) if collisions else None
    scene = None
    if task.objects or (task.scene is not None and task.scene.fixed_boxes()):
        from controller.feasibility_scene import SceneCheck

        coll = clearance.coll if clearance is not None else None
        scene = SceneCheck(
            task,
            arm,
            coll,
            plan.t,
            plan.targets,
            plan.segment,
            plan.at_waypoint,
            timeline(task),
            exhaustive=exhaustive,
        )
    problems: list[Problem] = []
    index: dict[tuple[int | None, Hand | None, ErrorCode], int] = {}
    worst: dict[int, tuple[float, int, int]] = {}  # unreachable: (size, sample, hand) at worst
    first: dict[int, float] = {}  # unreachable: the size of the miss the message names
    lost: set[tuple[int | None, Hand]] = set()  # (segment, hand) whose targets are unreachable

    def report(
        code: ErrorCode, k: int | None, hand: Hand | None, t: float, msg: str, always=False
    ) -> None:
        if (
            code is not ErrorCode.UNREACHABLE
            and not always
            and hand is not None
            and (k, hand) in lost
        ):
            return  # the best-effort posture of an unreachable target says nothing more
        key = (k, hand, code)
        if key in index:
            return
        index[key] = len(problems)
        seg = None if k is None else k + 1
        name = None if k is None else task.segments[k].name
        problems.append(Problem(code, msg, seg, name, hand, t))

    def reach(errs: list[float], s: int) -> None:
        goal = plan.targets[s]
        t = float(plan.t[s])
        for i, hand in enumerate(HANDS):
            if not _bad(errs, i):
                continue
            k = None if s == 0 else int(plan.segment[s, i])
            p = goal[i, :3, 3]
            where = "start pose" if k is None else "TCP target"
            size = _miss_size(errs, i)
            key = (k, hand, ErrorCode.UNREACHABLE)
            if key not in index:
                what = f"{where} {_fmt(p)} {_miss(errs, i)}"
                report(ErrorCode.UNREACHABLE, k, hand, t, f"{hand.value} {what}")
                lost.add((k, hand))
                worst[index[key]] = (size, s, i)
                first[index[key]] = size
            elif size > worst[index[key]][0]:
                worst[index[key]] = (size, s, i)

    # the start: the full IK from the nominal posture (as the simulation does)
    goal0 = plan.targets[0]
    try:
        q = _to_pin(
            arm,
            inverse_kinematics(
                arm, {h: goal0[i] for i, h in enumerate(HANDS)}, arm.nominal_q, tolerance=1e-12
            ),
        )
    except RobotError:
        q, errs = solver.refine(_to_pin(arm, arm.nominal_q), goal0, iterations=400)
        reach(errs, 0)
    velocity = arm.velocity_limits
    names = arm.joint_names
    joint_hand = [0] * arm.arm_sizes[0] + [1] * arm.arm_sizes[1]
    q_prev = _from_pin(arm, q).copy()
    if clearance is not None:
        hit = clearance.check(q, None)
        if hit is not None:
            _collision(report, clearance.coll, hit, None, plan, 0)
    if scene is not None:
        scene.sample(0, q, None, report)
    times = plan.t
    time_list = times.tolist()
    targets = plan.targets
    n = len(times)
    # sample s: one evaluation at the previous solution gives its residual against the
    # previous target (is sample s - 1 reached?) and the step towards target s
    for s in range(1, n + 1):
        goal = targets[min(s, n - 1)]
        solver.evaluate(
            q, goal, jacobian=s % _JACOBIAN_EVERY == 1, other=targets[s - 1] if s > 1 else None
        )
        if s > 1:
            prev = solver.other_errors
            assert prev is not None
            if _bad(prev, 0) or _bad(prev, 1):
                q_best, prev = solver.refine(q, targets[s - 1])
                if _bad(prev, 0) or _bad(prev, 1):
                    reach(prev, s - 1)
                q = q_best
                solver.evaluate(q, goal)
        if s == n:
            break
        q = solver.newton(q)
        qa = _from_pin(arm, q)
        dq = np.abs(qa - q_prev)
        dt = time_list[s] - time_list[s - 1]
        fast = dq > velocity * (dt * (1 + 1e-6))
        for j in np.flatnonzero(fast).tolist() if fast.any() else ():
            i = joint_hand[j]
            report(
                ErrorCode.TOO_FAST,
                int(plan.segment[s, i]),
                HANDS[i],
                float(times[s]),
                f"{names[j]} needs {dq[j] / dt:.2f} rad/s, limit {velocity[j]:.2f}",
            )
        q_prev = qa.copy()
        if clearance is not None:
            hit = clearance.check(q, dq)
            if hit is not None:
                _collision(report, clearance.coll, hit, int(plan.segment[s, 0]), plan, s)
        if scene is not None:
            scene.sample(s, q, dq, report)
    for i, (_, s_worst, h) in worst.items():
        p = problems[i]
        if p.time is None or abs(float(plan.t[s_worst]) - p.time) < 1e-9:
            continue
        # the farthest target of the segment, from the nominal posture as well as along
        # the plan (a warm start stretched against a limit may end in a poor posture),
        # solved on the whole pose as the first miss was, so the two figures compare
        goal = plan.targets[s_worst]
        errs = min(
            (
                solver.refine(_to_pin(arm, start), goal, iterations=300)[1]
                for start in (arm.nominal_q, _from_pin(arm, q))
            ),
            key=lambda e: _miss_size(e, h),
        )
        if not _bad(errs, h) or _miss_size(errs, h) <= first[i]:
            continue  # no worse than the miss the message already names
        far = goal[h, :3, 3]
        note = f"at worst (t = {plan.t[s_worst]:.2f} s) the target {_fmt(far)} {_miss(errs, h)}"
        problems[i] = Problem(
            p.code, f"{p.message}; {note}", p.segment, p.segment_name, p.hand, p.time
        )
    if scene is not None:
        if collisions:
            scene.object_collisions()
            scene.report_collisions(report)
        scene.reach(solver, lambda v: _to_pin(arm, v), lambda v: _from_pin(arm, v), report)
        scene.torques(lambda v: _from_pin(arm, v), report)
    return FeasibilityReport(profile.name, tuple(problems), len(times), _time.perf_counter() - t0)


def _collision(
    report, coll: CollisionModel, hit: int, k: int | None, plan: NominalPlan, s: int
) -> None:
    a, b = coll.pair_links[hit]
    hand = coll.pair_hands[hit]
    if k is not None and hand is not None:
        k = int(plan.segment[s, HANDS.index(hand)])
    goal = plan.targets[s]
    gap = float(np.linalg.norm(goal[0, :3, 3] - goal[1, :3, 3]))
    report(
        ErrorCode.COLLISION,
        k,
        hand,
        float(plan.t[s]),
        f"{a} collides with {b} (TCP targets {_fmt(goal[0, :3, 3])} and "
        f"{_fmt(goal[1, :3, 3])}, {gap:.2f} m apart)",
    )


def _arm_of(model: pin.Model, profile: RobotProfile, joint: int) -> Hand | None:
    """The hand whose arm moves joint ``joint`` of the reduced model (None: fixed)."""
    name = model.names[joint] if joint > 0 else ""
    for hand in HANDS:
        if name in profile.arm(hand):
            return hand
    return None
