"""Execution of a validated task on the simulated TALOS: the loop of paper Fig. 7.

One 1 kHz control period:

1. the measured state of the last period (:class:`~sim.robot_loop.LoopState`): TCP poses
   ``xi_h,c`` and each hand's error ``e_h`` against the target it was given;
2. scheduler step: the token game fires every enabled transition (pause, resume, finish,
   start, leader switch) from ``e_h`` and the phases ``phi_h``;
3. phases advance where the scheduler lets them (``phi += dt / duration``);
4. motion generation: targets per category (Eqs. 1, 2) from the phases and measured poses;
5. impedance torques and one physics step (:meth:`~sim.robot_loop.ArmLoop.step`).

The measured poses used in step 4 are those of the state the previous torques were computed
from (one control period old, 1 ms), as on a real robot whose control cycle reads the state
once. The initial arm configuration is found by inverse kinematics for the task's start
poses, so a task starts at rest where its file says it starts.

A run stops when the final marking is reached (plus ``settle_s``) or at ``max_time_s``
(default: three times the task's duration plus the perturbation windows plus 2 s), whichever
comes first; :attr:`SimResult.completed` says whether the final marking was reached.

Examples
--------
>>> from petrinet_bim.validation import validate_task
>>> from spatial_graph.bundled import bundled_task_path
>>> from spatial_graph.loader import load_task
>>> vt = validate_task(load_task(bundled_task_path("uni-r")))
>>> result = simulate(vt, seed=0)
>>> result.completed, result.warnings
(True, 0)
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from controller.gains import ImpedanceGains
from controller.motion import MotionBuffers, MotionGenerator, MotionParams
from controller.robot_model import (
    NOMINAL_ARM_Q,
    RobotModelError,
    inverse_kinematics,
    load_arm_model,
)
from petrinet_bim.eventlog import EventLog
from petrinet_bim.modes import Mode
from petrinet_bim.scheduler import Scheduler
from petrinet_bim.validation import ValidatedTask
from sim.perturbation import Impulse, Perturbation
from sim.robot_loop import ArmLoop, LoopNoise
from spatial_graph.vocabulary import Hand, is_tightly_coupled

__all__ = [
    "FRAME_EVERY_STEPS",
    "MODE_CODES",
    "TWIST_FILTER_TIME_CONSTANT_S",
    "SimConfig",
    "SimResult",
    "TaskLoop",
    "initial_posture",
    "simulate",
]

DT_S = 0.001
#: Control steps between two recorded arm postures of :attr:`SimResult.frame_q` (25 Hz).
FRAME_EVERY_STEPS = 40
#: Integer code of each mode in the trace arrays (and the CSV).
MODE_CODES: dict[Mode, int] = {m: i for i, m in enumerate(Mode)}
# the same keyed by the enum's plain string value (hashing a str Enum member runs Python code)
_CODE_OF_VALUE: dict[str, int] = {m._value_: i for m, i in MODE_CODES.items()}
_MODES = tuple(Mode)


@dataclass(frozen=True)
class SimConfig:
    """Settings of one run: impedance ``gains``, motion ``params``, seeded ``noise``,
    ``settle_s`` [s] simulated after the final marking, ``max_time_s`` [s] (``None``: from
    the task, see module docstring)."""

    gains: ImpedanceGains = field(default_factory=ImpedanceGains)
    params: MotionParams = field(default_factory=MotionParams)
    noise: LoopNoise = field(default_factory=LoopNoise)
    settle_s: float = 0.2
    max_time_s: float | None = None


@dataclass(frozen=True, eq=False)
class SimResult:
    """The trace of a run, one row per control period, and its event log.

    Arrays (N rows): ``t`` [s]; ``desired``, ``computed``, ``measured`` (N, 2, 3) [m]
    positions of ``xi_h,d``, ``xi_h`` (target) and ``xi_h,c`` for (left, right);
    ``e_abs`` (N, 2) [m] ``|p(xi_h,d) - p(xi_h,c)|``; ``e_rel`` (N,) [m]; ``e_sched`` (N, 2)
    [m] the errors the scheduler read; ``phase`` (N, 2); ``segment`` (N, 2) 0-based;
    ``mode`` (N, 2) codes of :data:`MODE_CODES`; ``leader`` (N,) 0 left, 1 right, -1 none.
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
    #: Arm joint angles [rad] (F, 14), arm-joint order, sampled every
    #: :data:`FRAME_EVERY_STEPS` control steps, and their times [s] (F,): enough to render
    #: the run afterwards (:mod:`sim.render`) without storing the state of every step.
    frame_q: np.ndarray = field(default_factory=lambda: np.zeros((0, 14)))
    frame_t: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def coupled_mask(self) -> np.ndarray:
        """Rows where both hands are in the same tightly coupled (asym/sym) segment."""
        coupled = np.asarray(self.coupled_segments, dtype=bool)
        same = self.segment[:, 0] == self.segment[:, 1]
        return same & coupled[self.segment[:, 0]]

    def summary(self) -> dict[str, object]:
        """The ``simulate --json`` summary (DESIGN section 7), errors in mm."""
        hands = {}
        for k, hand in enumerate((Hand.LEFT, Hand.RIGHT)):
            hands[hand.value] = {
                "mean_error_mm": float(1e3 * self.e_abs[:, k].mean()),
                "max_error_mm": float(1e3 * self.e_abs[:, k].max()),
            }
        return {
            "task": self.task_name,
            "seed": self.seed,
            "hands": hands,
            "relative": {
                "mean_error_mm": float(1e3 * self.e_rel.mean()),
                "max_error_mm": float(1e3 * self.e_rel.max()),
            },
            "simulated_seconds": float(self.t[-1] + DT_S) if len(self.t) else 0.0,
            "wall_seconds": self.wall_seconds,
            "completed": self.completed,
            "completion_time_s": self.completion_time_s,
            "mujoco_warnings": self.warnings,
            "perturbations": [_perturbation_json(p) for p in self.perturbations],
            "events": [
                {"t": e.t, "transition": e.transition, "segment": e.segment}
                for e in self.events.events
            ],
        }

    def csv_header(self) -> list[str]:
        """Column names of :meth:`csv_rows`."""
        cols = ["t"]
        for h in ("L", "R"):
            for what in ("desired", "computed", "measured"):
                cols += [f"{what}_{h}_{a}" for a in "xyz"]
        cols += ["e_a_L", "e_a_R", "e_rel", "e_L", "e_R", "phi_L", "phi_R"]
        cols += ["segment_L", "segment_R", "mode_L", "mode_R", "leader"]
        return cols

    def csv_rows(self) -> np.ndarray:
        """The numeric trace as one (N, columns) array (modes as :data:`MODE_CODES`)."""
        parts = [self.t[:, None]]
        for k in range(2):
            parts += [self.desired[:, k], self.computed[:, k], self.measured[:, k]]
        parts += [self.e_abs, self.e_rel[:, None], self.e_sched, self.phase]
        parts += [self.segment, self.mode, self.leader[:, None]]
        return np.hstack([np.asarray(p, dtype=float) for p in parts])

    def mode_names(self, hand: Hand) -> list[str]:
        """Per row the mode name of ``hand``."""
        k = 0 if hand is Hand.LEFT else 1
        return [_MODES[c].value for c in self.mode[:, k]]


def _perturbation_json(p: Perturbation | Impulse) -> dict[str, object]:
    return {"hand": p.hand.value, "t0": p.t0, "t1": p.t1, "force": list(p.force)}


@lru_cache(maxsize=64)
def _ik_cached(start: tuple[tuple[float, ...], ...]) -> np.ndarray:
    arm = load_arm_model()
    targets = {
        Hand.LEFT: np.array(start[0]).reshape(4, 4),
        Hand.RIGHT: np.array(start[1]).reshape(4, 4),
    }
    q = inverse_kinematics(arm, targets, NOMINAL_ARM_Q, tolerance=1e-12)
    q.setflags(write=False)
    return q


def initial_posture(validated: ValidatedTask) -> np.ndarray:
    """Arm configuration [rad] whose TCPs are at the task's start poses (IK from nominal).

    Raises :class:`~controller.robot_model.RobotModelError` when the start is unreachable.
    """
    task = validated.task
    key = (
        tuple(task.start_left.matrix().ravel()),
        tuple(task.start_right.matrix().ravel()),
    )
    try:
        return _ik_cached(key)
    except RobotModelError as exc:
        raise RobotModelError(
            f"task {task.name!r}: start poses are not reachable by TALOS ({exc.message})"
        ) from None


def _default_max_time(validated: ValidatedTask, perturbations: Sequence[object]) -> float:
    windows = sum(max(0.0, p.t1 - p.t0) for p in perturbations)  # type: ignore[attr-defined]
    return 3.0 * validated.task.duration + windows + 2.0


TWIST_FILTER_TIME_CONSTANT_S = 0.01
"""Time constant [s] of the first-order low-pass on the finite-difference target twists.

Why filter: a follower's target contains the leader's *measured* pose, whose position noise
(2e-5 m per sample) becomes 0.03 m/s of noise in a 1 ms finite difference; the filter brings
it to about ``sigma / tau`` = 2e-3 m/s (0.3 N through the damping, 0.1 mm of equivalent
error) and delays the twist by ``tau`` (0.2 mm of lag at 0.3 m/s^2). The targets of global
hands are smooth and pass the same filter."""

TWIST_JUMP_LIMITS = (2.0, 6.0)
"""Finite-difference speeds [m/s], [rad/s] above which a target is taken to have jumped (a
leader switch, a hand's segment change): that hand's feed-forward twist restarts at zero
instead of kicking the hand."""

_ALPHA = DT_S / (TWIST_FILTER_TIME_CONSTANT_S + DT_S)
# Finite-difference twist, already times the filter gain alpha, as one product: the row
# (dp (3), products R_t[i, k] R_p[j, l] (81, flat 27 i + 9 k + 3 j + l)) times _TWIST_MAP
# gives alpha (dp / dt, vee(E - E^T) / (2 dt)) with E = R_t R_p^T.
_TWIST_MAP = np.zeros((84, 6))
_TWIST_MAP[[0, 1, 2], [0, 1, 2]] = _ALPHA / DT_S
for _a, (_i, _j) in enumerate(((2, 1), (0, 2), (1, 0))):
    for _k in range(3):
        _TWIST_MAP[3 + 27 * _i + 9 * _k + 3 * _j + _k, 3 + _a] += 0.5 * _ALPHA / DT_S
        _TWIST_MAP[3 + 27 * _j + 9 * _k + 3 * _i + _k, 3 + _a] -= 0.5 * _ALPHA / DT_S
# the jump limits on alpha times the speeds, squared
_JUMP_V_SQ = (_ALPHA * TWIST_JUMP_LIMITS[0]) ** 2
_JUMP_W_SQ = (_ALPHA * TWIST_JUMP_LIMITS[1]) ** 2


class TaskLoop:
    """The task loop of one run, one :meth:`step` per 1 kHz control period (module docs).

    :func:`simulate` is ``TaskLoop`` stepped to the end plus :meth:`result`;
    ``benchmarks/loop.py`` times :meth:`step`. After :meth:`step` returns ``False`` the run
    is over (final marking plus ``settle_s``, or ``max_time_s``).

    Target twists: the feed-forward twist of each hand (:meth:`sim.robot_loop.ArmLoop.step`)
    is the finite difference of its computed targets between consecutive control steps,
    low-passed with :data:`TWIST_FILTER_TIME_CONSTANT_S`, reset on jumps
    (:data:`TWIST_JUMP_LIMITS`); the controller drops it for a compliant hand.
    """

    def __init__(
        self,
        validated: ValidatedTask,
        perturbations: Sequence[Perturbation | Impulse] = (),
        *,
        seed: int = 0,
        config: SimConfig | None = None,
    ) -> None:
        if not isinstance(validated, ValidatedTask):
            raise TypeError(
                "simulate needs a ValidatedTask (petrinet_bim.validation.validate_task)"
            )
        cfg = config if config is not None else SimConfig()
        self.config = cfg
        self.validated = validated
        self.seed = seed
        self.perturbations = tuple(perturbations)
        self.arm = ArmLoop(
            seed=seed,
            gains=cfg.gains,
            perturbations=self.perturbations,
            noise=cfg.noise,
            posture=initial_posture(validated),
        )
        self.scheduler = Scheduler(validated)
        self.generator = MotionGenerator(validated.task, cfg.params)
        max_time = (
            cfg.max_time_s
            if cfg.max_time_s is not None
            else _default_max_time(validated, self.perturbations)
        )
        self.max_time_s = max_time
        n_max = int(round(max_time / DT_S))
        self._n_max = n_max
        # the trace, per row: one block of the step's poses (MotionBuffers rows 0-6, their
        # 3x4 rotation and position parts: measured L, R, computed L, R, desired L, R,
        # xi_rel), one slice assignment per step; and one tuple of the floats (t, e_L, e_R,
        # phi_L, phi_R) and one of the integers (segment L, R, mode L, R, leader) appended
        # to lists (arrays in _columns)
        self._poses = np.zeros((n_max, 7, 3, 4))
        self._float_rows: list[tuple[float, float, float, float, float]] = []
        self._int_rows: list[tuple[int, int, int, int, int]] = []
        self._frames: list[tuple[float, np.ndarray]] = []
        self._next_frame = 0  # the step whose posture is kept next
        self._buffers = MotionBuffers()
        self._row = self._buffers.poses[:7, :3]
        self._xi_c_rot = self._buffers.measured[:, :3, :3]
        self._xi_c_pos = self._buffers.measured[:, :3, 3]
        self._targets = self._buffers.targets
        self._prev_targets = self._buffers.previous
        self._fd = np.zeros((2, 84))  # per hand (dp, rotation products), see _TWIST_MAP
        self._fd_dp = self._fd[:, :3]
        self._fd_products = self._fd[:, 3:].reshape(2, 3, 3, 3, 3)
        self._raw = np.zeros((2, 6))
        self._twist = np.zeros((2, 6))
        self._twist_rows = (self._twist[0], self._twist[1])
        tg, prev = self._targets, self._prev_targets
        # views of the two target buffers (fixed: MotionBuffers rows) the twist reads
        self._fd_views = (
            tg[:, :3, 3],
            prev[:, :3, 3],
            tg[:, :3, :3, None, None],
            prev[:, None, None, :3, :3],
        )
        self._has_prev = False
        left, right = self.arm.initial_targets()
        self.state = self.arm.step(left, right)
        # the scheduler's errors e_h of the next step (zero at the first: no target yet)
        self._e_l = self._e_r = 0.0
        self._seg_l = self._seg_r = 0
        self._phi_l = self._phi_r = 0.0
        self._scale = (1.0, 1.0)
        self.completion_time_s: float | None = None
        self._stop_at = max_time
        self.n = 0
        self.last_time = 0.0

    def _update_twist(self, compliant: tuple[bool, bool]) -> None:
        """Filtered finite-difference twists of ``self._targets`` (see class docs)."""
        raw = self._raw
        if not self._has_prev:
            self._has_prev = True
            return
        tg_p, prev_p, tg_r, prev_r = self._fd_views
        np.subtract(tg_p, prev_p, out=self._fd_dp)
        np.multiply(tg_r, prev_r, out=self._fd_products)
        np.dot(self._fd, _TWIST_MAP, out=raw)  # alpha times the raw twist
        twist = self._twist
        (a, b, c, d, e, f), (g, h, i, j, k, m) = raw.tolist()
        jump_l = (
            compliant[0] or a * a + b * b + c * c > _JUMP_V_SQ or d * d + e * e + f * f > _JUMP_W_SQ
        )
        jump_r = (
            compliant[1] or g * g + h * h + i * i > _JUMP_V_SQ or j * j + k * k + m * m > _JUMP_W_SQ
        )
        # first-order low-pass: twist = (1 - alpha) twist + alpha raw; a jumped or
        # compliant hand restarts at zero
        twist *= 1.0 - _ALPHA
        twist += raw
        if jump_l:
            self._twist_rows[0].fill(0.0)
        if jump_r:
            self._twist_rows[1].fill(0.0)

    def step(self) -> bool:
        """One control period; ``False`` (and nothing done) once the run is over."""
        state = self.state
        t = state.time
        n = self.n
        if n >= self._n_max or t >= self._stop_at:
            return False
        self._xi_c_rot[...] = state.tcp_rotation
        self._xi_c_pos[...] = state.tcp_position
        e_l, e_r = self._e_l, self._e_r
        result = self.scheduler.step(t, e_l, e_r, self._phi_l, self._phi_r)
        sl, sr = result.left, result.right
        gen = self.generator
        phi_l, phi_r = gen.advance_phases(
            result, self._seg_l, self._phi_l, self._seg_r, self._phi_r, DT_S
        )
        self._seg_l, self._seg_r = sl.segment, sr.segment
        self._phi_l, self._phi_r = phi_l, phi_r
        compliant_l, compliant_r, _ = gen.targets_into(result, phi_l, phi_r, self._buffers)
        compliant = (compliant_l, compliant_r)
        scale = (0.0 if compliant_l else 1.0, 0.0 if compliant_r else 1.0)
        if scale != self._scale:
            self.arm.set_hand_stiffness_scale(*scale)
            self._scale = scale
        self._update_twist(compliant)

        self._poses[n] = self._row
        self._float_rows.append((t, e_l, e_r, phi_l, phi_r))
        if n == self._next_frame:
            self._frames.append((t, state.q.copy()))
            self._next_frame = n + FRAME_EVERY_STEPS
        lead = result.leader
        self._int_rows.append(
            (
                sl.segment,
                sr.segment,
                _CODE_OF_VALUE[sl.mode._value_],
                _CODE_OF_VALUE[sr.mode._value_],
                -1 if lead is None else (0 if lead is Hand.LEFT else 1),
            )
        )
        self.n = n + 1
        self.last_time = t

        if result.done and self.completion_time_s is None:
            self.completion_time_s = t
            self._stop_at = min(self._stop_at, t + self.config.settle_s)
        self.state = self.arm.step_stacked(self._targets, self._twist)
        # the next step's errors; the position error is target minus measured position
        # (targets are finite), so it is finite exactly when the measured state is
        err = self.state.control.position_error.tolist()
        e_l = math.hypot(*err[0])
        e_r = math.hypot(*err[1])
        if not math.isfinite(e_l + e_r):
            raise RobotModelError(f"simulation diverged at t = {t:.3f} s")
        self._e_l, self._e_r = e_l, e_r
        return True

    def _columns(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The first ``n`` rows of the float and integer trace as (n, 5) arrays."""
        floats = np.array(self._float_rows[:n], dtype=float).reshape(n, 5)
        ints = np.array(self._int_rows[:n], dtype=np.int32).reshape(n, 5)
        return floats, ints

    def _demonstrated_relative(self, n: int, floats: np.ndarray, ints: np.ndarray) -> np.ndarray:
        """Per row the position of the demonstrated ``xi_rel`` [m] the run is measured
        against: where both hands are in the same segment, the segment's relative
        trajectory ``inv(xi_L,d(phi)) xi_R,d(phi)`` at the common phase ``phi`` of the hand
        further ahead (the relative pose the demonstration shows at that point; in coupled
        segments it is the ``xi_rel`` the follower tracks); elsewhere the motion
        generator's ``xi_rel`` of that step."""
        rel = self._poses[:n, 6, :, 3].copy()
        seg = ints[:, 0:2]
        same = np.flatnonzero(seg[:, 0] == seg[:, 1])
        if len(same):
            phi = floats[same, 3:5].max(axis=1)
            plan = self.generator.plan
            keys = np.stack([seg[same, 0], np.round(phi * 1e6)], axis=1)
            _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
            values = np.array(
                [plan.relative(int(seg[same[i], 0])).at(float(phi[i]))[:3, 3] for i in first]
            )
            rel[same] = values[inverse.ravel()]
        return rel

    def result(self, wall_seconds: float = 0.0) -> SimResult:
        """The trace so far as a :class:`SimResult` (copies)."""
        n = self.n
        task = self.validated.task
        poses = self._poses[:n]
        floats, ints = self._columns(n)
        measured = poses[:, 0:2, :, 3].copy()
        desired = poses[:, 4:6, :, 3].copy()
        e_abs = np.linalg.norm(desired - measured, axis=2)
        # e_rel = |p(inv(xi_L,c) xi_R,c) - p(xi_rel)|: right in left, in the left frame
        rel_world = measured[:, 1] - measured[:, 0]
        rel_p = np.einsum("nji,nj->ni", poses[:, 0, :, :3], rel_world)
        e_rel = np.linalg.norm(rel_p - self._demonstrated_relative(n, floats, ints), axis=1)
        warnings = int(sum(w.number for w in self.arm.data.warning))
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
            events=self.scheduler.event_log(),
            completed=self.completion_time_s is not None,
            completion_time_s=self.completion_time_s,
            wall_seconds=wall_seconds,
            warnings=warnings,
            frame_q=np.array([q for _, q in self._frames]).reshape(-1, 14),
            frame_t=np.array([t for t, _ in self._frames], dtype=float),
        )


def simulate(
    validated: ValidatedTask,
    perturbations: Sequence[Perturbation | Impulse] = (),
    *,
    seed: int = 0,
    config: SimConfig | None = None,
    progress: Callable[[float], None] | None = None,
) -> SimResult:
    """Run ``validated`` on the simulated TALOS with ``perturbations``; see module docs.

    ``progress``, when given, is called about every 100 ms of simulated time with the
    simulated time [s] (for a progress bar).
    """
    loop = TaskLoop(validated, perturbations, seed=seed, config=config)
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
    return loop.result(wall_seconds=_time.perf_counter() - wall0)
