"""Grasps of held objects during a run: welds made and released, loads measured, slips and
drops detected.

**Grasps.** A hand's grasp of an object spans a run of its consecutive segments that hold
that object (``hold`` in the task file, :func:`controller.loop.grasp_runs`). The control
loop (:class:`controller.loop.ControlLoop`) tells the plant when the hand enters the run's
first segment and when it leaves the run's last one (:class:`controller.loop.HoldEvent`,
through :meth:`sim.plant.MujocoPlant.hold` and :meth:`~sim.plant.MujocoPlant.release`),
and the tracker makes and releases the grasp then: the weld between the hand's
TCP link and the object (:mod:`sim.scene`) is switched on with the relative pose measured at
that moment, and off again. An object no hand holds when a grasp is made is first brought
to the grasp: centred between the TCPs of the hands that hold it in that segment (or at the
one hand's TCP), its local z axis (a cylinder's axis) from the left to the right grasp (or
along world z for one hand), moving with the hands. A released object falls onto the table
or the floor.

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
:data:`DROP_HEIGHT_M` is ``object-dropped``. A planned release is not a drop.

The controller's payload term (:class:`controller.payload.Payload`) follows the grasps: a
hand carries its share of an object's weight exactly while its weld is on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from controller.loop import GraspRun, HoldEvent, grasp_runs
from controller.payload import Payload
from controller.robot_model import HANDS
from sim.columns import OBJECT_FIELDS
from sim.scene import ObjectScene
from spatial_graph.model import HeldObject, Task

__all__ = [
    "DROP_HEIGHT_M",
    "OBJECT_EVENT_KINDS",
    "SLIP_STEPS",
    "TRACE_FIELDS",
    "GraspRun",
    "ObjectEvent",
    "ObjectTrace",
    "ObjectTracker",
    "grasp_runs",
]

SLIP_STEPS = 5
"""Consecutive control steps (1 ms each) the internal force must exceed ``max_force`` before
a grasp slips."""
DROP_HEIGHT_M = 0.05
"""Fall [m] below its height at the moment it lost its last grasp after which an object is
``object-dropped``."""
OBJECT_EVENT_KINDS = ("object-grasped", "object-released", "object-slipped", "object-dropped")
#: Columns of an object's trace, in order (prefixed ``NAME_`` in the run's CSV).
TRACE_FIELDS: tuple[str, ...] = OBJECT_FIELDS
"""The fields of an object's trace rows (:data:`sim.columns.OBJECT_FIELDS`)."""
_BLOCK = 8192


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
    and whether it ``slipped`` or was ``dropped``."""

    obj: HeldObject
    rows: np.ndarray = field(repr=False)
    slipped: bool
    dropped: bool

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
        they never do), ``slipped``, ``dropped``."""
        f = self.column("f_int")
        both = self.two_handed
        return {
            "internal_force_max_N": round(float(f.max()), 3) if len(f) else 0.0,
            "internal_force_mean_N": round(float(f[both].mean()), 3) if both.any() else 0.0,
            "slipped": self.slipped,
            "dropped": self.dropped,
        }


class _Grasp:
    __slots__ = ("run", "weld", "active", "slipped", "force")

    def __init__(self, run: GraspRun, weld: int) -> None:
        self.run = run
        self.weld = weld
        self.active = False
        self.slipped = False
        self.force = np.zeros(6)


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

    # -- grasps -------------------------------------------------------------------------

    def hold(self, event: HoldEvent) -> None:
        """Make the grasp of ``event`` (its hand enters a run of segments holding its
        object; ``event.segment`` is the segment the hand counts as being in)."""
        self._make(self._grasp_of[event.run], event.segment, event.t)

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
        if not self._holders(name):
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
        if self.payload is not None:
            site = self.scene.robot.tcp_site_ids[k]
            com_in_tcp = d.site_xmat[site].reshape(3, 3).T @ (d.xpos[ob] - d.site_xpos[site])
            self.payload.attach(k, name, self.objects[name].mass, com_in_tcp)
        self.events.append(ObjectEvent(t, "object-grasped", name, HANDS[k].value))

    def _bring(self, name: str, hands: list[int]) -> None:
        """Place object ``name`` at the grasp of ``hands`` (module docs), moving with them."""
        m, d = self.model, self.data
        sites = self.scene.robot.tcp_site_ids
        tcp = np.array([d.site_xpos[sites[k]] for k in hands])
        centre = tcp.mean(axis=0)
        frame = np.eye(3)
        if len(hands) == 2:
            z = tcp[1] - tcp[0]
            if np.linalg.norm(z) > 1e-9:
                z = z / np.linalg.norm(z)
                ref = np.array([0.0, 0.0, 1.0]) if abs(z[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
                x = np.cross(ref, z)
                x /= np.linalg.norm(x)
                frame = np.column_stack([x, np.cross(z, x), z])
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
                else:  # a lone grasp carries the whole load
                    f = holders[0].force
                    row[7:13] = f
                    fx, fy, fz = f[:3].tolist()
                    load = math.sqrt(fx * fx + fy * fy + fz * fz)
                if load > max_force or self._over[name]:
                    self._check_slip(name, holders, load, t)
            elif self._lost_at[name] is not None:
                self._check_drop(name, float(row[2]), t)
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

    def traces(self, n: int) -> tuple[ObjectTrace, ...]:
        """The first ``n`` rows of every object's trace."""
        return tuple(
            ObjectTrace(
                obj=self.objects[name],
                rows=self._rows[i, :n].copy(),
                slipped=self._slipped[name],
                dropped=self._dropped[name],
            )
            for i, name in enumerate(self._names)
        )
