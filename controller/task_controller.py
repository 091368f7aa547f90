"""The task loop of paper Fig. 7 as one controller, independent of any simulator.

:meth:`TaskController.update` is one 1 kHz control period, given the plant's measured
state (:class:`controller.plant.SensedState`):

1. impedance torques (:mod:`controller.impedance`) for the targets computed in the period
   before, at the state just measured; their position errors are each hand's ``e_h``;
2. scheduler step (:mod:`petrinet_bim.scheduler`): the token game fires every enabled
   transition (pause, resume, finish, start, leader switch) from ``e_h`` and the phases;
3. phases advance where the scheduler lets them (``phi += dt / duration``);
4. motion generation (:mod:`controller.motion`): targets per category (Eqs. 1, 2) from the
   phases and the measured poses; while both hands hold one object in a coupled segment,
   with the relative pose the grasp made (measured in the period the hold began) instead
   of the demonstrated one;
5. target twists: the finite difference of consecutive targets, low-passed, fed forward
   through the damping of the next period's torques.

While both hands hold one object in a coupled segment (``sym``, ``asym_*``, a following
hand of ``loosely``: :func:`coupled_holds`), the torques of step 1 also carry the
internal-force law (:mod:`controller.cooperative`): it keeps the object's squeeze
(:attr:`spatial_graph.model.HeldObject.squeeze`) against what the grasps measure
(:attr:`controller.plant.SensedState.grasp_wrench`), so that a push on one hand moves the
pair instead of loading the object. Tasks without such a hold take exactly the plain path.

Targets computed from this period's measurement are applied with the next period's
measurement: the motion generator works on a state one control period old (1 ms), as on a
real robot whose cycle reads the state once. The errors the scheduler reads at the very
first period are zero (no target has been tracked yet).

Any plant runs the same object: ``plant.sense()``, ``update()``, ``plant.apply(tau)``,
``plant.step()``. :class:`controller.loop.ControlLoop` does this on any
:class:`controller.plant.Plant` and judges the run (completion, stalls, health);
``sim.runner`` runs that loop on MuJoCo and records the trace.
"""

from __future__ import annotations

import math

import numpy as np

from controller.cooperative import InternalForceGains, InternalForceLaw
from controller.gains import ImpedanceGains
from controller.impedance import ControlOutput, ImpedanceController
from controller.motion import MotionBuffers, MotionGenerator, MotionParams, Role
from controller.numpy_fast import copyto as _copyto
from controller.numpy_fast import dot as _dot
from controller.payload import Payload
from controller.plant import SensedState
from petrinet_bim.modes import Mode, StepResult
from petrinet_bim.scheduler import Scheduler
from petrinet_bim.validation import ValidatedTask
from spatial_graph.errors import ConfigurationError, DivergenceError
from spatial_graph.model import HeldObject, Task
from spatial_graph.vocabulary import Hand

__all__ = [
    "TWIST_FILTER_TIME_CONSTANT_S",
    "TWIST_JUMP_LIMITS",
    "TaskController",
    "coupled_holds",
]

_COUPLED_ROLES = (Role.FOLLOWER, Role.LEADER_SWITCH, Role.SHARED)
# ufuncs and dot by local name, called with positional outputs (the 1 kHz path)
_add, _subtract, _multiply = np.add, np.subtract, np.multiply


def coupled_holds(task: Task, generator: MotionGenerator) -> tuple[HeldObject | None, ...]:
    """Per segment of ``task``, the object both hands hold in it where the segment couples
    the hands (a hand follows the other, ``sym`` of either grounding), else ``None``: the
    segments where the controller protects what the hands hold.

    >>> from spatial_graph.bundled import load_bundled
    >>> task = load_bundled("roll-dough-objects")
    >>> [None if o is None else o.name for o in coupled_holds(task, MotionGenerator(task))]
    [None, None, 'rolling-pin', None]
    """
    out: list[HeldObject | None] = []
    for k, seg in enumerate(task.segments):
        name = seg.hold.both
        roles = (generator.role(k, Hand.LEFT), generator.role(k, Hand.RIGHT))
        coupled = any(r in _COUPLED_ROLES for r in roles)
        out.append(task.object(name) if name is not None and coupled else None)
    return tuple(out)


TWIST_FILTER_TIME_CONSTANT_S = 0.01
"""Time constant [s] of the first-order low-pass on the finite-difference target twists.

Why filter: a follower's target contains the leader's *measured* pose, whose position noise
(2e-5 m per sample in simulation) becomes 0.03 m/s of noise in a 1 ms finite difference;
the filter brings it to about ``sigma / tau`` = 2e-3 m/s (0.3 N through the damping, 0.1 mm
of equivalent error) and delays the twist by ``tau`` (0.2 mm of lag at 0.3 m/s^2). The
targets of global hands are smooth and pass the same filter."""

TWIST_JUMP_LIMITS = (2.0, 6.0)
"""Finite-difference speeds [m/s], [rad/s] above which a target is taken to have jumped (a
leader switch, a hand's segment change): that hand's feed-forward twist restarts at zero
instead of kicking the hand."""


class _TwistFilter:
    """Filtered finite-difference twists of the targets in a :class:`MotionBuffers`."""

    def __init__(self, buffers: MotionBuffers, dt: float, out: np.ndarray | None = None) -> None:
        alpha = dt / (TWIST_FILTER_TIME_CONSTANT_S + dt)
        self._alpha = alpha
        # finite-difference twist, already times alpha, as one product: the row (dp (3),
        # products R_t[i, k] R_p[j, l] (81, flat 27 i + 9 k + 3 j + l)) times the map gives
        # alpha (dp / dt, vee(E - E^T) / (2 dt)) with E = R_t R_p^T
        tw = np.zeros((84, 6))
        tw[[0, 1, 2], [0, 1, 2]] = alpha / dt
        for a, (i, j) in enumerate(((2, 1), (0, 2), (1, 0))):
            for k in range(3):
                tw[3 + 27 * i + 9 * k + 3 * j + k, 3 + a] += 0.5 * alpha / dt
                tw[3 + 27 * j + 9 * k + 3 * i + k, 3 + a] -= 0.5 * alpha / dt
        self._map = tw
        self._jump_v_sq = (alpha * TWIST_JUMP_LIMITS[0]) ** 2
        self._jump_w_sq = (alpha * TWIST_JUMP_LIMITS[1]) ** 2
        self._fd = np.zeros((2, 84))
        self._fd_dp = self._fd[:, :3]
        self._fd_products = self._fd[:, 3:].reshape(2, 3, 3, 3, 3)
        self._raw = np.zeros((2, 6))
        #: (2, 6) filtered twists; ``out`` (the impedance law's own buffer) saves a copy
        self.twist = np.zeros((2, 6)) if out is None else out
        self._decay = 1.0 - alpha
        self._rows = (self.twist[0], self.twist[1])
        tg, prev = buffers.targets, buffers.previous
        self._views = (
            tg[:, :3, 3],
            prev[:, :3, 3],
            tg[:, :3, :3, None, None],
            prev[:, None, None, :3, :3],
        )
        self._has_prev = False

    def update(self, compliant_l: bool, compliant_r: bool) -> None:
        raw = self._raw
        if not self._has_prev:
            self._has_prev = True
            return
        tg_p, prev_p, tg_r, prev_r = self._views
        _subtract(tg_p, prev_p, self._fd_dp)
        _multiply(tg_r, prev_r, self._fd_products)
        _dot(self._fd, self._map, raw)  # alpha times the raw twist
        (a, b, c, d, e, f), (g, h, i, j, k, m) = raw.tolist()
        jv, jw = self._jump_v_sq, self._jump_w_sq
        jump_l = compliant_l or a * a + b * b + c * c > jv or d * d + e * e + f * f > jw
        jump_r = compliant_r or g * g + h * h + i * i > jv or j * j + k * k + m * m > jw
        # first-order low-pass: twist = (1 - alpha) twist + alpha raw; a jumped or
        # compliant hand restarts at zero
        twist = self.twist
        _multiply(twist, self._decay, twist)
        _add(twist, raw, twist)
        if jump_l:
            self._rows[0].fill(0.0)
        if jump_r:
            self._rows[1].fill(0.0)


class TaskController:
    """Scheduler, motion generation, target twists and impedance law of one task run.

    ``gains`` and ``torque_limits`` [Nm] (arm-joint order) parametrise the impedance law,
    ``posture`` [rad] is its null-space posture, ``arm_sizes`` the joints per arm,
    ``initial_targets`` the (2, 4, 4) TCP poses held before the first update (the measured
    start poses; or set them with :meth:`hold`), ``dt`` [s] the control period.

    After each :meth:`update` the period's values are readable for recording:
    :attr:`step_result` (the scheduler's output), :attr:`phases` (left, right),
    :attr:`errors` (the ``e_h`` [m] the scheduler read), :attr:`buffers` (measured,
    computed, desired poses and ``xi_rel``) and :attr:`done` (final marking reached).

    ``payload`` (optional, :class:`controller.payload.Payload`): the held objects whose
    weight the law compensates; while it holds nothing the law is exactly the plain one.

    ``force_gains`` (optional, :class:`controller.cooperative.InternalForceGains`, default
    its defaults): the internal-force law (:attr:`force_law`) that runs while both hands
    hold one object in a coupled segment (:attr:`hold_object`, :attr:`force_active`); a
    task with no such segment never runs it.
    """

    def __init__(
        self,
        validated: ValidatedTask,
        *,
        gains: ImpedanceGains,
        torque_limits: np.ndarray,
        posture: np.ndarray,
        arm_sizes: tuple[int, int],
        initial_targets: np.ndarray | None = None,
        params: MotionParams | None = None,
        dt: float = 0.001,
        payload: Payload | None = None,
        force_gains: InternalForceGains | None = None,
    ) -> None:
        if not isinstance(validated, ValidatedTask):
            raise ConfigurationError(
                "the controller needs a ValidatedTask (petrinet_bim.validation.validate_task)"
            )
        if not (math.isfinite(dt) and dt > 0):
            raise ConfigurationError(f"control period dt must be finite and > 0 [s], got {dt}")
        self.dt = dt
        self.validated = validated
        self.payload = payload
        self.impedance = ImpedanceController(gains, posture, torque_limits, arm_sizes)
        self._payload_bias = np.zeros(self.impedance.n_dof)
        self.scheduler = Scheduler(validated)
        self.generator = MotionGenerator(validated.task, params or MotionParams())
        self.buffers = MotionBuffers()
        self.sensed = SensedState(
            time=0.0,
            tcp_position=self.buffers.measured[:, :3, 3],
            tcp_rotation=np.tile(np.eye(3), (2, 1, 1)),
            q=self.impedance.q_buffer,
            qvel=self.impedance.qvel_buffer,
            jacobian=self.impedance.jacobian_buffer,
            bias=np.zeros(self.impedance.n_dof),
        )
        """Buffers a plant may fill in place (the Jacobian, ``q`` and ``qvel`` are the
        impedance law's own, the TCP positions the motion buffers' measured rows: copies
        saved every period)."""
        self._targets = self.buffers.targets
        if initial_targets is not None:
            self.hold(initial_targets)
        self._target_pos = self._targets[:, :3, 3]
        self._target_rot = self._targets[:, :3, :3]
        self._xi_c_rot = self.buffers.measured[:, :3, :3]
        self._xi_c_pos = self.sensed.tcp_position  # the very view the plant fills
        self._twist = _TwistFilter(self.buffers, dt, self.impedance.target_velocity_buffer)
        self._first = True
        self._seg_l = self._seg_r = 0
        self._phi_l = self._phi_r = 0.0
        self._scale = (1.0, 1.0)
        # what both hands hold, per segment, where the segment couples them; the object
        # and the grasp's relative pose (right in left) of the current two-handed hold
        self._holds = coupled_holds(validated.task, self.generator)
        self._protects = any(o is not None for o in self._holds)
        self.force_law = InternalForceLaw(
            force_gains or InternalForceGains(), self.impedance.n_dof, dt
        )
        self._hold: HeldObject | None = None
        self._relative = np.eye(4)
        self._force_bias = np.zeros(self.impedance.n_dof)
        self.force_active = False
        """Whether the internal-force law acted on this period's torques."""
        self.errors: tuple[float, float] = (0.0, 0.0)
        self.phases: tuple[float, float] = (0.0, 0.0)
        self.step_result: StepResult | None = None
        self.done = False

    def hold(self, targets: np.ndarray) -> None:
        """Set the (2, 4, 4) TCP targets tracked until the first :meth:`update` has computed
        its own (the measured start poses)."""
        arr = np.asarray(targets, dtype=float).reshape(2, 4, 4)
        if not np.all(np.isfinite(arr)):
            raise ConfigurationError("initial targets must be finite 4x4 poses")
        self._targets[...] = arr

    @property
    def twist(self) -> np.ndarray:
        """(2, 6) feed-forward target twists of the next period's torques."""
        return self._twist.twist

    def update(self, state: SensedState) -> ControlOutput:
        """One control period (module docs); returns the torques to apply (the impedance
        law's buffers: copy what you keep). Raises :class:`DivergenceError` when the
        measured state is not finite."""
        bias = state.bias
        payload = self.payload
        if payload is not None and payload.active:
            # the plant's bias may be a view of the simulator's own state: never add in place
            bias = _add(
                state.bias,
                payload.torques(state.jacobian, state.tcp_position, state.tcp_rotation),
                self._payload_bias,
            )
        if self._hold is not None:
            tau_force = self._internal_force_torques(state)
            if tau_force is not None:
                # never in place: ``bias`` may be the plant's (or the simulator's) own
                bias = np.add(bias, tau_force, out=self._force_bias)
        elif self.force_active:
            self.force_active = False
        out = self.impedance.compute(
            state.jacobian,
            state.tcp_position,
            state.tcp_rotation,
            self._target_pos,
            self._target_rot,
            state.q,
            state.qvel,
            bias,
            self._twist.twist,
        )
        # the position error is target minus measured position (targets are finite), so
        # it is finite exactly when the measured state is
        err = out.position_error.tolist()
        e_l = math.hypot(*err[0])
        e_r = math.hypot(*err[1])
        if not math.isfinite(e_l + e_r):
            raise DivergenceError(
                f"the measured state became non-finite at t = {state.time:.3f} s", state.time
            )
        if self._first:
            e_l = e_r = 0.0
            self._first = False
        self.errors = (e_l, e_r)
        _copyto(self._xi_c_rot, state.tcp_rotation)
        if state.tcp_position is not self._xi_c_pos:  # a plant that kept its own buffer
            self._xi_c_pos[...] = state.tcp_position
        result = self.scheduler.step(state.time, e_l, e_r, self._phi_l, self._phi_r)
        self.step_result = result
        gen = self.generator
        phi_l, phi_r = gen.advance_phases(
            result, self._seg_l, self._phi_l, self._seg_r, self._phi_r, self.dt
        )
        self._seg_l, self._seg_r = result.left.segment, result.right.segment
        self._phi_l, self._phi_r = phi_l, phi_r
        self.phases = (phi_l, phi_r)
        if self._protects:
            self._track_hold(result)
        compliant_l, compliant_r, _ = gen.targets_into(
            result, phi_l, phi_r, self.buffers, None if self._hold is None else self._relative
        )
        scale = (0.0 if compliant_l else 1.0, 0.0 if compliant_r else 1.0)
        if scale != self._scale:
            self.impedance.set_hand_stiffness_scale(*scale)
            self._scale = scale
        self._twist.update(compliant_l, compliant_r)
        if result.done:
            self.done = True
        return out

    @property
    def hold_object(self) -> HeldObject | None:
        """The object both hands hold in a coupled segment now (``None``: no such hold):
        while it is set, the coupled rules track :attr:`grasp_relative` and the
        internal-force law regulates the object's squeeze."""
        return self._hold

    @property
    def grasp_relative(self) -> np.ndarray:
        """The relative pose (right TCP in the left one, 4x4) measured when the current
        two-handed hold began (identity before any)."""
        return self._relative

    def _track_hold(self, result: StepResult) -> None:
        """Follow the two-handed holds of the task (after the scheduler step): a hand
        ready to start a segment still holds what it held in the one before, as the loop
        makes its grasps (:class:`controller.loop.ControlLoop`). A hold that starts takes
        the measured relative pose of the TCPs as its relative target and restarts the
        internal-force law."""
        sl, sr = result.left, result.right
        hl = sl.segment - (sl.mode is Mode.READY)
        hr = sr.segment - (sr.mode is Mode.READY)
        holds = self._holds
        obj = holds[hl] if hl >= 0 else None
        if obj is not None and hr != hl:
            other = holds[hr] if hr >= 0 else None
            if other is None or other.name != obj.name:
                obj = None
        previous = self._hold
        if obj is None:
            self._hold = None
            return
        if previous is None or previous.name != obj.name:
            m = self.buffers.measured
            rot_l = m[0, :3, :3]
            rel = self._relative
            rel[:3, :3] = rot_l.T @ m[1, :3, :3]
            rel[:3, 3] = rot_l.T @ (m[1, :3, 3] - m[0, :3, 3])
            self.force_law.reset()
        self._hold = obj

    def _internal_force_torques(self, state: SensedState) -> np.ndarray | None:
        """The internal-force law's torques of this period, or ``None`` while either grasp
        measures no load (not made yet, slipped, or a plant without wrist sensing)."""
        w = state.grasp_wrench
        hold = self._hold
        if hold is None or not (w[0].any() and w[1].any()):
            self.force_active = False
            return None
        self.force_active = True
        self.force_law.update(w, state.tcp_position, hold.squeeze)
        return self.force_law.torques(state.jacobian)
