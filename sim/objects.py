"""Grasps of held objects during a run: welds made and released, loads measured, slips and
drops detected.

**Grasps.** A hand's grasp of an object spans a run of its consecutive segments that hold
that object (``hold`` in the task file, :func:`controller.loop.grasp_runs`). The control
loop (:class:`controller.loop.ControlLoop`) tells the plant when the hand enters the run's
first segment and when it leaves the run's last one (:class:`controller.loop.HoldEvent`,
through :meth:`sim.plant.MujocoPlant.hold` and :meth:`~sim.plant.MujocoPlant.release`),
and the tracker makes and releases the grasp then: the weld between the hand's
TCP link and the object (:mod:`sim.scene`) is switched on with the relative pose measured at
that moment (the grasp *as made*), and off again.

* An object with a resting pose (``at``) is where physics left it, and a grasp is made
  only by **arrival**: the hand's TCP must be within
  :data:`~spatial_graph.objects.GRASP_TOLERANCE_M` of its grasp point on the object where
  the object is now (:func:`spatial_graph.objects.grasp_point`; the offset is two-handed
  when some segment of the task holds the object in both hands,
  :func:`spatial_graph.objects.two_handed`), and,
  for a grasp offset the file gives, within
  :data:`~spatial_graph.objects.GRASP_TOLERANCE_RAD` of its orientation. A hand that is
  not there gets no grasp: :meth:`ObjectTracker.hold` answers a
  :class:`~controller.loop.GraspMiss` and the run ends ``stalled`` with the cause
  ``grasp missed: the left hand is 0.084 m from the tray's grasp point (tolerance
  0.02 m)``.
* An object without ``at`` that no hand holds when a grasp is made is first brought to the
  grasp: centred between the TCPs of the hands that hold it in that segment (or at the one
  hand's TCP), its local z axis (a cylinder's axis) from the left to the right grasp (or
  along world z for one hand), moving with the hands.

**Releases.** A released object is left to gravity and contacts: it rests, slides or falls
on the scene's boxes and the floor. Where the task put it is the pose that the releasing
hand's *demonstrated* pose at the end of its holding run implies through the grasp as made
(the relative pose of the weld), lowered (or raised) straight onto the fixed box below it
when there is one (a release above a table puts the object on the table). At the end of a
run each object has ended (:data:`ENDED`):

* ``held``: a hand still holds it (``distance_m`` from the pose the hand's planned pose at
  the end implies through the grasp);
* ``placed``: it was let go and lies within :data:`PLACE_TOLERANCE_M` of where the task put
  it, on the box the task put it on (if any);
* ``moved``: it was let go and lies farther than that, or on another box than planned (a
  tray that slid off the table onto a shelf is ``moved``, whatever the distance), or on
  none;
* ``dropped``: it fell (below);
* ``untouched``: no hand ever held it (``distance_m`` from its resting pose, or 0 for a
  parked one).

**Loads.** Each control step the wrench every active weld exerts on its object is read from
the constraint forces (``efc_force`` through the weld's rows of the constraint Jacobian,
projected on the object's free joint), as force [N] and moment [Nm] about the object's
centre of mass in world axes. For an object in two grasps with wrenches ``w_L``, ``w_R``:

* the **net** wrench ``w_L + w_R`` carries the object's weight and accelerates it;
* the **internal** wrench ``(w_L - w_R) / 2`` is the part that cancels between the hands:
  it squeezes, stretches, shears or twists the object without moving it. Its force
  magnitude is the *internal force* [N], its moment magnitude the *internal torque* [Nm].

An object in one grasp has no internal wrench (the grasp carries the net wrench alone).

**Slips and drops.** A grasp's load is the internal force while two hands hold the object,
and the whole force it carries while it holds the object alone. When the load stays above
the object's ``max_force`` for :data:`SLIP_STEPS` consecutive steps (5 ms: a single contact
impulse is not a slip), the weaker grasp slips: both grasps withstand the same load, so the
one carrying the larger force gives first; its weld is released and an ``object-slipped``
event is logged (its ``value`` is the load). An
object that has lost its last grasp by slipping and then falls by more than
:data:`DROP_HEIGHT_M` is ``object-dropped``. An object let go as planned is
``object-dropped`` when it falls more than :data:`DROP_HEIGHT_M` below where it was
released, or below its resting height on the box the task put it on when that is lower
(the fall is measured against the surface below: a bowl let go 7 cm above the table lands
on it, it is not dropped; one let go beside the table falls to the floor, it is). A drop
ends the run ``dropped`` (:meth:`ObjectTracker.dropped`, :class:`~controller.loop.Drop`:
the object, the hand it fell from, the time and the internal force of the last period both
hands held it).

The controller's payload term (:class:`controller.payload.Payload`) follows the grasps: a
hand carries its share of an object's weight exactly while its weld is on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from controller.loop import Drop, GraspMiss, GraspRun, HoldEvent, grasp_runs
from controller.payload import Payload
from controller.robot_model import HANDS
from sim.columns import OBJECT_FIELDS
from sim.scene import ObjectScene
from spatial_graph.model import HeldObject, ObjectShape, Pose, SceneBox, Task, quat_to_matrix
from spatial_graph.objects import (
    GRASP_TOLERANCE_M,
    GRASP_TOLERANCE_RAD,
    brought_pose,
    grasp_point,
    two_handed,
)

__all__ = [
    "DROP_HEIGHT_M",
    "ENDED",
    "OBJECT_EVENT_KINDS",
    "PLACE_TOLERANCE_M",
    "SLIP_STEPS",
    "TRACE_FIELDS",
    "GraspRun",
    "ObjectEvent",
    "ObjectTrace",
    "ObjectTracker",
    "demonstrated_end",
    "grasp_runs",
    "support_below",
    "vertical_half_extent",
]

SLIP_STEPS = 5
"""Consecutive control steps (1 ms each) the internal force must exceed ``max_force`` before
a grasp slips."""
DROP_HEIGHT_M = 0.05
"""Fall [m] below its height at the moment it lost its last grasp after which an object is
``object-dropped``."""
PLACE_TOLERANCE_M = 0.03
"""Largest distance [m] between where a released object lies and where the task put it for
it to be ``placed`` (module docs); farther it is ``moved``."""
#: How an object's run ended (``ended`` in the summary, module docs).
ENDED = ("placed", "moved", "dropped", "held", "untouched")
OBJECT_EVENT_KINDS = ("object-grasped", "object-released", "object-slipped", "object-dropped")
#: Columns of an object's trace, in order (prefixed ``NAME_`` in the run's CSV).
TRACE_FIELDS: tuple[str, ...] = OBJECT_FIELDS
"""The fields of an object's trace rows (:data:`sim.columns.OBJECT_FIELDS`)."""
_BLOCK = 8192


def demonstrated_end(task: Task, hand_index: int, last: int) -> np.ndarray:
    """The 4x4 pose [m] hand ``hand_index`` is demonstrated at by the end of segment ``last``
    (0-based): its last waypoint up to there, else its start pose."""
    pose = task.start_left if hand_index == 0 else task.start_right
    hand = HANDS[hand_index]
    for seg in task.segments[: last + 1]:
        waypoints = seg.hand(hand).waypoints
        if waypoints:
            pose = waypoints[-1].pose
    return pose.matrix()


def vertical_half_extent(obj: HeldObject, rotation: np.ndarray) -> float:
    """Half the object's extent [m] along world z when its frame is turned by ``rotation``
    (3x3): how high its centre rests above a flat surface."""
    r = np.asarray(rotation, dtype=float)
    if obj.shape is ObjectShape.SPHERE:
        return float(obj.size[0])
    if obj.shape is ObjectShape.CYLINDER:
        radius, half = float(obj.size[0]), float(obj.size[1])
        c = min(1.0, abs(float(r[2, 2])))
        return radius * math.sqrt(max(0.0, 1.0 - c * c)) + half * c
    return float(sum(abs(float(r[2, i])) * float(obj.size[i]) for i in range(3)))


def support_below(
    boxes: tuple[SceneBox, ...], position: np.ndarray, half_height: float
) -> SceneBox | None:
    """The fixed box an object centred at ``position`` [m], ``half_height`` [m] high above
    its centre, would rest on if lowered straight down: the highest box whose top lies
    under the object's top and whose footprint holds the centre; ``None`` over none."""
    x, y, z = (float(v) for v in position)
    best: SceneBox | None = None
    for box in boxes:
        (bx, by, bz), (sx, sy, sz) = box.position, box.size
        top = bz + sz
        if abs(x - bx) <= sx and abs(y - by) <= sy and top <= z + half_height:
            if best is None or top > best.position[2] + best.size[2]:
                best = box
    return best


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    """The angle [rad] between rotations ``a`` and ``b`` (3x3)."""
    cos = (float(np.trace(a.T @ b)) - 1.0) / 2.0
    return math.acos(max(-1.0, min(1.0, cos)))


@dataclass(frozen=True)
class _Put:
    """Where an object was let go: when ``t`` [s], by hand ``hand_index``, how (``kind``
    ``released`` or ``slipped``), its height then ``z0`` [m], the height below which it
    counts as dropped plus :data:`DROP_HEIGHT_M` (``z_ref`` [m]), where the task put it
    (``planned`` [m], rest-adjusted) and on which box (``support``)."""

    t: float
    hand_index: int
    kind: str
    z0: float
    z_ref: float
    planned: tuple[float, float, float] | None
    support: str | None


@dataclass(frozen=True)
class ObjectEvent:
    """Something that happened to an object: time ``t`` [s], ``kind`` (one of
    :data:`OBJECT_EVENT_KINDS`), the ``object``, the ``hand`` (``left`` / ``right``, ``None``
    for a drop) and ``value``: the internal force [N] at a slip, the fall [m] at a drop, 0
    otherwise."""

    t: float
    kind: str
    object: str
    hand: str | None
    value: float = 0.0

    def to_json(self) -> dict[str, object]:
        """The event as a JSON object."""
        return {
            "t": round(self.t, 4),
            "kind": self.kind,
            "object": self.object,
            "hand": self.hand,
            "value": round(self.value, 4),
        }


@dataclass(frozen=True, eq=False)
class ObjectTrace:
    """One object over a run: ``rows`` (N, len(:data:`TRACE_FIELDS`)) one per control step,
    whether it ``slipped`` or was ``dropped``, how it ``ended`` (:data:`ENDED`), its
    ``distance_m`` [m] from where the task put it (module docs), the box it ``rests_on``
    at the end (``floor``, a box's name, ``None`` when it touches neither) and the
    ``planned`` position [m] it is measured against."""

    obj: HeldObject
    rows: np.ndarray = field(repr=False)
    slipped: bool
    dropped: bool
    ended: str = "untouched"
    distance_m: float = 0.0
    rests_on: str | None = None
    planned: tuple[float, float, float] | None = None

    def column(self, name: str) -> np.ndarray:
        """The column ``name`` of :data:`TRACE_FIELDS`."""
        return self.rows[:, TRACE_FIELDS.index(name)]

    @property
    def two_handed(self) -> np.ndarray:
        """Rows where both hands hold the object."""
        return (self.column("grasp_L") > 0) & (self.column("grasp_R") > 0)

    def summary(self) -> dict[str, object]:
        """The object's entry of the ``simulate --json`` summary: peak internal force [N]
        over the run, mean internal force [N] over the rows both hands hold it (0 when
        they never do), ``slipped``, ``dropped``, ``ended``, ``distance_m`` [m],
        ``rests_on``, ``planned`` [m]."""
        f = self.column("f_int")
        both = self.two_handed
        return {
            "internal_force_max_N": round(float(f.max()), 3) if len(f) else 0.0,
            "internal_force_mean_N": round(float(f[both].mean()), 3) if both.any() else 0.0,
            "slipped": self.slipped,
            "dropped": self.dropped,
            "ended": self.ended,
            "distance_m": round(self.distance_m, 4),
            "rests_on": self.rests_on,
            "planned": None if self.planned is None else [round(v, 4) for v in self.planned],
        }


class _Grasp:
    __slots__ = ("run", "weld", "active", "slipped", "force", "obj_in_tcp")

    def __init__(self, run: GraspRun, weld: int) -> None:
        self.run = run
        self.weld = weld
        self.active = False
        self.slipped = False
        self.force = np.zeros(6)
        self.obj_in_tcp = np.eye(4)  # the grasp as made: the object's pose in the TCP frame


class ObjectTracker:
    """The grasps, loads and events of one run on a scene (module docs).

    ``scene`` the compiled scene, ``model`` / ``data`` the run's own (the model is written:
    weld poses and ``gravcomp``), ``payload`` the controller's payload term to keep in step.
    The plant calls :meth:`hold` and :meth:`release` for the control loop's
    :class:`~controller.loop.HoldEvent` (before the physics step) and :meth:`after_physics`
    after each physics step.
    """

    def __init__(
        self,
        task: Task,
        scene: ObjectScene,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        payload: Payload | None = None,
    ) -> None:
        self.task = task
        self.scene = scene
        self.model = model
        self.data = data
        self.payload = payload
        self.objects = {o.name: o for o in scene.objects}
        self.runs = grasp_runs(task)
        self.events: list[ObjectEvent] = []
        self._grasp_of: dict[GraspRun, _Grasp] = {
            run: _Grasp(run, scene.weld_ids[(run.name, run.hand_index)]) for run in self.runs
        }
        names = scene.object_names
        self._names = names
        self._over = dict.fromkeys(names, 0)
        self._slipped = dict.fromkeys(names, False)
        self._dropped = dict.fromkeys(names, False)
        self._lost_at: dict[str, float | None] = dict.fromkeys(names, None)
        self._active: dict[str, list[_Grasp]] = {name: [] for name in names}
        # per object: (index, name, qpos address, free-joint dof, body, max_force)
        self._slots = tuple(
            (
                i,
                name,
                scene.qpos_adr[name],
                scene.dof_adr[name],
                scene.body_ids[name],
                self.objects[name].max_force,
            )
            for i, name in enumerate(names)
        )
        self._rows = np.zeros((len(names), _BLOCK, len(TRACE_FIELDS)))
        self.n = 0
        self._any_active = False
        self._two_handed = {name: two_handed(task.segments, name) for name in names}
        self._grasped = dict.fromkeys(names, False)
        self._put: dict[str, _Put | None] = dict.fromkeys(names, None)
        self._last_f_int = dict.fromkeys(names, 0.0)
        self._last_hand = dict.fromkeys(names, 0)
        #: the first object that fell (the run ends ``dropped``), ``None`` until one does
        self.drop: Drop | None = None

    # -- grasps -------------------------------------------------------------------------

    def hold(self, event: HoldEvent) -> GraspMiss | None:
        """Make the grasp of ``event`` (its hand enters a run of segments holding its
        object; ``event.segment`` is the segment the hand counts as being in); for an
        object with a resting pose only if the hand has arrived at it (module docs), else
        the miss and no grasp."""
        g = self._grasp_of[event.run]
        if self.objects[event.run.name].at is not None:
            miss = self._arrival(g)
            if miss is not None:
                return miss
        self._make(g, event.segment, event.t)
        return None

    def dropped(self) -> Drop | None:
        """The first object that fell this run (module docs), ``None`` until one does."""
        return self.drop

    def _arrival(self, g: _Grasp) -> GraspMiss | None:
        """Whether hand ``g.run.hand_index``'s TCP is at its grasp point on the object
        where the object is now (module docs): ``None`` when it is, else the miss."""
        name, k = g.run.name, g.run.hand_index
        d = self.data
        obj = self.objects[name]
        body = self.scene.body_ids[name]
        now = Pose(tuple(float(v) for v in d.xpos[body]), tuple(float(v) for v in d.xquat[body]))  # type: ignore[arg-type]
        hand = HANDS[k]
        point = grasp_point(obj, hand, self._two_handed[name], now)
        site = self.scene.robot.tcp_site_ids[k]
        target = np.array(point.position)
        distance = float(np.linalg.norm(d.site_xpos[site] - target))
        where = tuple(round(float(v), 4) for v in target)
        if distance > GRASP_TOLERANCE_M:
            return GraspMiss(
                distance,
                where,  # type: ignore[arg-type]
                f"grasp missed: the {hand.value} hand is {distance:.3f} m from the {name}'s "
                f"grasp point (tolerance {GRASP_TOLERANCE_M:g} m)",
            )
        if obj.grasp.of(hand) is not None:
            turn = _angle(d.site_xmat[site].reshape(3, 3), quat_to_matrix(point.quat))
            if turn > GRASP_TOLERANCE_RAD:
                return GraspMiss(
                    distance,
                    where,  # type: ignore[arg-type]
                    f"grasp missed: the {hand.value} hand is turned {turn:.2f} rad from the "
                    f"{name}'s grasp (tolerance {GRASP_TOLERANCE_RAD:g} rad)",
                )
        return None

    def release(self, event: HoldEvent) -> None:
        """Release the grasp of ``event`` as planned (its hand leaves the run); nothing
        happens when it has slipped already."""
        self._release(self._grasp_of[event.run], event.t, "object-released")

    def _holders(self, name: str) -> list[_Grasp]:
        """The active grasps of ``name`` (kept in step by :meth:`_make` and :meth:`_release`)."""
        return self._active[name]

    def _make(self, g: _Grasp, segment: int, t: float) -> None:
        name = g.run.name
        m, d = self.model, self.data
        if not self._holders(name) and self.objects[name].at is None:
            seg = self.task.segments[segment]
            hands = [k for k, hand in enumerate(HANDS) if seg.hold.of(hand) == name]
            self._bring(name, hands)
        k = g.run.hand_index
        hb = self.scene.tcp_body_ids[k]
        ob = self.scene.body_ids[name]
        rot_h = d.xmat[hb].reshape(3, 3)
        eq = m.eq_data[g.weld]
        eq[0:3] = 0.0  # anchor at the object's origin
        eq[3:6] = rot_h.T @ (d.xpos[ob] - d.xpos[hb])
        inv = np.zeros(4)
        mujoco.mju_negQuat(inv, d.xquat[hb])
        mujoco.mju_mulQuat(eq[6:10], inv, d.xquat[ob])
        eq[10] = 1.0  # torquescale
        eq[11] = 0.0  # relative pose given: never recomputed from qpos0
        d.eq_active[g.weld] = 1
        g.active = True
        self._active[name].append(g)
        self._any_active = True
        self._lost_at[name] = None
        self._grasped[name] = True
        self._put[name] = None
        site = self.scene.robot.tcp_site_ids[k]
        rot_s = d.site_xmat[site].reshape(3, 3)
        g.obj_in_tcp[:3, :3] = rot_s.T @ d.xmat[ob].reshape(3, 3)
        g.obj_in_tcp[:3, 3] = rot_s.T @ (d.xpos[ob] - d.site_xpos[site])
        if self.payload is not None:
            com_in_tcp = rot_s.T @ (d.xpos[ob] - d.site_xpos[site])
            self.payload.attach(k, name, self.objects[name].mass, com_in_tcp)
        self.events.append(ObjectEvent(t, "object-grasped", name, HANDS[k].value))

    def _bring(self, name: str, hands: list[int]) -> None:
        """Place object ``name`` at the grasp of ``hands`` (module docs), moving with them."""
        m, d = self.model, self.data
        sites = self.scene.robot.tcp_site_ids
        pose = brought_pose(np.array([d.site_xpos[sites[k]] for k in hands]))
        centre, frame = pose[:3, 3], np.ascontiguousarray(pose[:3, :3])
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, frame.reshape(9))
        adr = self.scene.qpos_adr[name]
        d.qpos[adr : adr + 3] = centre
        d.qpos[adr + 3 : adr + 7] = quat
        # velocity of the grasp: the hands' mean twist carried to the object's centre
        v = np.zeros(3)
        w = np.zeros(3)
        twist = np.zeros(6)
        for k in hands:
            mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, sites[k], twist, 0)
            w += twist[:3]
            v += twist[3:] + np.cross(twist[:3], centre - d.site_xpos[sites[k]])
        v /= len(hands)
        w /= len(hands)
        dof = self.scene.dof_adr[name]
        d.qvel[dof : dof + 3] = v
        d.qvel[dof + 3 : dof + 6] = frame.T @ w
        m.body_gravcomp[self.scene.body_ids[name]] = 0.0
        # positions of the object (and the rest) for the weld's relative pose
        mujoco.mj_kinematics(m, d)

    def _release(self, g: _Grasp, t: float, kind: str, value: float = 0.0) -> None:
        if not g.active:
            return
        name = g.run.name
        self.data.eq_active[g.weld] = 0
        g.active = False
        self._active[name].remove(g)
        g.force.fill(0.0)
        k = g.run.hand_index
        if self.payload is not None:
            self.payload.detach(k)  # the other hand, if any, now carries the whole weight
        self.events.append(ObjectEvent(t, kind, name, HANDS[k].value, value))
        self._any_active = any(self._active.values())
        self._last_hand[name] = k
        if not self._active[name]:
            how = "released" if kind == "object-released" else "slipped"
            self._put[name] = self._put_down(g, t, how)

    def _put_down(self, g: _Grasp, t: float, kind: str) -> _Put:
        """Where grasp ``g``'s object, let go now, was put by the task (module docs)."""
        name, k = g.run.name, g.run.hand_index
        obj = self.objects[name]
        planned = demonstrated_end(self.task, k, g.run.last) @ g.obj_in_tcp
        z0 = float(self.data.xpos[self.scene.body_ids[name]][2])
        half = vertical_half_extent(obj, planned[:3, :3])
        box = support_below(self.scene.boxes, planned[:3, 3], half)
        p = planned[:3, 3].copy()
        z_ref = z0
        if box is not None:
            p[2] = box.position[2] + box.size[2] + half
            z_ref = min(z0, float(p[2]))
        return _Put(
            t,
            k,
            kind,
            z0,
            z_ref,
            (float(p[0]), float(p[1]), float(p[2])),
            None if box is None else box.name,
        )

    # -- loads --------------------------------------------------------------------------

    def _measure(self) -> None:
        """Every active weld's wrench on its object [N, Nm], world axes, about its centre."""
        m, d = self.model, self.data
        nv = m.nv
        ne = d.ne
        # equality rows come first (d.ne of them), six per weld instantiated this step
        ids = d.efc_id[:ne].tolist()
        jac = d.efc_J
        force = d.efc_force
        for _, name, _, dof, body, _ in self._slots:
            for g in self._active[name]:
                if g.weld not in ids:  # made this step: its rows exist from the next one
                    g.force.fill(0.0)
                    continue
                r = ids.index(g.weld)
                rows = jac[r * nv : (r + 6) * nv].reshape(6, nv)[:, dof : dof + 6]
                gen = np.dot(force[r : r + 6], rows)
                g.force[:3] = gen[:3]
                g.force[3:] = np.dot(d.xmat[body].reshape(3, 3), gen[3:])

    def after_physics(self, t: float) -> None:
        """Record every object's row for this step (loads of the step just integrated),
        then slip and drop checks."""
        if self._any_active:
            self._measure()
        n = self.n
        if n >= self._rows.shape[1]:
            grown = np.zeros((len(self._names), 2 * self._rows.shape[1], len(TRACE_FIELDS)))
            grown[:, :n] = self._rows
            self._rows = grown
        qpos = self.data.qpos
        rows = self._rows
        for i, name, adr, _, _, max_force in self._slots:
            row = rows[i, n]
            row[0:7] = qpos[adr : adr + 7]
            holders = self._active[name]
            if holders:
                for g in holders:
                    row[15 + g.run.hand_index] = 1.0
                if len(holders) == 2:
                    a, b = holders[0].force, holders[1].force
                    row[7:13] = a + b
                    fx, fy, fz, mx, my, mz = (0.5 * (a - b)).tolist()
                    load = math.sqrt(fx * fx + fy * fy + fz * fz)
                    row[13] = load
                    row[14] = math.sqrt(mx * mx + my * my + mz * mz)
                    self._last_f_int[name] = load
                else:  # a lone grasp carries the whole load
                    f = holders[0].force
                    row[7:13] = f
                    fx, fy, fz = f[:3].tolist()
                    load = math.sqrt(fx * fx + fy * fy + fz * fz)
                if load > max_force or self._over[name]:
                    self._check_slip(name, holders, load, t)
            elif self._lost_at[name] is not None:
                self._check_drop(name, float(row[2]), t)
            elif self._put[name] is not None and not self._dropped[name]:
                self._check_fall(name, float(row[2]), t)
        self.n = n + 1

    def _check_slip(self, name: str, holders: list[_Grasp], load: float, t: float) -> None:
        if load <= self.objects[name].max_force:
            self._over[name] = 0
            return
        self._over[name] += 1
        if self._over[name] < SLIP_STEPS:
            return
        self._over[name] = 0
        weaker = max(holders, key=lambda g: float(np.linalg.norm(g.force[:3])))
        weaker.slipped = True
        self._slipped[name] = True
        self._release(weaker, t, "object-slipped", load)
        if not self._active[name]:
            self._lost_at[name] = float(self.data.qpos[self.scene.qpos_adr[name] + 2])

    def _check_drop(self, name: str, z: float, t: float) -> None:
        z0 = self._lost_at[name]
        if z0 is None or self._active[name]:
            return
        if z0 - z > DROP_HEIGHT_M:
            self._dropped[name] = True
            self._lost_at[name] = None
            self.events.append(ObjectEvent(t, "object-dropped", name, None, z0 - z))
            put = self._put[name]
            hand = HANDS[self._last_hand[name]]
            since = "" if put is None else f" at t = {put.t:.2f} s"
            self._note_drop(
                name,
                t,
                f"the {name} fell {z0 - z:.2f} m after its grasp in the {hand.value} hand "
                f"slipped{since}",
            )

    def _check_fall(self, name: str, z: float, t: float) -> None:
        """A drop of an object let go as planned (module docs)."""
        put = self._put[name]
        if put is None or put.kind != "released" or z >= put.z_ref - DROP_HEIGHT_M:
            return
        self._dropped[name] = True
        fall = put.z0 - z
        self.events.append(ObjectEvent(t, "object-dropped", name, None, fall))
        hand = HANDS[put.hand_index]
        where = "it" if put.support is None else f"it on the {put.support}"
        self._note_drop(
            name,
            t,
            f"the {name} fell {fall:.2f} m after the {hand.value} hand let go of {where} "
            f"at t = {put.t:.2f} s",
        )

    def _note_drop(self, name: str, t: float, what: str) -> None:
        """Keep the first drop of the run for :meth:`dropped`."""
        if self.drop is not None:
            return
        hand = HANDS[self._last_hand[name]]
        f = self._last_f_int[name]
        self.drop = Drop(
            name,
            hand,
            t,
            f,
            f"dropped: {what}, detected at t = {t:.2f} s (internal force {f:.1f} N the last "
            "period both hands held it)",
        )

    def grasp_wrenches(self, out: np.ndarray) -> None:
        """Write into ``out`` (2, 6) the wrench each hand's active grasp exerts on its object
        (:class:`controller.plant.SensedState.grasp_wrench`), zeros for a hand that holds
        nothing."""
        out.fill(0.0)
        if not self._any_active:
            return
        for holders in self._active.values():
            for g in holders:
                out[g.run.hand_index] = g.force

    def touching(self, name: str) -> list[str]:
        """The scene geoms (boxes by name, ``floor``) object ``name`` touches now."""
        m, d = self.model, self.data
        geom_names = self.scene.geom_names
        own = self.scene.body_ids[name]
        out: list[str] = []
        for c in d.contact[: d.ncon]:
            g1, g2 = int(c.geom[0]), int(c.geom[1])
            if int(m.geom_bodyid[g1]) == own:
                other = g2
            elif int(m.geom_bodyid[g2]) == own:
                other = g1
            else:
                continue
            partner = geom_names.get(other)
            if partner is not None and partner not in out:
                out.append(partner)
        return out

    def held_by(self, hand_index: int) -> list[str]:
        """The objects hand ``hand_index`` holds now."""
        return [
            name
            for name, holders in self._active.items()
            if any(g.run.hand_index == hand_index for g in holders)
        ]

    def _ended(
        self, name: str, desired: np.ndarray | None
    ) -> tuple[str, float, str | None, tuple[float, float, float] | None]:
        """How object ``name`` ended (module docs): ``(ended, distance_m, rests_on,
        planned)``; ``desired`` (2, 3, 4) the hands' planned poses at the end."""
        d = self.data
        p = np.array(d.xpos[self.scene.body_ids[name]])
        touching = self.touching(name)
        rests = next((g for g in touching if not g.startswith("object:")), None)
        holders = self._active[name]
        if holders:
            g = holders[0]
            k = g.run.hand_index
            if desired is None:
                site = self.scene.robot.tcp_site_ids[k]
                hand = np.eye(4)
                hand[:3, :3] = d.site_xmat[site].reshape(3, 3)
                hand[:3, 3] = d.site_xpos[site]
            else:
                hand = np.eye(4)
                hand[:3, :] = desired[k]
            planned = (hand @ g.obj_in_tcp)[:3, 3]
            where = (float(planned[0]), float(planned[1]), float(planned[2]))
            return "held", float(np.linalg.norm(p - planned)), rests, where
        put = self._put[name]
        if put is None or put.planned is None:
            obj = self.objects[name]
            start = np.array(obj.at.position if obj.at is not None else self.scene.park[name])
            ended = "dropped" if self._dropped[name] else "untouched"
            where = (float(start[0]), float(start[1]), float(start[2]))
            return ended, float(np.linalg.norm(p - start)), rests, where
        distance = float(np.linalg.norm(p - np.array(put.planned)))
        if self._dropped[name]:
            return "dropped", distance, rests, put.planned
        on_plan = put.support is None or rests == put.support
        placed = distance <= PLACE_TOLERANCE_M and on_plan and rests is not None
        return ("placed" if placed else "moved"), distance, rests, put.planned

    def traces(self, n: int, desired: np.ndarray | None = None) -> tuple[ObjectTrace, ...]:
        """The first ``n`` rows of every object's trace, with how it ended (module docs);
        ``desired`` (2, 3, 4) are the hands' planned poses (rotation, position [m]) at the
        end, against which a held object is measured (``None``: the TCPs' poses)."""
        out = []
        for i, name in enumerate(self._names):
            ended, distance, rests, planned = self._ended(name, desired)
            out.append(
                ObjectTrace(
                    obj=self.objects[name],
                    rows=self._rows[i, :n].copy(),
                    slipped=self._slipped[name],
                    dropped=self._dropped[name],
                    ended=ended,
                    distance_m=distance,
                    rests_on=rests,
                    planned=planned,
                )
            )
        return tuple(out)
