"""The scene and the held objects in the feasibility check: what
:func:`controller.feasibility.check_feasibility` adds for a task with fixed boxes or objects.

A task with neither a scene nor objects never reaches this module: its check, its numbers
and its time are those of the arms alone. Otherwise, along the same nominal plan:

* **Arms against the boxes** (code ``collision``): every collision geometry an arm joint
  moves is checked against every box of :meth:`Scene.fixed_boxes
  <spatial_graph.model.Scene.fixed_boxes>` (the table first) at every sample; a geometry
  that enters a box by more than :data:`CONTACT_SLACK_M` collides (touching is not a
  collision). Conservative advancement skips most queries: a geometry is queried again only
  once the joint motion since its last query could have closed its clearance to the
  nearest box.
* **Held objects against the boxes** (code ``collision``): while a hand holds an object it
  is attached to that hand's demonstrated pose, the object's pose in the TCP frame fixed
  when the grasp is made: an object with ``at`` rests there until its first grasp (and
  where a release left it until the next); an object without ``at`` is brought to the
  hands as the simulator brings it, centred between the TCPs with its z axis from the left
  TCP to the right one (at the one TCP, world axes, in one hand).
* **Resting contacts.** A grasp or release at which the object is within
  :data:`SUPPORT_TOLERANCE_M` of a box (gap or depth) is a resting contact with that box:
  the object is picked up from it or put down on it. Near such a moment (the hand's TCP
  target within :data:`SUPPORT_TOLERANCE_M` of its target at the grasp or release, the
  object within as much of its pose then) the object and the gripper links of that hand
  (the geometries its last arm joint carries) may enter that box by up to
  :data:`SUPPORT_TOLERANCE_M`: a hand or object stopped by the surface that much short of
  its target still makes or ends its grasp within the grasp tolerance. Deeper is a
  ``collision``, and so is any contact elsewhere.
* **Resting objects within reach** (code ``object``): the grasp point
  (:func:`spatial_graph.objects.grasp_point` at ``at``) of every hand that makes an
  object's first grasp must be reachable by that hand (the same damped least squares as
  ``unreachable``, from the nominal posture and from the plan's), to within the grasp
  tolerance (:data:`~spatial_graph.objects.GRASP_TOLERANCE_M`, and for a grasp offset the
  file gives :data:`~spatial_graph.objects.GRASP_TOLERANCE_RAD`): a hand that cannot get
  that close cannot take the object.
* **Torques of held objects** (code ``force``): at each waypoint sample of a hand that
  holds an object, the static torques ``g(q) + J(q)^T w`` must stay within the profile's
  torque limits, ``g`` the arm's own gravity torques and ``w`` the wrench the hand exerts on
  the object at its TCP (world axes): its share of the weight (the mass over the number of
  hands holding it, as the controller's payload term shares it) with the moment of that
  share about the TCP, plus, while both hands hold the object, its squeeze
  (:attr:`~spatial_graph.model.HeldObject.squeeze`) along the line between the TCP targets,
  towards the other hand.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import coal
import numpy as np
import pinocchio as pin

from controller.robot_model import HANDS, ArmModel
from spatial_graph.errors import ErrorCode
from spatial_graph.model import HeldObject, ObjectShape, SceneBox, Task
from spatial_graph.objects import (
    GRASP_TOLERANCE_M,
    GRASP_TOLERANCE_RAD,
    brought_pose,
    grasp_point,
    two_handed,
)

__all__ = [
    "CONTACT_SLACK_M",
    "SUPPORT_TOLERANCE_M",
    "GraspEvent",
    "HoldingPlan",
    "SceneCheck",
    "holding_plan",
    "needs_scene_check",
]

SUPPORT_TOLERANCE_M = GRASP_TOLERANCE_M
"""Distance [m] (gap or depth) within which an object grasped or released rests on a box,
and how deep the object and the gripper may enter that box near the grasp or release."""
CONTACT_SLACK_M = 1e-4
"""Depth [m] into a box beyond which a link or an object collides with it (a surface that
is only touched, as a resting object touches its table, is no collision)."""
_EPS_T = 1e-9


def needs_scene_check(task: Task) -> bool:
    """Whether ``task`` has fixed boxes or objects (else the arms-only check is all)."""
    return bool(task.objects) or (task.scene is not None and bool(task.scene.fixed_boxes()))


def object_shape(obj: HeldObject) -> coal.ShapeBase:
    """The object's collision shape in its own frame (centred, a cylinder along z)."""
    if obj.shape is ObjectShape.BOX:
        return coal.Box(2.0 * np.asarray(obj.size, dtype=float))
    if obj.shape is ObjectShape.CYLINDER:
        return coal.Cylinder(float(obj.size[0]), 2.0 * float(obj.size[1]))
    return coal.Sphere(float(obj.size[0]))


def _radius(obj: HeldObject) -> float:
    """Radius [m] of a sphere about the object's origin that contains it."""
    if obj.shape is ObjectShape.BOX:
        return float(np.linalg.norm(obj.size))
    if obj.shape is ObjectShape.CYLINDER:
        return float(math.hypot(obj.size[0], obj.size[1]))
    return float(obj.size[0])


def _transform(m: np.ndarray) -> coal.Transform3s:
    return coal.Transform3s(np.ascontiguousarray(m[:3, :3]), np.ascontiguousarray(m[:3, 3]))


def _distance(a, tf_a: coal.Transform3s, b, tf_b: coal.Transform3s, query) -> float:
    """Signed distance [m] of two shapes (negative: the depth of their penetration); the
    result is cleared first (coal keeps the least distance a result has seen)."""
    req, res = query
    res.clear()
    return float(coal.distance(a, tf_a, b, tf_b, req, res))


def _box_gap(points: np.ndarray, centre: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Distance [m] of each point (..., 3) to an axis-aligned box (0 inside)."""
    return np.linalg.norm(np.maximum(np.abs(points - centre) - half, 0.0), axis=-1)


@dataclass(frozen=True)
class GraspEvent:
    """A grasp (``kind`` ``"grasp"``) or release of object ``obj`` (index in the task's
    objects) by hand ``hand`` (0 left, 1 right) at plan sample ``sample``, with the boxes
    (indices in the scene's fixed boxes) the object rests on then."""

    obj: int
    hand: int
    sample: int
    kind: str
    supports: tuple[int, ...]
    segment: int
    """The 0-based segment where the grasp is made (the run's first) or ended (its last)."""
    two_handed: bool
    """Whether some segment holds the object in both hands (its grasps take the two-handed
    default offsets, :func:`spatial_graph.objects.two_handed`)."""


@dataclass(frozen=True, eq=False)
class HoldingPlan:
    """What each hand holds along a nominal plan: ``held`` (S, 2) the index of the object
    each hand holds at each sample (-1: none), ``poses`` (O, S, 4, 4) each object's pose
    where a hand holds it (identity elsewhere), ``carried`` (O, S) where it is held, and the
    grasp and release ``events`` in time order."""

    held: np.ndarray
    poses: np.ndarray
    carried: np.ndarray
    events: tuple[GraspEvent, ...]
    #: per object: whether it rests at ``at`` until its first grasp
    resting: tuple[bool, ...] = field(default=())


def _runs(task: Task) -> list[tuple[int, int, int, int]]:
    """(object index, hand, first segment, last segment) of every grasp run."""
    index = {o.name: i for i, o in enumerate(task.objects)}
    out = []
    for h, hand in enumerate(HANDS):
        current: str | None = None
        start = 0
        for k, seg in enumerate((*task.segments, None)):
            name = None if seg is None else seg.hold.of(hand)
            if name != current:
                if current is not None and current in index:
                    out.append((index[current], h, start, k - 1))
                current, start = name, k
    return out


def holding_plan(task: Task, t: np.ndarray, targets: np.ndarray, spans) -> HoldingPlan:
    """The objects along the plan (samples ``t``, TCP ``targets``, the ``spans`` of
    :func:`controller.feasibility.timeline`): module docs."""
    n, n_obj = len(t), len(task.objects)
    boxes = task.scene.fixed_boxes() if task.scene is not None else ()
    box_shapes = [coal.Box(2.0 * np.asarray(b.size, dtype=float)) for b in boxes]
    box_tf = [_transform(_box_matrix(b)) for b in boxes]
    shapes = [object_shape(o) for o in task.objects]
    held = np.full((n, 2), -1, dtype=np.int64)
    poses = np.tile(np.eye(4), (n_obj, n, 1, 1))
    carried = np.zeros((n_obj, n), dtype=bool)

    def sample(time: float) -> int:
        return int(np.abs(t - time).argmin())

    # (time, order, object, hand, kind, segment): grasps before releases at one time
    raw = []
    for obj, h, first, last in _runs(task):
        t_grasp, t_release = spans[first][h][0], spans[last][h][1]
        rows = (t >= t_grasp - _EPS_T) & (t <= t_release + _EPS_T)
        held[rows, h] = obj
        raw.append((t_grasp, 0, obj, h, "grasp", first))
        raw.append((t_release, 1, obj, h, "release", last))
    raw.sort(key=lambda e: (e[0], e[1], e[2], e[3]))

    def supports(obj: int, pose: np.ndarray) -> tuple[int, ...]:
        out = []
        tf = _transform(pose)
        for b in range(len(boxes)):
            d = _distance(shapes[obj], tf, box_shapes[b], box_tf[b], query)
            if abs(d) <= SUPPORT_TOLERANCE_M or d < 0:
                out.append(b)
        return tuple(out)

    rest: list[np.ndarray | None] = [None if o.at is None else o.at.matrix() for o in task.objects]
    holders: list[dict[int, np.ndarray]] = [{} for _ in task.objects]  # hand -> offset
    query = (coal.DistanceRequest(), coal.DistanceResult())
    since: list[float] = [0.0] * n_obj
    events: list[GraspEvent] = []

    def fill(obj: int, t0: float, t1: float) -> None:
        """Poses of ``obj`` on the samples of [t0, t1], its holders unchanged there."""
        hands = holders[obj]
        if not hands:
            return
        h = min(hands)
        rows = np.flatnonzero((t >= t0 - _EPS_T) & (t <= t1 + _EPS_T))
        poses[obj, rows] = targets[rows, h] @ hands[h]
        carried[obj, rows] = True

    i = 0
    while i < len(raw):
        time = raw[i][0]
        group = [e for e in raw[i:] if abs(e[0] - time) <= _EPS_T]
        i += len(group)
        s = sample(time)
        for obj in sorted({e[2] for e in group}):
            fill(obj, since[obj], time)
            since[obj] = time
            mine = [e for e in group if e[2] == obj]
            grasps = [e for e in mine if e[4] == "grasp"]
            hands = holders[obj]
            if grasps:
                if hands:
                    h0 = min(hands)
                    pose = targets[s, h0] @ hands[h0]
                elif rest[obj] is not None:
                    pose = rest[obj]
                else:
                    pose = brought_pose(targets[s, sorted(e[3] for e in grasps), :3, 3])
                assert pose is not None
                for e in grasps:
                    hands[e[3]] = np.linalg.inv(targets[s, e[3]]) @ pose
                sup = supports(obj, pose)
                for e in grasps:
                    both = two_handed(task.segments, task.objects[obj].name)
                    events.append(GraspEvent(obj, e[3], s, "grasp", sup, e[5], both))
            releases = [e for e in mine if e[4] == "release"]
            if releases:
                h0 = min(hands)
                pose = targets[s, h0] @ hands[h0]
                poses[obj, s] = pose
                carried[obj, s] = True
                sup = supports(obj, pose)
                for e in releases:
                    both = two_handed(task.segments, task.objects[obj].name)
                    events.append(GraspEvent(obj, e[3], s, "release", sup, e[5], both))
                    hands.pop(e[3], None)
                if not hands:
                    rest[obj] = pose if task.objects[obj].at is not None else None
    return HoldingPlan(
        held, poses, carried, tuple(events), tuple(o.at is not None for o in task.objects)
    )


def _box_matrix(box: SceneBox) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = box.position
    return m


def _fmt(p: np.ndarray) -> str:
    return f"({p[0]:.2f}, {p[1]:.2f}, {p[2]:.2f})"


def _depth_text(depth: float) -> str:
    return f"by {1e3 * depth:.1f} mm"


class SceneCheck:
    """The scene's part of one feasibility check (module docs): built before the plan is
    followed, fed each sample's configuration (:meth:`sample`), asked for the problems
    that need the whole plan at the end (:meth:`finish`).

    ``report(code, k, hand, t, message)`` is the check's reporter (one problem per
    segment, hand and code); ``coll`` the :class:`~controller.feasibility.CollisionModel`
    (None: no arm geometry checks), ``segment`` (S, 2) the plan's segments; ``exhaustive``
    bounds every geometry against the boxes at every sample (no conservative advancement:
    the reference of the tests)."""

    def __init__(
        self,
        task: Task,
        arm: ArmModel,
        coll,
        t,
        targets,
        segment,
        at_waypoint,
        spans,
        *,
        exhaustive: bool = False,
    ):
        self.task = task
        self.exhaustive = exhaustive
        self.arm = arm
        self.coll = coll
        self.t = t
        self.targets = targets
        self.segment = segment
        self.boxes = task.scene.fixed_boxes() if task.scene is not None else ()
        self.hold = holding_plan(task, t, targets, spans)
        n = len(t)
        self._box_shape = [coal.Box(2.0 * np.asarray(b.size, dtype=float)) for b in self.boxes]
        self._box_tf = [_transform(_box_matrix(b)) for b in self.boxes]
        self._box_c = np.array([b.position for b in self.boxes], dtype=float).reshape(-1, 3)
        self._box_h = np.array([b.size for b in self.boxes], dtype=float).reshape(-1, 3)
        # resting contacts: per (hand, box) the samples where that hand's gripper may
        # enter that box; per (object, box) the samples where the object may
        self.gripper_ok: dict[tuple[int, int], np.ndarray] = {}
        self.object_ok: dict[tuple[int, int], np.ndarray] = {}
        for e in self.hold.events:
            if not e.supports:
                continue
            p = targets[:, e.hand, :3, 3]
            near_hand = np.linalg.norm(p - p[e.sample], axis=1) <= SUPPORT_TOLERANCE_M
            q = self.hold.poses[e.obj, :, :3, 3]
            near_obj = self.hold.carried[e.obj] & (
                np.linalg.norm(q - q[e.sample], axis=1) <= SUPPORT_TOLERANCE_M
            )
            for b in e.supports:
                key = (e.hand, b)
                self.gripper_ok[key] = self.gripper_ok.get(key, np.zeros(n, bool)) | near_hand
                key = (e.obj, b)
                self.object_ok[key] = self.object_ok.get(key, np.zeros(n, bool)) | near_obj
        # the samples whose configuration the torque check needs
        self._force_rows = set(
            np.flatnonzero(at_waypoint & (self.hold.held >= 0).any(axis=1)).tolist()
        )
        self.q_at: dict[int, np.ndarray] = {}
        self._hits: dict[tuple[int, int], tuple[tuple, tuple]] = {}
        self._geoms = None
        if coll is not None and self.boxes:
            self._init_geometry(coll)

    # ----------------------------------------------------------------- arm geometry
    def _init_geometry(self, coll) -> None:
        from controller.feasibility import _arm_of, _object_levers

        model, geom = coll.model, coll.geometry
        profile = self.arm.profile
        tcp_joint = [self.arm.model.frames[f].parentJoint for f in self.arm.tcp_frame_ids]
        rows, hands, grip, joint, rot, trans, centre, radius = [], [], [], [], [], [], [], []
        for k, obj in enumerate(geom.geometryObjects):
            j = obj.parentJoint
            hand = _arm_of(model, profile, j) if j > 0 else None
            if hand is None:
                continue
            g = obj.geometry
            g.computeLocalAABB()
            rows.append(k)
            hands.append(HANDS.index(hand))
            grip.append(j == tcp_joint[HANDS.index(hand)])
            joint.append(j)
            rot.append(obj.placement.rotation.copy())
            trans.append(obj.placement.translation.copy())
            centre.append(np.array(g.aabb_center, dtype=float))
            radius.append(float(g.aabb_radius))
        levers = _object_levers(model, geom)[rows]
        if self.arm.pin_index is not None:
            levers = levers[:, self.arm.pin_index]
        rot_a, trans_a = np.array(rot), np.array(trans)
        self._geoms = {
            "centre_j": np.einsum("kij,kj->ki", rot_a, np.array(centre)) + trans_a,
            "rows": np.array(rows, dtype=np.int64),
            "hand": np.array(hands, dtype=np.int64),
            "grip": np.array(grip, dtype=bool),
            "joint": np.array(joint, dtype=np.int64),
            "rot": np.array(rot),
            "trans": np.array(trans),
            "centre": np.array(centre),
            "radius": np.array(radius),
            "levers": levers,
            "names": [model.frames[geom.geometryObjects[k].parentFrame].name for k in rows],
        }
        m = len(rows)
        self._clear = np.zeros(m)  # every geometry is queried at the first sample
        self._used = np.zeros(m)
        self._data = model.createData()
        self._query = (coal.DistanceRequest(), coal.DistanceResult())

    def sample(self, s: int, q_pin: np.ndarray, dq_abs: np.ndarray | None, report) -> None:
        """Sample ``s`` at configuration ``q_pin`` (Pinocchio order) after the joint motion
        ``|dq|`` (arm-joint order; None at the first sample): arm geometry against the
        boxes, and the configuration kept where the torque check needs it."""
        if s in self._force_rows:
            self.q_at[s] = q_pin.copy()
        g = self._geoms
        if g is None:
            return
        if dq_abs is not None and not self.exhaustive:
            self._used += g["levers"] @ dq_abs
            if not (self._used >= self._clear).any():
                return
            # the kinematics are paid for now: refresh the geometries past half their
            # budget too, so that the next queries come in fewer, larger batches
            due = np.flatnonzero(self._used >= 0.5 * self._clear)
        else:
            due = np.arange(len(g["rows"]))
        model, data = self.coll.model, self._data
        pin.forwardKinematics(model, data, q_pin)
        oMi = data.oMi
        # only the joints that carry a due geometry (reading a placement costs more than
        # the kinematics)
        used, slot = np.unique(g["joint"][due], return_inverse=True)
        placements = [oMi[j] for j in used.tolist()]
        rot = np.array([p.rotation for p in placements])
        pos = np.array([p.translation for p in placements])
        centre = np.einsum("kij,kj->ki", rot[slot], g["centre_j"][due]) + pos[slot]
        gaps = (
            np.linalg.norm(
                np.maximum(np.abs(centre[:, None, :] - self._box_c) - self._box_h, 0.0), axis=2
            )
            - g["radius"][due, None]
        )
        clear = gaps.min(axis=1)
        self._used[due] = 0.0
        self._clear[due] = np.maximum(clear, 0.0)
        for i in np.flatnonzero(clear <= 0.0).tolist():
            idx = int(due[i])
            r_joint, p_joint = rot[slot[i]], pos[slot[i]]
            tf = coal.Transform3s(r_joint @ g["rot"][idx], r_joint @ g["trans"][idx] + p_joint)
            shape = self.coll.geometry.geometryObjects[int(g["rows"][idx])].geometry
            best = math.inf
            for b in range(len(self.boxes)):
                if gaps[i, b] > 0.0:
                    best = min(best, float(gaps[i, b]))
                    continue
                d = _distance(shape, tf, self._box_shape[b], self._box_tf[b], self._query)
                best = min(best, d)
                if d < -CONTACT_SLACK_M:
                    self._arm_hit(s, idx, b, -d, report)
            self._clear[idx] = max(best, 0.0)

    def _arm_hit(self, s: int, idx: int, b: int, depth: float, report) -> None:
        g = self._geoms
        assert g is not None
        h = int(g["hand"][idx])
        allowed = self.gripper_ok.get((h, b))
        resting = bool(g["grip"][idx]) and allowed is not None and bool(allowed[s])
        if resting and depth <= SUPPORT_TOLERANCE_M:
            return
        goal = self.targets[s, h, :3, 3]
        self._hit(s, h, depth, str(g["names"][idx]), b, resting, f"TCP target {_fmt(goal)}")

    def _hit(
        self,
        s: int,
        h: int,
        depth: float,
        what: str,
        b: int,
        resting: bool,
        where: str,
        k: int | None = None,
    ) -> None:
        """Record a contact with box ``b`` in segment ``k`` (default: the plan's): the
        first of its segment and hand, and the deepest (reported by
        :meth:`report_collisions`)."""
        key = (int(self.segment[s, h]) if k is None else k, h)
        entry = (float(self.t[s]), depth, what, b, resting, where)
        first, worst = self._hits.get(key, (entry, entry))
        if entry[0] < first[0]:
            first = entry
        if depth > worst[1]:
            worst = entry
        self._hits[key] = (first, worst)

    def _holding_segment(self, s: int, h: int, name: str) -> int:
        """The segment in which hand ``h`` holds ``name`` at sample ``s``: the plan's, or
        the next one at the grasp (a boundary sample belongs to the segment that ends)."""
        k = int(self.segment[s, h])
        segments = self.task.segments
        if segments[k].hold.of(HANDS[h]) != name and k + 1 < len(segments):
            return k + 1
        return k

    def report_collisions(self, report) -> None:
        """Report the recorded box contacts in time order, one per segment and hand: the
        first (what enters which box, how deep) and, when deeper later, the deepest."""
        allows = f" (a resting contact allows {1e3 * SUPPORT_TOLERANCE_M:.0f} mm)"
        for (k, h), (first, worst) in sorted(self._hits.items(), key=lambda kv: kv[1][0][0]):
            t, depth, what, b, resting, where = first
            note = " near a grasp or release on it" + allows if resting else ""
            message = (
                f"{what} enters the box {self.boxes[b].name!r} {_depth_text(depth)}{note} ({where})"
            )
            if worst[1] > depth + 5e-4:
                message += (
                    f"; at worst (t = {worst[0]:.2f} s) {worst[2]} enters "
                    f"{self.boxes[worst[3]].name!r} {_depth_text(worst[1])}"
                )
            report(ErrorCode.COLLISION, k, HANDS[h], t, message)

    # ----------------------------------------------------------------- held objects
    def object_collisions(self) -> None:
        """Every held object against the boxes, at the samples where a hand holds it
        (recorded for :meth:`report_collisions`)."""
        if not self.boxes:
            return
        hold = self.hold
        query = (coal.DistanceRequest(), coal.DistanceResult())
        for o, obj in enumerate(self.task.objects):
            rows = np.flatnonzero(hold.carried[o])
            if not len(rows):
                continue
            shape = object_shape(obj)
            centres = hold.poses[o, rows, :3, 3]
            radius = _radius(obj)
            for b in range(len(self.boxes)):
                near = _box_gap(centres, self._box_c[b], self._box_h[b]) <= radius
                for s in rows[near].tolist():
                    tf = _transform(hold.poses[o, s])
                    d = _distance(shape, tf, self._box_shape[b], self._box_tf[b], query)
                    if d >= -CONTACT_SLACK_M:
                        continue
                    allowed = self.object_ok.get((o, b))
                    resting = allowed is not None and bool(allowed[s])
                    if resting and -d <= SUPPORT_TOLERANCE_M:
                        continue
                    h = int(np.flatnonzero(hold.held[s] == o)[0])
                    what = f"{obj.name!r} held by the {HANDS[h].value} hand"
                    where = f"object at {_fmt(hold.poses[o, s, :3, 3])}"
                    k = self._holding_segment(s, h, obj.name)
                    self._hit(s, h, -d, what, b, resting, where, k)

    # ----------------------------------------------------------------- reach
    def reach(self, solver, to_pin, from_pin, report) -> None:
        """The grasp points of every object's first grasp from ``at`` within reach of
        the hands that make it (code ``object``)."""
        arm = self.arm
        firsts: dict[int, list[GraspEvent]] = {}
        for e in self.hold.events:
            if e.kind == "grasp" and self.hold.resting[e.obj]:
                if e.obj not in firsts or firsts[e.obj][0].sample == e.sample:
                    firsts.setdefault(e.obj, []).append(e)
        rest_poses = arm.tcp_poses(arm.nominal_q)
        for o, evs in firsts.items():
            obj = self.task.objects[o]
            assert obj.at is not None
            for e in evs:
                hand = HANDS[e.hand]
                point = grasp_point(obj, hand, e.two_handed, obj.at).matrix()
                goal = np.array(rest_poses)
                goal[e.hand] = point
                given = obj.grasp.of(hand) is not None
                seeds = [arm.nominal_q]
                if e.sample in self.q_at:
                    seeds.append(from_pin(self.q_at[e.sample]))
                h = e.hand

                def within(errs: list[float], h: int = h, given: bool = given) -> bool:
                    return errs[2 * h] <= GRASP_TOLERANCE_M and not (
                        given and errs[2 * h + 1] > GRASP_TOLERANCE_RAD
                    )

                # a grasp within its tolerance from some start is all this asks: the first
                # such iterate ends the search; else the closest start's answer is reported
                misses = []
                for seed in seeds:
                    _, errs = solver.refine(
                        to_pin(seed), goal, iterations=200, position_only=not given, enough=within
                    )
                    if within(errs):
                        break
                    score = errs[2 * h] + (errs[2 * h + 1] * 0.01 if given else 0)
                    misses.append((score, errs))
                else:
                    errs = min(misses, key=lambda m: m[0])[1]
                if within(errs):
                    continue
                far, turn = errs[2 * e.hand], errs[2 * e.hand + 1]
                side = hand.value
                if far > GRASP_TOLERANCE_M:
                    what = f"{far:.2f} m beyond"
                elif given and turn > GRASP_TOLERANCE_RAD:
                    what = f"turned {turn:.2f} rad from the nearest reachable orientation"
                else:
                    continue
                report(
                    ErrorCode.OBJECT,
                    e.segment,
                    hand,
                    float(self.t[e.sample]),
                    f"the {obj.name!r} {side} grasp point {_fmt(point[:3, 3])} is out of "
                    f"reach of the {side} hand ({what}; the grasp tolerance is "
                    f"{GRASP_TOLERANCE_M:g} m)",
                    True,  # the cause of the unreachable targets around it, if any
                )

    # ----------------------------------------------------------------- torques
    def torques(self, from_pin, report) -> None:
        """Static torques of the held objects at the kept waypoint samples (code
        ``force``)."""
        arm = self.arm
        g = -np.asarray(arm.model.gravity.linear, dtype=float)  # support: against gravity
        limits = arm.torque_limits
        names = arm.joint_names
        hold = self.hold
        for s in sorted(self.q_at):
            q = from_pin(self.q_at[s])
            tau_g = arm.gravity(q)
            for h, hand in enumerate(HANDS):
                o = int(hold.held[s, h])
                if o < 0:
                    continue
                obj = self.task.objects[o]
                holders = np.flatnonzero(hold.held[s] == o)
                share = obj.mass / len(holders)
                p = self.targets[s, h, :3, 3]
                com = hold.poses[o, s, :3, 3] if hold.carried[o, s] else p
                force = share * g
                squeeze = 0.0
                if len(holders) == 2:
                    axis = self.targets[s, 1 - h, :3, 3] - p
                    if np.linalg.norm(axis) > 1e-9:
                        squeeze = obj.squeeze
                        force = force + squeeze * axis / np.linalg.norm(axis)
                moment = np.cross(com - p, share * g)
                wrench = np.concatenate([force, moment])
                cols = arm.arm_slice(hand)
                tau = tau_g[cols] + arm.jacobian(q, hand)[:, cols].T @ wrench
                ratio = np.abs(tau) / limits[cols]
                j = int(ratio.argmax())
                if ratio[j] <= 1.0:
                    continue
                joint = cols.start + j
                extra = f" and the {squeeze:g} N squeeze" if squeeze else ""
                report(
                    ErrorCode.FORCE,
                    self._holding_segment(s, h, obj.name),
                    hand,
                    float(self.t[s]),
                    f"holding {obj.name!r} (its {share * float(np.linalg.norm(g)):.1f} N "
                    f"weight share{extra}) needs {abs(tau[j]):.1f} Nm at {names[joint]}, "
                    f"limit {limits[joint]:.1f} Nm (TCP target {_fmt(p)})",
                )
