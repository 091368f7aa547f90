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

import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from controller.gains import ImpedanceGains
from controller.motion import MotionGenerator, MotionParams, MotionTargets, Phases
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

__all__ = ["SimConfig", "SimResult", "simulate", "initial_posture", "MODE_CODES"]

DT_S = 0.001
#: Integer code of each mode in the trace arrays (and the CSV).
MODE_CODES: dict[Mode, int] = {m: i for i, m in enumerate(Mode)}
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
    if not isinstance(validated, ValidatedTask):
        raise TypeError("simulate needs a ValidatedTask (petrinet_bim.validation.validate_task)")
    cfg = config if config is not None else SimConfig()
    task = validated.task
    perturbations = tuple(perturbations)
    posture = initial_posture(validated)
    loop = ArmLoop(
        seed=seed, gains=cfg.gains, perturbations=perturbations, noise=cfg.noise, posture=posture
    )
    scheduler = Scheduler(validated)
    generator = MotionGenerator(task, cfg.params)
    max_time = cfg.max_time_s if cfg.max_time_s is not None else _default_max_time(
        validated, perturbations
    )
    n_max = int(round(max_time / DT_S))

    t_arr = np.zeros(n_max)
    desired = np.zeros((n_max, 2, 3))
    computed = np.zeros((n_max, 2, 3))
    measured = np.zeros((n_max, 2, 3))
    e_abs = np.zeros((n_max, 2))
    e_rel = np.zeros(n_max)
    e_sched = np.zeros((n_max, 2))
    phase = np.zeros((n_max, 2))
    segment = np.zeros((n_max, 2), dtype=np.int32)
    mode = np.zeros((n_max, 2), dtype=np.int8)
    leader = np.full(n_max, -1, dtype=np.int8)

    xi_c = np.tile(np.eye(4), (2, 1, 1))
    targets_left, targets_right = loop.initial_targets()
    state = loop.step(targets_left, targets_right)
    previous: MotionTargets | None = None
    phases = Phases()
    stiffness_scale = (1.0, 1.0)
    completion: float | None = None
    stop_at = max_time
    wall0 = _time.perf_counter()
    n = 0
    next_progress = 0.0
    while n < n_max:
        t = state.time
        if t >= stop_at:
            break
        xi_c[:, :3, :3] = state.tcp_rotation
        xi_c[:, :3, 3] = state.tcp_position
        pos_err = state.control.position_error
        if previous is None:
            e_l = e_r = 0.0
        else:
            e_l = float(np.sqrt(pos_err[0] @ pos_err[0]))
            e_r = float(np.sqrt(pos_err[1] @ pos_err[1]))
        result = scheduler.step(t, e_l, e_r, phases.left, phases.right)
        phases = generator.advance(phases, result, DT_S)
        previous = generator.targets(result, phases.left, phases.right, xi_c[0], xi_c[1], previous)
        scale = (0.0 if previous.compliant_left else 1.0, 0.0 if previous.compliant_right else 1.0)
        if scale != stiffness_scale:
            loop.set_hand_stiffness_scale(*scale)
            stiffness_scale = scale

        t_arr[n] = t
        desired[n, 0] = previous.left_desired[:3, 3]
        desired[n, 1] = previous.right_desired[:3, 3]
        computed[n, 0] = previous.left[:3, 3]
        computed[n, 1] = previous.right[:3, 3]
        measured[n] = xi_c[:, :3, 3]
        e_sched[n] = (e_l, e_r)
        phase[n] = (phases.left, phases.right)
        segment[n] = (result.left.segment, result.right.segment)
        mode[n] = (MODE_CODES[result.left.mode], MODE_CODES[result.right.mode])
        if result.leader is not None:
            leader[n] = 0 if result.leader is Hand.LEFT else 1
        # e_rel = |p(inv(xi_L,c) xi_R,c) - p(xi_rel)|: right in left, in the left frame
        rel_p = xi_c[0, :3, :3].T @ (xi_c[1, :3, 3] - xi_c[0, :3, 3])
        e_rel[n] = float(np.linalg.norm(rel_p - previous.xi_rel[:3, 3]))
        n += 1

        if result.done and completion is None:
            completion = t
            stop_at = min(stop_at, t + cfg.settle_s)
        if progress is not None and t >= next_progress:
            progress(t)
            next_progress = t + 0.1
        state = loop.step(previous.left, previous.right)
        if not np.isfinite(state.tcp_position).all():
            raise RobotModelError(f"simulation diverged at t = {t:.3f} s")

    e_abs[:n] = np.linalg.norm(desired[:n] - measured[:n], axis=2)
    warnings = int(sum(w.number for w in loop.data.warning))
    return SimResult(
        task_name=task.name,
        seed=seed,
        perturbations=perturbations,
        t=t_arr[:n],
        desired=desired[:n],
        computed=computed[:n],
        measured=measured[:n],
        e_abs=e_abs[:n],
        e_rel=e_rel[:n],
        e_sched=e_sched[:n],
        phase=phase[:n],
        segment=segment[:n],
        mode=mode[:n],
        leader=leader[:n],
        coupled_segments=tuple(is_tightly_coupled(s.category) for s in task.segments),
        events=scheduler.event_log(),
        completed=completion is not None,
        completion_time_s=completion,
        wall_seconds=_time.perf_counter() - wall0,
        warnings=warnings,
    )
