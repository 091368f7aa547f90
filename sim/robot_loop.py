"""A closed loop that holds or tracks TCP target poses of both hands on the simulated TALOS.

One :meth:`ArmLoop.step` is one 1 kHz control period:

1. ``mj_step1``: kinematics, Jacobian inputs and ``qfrc_bias`` (gravity + Coriolis) of the
   current state;
2. measurement: TCP positions (``site_xpos``) and rotations (``site_xmat``), joint angles and
   velocities, plus seeded Gaussian measurement noise (positions [m], joint velocities
   [rad/s]) drawn in blocks beforehand so the loop does not call the generator each step;
3. world-aligned TCP Jacobians with ``mj_jacSite`` (the law, :mod:`controller.impedance`,
   takes them as arrays: MuJoCo already has the current kinematics, Pinocchio would redo
   them);
4. impedance torques, written to ``ctrl``; perturbations written to ``xfrc_applied``;
5. ``mj_step2``: actuation, constraint forces and integration.

The returned :class:`LoopState` describes the state the torques were computed from (time
``t`` before integration), so ``position_error`` is the error against this step's target,
what the scheduler's guards read (``e_h``).

Determinism: a run is a function of its seed. The seed draws a small initial offset of the
arm angles (Gaussian, ``initial_q_noise_rad``) and the measurement noise.

Examples
--------
>>> loop = ArmLoop(seed=0)
>>> targets = loop.initial_targets()
>>> state = loop.step(targets[0], targets[1])
>>> state.tcp_position.shape, round(state.time, 3)
((2, 3), 0.0)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np

from controller.gains import ImpedanceGains
from controller.impedance import ControlOutput, ImpedanceController
from controller.robot_model import NOMINAL_ARM_Q, RobotModelError
from sim.perturbation import Impulse, Perturbation, apply_perturbations
from sim.robot import SimRobot, load_robot

__all__ = ["ArmLoop", "LoopNoise", "LoopState"]

_NOISE_BLOCK = 1024


@dataclass(frozen=True)
class LoopNoise:
    """Seeded noise of a run: ``initial_q_noise_rad`` [rad] std of the initial arm angles,
    ``position_noise_m`` [m] std of measured TCP positions, ``velocity_noise_rad_s``
    [rad/s] std of measured joint velocities."""

    initial_q_noise_rad: float = 0.002
    position_noise_m: float = 2e-5
    velocity_noise_rad_s: float = 1e-3

    def __post_init__(self) -> None:
        for name in ("initial_q_noise_rad", "position_noise_m", "velocity_noise_rad_s"):
            value = float(getattr(self, name))
            if not (np.isfinite(value) and value >= 0):
                raise RobotModelError(f"{name} must be finite and >= 0, got {value}")
            object.__setattr__(self, name, value)


@dataclass(eq=False)
class LoopState:
    """Measured state of one step. Not frozen on purpose: it is the loop's reusable view, its
    arrays are the loop's buffers and are overwritten by the next step (no allocation per
    step); :meth:`snapshot` copies them.

    * ``time`` [s] of the state the torques were computed from
    * ``tcp_position`` (2, 3) [m], ``tcp_rotation`` (2, 3, 3): measured TCP poses (left,
      right) in base_link, with measurement noise
    * ``tcp_velocity`` (2, 6): TCP twists (v [m/s], omega [rad/s]), world axes, from the
      measured joint velocities
    * ``q`` [rad], ``qvel`` [rad/s] (14,), arm-joint order (``qvel`` with noise)
    * ``control``: the impedance output (``tau`` [Nm], ``wrench``, ``position_error`` [m])
    """

    time: float
    tcp_position: np.ndarray
    tcp_rotation: np.ndarray
    tcp_velocity: np.ndarray
    q: np.ndarray
    qvel: np.ndarray
    control: ControlOutput = field(repr=False)

    def snapshot(self) -> LoopState:
        """A copy whose arrays no later step changes."""
        c = self.control
        return LoopState(
            time=self.time,
            tcp_position=self.tcp_position.copy(),
            tcp_rotation=self.tcp_rotation.copy(),
            tcp_velocity=self.tcp_velocity.copy(),
            q=self.q.copy(),
            qvel=self.qvel.copy(),
            control=ControlOutput(
                tau=c.tau.copy(),
                tau_unclipped=c.tau_unclipped.copy(),
                wrench=c.wrench.copy(),
                position_error=c.position_error.copy(),
                velocity=c.velocity.copy(),
                torque_limits=c.torque_limits,
            ),
        )


class ArmLoop:
    """Impedance control of both TALOS arms in MuJoCo, one call per 1 ms step.

    ``gains`` default :class:`ImpedanceGains`; ``posture`` [rad] is the initial configuration
    and null-space posture (default nominal); ``perturbations`` act on the wrist bodies.
    The robot model's motor limits are the gains' torque limits.
    """

    def __init__(
        self,
        seed: int = 0,
        gains: ImpedanceGains | None = None,
        perturbations: Sequence[Perturbation | Impulse] = (),
        noise: LoopNoise | None = None,
        posture: Sequence[float] | np.ndarray | None = None,
    ) -> None:
        self.gains = ImpedanceGains() if gains is None else gains
        self.noise = LoopNoise() if noise is None else noise
        self.robot: SimRobot = load_robot(self.gains.torque_limits)
        if not self.robot.dof_order_is_arm_order:
            raise RobotModelError("the MuJoCo model's dof order is not the arm-joint order")
        self.perturbations = tuple(perturbations)
        posture_q = np.array(NOMINAL_ARM_Q if posture is None else posture, dtype=float)
        self._rng = np.random.default_rng(seed)
        q0 = posture_q + self._rng.normal(0.0, self.noise.initial_q_noise_rad, posture_q.shape)
        self.model = self.robot.model
        self.data = self.robot.make_data(q0)
        self.controller = ImpedanceController(self.gains, posture_q)
        m, d = self.model, self.data
        self._sites = self.robot.tcp_site_ids
        if self._sites != (0, 1):
            raise RobotModelError(f"expected the TCP sites to be sites 0 and 1, got {self._sites}")
        # views into MjData (valid for the lifetime of self.data)
        self._xpos = d.site_xpos[0:2]
        self._xmat = d.site_xmat[0:2].reshape(2, 3, 3)
        self._qpos = d.qpos
        self._qvel = d.qvel
        self._bias = d.qfrc_bias
        self._ctrl = d.ctrl
        self._xfrc = d.xfrc_applied
        # buffers
        # the controller's own buffers: mj_jacSite and the noise write there (no copies)
        self._jac = self.controller.jacobian_buffer
        self._jacp = (self._jac[0, :3], self._jac[1, :3])
        self._jacr = (self._jac[0, 3:], self._jac[1, 3:])
        self._targets = np.zeros((2, 4, 4))
        self._target_pos = self._targets[:, :3, 3]
        self._target_rot = self._targets[:, :3, :3]
        self._target_vel = np.zeros((2, 6))
        # (targets, its position view, its rotation view) of the last step_stacked call:
        # a caller that passes the same buffer every step makes the views once
        self._target_views: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._pos = np.zeros((2, 3))
        self._qvel_meas = self.controller.qvel_buffer
        self._noise_k = _NOISE_BLOCK
        self._pos_noise = np.zeros((_NOISE_BLOCK, 2, 3))
        self._vel_noise = np.zeros((_NOISE_BLOCK, m.nv))
        self._state_time = 0.0
        self._state = LoopState(
            time=0.0,
            tcp_position=self._pos,
            tcp_rotation=self._xmat,
            tcp_velocity=self.controller._output.velocity,
            q=self._qpos,
            qvel=self._qvel_meas,
            control=self.controller._output,
        )

    @property
    def time(self) -> float:
        """Simulated time [s] of the next step's state."""
        return float(self.data.time)

    def initial_targets(self) -> tuple[np.ndarray, np.ndarray]:
        """4x4 TCP poses (left, right) of the initial state: targets that hold it."""
        out = []
        for k in range(2):
            pose = np.eye(4)
            pose[:3, :3] = self.data.site_xmat[k].reshape(3, 3)
            pose[:3, 3] = self.data.site_xpos[k]
            out.append(pose)
        return out[0], out[1]

    def set_hand_stiffness_scale(self, left: float, right: float) -> None:
        """Scale each hand's task stiffness (0: compliant hand), see the controller."""
        self.controller.set_hand_stiffness_scale(left, right)

    def _refill_noise(self) -> None:
        self._rng.standard_normal(out=self._pos_noise)
        self._pos_noise *= self.noise.position_noise_m
        self._rng.standard_normal(out=self._vel_noise)
        self._vel_noise *= self.noise.velocity_noise_rad_s
        self._noise_k = 0

    def step(
        self,
        target_left: np.ndarray,
        target_right: np.ndarray,
        velocity_left: np.ndarray | None = None,
        velocity_right: np.ndarray | None = None,
    ) -> LoopState:
        """Advance one control period towards the 4x4 TCP targets (base_link) of each hand.

        ``velocity_left`` / ``velocity_right``: optional target twists (6,) of the TCPs, world
        axes (v [m/s], omega [rad/s]), fed forward through the damping (a missing one is
        zero: the target is taken to be at rest)."""
        np.copyto(self._targets[0], target_left)
        np.copyto(self._targets[1], target_right)
        if velocity_left is None and velocity_right is None:
            return self.step_stacked(self._targets)
        vel = self._target_vel
        vel[0] = 0.0 if velocity_left is None else velocity_left
        vel[1] = 0.0 if velocity_right is None else velocity_right
        return self.step_stacked(self._targets, vel)

    def step_stacked(self, targets: np.ndarray, velocities: np.ndarray | None = None) -> LoopState:
        """:meth:`step` with the targets stacked as one (2, 4, 4) array (left, right) and the
        optional target twists as one C-contiguous (2, 6) array."""
        m, d = self.model, self.data
        mujoco.mj_step1(m, d)
        if self._noise_k == _NOISE_BLOCK:
            self._refill_noise()
        k = self._noise_k
        self._noise_k = k + 1
        np.add(self._xpos, self._pos_noise[k], out=self._pos)
        np.add(self._qvel, self._vel_noise[k], out=self._qvel_meas)
        mujoco.mj_jacSite(m, d, self._jacp[0], self._jacr[0], 0)
        mujoco.mj_jacSite(m, d, self._jacp[1], self._jacr[1], 1)
        views = self._target_views
        if views is None or views[0] is not targets:
            views = (targets, targets[:, :3, 3], targets[:, :3, :3])
            self._target_views = views
        out = self.controller.compute(
            self._jac,
            self._pos,
            self._xmat,
            views[1],
            views[2],
            self._qpos,
            self._qvel_meas,
            self._bias,
            velocities,
        )
        np.copyto(self._ctrl, out.tau)
        t = d.time
        if self.perturbations:
            apply_perturbations(self._xfrc, self.robot.wrist_body_ids, self.perturbations, t)
        mujoco.mj_step2(m, d)
        self._state.time = t
        return self._state

    def warnings(self) -> dict[str, int]:
        """MuJoCo warning counts that are non-zero (name -> count); empty when healthy."""
        return {
            mujoco.mjtWarning(i).name: int(w.number)
            for i, w in enumerate(self.data.warning)
            if w.number
        }
