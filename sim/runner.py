"""Execution of a validated task on a simulated robot: the loop of paper Fig. 7.

Each 1 kHz control period the control loop (:class:`controller.loop.ControlLoop`) has the
MuJoCo plant (:class:`sim.plant.MujocoPlant`) measure the state, the task controller
(:class:`controller.task_controller.TaskController`: scheduler, phases, motion generation,
target twists, impedance law) compute the torques, and the plant apply them and integrate
one step; the loop keeps the trace and decides the outcome, and this module builds the
MuJoCo plant for the task (with its scene and objects) and turns the trace into a
:class:`SimResult`. The initial arm configuration is found by inverse kinematics for the
task's start poses, so a task starts at rest where its file says it starts.

Outcomes (:attr:`SimResult.outcome`, decided by :class:`controller.loop.ControlLoop`):

* ``completed``: the final marking was reached; the run goes on for ``settle_s``.
* ``stalled``: a hand has been paused for longer than ``stall_s`` (default 3 s) with no
  push acting, or no hand's phase has advanced for that long; the run stops there and
  :attr:`SimResult.stall` says which hand, since when, its error and target, and the likely
  cause (target out of reach, a joint at its limit, a contact, the other hand).
* ``diverged``: a non-finite state, a MuJoCo warning, or a state outside physical bounds
  (:data:`sim.plant.PHYSICAL_BOUNDS`); the run stops at once and is never ``completed``.
* ``dropped``: a held object fell (its last grasp slipped and it fell, or it fell off what
  a planned release put it on, :mod:`sim.objects`); the run stops at once, is never
  ``completed``, and :attr:`SimResult.drop` says which object, from which hand, when, and
  the internal force before it.
* a hand that does not arrive at a resting object's grasp point ends the run ``stalled``
  at once, with the cause ``grasp missed: ...`` and the distance.
* without either, the run stops at ``max_time_s`` (default three times the task's duration
  plus the push windows plus 2 s) as ``stalled``, with the cause "time budget spent".

Memory grows with the simulated time, not with the planned one: the trace is kept in blocks
that grow as the run goes; a task longer than :data:`MAX_SIMULATED_S` is refused.

Examples
--------
>>> from petrinet_bim.validation import validate_task
>>> from spatial_graph.bundled import bundled_task_path
>>> from spatial_graph.loader import load_task
>>> vt = validate_task(load_task(bundled_task_path("uni-r")))
>>> result = simulate(vt, seed=0)
>>> result.outcome, result.completed, result.warnings
('completed', True, 0)
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from controller.defaults import DEFAULT_ROBOT
from controller.gains import ImpedanceGains
from controller.loop import (
    FRAME_EVERY_STEPS,
    HEALTH_EVERY_STEPS,
    MODE_CODES,
    OUTCOMES,
    ControlLoop,
    Drop,
    LoopTrace,
    Stall,
    default_time_budget,
)
from controller.motion import MotionParams
from controller.payload import Payload
from controller.profile import RobotProfile, resolve_profile
from controller.robot_model import inverse_kinematics, load_arm_model
from controller.task_controller import TaskController
from petrinet_bim.eventlog import EventLog
from petrinet_bim.validation import ValidatedTask
from sim.columns import TRACE_COLUMNS, object_columns
from sim.objects import ObjectEvent, ObjectTrace, ObjectTracker
from sim.perturbation import Impulse, Perturbation
from sim.plant import LoopNoise, MujocoPlant
from sim.robot import SimRobot, load_robot
from sim.scene import ObjectScene, has_scene, load_scene
from spatial_graph.errors import ConfigurationError, RobotError
from spatial_graph.vocabulary import Hand, is_tightly_coupled

if TYPE_CHECKING:
    from sim.specs import Spec, SpecVerdict

__all__ = [
    "FRAME_EVERY_STEPS",
    "HEALTH_EVERY_STEPS",
    "MAX_SIMULATED_S",
    "MODE_CODES",
    "OUTCOMES",
    "SimConfig",
    "SimResult",
    "Stall",
    "TaskLoop",
    "initial_posture",
    "simulate",
]

#: Control period [s] of a simulated run (MuJoCo's step).
DT_S = 0.001
# FRAME_EVERY_STEPS (arm postures of SimResult.frame_q every 40 steps: 25 Hz), MODE_CODES
# (mode codes of the trace arrays and the CSV), OUTCOMES and HEALTH_EVERY_STEPS (10 ms
# between two health checks of the physics) are the control loop's (controller.loop).
MAX_SIMULATED_S = 3600.0
"""Longest task [s] (and run budget) a simulation accepts: an hour simulated, which keeps
the trace under about 3 GB. A longer task is a usage error."""


@dataclass(frozen=True)
class SimConfig:
    """Settings of one run: impedance ``gains`` (``None``: the robot profile's), motion
    ``params``, seeded ``noise``, ``settle_s`` [s] simulated after the final marking,
    ``max_time_s`` [s] (``None``: from the task, see module docstring), ``stall_s`` [s]."""

    gains: ImpedanceGains | None = None
    params: MotionParams = field(default_factory=MotionParams)
    noise: LoopNoise = field(default_factory=LoopNoise)
    settle_s: float = 0.2
    max_time_s: float | None = None
    stall_s: float = 3.0

    def __post_init__(self) -> None:
        for name in ("settle_s", "stall_s"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ConfigurationError(f"{name} must be a finite number > 0 [s], got {value!r}")
        m = self.max_time_s
        if m is not None and not (math.isfinite(m) and 0 < m <= MAX_SIMULATED_S):
            raise ConfigurationError(f"max_time_s must be in (0, {MAX_SIMULATED_S:g}] s, got {m!r}")


@dataclass(frozen=True, eq=False)
class SimResult:
    """The trace of a run, one row per control period, and its event log.

    Arrays (N rows): ``t`` [s]; ``desired``, ``computed``, ``measured`` (N, 2, 3) [m]
    positions of ``xi_h,d``, ``xi_h`` (target) and ``xi_h,c`` for (left, right);
    ``e_abs`` (N, 2) [m] ``|p(xi_h,d) - p(xi_h,c)|``; ``e_rel`` (N,) [m]; ``e_rot`` (N, 2)
    [rad] the angle between each hand's desired and measured orientation; ``e_rel_rot`` (N,)
    [rad] the same for the relative pose (right in left); ``e_sched`` (N, 2) [m] the errors
    the scheduler read; ``phase`` (N, 2); ``segment`` (N, 2) 0-based in the arrays (the CSV
    and the summary number segments from 1, as the validator does); ``mode`` (N, 2) codes
    of :data:`MODE_CODES`; ``leader`` (N,) 0 left, 1 right, -1 none.
    """

    task_name: str
    seed: int
    perturbations: tuple[Perturbation | Impulse, ...]
    t: np.ndarray
    desired: np.ndarray
    computed: np.ndarray
    measured: np.ndarray
    e_abs: np.ndarray
    e_rel: np.ndarray
    e_sched: np.ndarray
    phase: np.ndarray
    segment: np.ndarray
    mode: np.ndarray
    leader: np.ndarray
    coupled_segments: tuple[bool, ...]
    events: EventLog
    completed: bool
    completion_time_s: float | None
    wall_seconds: float
    warnings: int
    #: Arm joint angles [rad] (F, n), arm-joint order, sampled every
    #: :data:`FRAME_EVERY_STEPS` control steps, and their times [s] (F,): enough to render
    #: the run afterwards (:mod:`sim.render`) without storing the state of every step.
    frame_q: np.ndarray = field(default_factory=lambda: np.zeros((0, 14)))
    frame_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    robot: str = DEFAULT_ROBOT
    #: ``completed``, ``stalled``, ``diverged`` or ``dropped`` (module docs)
    outcome: str = "completed"
    #: why the run did not complete (``None`` when it did)
    cause: str | None = None
    stall: Stall | None = None
    e_rot: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    e_rel_rot: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: per segment: its name, its category and its (pause, resume) thresholds [m]
    segment_names: tuple[str, ...] = ()
    segment_categories: tuple[str, ...] = ()
    segment_thresholds: tuple[tuple[float, float], ...] = ()
    #: per declared object its trace, slip and drop (:mod:`sim.objects`); empty without
    objects: tuple[ObjectTrace, ...] = ()
    #: grasps made and released, slips and drops, in time order
    object_events: tuple[ObjectEvent, ...] = ()
    #: the verdict of every specification checked on the run (:mod:`sim.specs`), in order:
    #: the category specs, the task file's ``specs:``, then those asked for
    specs: tuple[SpecVerdict, ...] = ()
    #: the object that fell, when the outcome is ``dropped``
    drop: Drop | None = None

    @property
    def push(self) -> np.ndarray:
        """(N, 2) [N] the norm of the push force on each wrist (left, right) at every row,
        as the plant applied it (a push acts for ``t0 <= t < t1``; torques not counted)."""
        force = np.zeros((len(self.t), 2, 3))
        for p in self.perturbations:
            push = p if isinstance(p, Perturbation) else p.as_perturbation()
            rows = (self.t >= push.t0) & (self.t < push.t1)
            force[rows, 0 if push.hand is Hand.LEFT else 1] += push.force
        return np.linalg.norm(force, axis=2)

    @property
    def specs_satisfied(self) -> bool:
        """True when every specification checked on the run holds (vacuously without)."""
        return all(v.satisfied for v in self.specs)

    @property
    def coupled_mask(self) -> np.ndarray:
        """Rows where both hands are in the same tightly coupled (asym/sym) segment."""
        coupled = np.asarray(self.coupled_segments, dtype=bool)
        same = self.segment[:, 0] == self.segment[:, 1]
        return same & coupled[self.segment[:, 0]]

    def to_json(self) -> dict[str, object]:
        """The run as ``simulate --json`` prints it, less the wall-clock field
        (``wall_seconds``): equal for equal inputs, on any machine."""
        out = self.summary()
        del out["wall_seconds"]
        return out

    def summary(self) -> dict[str, object]:
        """The ``simulate --json`` summary (fields in docs/cli.md), errors in mm, with the
        run's ``wall_seconds``."""
        hands = {}
        rot = self.e_rot if len(self.e_rot) == len(self.t) else np.zeros((len(self.t), 2))
        rel_rot = self.e_rel_rot if len(self.e_rel_rot) == len(self.t) else np.zeros(len(self.t))
        for k, hand in enumerate((Hand.LEFT, Hand.RIGHT)):
            hands[hand.value] = {
                "mean_error_mm": _stat(self.e_abs[:, k], np.mean),
                "max_error_mm": _stat(self.e_abs[:, k], np.max),
                "mean_rotation_error_deg": _deg(rot[:, k], np.mean),
                "max_rotation_error_deg": _deg(rot[:, k], np.max),
            }
        coupled = self.coupled_mask if len(self.t) else np.zeros(0, dtype=bool)
        coupled_ids = (
            sorted({int(k) + 1 for k in self.segment[coupled, 0]}) if coupled.any() else []
        )
        return {
            "task": self.task_name,
            "robot": self.robot,
            "seed": self.seed,
            "outcome": self.outcome,
            "cause": self.cause,
            "stall": None if self.stall is None else self.stall.to_json(),
            "drop": None if self.drop is None else self.drop.to_json(),
            "hands": hands,
            "relative": {
                "scope": "whole run",
                "mean_error_mm": _stat(self.e_rel, np.mean),
                "max_error_mm": _stat(self.e_rel, np.max),
                "mean_rotation_error_deg": _deg(rel_rot, np.mean),
                "max_rotation_error_deg": _deg(rel_rot, np.max),
            },
            "relative_coupled": None
            if not coupled.any()
            else {
                "scope": "coupled segments (asym, sym) while both hands are in them",
                "segments": coupled_ids,
                "mean_error_mm": _stat(self.e_rel[coupled], np.mean),
                "max_error_mm": _stat(self.e_rel[coupled], np.max),
                "mean_rotation_error_deg": _deg(rel_rot[coupled], np.mean),
                "max_rotation_error_deg": _deg(rel_rot[coupled], np.max),
            },
            "simulated_seconds": float(self.t[-1] + DT_S) if len(self.t) else 0.0,
            "wall_seconds": self.wall_seconds,
            "completed": self.completed,
            "completion_time_s": self.completion_time_s,
            "mujoco_warnings": self.warnings,
            "perturbations": [_perturbation_json(p) for p in self.perturbations],
            "events": [
                {
                    "t": e.t,
                    "transition": e.transition,
                    "segment": None if e.segment is None else e.segment + 1,
                }
                for e in self.events.events
            ],
            "objects": {o.obj.name: o.summary() for o in self.objects},
            "object_events": [e.to_json() for e in self.object_events],
            "specs": [v.to_json() for v in self.specs],
        }

    def csv_header(self) -> list[str]:
        """Column names of :meth:`csv_rows`."""
        cols = list(TRACE_COLUMNS)
        # the object columns (none for an object-free run; the docs check calls this unbound)
        for o in getattr(self, "objects", ()):
            cols += object_columns(o.obj.name)
        return cols

    def csv_rows(self) -> np.ndarray:
        """The numeric trace as one (N, columns) array (modes as :data:`MODE_CODES`)."""
        parts = [self.t[:, None]]
        for k in range(2):
            parts += [self.desired[:, k], self.computed[:, k], self.measured[:, k]]
        parts += [self.e_abs, self.e_rel[:, None], self.e_sched, self.phase]
        parts += [self.segment + 1, self.mode, self.leader[:, None]]
        n = len(self.t)
        rot = self.e_rot if len(self.e_rot) == n else np.zeros((n, 2))
        rel_rot = self.e_rel_rot if len(self.e_rel_rot) == n else np.zeros(n)
        parts += [np.degrees(rot), np.degrees(rel_rot)[:, None], self.push]
        parts += [o.rows for o in self.objects]
        return np.hstack([np.asarray(p, dtype=float) for p in parts])


def _stat(values: np.ndarray, f: Callable[[np.ndarray], float]) -> float | None:
    """``f`` of ``values`` [m] in mm, ``None`` for an empty trace."""
    return float(1e3 * f(values)) if len(values) else None


def _deg(values: np.ndarray, f: Callable[[np.ndarray], float]) -> float | None:
    """``f`` of ``values`` [rad] in degrees, ``None`` for an empty trace."""
    return float(np.degrees(f(values))) if len(values) else None


def _angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angles [rad] between the rotations ``a`` and ``b`` (..., 3, 3), row by row."""
    cos = (np.einsum("...ij,...ij->...", a, b) - 1.0) / 2.0
    return np.arccos(np.clip(cos, -1.0, 1.0))


def _perturbation_json(p: Perturbation | Impulse) -> dict[str, object]:
    return {"hand": p.hand.value, "t0": p.t0, "t1": p.t1, "force": list(p.force)}


@lru_cache(maxsize=64)
def _ik_cached(profile: RobotProfile, start: tuple[tuple[float, ...], ...]) -> np.ndarray:
    arm = load_arm_model(profile)
    targets = {
        Hand.LEFT: np.array(start[0]).reshape(4, 4),
        Hand.RIGHT: np.array(start[1]).reshape(4, 4),
    }
    q = inverse_kinematics(arm, targets, arm.nominal_q, tolerance=1e-12)
    q.setflags(write=False)
    return q


def initial_posture(
    validated: ValidatedTask, robot: RobotProfile | str | None = None
) -> np.ndarray:
    """Arm configuration [rad] whose TCPs are at the task's start poses (IK from nominal).

    Raises :class:`~spatial_graph.errors.RobotError` when the start is unreachable.
    """
    task = validated.task
    profile = resolve_profile(robot)
    key = (
        tuple(task.start_left.matrix().ravel()),
        tuple(task.start_right.matrix().ravel()),
    )
    try:
        return _ik_cached(profile, key)
    except RobotError as exc:
        raise RobotError(
            f"task {task.name!r}: the start poses are not reachable by {profile.name} "
            f"({exc.message}); run `bimanual validate --robot {profile.name}` for details"
        ) from None


class TaskLoop(ControlLoop):
    """The control loop (:class:`controller.loop.ControlLoop`) of one run on the MuJoCo
    plant of ``robot`` (default ``talos``), one :meth:`step` per 1 kHz control period
    (module docs).

    It builds what the run needs: the robot (or the task's scene), the seeded initial
    posture, the :class:`~controller.task_controller.TaskController` and the
    :class:`~sim.plant.MujocoPlant` (tracking the objects of a task that declares some);
    the pushes' windows are the loop's push windows. :func:`simulate` is ``TaskLoop``
    stepped to the end plus :meth:`result`; ``benchmarks/loop.py`` times :meth:`step`.
    After :meth:`step` returns ``False`` the run is over: :attr:`outcome` says how.
    """

    def __init__(
        self,
        validated: ValidatedTask,
        perturbations: Sequence[Perturbation | Impulse] = (),
        *,
        seed: int = 0,
        config: SimConfig | None = None,
        robot: RobotProfile | str | None = None,
    ) -> None:
        if not isinstance(validated, ValidatedTask):
            raise ConfigurationError(
                "simulate needs a ValidatedTask (petrinet_bim.validation.validate_task)"
            )
        if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed < 2**63:
            raise ConfigurationError(f"seed must be an integer in [0, 2^63), got {seed!r}")
        cfg = config if config is not None else SimConfig()
        self.config = cfg
        self.validated = validated
        self.seed = seed
        self.perturbations = tuple(perturbations)
        task = validated.task
        if task.duration > MAX_SIMULATED_S:
            raise ConfigurationError(
                f"task {task.name!r} lasts {task.duration:g} s; a simulation runs at most "
                f"{MAX_SIMULATED_S:g} s (split the task)"
            )
        self.profile = resolve_profile(robot)
        # a task with a table or objects runs on its scene (sim.scene); others on the robot
        self.scene: ObjectScene | None = load_scene(task, self.profile) if has_scene(task) else None
        self.robot: SimRobot = (
            load_robot(self.profile) if self.scene is None else self.scene.fresh_robot()
        )
        payload = (
            Payload(self.robot.nq, tuple(float(g) for g in self.robot.model.opt.gravity))
            if task.objects
            else None
        )
        posture = initial_posture(validated, self.profile)
        rng = np.random.default_rng(seed)
        q0 = posture + rng.normal(0.0, cfg.noise.initial_q_noise_rad, posture.shape)
        gains = cfg.gains if cfg.gains is not None else self.profile.impedance_gains()
        controller = TaskController(
            validated,
            gains=gains,
            torque_limits=self.robot.torque_limits,
            posture=np.array(posture),
            arm_sizes=self.robot.arm.arm_sizes,
            params=cfg.params,
            dt=DT_S,
            payload=payload,
        )
        # the plant fills the controller's buffers (its Jacobian and qvel are the law's)
        plant = MujocoPlant(
            self.robot, q0, rng, cfg.noise, self.perturbations, state=controller.sensed
        )
        self.objects: ObjectTracker | None = (
            None if self.scene is None else plant.track_objects(task, self.scene, payload)
        )
        windows = tuple((p.t0, p.t1) for p in self.perturbations)
        max_time = cfg.max_time_s
        if max_time is None:
            max_time = default_time_budget(task.duration, windows)
        super().__init__(
            controller,
            plant,
            settle_s=cfg.settle_s,
            stall_s=cfg.stall_s,
            max_time_s=min(max_time, MAX_SIMULATED_S),
            push_windows=windows,
        )
        self.plant: MujocoPlant = plant
        self._recorded = LoopTrace() if self.trace is None else self.trace

    def _demonstrated_relative(self, n: int, floats: np.ndarray, ints: np.ndarray) -> np.ndarray:
        """Per row the demonstrated ``xi_rel`` (n, 3, 4: rotation and position [m]) the run
        is measured against: where both hands are in the same segment, the segment's
        relative trajectory ``inv(xi_L,d(phi)) xi_R,d(phi)`` at the common phase ``phi`` of
        the hand further ahead (the relative pose the demonstration shows at that point; in
        coupled segments it is the ``xi_rel`` the follower tracks); elsewhere the motion
        generator's ``xi_rel`` of that step."""
        rel = self._recorded.poses[:n, 6].copy()
        seg = ints[:, 0:2]
        same = np.flatnonzero(seg[:, 0] == seg[:, 1])
        if len(same):
            phi = floats[same, 3:5].max(axis=1)
            plan = self.controller.generator.plan
            keys = np.stack([seg[same, 0], np.round(phi * 1e6)], axis=1)
            _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
            values = np.array(
                [plan.relative(int(seg[same[i], 0])).at(float(phi[i]))[:3] for i in first]
            )
            rel[same] = values[inverse.ravel()]
        return rel

    def result(self, wall_seconds: float = 0.0) -> SimResult:
        """The trace so far as a :class:`SimResult` (copies)."""
        n = self.n
        task = self.validated.task
        trace = self._recorded
        poses = trace.poses[:n]
        floats, ints = trace.columns(n)
        measured = poses[:, 0:2, :, 3].copy()
        desired = poses[:, 4:6, :, 3].copy()
        e_abs = np.linalg.norm(desired - measured, axis=2)
        # e_rel = |p(inv(xi_L,c) xi_R,c) - p(xi_rel)|: right in left, in the left frame
        rel_world = measured[:, 1] - measured[:, 0]
        rel_p = np.einsum("nji,nj->ni", poses[:, 0, :, :3], rel_world)
        demo_rel = self._demonstrated_relative(n, floats, ints)
        e_rel = np.linalg.norm(rel_p - demo_rel[:, :, 3], axis=1)
        # orientation errors: desired against measured per hand, and the relative rotation
        r_meas = poses[:, 0:2, :, :3]
        e_rot = _angles(poses[:, 4:6, :, :3], r_meas)
        rel_rot = np.einsum("nji,njk->nik", r_meas[:, 0], r_meas[:, 1])
        e_rel_rot = _angles(rel_rot, demo_rel[:, :, :3])
        warnings = int(sum(self.plant.warnings().values()))
        outcome = self.outcome
        if outcome is None:  # asked for the result of a run still going
            outcome = "completed" if self.completion_time_s is not None else "stalled"
        frames = trace.frames
        return SimResult(
            task_name=task.name,
            seed=self.seed,
            perturbations=self.perturbations,
            t=floats[:, 0].copy(),
            desired=desired,
            computed=poses[:, 2:4, :, 3].copy(),
            measured=measured,
            e_abs=e_abs,
            e_rel=e_rel,
            e_sched=floats[:, 1:3].copy(),
            phase=floats[:, 3:5].copy(),
            segment=ints[:, 0:2].copy(),
            mode=ints[:, 2:4].astype(np.int8),
            leader=ints[:, 4].astype(np.int8),
            coupled_segments=tuple(is_tightly_coupled(s.category) for s in task.segments),
            events=self.controller.scheduler.event_log(),
            completed=outcome == "completed",
            completion_time_s=self.completion_time_s,
            wall_seconds=wall_seconds,
            warnings=warnings,
            frame_q=np.array([q for _, q in frames]).reshape(-1, self.robot.nq),
            frame_t=np.array([t for t, _ in frames], dtype=float),
            robot=self.profile.name,
            outcome=outcome,
            cause=None if outcome == "completed" else self.cause,
            stall=self.stall if outcome == "stalled" else None,
            e_rot=e_rot,
            e_rel_rot=e_rel_rot,
            segment_names=tuple(s.name or f"segment {k + 1}" for k, s in enumerate(task.segments)),
            segment_categories=tuple(s.category.value for s in task.segments),
            segment_thresholds=tuple(
                (s.thresholds.pause, s.thresholds.resume) for s in task.segments
            ),
            objects=() if self.objects is None else self.objects.traces(n, self._desired_end(n)),
            object_events=() if self.objects is None else tuple(self.objects.events),
            drop=self.drop if outcome == "dropped" else None,
        )

    def _desired_end(self, n: int) -> np.ndarray | None:
        """(2, 3, 4) the hands' desired poses of the last row (``None`` before the first)."""
        return None if n == 0 else self._recorded.poses[n - 1, 4:6].copy()


def simulate(
    validated: ValidatedTask,
    perturbations: Sequence[Perturbation | Impulse] = (),
    *,
    seed: int = 0,
    config: SimConfig | None = None,
    progress: Callable[[float], None] | None = None,
    robot: RobotProfile | str | None = None,
    specs: Sequence[Spec] = (),
    category_specs: bool = True,
) -> SimResult:
    """Run ``validated`` on the simulated ``robot`` (default ``talos``) with
    ``perturbations``; see module docs.

    ``progress``, when given, is called about every 100 ms of simulated time with the
    simulated time [s] (for a progress bar). The result's :attr:`SimResult.specs` are the
    verdicts of the category specs (unless ``category_specs=False``), the task file's
    ``specs:`` and ``specs`` (:mod:`sim.specs`); every formula is parsed before the run
    starts (:class:`~sim.stl.SpecError` for one that does not parse).
    """
    from sim import specs as run_specs

    if not isinstance(validated, ValidatedTask):
        raise ConfigurationError(
            "simulate needs a ValidatedTask (petrinet_bim.validation.validate_task)"
        )
    task = validated.task
    checked = (
        (run_specs.category_specs(task) if category_specs else ())
        + run_specs.task_specs(task)
        + tuple(specs)
    )
    run_specs.parse_specs(checked, task)
    loop = TaskLoop(validated, perturbations, seed=seed, config=config, robot=robot)
    wall0 = _time.perf_counter()
    next_progress = 0.0
    if progress is None:
        while loop.step():
            pass
    else:
        while loop.step():
            t = loop.last_time
            if t >= next_progress:
                progress(t)
                next_progress = t + 0.1
    result = loop.result(wall_seconds=_time.perf_counter() - wall0)
    return replace(result, specs=run_specs.check_specs(result, checked))
