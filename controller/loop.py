"""The control loop of a task run on any :class:`controller.plant.Plant`, with its verdict.

One :meth:`ControlLoop.step` is one control period (1 ms by default):

1. :meth:`Plant.sense <controller.plant.Plant.sense>`: the measured state;
2. :meth:`TaskController.update <controller.task_controller.TaskController.update>`:
   impedance torques, scheduler step, phases, motion generation, target twists;
3. the period's row of the trace (:class:`LoopTrace`, unless recording is off);
4. :meth:`Plant.apply <controller.plant.Plant.apply>`: the torques;
5. grasps made and released (:class:`HoldEvent`, only in a period where a hand enters or
   leaves a run of segments holding an object);
6. :meth:`Plant.step <controller.plant.Plant.step>`: one period passes;
7. the verdict: completion and settling, stall detection, and every
   :data:`HEALTH_EVERY_STEPS` periods :meth:`Plant.health <controller.plant.Plant.health>`.

The loop talks to the plant through the protocol alone, so the same stall, health and
completion logic runs in simulation (``sim.runner`` on MuJoCo), on the rigid-body
:class:`controller.pinocchio_plant.PinocchioPlant`, or on a real robot's driver
(docs/real-robot.md).

Outcomes (:attr:`ControlLoop.outcome`, one of :data:`OUTCOMES`; ``None`` while running):

* ``completed``: the final marking was reached; the loop goes on for ``settle_s`` [s].
* ``stalled``: a hand has been paused for longer than ``stall_s`` [s] with no push acting,
  or no hand's phase has advanced for that long; :attr:`ControlLoop.stall` says which
  hand, since when, its error and target, and the likely cause (the plant's
  :meth:`~controller.plant.StallExplainingPlant.explain_stall` where it has one). The run
  also stops as ``stalled`` when ``max_time_s`` is spent before the final marking.
* ``diverged``: the measured state is not finite, or the plant's health check failed; the
  run stops at once and is never ``completed``.
* ``dropped``: a held object fell (the plant's
  :meth:`~controller.plant.DropWatchingPlant.dropped`: a grasp slipped and the object fell,
  or a released object fell off what it was put on); the run stops at once, is never
  ``completed``, and :attr:`ControlLoop.drop` says which object, from which hand, when,
  and the internal force on it before it went.

A grasp the plant cannot make (the hand is not at the object's grasp point: its
:meth:`~controller.plant.GraspingPlant.hold` answers a :class:`GraspMiss`) ends the run
``stalled`` at once, the stall blaming that hand with the cause ``grasp missed: ...``.

"No push acting" needs to know when someone pushes on purpose (a perturbation in
simulation, an operator on a real robot): the loop takes those times as plain ``(t0, t1)``
windows [s], ``t0 <= t < t1``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from controller.plant import DropWatchingPlant, GraspingPlant, Plant, StallExplainingPlant
from controller.robot_model import HANDS, ArmModel, inverse_kinematics
from controller.task_controller import TaskController
from petrinet_bim.modes import Mode
from spatial_graph.errors import ConfigurationError, DivergenceError
from spatial_graph.model import Task
from spatial_graph.vocabulary import Hand

__all__ = [
    "FRAME_EVERY_STEPS",
    "HEALTH_EVERY_STEPS",
    "JOINT_LIMIT_MARGIN_RAD",
    "MODE_CODES",
    "OUTCOMES",
    "ControlLoop",
    "Drop",
    "GraspMiss",
    "GraspRun",
    "HoldEvent",
    "LoopReport",
    "LoopTrace",
    "Stall",
    "arm_stall_cause",
    "default_time_budget",
    "grasp_runs",
]

#: Integer code of each mode in the trace (and the CSV of a simulated run).
MODE_CODES: dict[Mode, int] = {m: i for i, m in enumerate(Mode)}
# the same keyed by the enum's plain string value (hashing a str Enum member runs Python code)
_CODE_OF_VALUE: dict[str, int] = {m._value_: i for m, i in MODE_CODES.items()}
_PAUSED = MODE_CODES[Mode.PAUSED]
_READY = MODE_CODES[Mode.READY]
#: Possible values of :attr:`ControlLoop.outcome` once a run is over (module docs).
OUTCOMES = ("completed", "stalled", "diverged", "dropped")
#: Periods between two health checks of the plant: 10 ms at 1 kHz.
HEALTH_EVERY_STEPS = 10
#: Periods between two arm postures kept in :attr:`LoopTrace.frames` (25 Hz at 1 kHz).
FRAME_EVERY_STEPS = 40
JOINT_LIMIT_MARGIN_RAD = 0.02
"""A joint this close to its range end [rad] counts as at its limit (:func:`arm_stall_cause`)."""
_BLOCK = 8192  # trace rows per growth block
_NOT_PAUSED = [None, None]  # ControlLoop._paused_since while neither hand is paused


@dataclass(frozen=True)
class GraspRun:
    """Hand ``hand_index`` (0 left, 1 right) holds object ``name`` from its segment
    ``first`` to ``last`` (0-based, inclusive)."""

    name: str
    hand_index: int
    first: int
    last: int


def grasp_runs(task: Task) -> tuple[GraspRun, ...]:
    """Every grasp of ``task``: per hand, the maximal runs of consecutive segments that hold
    the same object (``hold`` in the task file)."""
    runs: list[GraspRun] = []
    for k, hand in enumerate(HANDS):
        current: str | None = None
        start = 0
        for i, seg in enumerate((*task.segments, None)):
            name = None if seg is None else seg.hold.of(hand)
            if name != current:
                if current is not None:
                    runs.append(GraspRun(current, k, start, i - 1))
                current, start = name, i
    return tuple(runs)


@dataclass(frozen=True)
class HoldEvent:
    """A grasp made (``kind`` ``"hold"``) or released (``"release"``) by the loop at time
    ``t`` [s]: the grasp ``run`` (object, hand, segments) and the ``segment`` (0-based)
    the hand counts as being in at that moment (a hand ready to start a segment still
    holds what it held in the one before)."""

    t: float
    kind: str
    run: GraspRun
    segment: int

    @property
    def object(self) -> str:
        """Name of the object grasped or released."""
        return self.run.name

    @property
    def hand_index(self) -> int:
        """0 left, 1 right."""
        return self.run.hand_index


@dataclass(frozen=True)
class GraspMiss:
    """Why a plant could not make a grasp: the hand's TCP is ``distance_m`` [m] from its
    grasp point ``target`` [m] (or turned too far from it), in words ``cause`` (starting
    ``grasp missed:``)."""

    distance_m: float
    target: tuple[float, float, float]
    cause: str


@dataclass(frozen=True)
class Drop:
    """A held object that fell: the ``object``, the ``hand`` it fell from (the last one to
    hold it), the time ``t`` [s] the fall was detected, the ``internal_force_N`` [N] on it
    the last period both hands held it (0 for an object never held in two), and ``cause``
    in words."""

    object: str
    hand: Hand | None
    t: float
    internal_force_N: float
    cause: str

    def to_json(self) -> dict[str, object]:
        """The ``drop`` object of ``simulate --json``."""
        return {
            "object": self.object,
            "hand": None if self.hand is None else self.hand.value,
            "t": round(self.t, 4),
            "internal_force_N": round(self.internal_force_N, 3),
        }


@dataclass(frozen=True)
class Stall:
    """Why a run stopped early: ``hand`` (``None``: neither could be blamed), ``since_s``
    [s] when the hand stopped progressing, its error ``error_mm`` [mm] and ``target`` [m]
    position, and ``cause`` in words."""

    hand: Hand | None
    since_s: float
    error_mm: float
    target: tuple[float, float, float]
    cause: str

    def to_json(self) -> dict[str, object]:
        """The ``stall`` object of ``simulate --json``."""
        return {
            "hand": None if self.hand is None else self.hand.value,
            "since_s": round(self.since_s, 3),
            "error_mm": round(self.error_mm, 2),
            "target": [round(v, 4) for v in self.target],
            "cause": self.cause,
        }


@dataclass(frozen=True)
class LoopReport:
    """What a run came to (:meth:`ControlLoop.report`): its ``outcome`` (one of
    :data:`OUTCOMES`, ``None`` while it runs), ``cause`` (``None`` when completed), the
    ``stall`` (when stalled), ``completion_time_s`` [s] (``None`` unless the final marking
    was reached), the grasps made and released (``hold_events``, in time order), the
    ``periods`` run and the time of the last one ``last_time_s`` [s], and the ``drop``
    (when dropped)."""

    outcome: str | None
    cause: str | None
    stall: Stall | None
    completion_time_s: float | None
    hold_events: tuple[HoldEvent, ...]
    periods: int
    last_time_s: float
    drop: Drop | None = None


def arm_stall_cause(arm: ArmModel, q: np.ndarray, hand_index: int, targets: np.ndarray) -> str:
    """The likely cause of a stall of hand ``hand_index`` from the kinematics alone, for a
    plant's :meth:`~controller.plant.StallExplainingPlant.explain_stall`: an arm joint
    within :data:`JOINT_LIMIT_MARGIN_RAD` of its range end, else a target (2, 4, 4) [m]
    of this hand that inverse kinematics from ``q`` [rad] cannot reach within the joint
    limits (more than 1 mm left; the other hand kept where it is), else the other hand (a
    joint transition waits for it)."""
    hand = HANDS[hand_index]
    q = np.asarray(q, dtype=float)
    cols = arm.arm_slice(hand)
    lo, hi = arm.q_lower[cols], arm.q_upper[cols]
    names = arm.joint_names[cols]
    for name, v, a, b in zip(names, q[cols], lo, hi, strict=True):
        if v - a < JOINT_LIMIT_MARGIN_RAD or b - v < JOINT_LIMIT_MARGIN_RAD:
            return f"a joint at its limit: {name} at {v:.3f} rad, range [{a:.3f}, {b:.3f}]"
    # the other hand's goal is where it is: the inverse kinematics solves both hands at
    # once, and the other arm's unreachable target must not be reported on this hand
    here = arm.tcp_poses(q)
    goal = {h: np.array(targets[k] if k == hand_index else here[k]) for k, h in enumerate(HANDS)}
    try:
        inverse_kinematics(arm, goal, q, iterations=300, tolerance=1e-6)
    except Exception:  # noqa: BLE001 - any failure of the IK means: not reachable
        p = targets[hand_index, :3, 3]
        return (
            f"target out of reach: the {hand.value} target ({p[0]:.2f}, {p[1]:.2f}, "
            f"{p[2]:.2f}) cannot be reached within the joint limits"
        )
    return f"the other hand: the {hand.value} hand waits for the {hand.other.value} hand"


def default_time_budget(duration_s: float, push_windows: Sequence[tuple[float, float]]) -> float:
    """The default ``max_time_s`` [s] of a run: three times the task's ``duration_s`` plus
    the push windows' lengths plus 2 s."""
    return 3.0 * duration_s + sum(max(0.0, t1 - t0) for t0, t1 in push_windows) + 2.0


class LoopTrace:
    """Growable per-period record of a run (one row per :meth:`ControlLoop.step` that ran
    the controller), kept in blocks so that memory follows the run, not its budget.

    * ``poses`` (capacity, 7, 3, 4): rows 0-6 of the controller's
      :class:`~controller.motion.MotionBuffers` (measured, computed, desired poses, then
      ``xi_rel``; rotation and position [m]); only the first ``n`` rows are filled;
    * ``floats``: per row ``(t [s], e_L [m], e_R [m], phi_L, phi_R)``;
    * ``ints``: per row ``(segment_L, segment_R, mode_L, mode_R, leader)`` with modes as
      :data:`MODE_CODES` and the leader 0 left, 1 right, -1 none;
    * ``frames``: ``(t [s], q [rad])`` every :data:`FRAME_EVERY_STEPS` rows.
    """

    def __init__(self) -> None:
        self.poses = np.zeros((_BLOCK, 7, 3, 4))
        self.floats: list[tuple[float, float, float, float, float]] = []
        self.ints: list[tuple[int, int, int, int, int]] = []
        self.frames: list[tuple[float, np.ndarray]] = []

    def ensure(self, n: int) -> None:
        """Room for row ``n`` (capacity doubles: amortised O(1) per row)."""
        if n >= len(self.poses):
            grown = np.zeros((2 * len(self.poses), 7, 3, 4))
            grown[: len(self.poses)] = self.poses
            self.poses = grown

    def columns(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The first ``n`` rows of :attr:`floats` and :attr:`ints` as (n, 5) arrays."""
        floats = np.array(self.floats[:n], dtype=float).reshape(n, 5)
        ints = np.array(self.ints[:n], dtype=np.int32).reshape(n, 5)
        return floats, ints


def _positive(name: str, value: object) -> float:
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
        raise ConfigurationError(f"{name} must be a finite number > 0 [s], got {value!r}")
    return float(value)


class ControlLoop:
    """``controller`` run on ``plant``, one :meth:`step` per control period (module docs).

    ``settle_s`` [s] is run after the final marking, ``stall_s`` [s] the longest a hand may
    make no progress, ``max_time_s`` [s] the time budget (``None``:
    :func:`default_time_budget`), ``push_windows`` the ``(t0, t1)`` [s] times of intended
    pushes (no stall is declared while one acts), ``record`` whether to keep
    :attr:`trace`. The controller holds the plant's :meth:`~controller.plant.Plant.tcp_poses`
    until its first update.

    After :meth:`step` returns ``False`` the run is over: :attr:`outcome`, :attr:`cause`
    (``None`` when completed), :attr:`stall`, :attr:`completion_time_s` [s] and
    :attr:`hold_events` say how it went; :attr:`n` periods ran, the last at
    :attr:`last_time` [s]. :meth:`report` (what :meth:`run` returns) is the same as one
    frozen :class:`LoopReport`.
    """

    def __init__(
        self,
        controller: TaskController,
        plant: Plant,
        *,
        settle_s: float = 0.2,
        stall_s: float = 3.0,
        max_time_s: float | None = None,
        push_windows: Sequence[tuple[float, float]] = (),
        record: bool = True,
    ) -> None:
        if not isinstance(controller, TaskController):
            raise ConfigurationError(
                "a control loop needs a controller.task_controller.TaskController"
            )
        if not isinstance(plant, Plant):
            raise ConfigurationError(
                "a control loop needs a plant with time, sense, apply, step, tcp_poses and "
                "health (controller.plant.Plant)"
            )
        self.settle_s = _positive("settle_s", settle_s)
        self.stall_s = _positive("stall_s", stall_s)
        windows = tuple((float(t0), float(t1)) for t0, t1 in push_windows)
        task = controller.validated.task
        budget = default_time_budget(task.duration, windows) if max_time_s is None else max_time_s
        self.max_time_s = _positive("max_time_s", budget)
        self.controller = controller
        self.plant = plant
        controller.hold(plant.tcp_poses())
        self.trace: LoopTrace | None = LoopTrace() if record else None
        self._capacity = 0 if self.trace is None else len(self.trace.poses)
        self._row = controller.buffers.poses[:7, :3]
        self._next_frame = 0
        self._stop_at = self.max_time_s
        self.completion_time_s: float | None = None
        self.outcome: str | None = None
        self.cause: str | None = None
        self.stall: Stall | None = None
        self.drop: Drop | None = None
        self.n = 0
        self.last_time = 0.0
        # grasps: the runs per hand, the run each hand is in, the segments last seen
        runs = grasp_runs(task)
        self._runs_by_hand = tuple(tuple(r for r in runs if r.hand_index == k) for k in (0, 1))
        self._has_grasps = bool(runs)
        self._grasping = plant if isinstance(plant, GraspingPlant) else None
        self._dropping = plant if runs and isinstance(plant, DropWatchingPlant) else None
        self._current: list[GraspRun | None] = [None, None]
        self._held = (-1, -1)
        self.hold_events: list[HoldEvent] = []
        # stall bookkeeping: since when each hand is paused with no push acting, and when
        # any phase last advanced
        self._paused_since: list[float | None] = [None, None]
        self._progress_at = 0.0
        self._last_phases = (-1.0, -1.0)
        self._windows = windows

    def _pushed(self, t: float) -> bool:
        return any(t0 <= t < t1 for t0, t1 in self._windows)

    def step(self) -> bool:
        """One control period; ``False`` (and nothing done) once the run is over."""
        if self.outcome is not None:
            return False
        plant = self.plant
        t = plant.time
        n = self.n
        if t >= self._stop_at:
            self._finish_budget(t)
            return False
        state = plant.sense()
        ctrl = self.controller
        try:
            out = ctrl.update(state)
        except DivergenceError as exc:
            self.outcome, self.cause = "diverged", exc.message
            return False
        result = ctrl.step_result
        sl, sr = result.left, result.right  # type: ignore[union-attr]
        phi_l, phi_r = ctrl.phases
        e_l, e_r = ctrl.errors
        mode_l = _CODE_OF_VALUE[sl.mode._value_]
        mode_r = _CODE_OF_VALUE[sr.mode._value_]
        trace = self.trace
        if trace is not None:
            if n >= self._capacity:
                trace.ensure(n)
                self._capacity = len(trace.poses)
            trace.poses[n] = self._row
            trace.floats.append((t, e_l, e_r, phi_l, phi_r))
            if n == self._next_frame:
                trace.frames.append((t, np.array(state.q)))
                self._next_frame = n + FRAME_EVERY_STEPS
            lead = result.leader  # type: ignore[union-attr]
            trace.ints.append(
                (
                    sl.segment,
                    sr.segment,
                    mode_l,
                    mode_r,
                    -1 if lead is None else (0 if lead is Hand.LEFT else 1),
                )
            )
        self.n = n + 1
        self.last_time = t
        plant.apply(out.tau)
        if self._has_grasps:
            # a hand ready to start a segment is still in the one before (for its grasps)
            held = (sl.segment - (mode_l == _READY), sr.segment - (mode_r == _READY))
            if held != self._held:
                self._regrasp(held, t)
        plant.step()
        if self._dropping is not None:
            drop = self._dropping.dropped()
            if drop is not None:
                self.outcome, self.cause, self.drop, self.stall = "dropped", drop.cause, drop, None
                return False
        if self.outcome is not None:  # a grasp missed in this period
            return False
        if ctrl.done:
            if self.completion_time_s is None:
                self.completion_time_s = t
                self._stop_at = min(self._stop_at, t + self.settle_s)
        elif (
            mode_l != _PAUSED
            and mode_r != _PAUSED
            and (phi_l, phi_r) != self._last_phases
            and self._paused_since == _NOT_PAUSED
        ):
            # the common period: a phase advanced and neither hand is paused (the first
            # branch of _watch_stall, without the call)
            self._progress_at = t
            self._last_phases = (phi_l, phi_r)
        else:
            self._watch_stall(t, mode_l, mode_r, phi_l, phi_r, e_l, e_r)
        finishing = self.completion_time_s is not None and plant.time >= self._stop_at
        if n % HEALTH_EVERY_STEPS == 0 or finishing:
            problem = plant.health()
            if problem is not None:
                self.outcome, self.cause = "diverged", f"{problem} (t = {t:.3f} s)"
                self.stall = None
        if self.outcome is None and finishing:
            self.outcome = "completed"
        return self.outcome is None

    def _regrasp(self, held: tuple[int, int], t: float) -> None:
        """Release the grasps whose run a hand has left, then make those of the runs it has
        entered (left before right), as :class:`HoldEvent` and the plant's hooks."""
        self._held = held
        current = self._current
        plant = self._grasping
        for k in (0, 1):
            run = current[k]
            if run is not None and not run.first <= held[k] <= run.last:
                event = HoldEvent(t, "release", run, held[k])
                self.hold_events.append(event)
                if plant is not None:
                    plant.release(event)
                current[k] = None
        for k in (0, 1):
            if current[k] is not None:
                continue
            for run in self._runs_by_hand[k]:
                if run.first <= held[k] <= run.last:
                    current[k] = run
                    event = HoldEvent(t, "hold", run, held[k])
                    self.hold_events.append(event)
                    miss = None if plant is None else plant.hold(event)
                    if miss is not None and self.outcome is None:
                        self._missed(k, t, miss)
                    break

    def _watch_stall(
        self, t: float, mode_l: int, mode_r: int, phi_l: float, phi_r: float, e_l: float, e_r: float
    ) -> None:
        """Stall bookkeeping of one period (module docs); cheap while the task progresses."""
        limit = self.stall_s
        if (phi_l, phi_r) != self._last_phases:
            self._progress_at = t
            self._last_phases = (phi_l, phi_r)
            if mode_l != _PAUSED and mode_r != _PAUSED:
                if self._paused_since[0] is not None or self._paused_since[1] is not None:
                    self._paused_since = [None, None]
                return
        pushed = self._pushed(t)
        if pushed:
            self._progress_at = t
        for k, mode in enumerate((mode_l, mode_r)):
            if mode != _PAUSED or pushed:
                self._paused_since[k] = None
            elif self._paused_since[k] is None:
                self._paused_since[k] = t
        blamed: int | None = None
        since = None
        for k in (0, 1):
            ps = self._paused_since[k]
            if ps is not None and t - ps > limit:
                blamed, since = k, ps
                break
        if blamed is None and t - self._progress_at > limit:
            since = self._progress_at
            blamed = int(np.argmax((e_l, e_r))) if max(e_l, e_r) > 0 else None
        if since is not None:
            self._stalled(t, blamed, since)

    def _stall_cause(self, hand_index: int | None) -> str:
        """The plant's explanation of a stall, or a generic one."""
        if hand_index is None:
            return "no hand can be blamed; the scheduler waits for a transition that never fires"
        plant = self.plant
        if isinstance(plant, StallExplainingPlant):
            cause = plant.explain_stall(hand_index, self.controller.buffers.targets)
            if cause is not None:
                return cause
        hand = HANDS[hand_index]
        return f"the {hand.value} hand makes no progress (the plant gives no likely cause)"

    def _stalled(self, t: float, hand_index: int | None, since: float) -> None:
        errors = self.controller.errors
        target = (0.0, 0.0, 0.0)
        hand = None
        err_mm = 0.0
        if hand_index is not None:
            hand = HANDS[hand_index]
            target = tuple(float(v) for v in self.controller.buffers.targets[hand_index, :3, 3])
            err_mm = 1e3 * errors[hand_index]
        cause = self._stall_cause(hand_index)
        who = "neither hand progresses" if hand is None else f"the {hand.value} hand is paused"
        self.stall = Stall(hand, since, err_mm, target, cause)  # type: ignore[arg-type]
        self.outcome = "stalled"
        self.cause = (
            f"{who} since t = {since:.2f} s with no push acting "
            f"(error {err_mm:.1f} mm at t = {t:.2f} s): {cause}"
        )

    def _missed(self, hand_index: int, t: float, miss: GraspMiss) -> None:
        """End the run ``stalled`` at once: hand ``hand_index`` could not take its object."""
        hand = HANDS[hand_index]
        self.stall = Stall(hand, t, 1e3 * miss.distance_m, miss.target, miss.cause)
        self.outcome = "stalled"
        self.cause = f"{miss.cause} at t = {t:.2f} s"

    def _finish_budget(self, t: float) -> None:
        if self.completion_time_s is not None:
            self.outcome = "completed"
            return
        self.outcome = "stalled"
        self.cause = (
            f"time budget spent: {self.max_time_s:.1f} s simulated without reaching the "
            "final marking"
        )
        self.stall = Stall(None, t, 0.0, (0.0, 0.0, 0.0), self.cause)

    def report(self) -> LoopReport:
        """The run so far as a frozen :class:`LoopReport`."""
        return LoopReport(
            outcome=self.outcome,
            cause=self.cause,
            stall=self.stall,
            completion_time_s=self.completion_time_s,
            hold_events=tuple(self.hold_events),
            periods=self.n,
            last_time_s=self.last_time,
            drop=self.drop,
        )

    def run(self) -> LoopReport:
        """:meth:`step` until the run is over; returns its :meth:`report`."""
        while self.step():
            pass
        return self.report()
