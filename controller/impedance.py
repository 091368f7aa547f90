"""Task-space impedance law for both hands at once (paper Sec. IV), numpy only.

    tau = clip( J^T (K e + D (v_d - J qdot)) + bias + N^T (K_n (q_n - q) - D_n qdot), +-tau_max )

* ``J`` (2, 6, n): per hand the world-aligned TCP Jacobian, rows (v [m/s], omega [rad/s]),
  columns in arm-joint order (left arm's ``n_L`` joints, then the right's ``n_R``). Each
  hand's rows must be zero on the other arm's columns (the arms share no joint, which
  :mod:`controller.robot_model` checks); the null-space term relies on it.
* ``e`` = (position error [m], orientation error) per hand, world axes. The orientation
  error is ``vee(R_d R^T - R R_d^T) / 2 = sin(theta) * axis`` of the rotation that turns the
  measured into the desired orientation: exact to first order, cheap (no trigonometry) and
  restoring up to 180 degrees.
* ``v_d`` (2, 6): the target twist per hand (v [m/s], omega [rad/s], world axes), optional
  (zero when not given). Without it a target moving at ``v_d`` lags by about ``D v_d / K``
  (0.07 m/s gives 5 mm at D/K = 0.068 s); with it the damping acts on the velocity error
  only. A compliant hand (stiffness scale 0) gets no feed-forward: it must not be dragged.
* ``bias`` (14) [Nm]: the joint torques that hold the arms against gravity (and, optionally,
  Coriolis/centrifugal forces). The law takes it as an input so its source is the caller's
  choice: the simulation passes MuJoCo's ``qfrc_bias`` (gravity + Coriolis, computed anyway
  by ``mj_step1``), a real robot would pass Pinocchio's ``computeGeneralizedGravity``
  (:meth:`controller.robot_model.ArmModel.gravity`); ``tests/test_robot_model.py`` shows the
  two agree.
* ``N^T`` per arm projects the posture torque onto the arm's null space ``N = I - J^+ J``.
  For two 7-DoF arms (every bundled robot) the null space is one-dimensional: with ``n``
  the unit null vector of the arm's 6x7 Jacobian block, ``N = n n^T``, and ``n`` is the
  generalised cross product of the six rows (signed 6x6 minors, one batched determinant
  call for both arms): no inversion. At a singular Jacobian the minors vanish and the
  posture torque fades out instead of blowing up. Arms of other sizes use the
  pseudo-inverse form per arm (an SVD with a cut-off, bounded near singularities too).

Why the law takes kinematics as arrays: ``controller`` must not import MuJoCo, and in the
simulated loop MuJoCo already has the kinematics of the current state after ``mj_step1``
(``mj_jacSite`` costs about a microsecond per hand); recomputing them with Pinocchio would
double the work. A real robot would fill the same arrays from :mod:`controller.robot_model`.

:class:`ImpedanceController` is the fast in-place form (preallocated buffers, about 15 small
numpy calls per step, no allocation); :func:`impedance_torques` is the pure form.

Examples
--------
>>> import numpy as np
>>> ctrl = ImpedanceController(ImpedanceGains(), np.zeros(14), np.full(14, 50.0), (7, 7))
>>> J = np.zeros((2, 6, 14)); J[0, :, :6] = np.eye(6); J[1, :, 7:13] = np.eye(6)
>>> R = np.tile(np.eye(3), (2, 1, 1)); p = np.zeros((2, 3))
>>> out = ctrl.compute(J, p, R, p, R, np.zeros(14), np.zeros(14), np.zeros(14))
>>> float(np.abs(out.wrench).max()), float(np.abs(out.tau).max())
(0.0, 0.0)
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

try:  # the gufunc behind np.linalg.det, called without its wrapper's checks (same LU)
    from numpy.linalg import _umath_linalg

    _DET = _umath_linalg.det
except (ImportError, AttributeError):  # pragma: no cover - a numpy without the module
    _DET = None

from controller.gains import ImpedanceGains
from controller.numpy_fast import copyto as _copyto
from controller.numpy_fast import dot as _dot
from spatial_graph.errors import ConfigurationError

__all__ = [
    "NULL_VECTOR_UPDATE_STEPS",
    "ControlOutput",
    "ImpedanceController",
    "impedance_torques",
]

_ARM_DOF = 7  # the size of the fast null-space path (signed 6x6 minors)
# vee(R_d R^T - R R_d^T) = sum_k R_d[:, k] x R[:, k] as a bilinear form in the products
# R_d[i, k] R[j, l] (flat index 27 i + 9 k + 3 j + l)
_VEE_BILINEAR = np.zeros((81, 3))
for _a, (_i, _j) in enumerate(((2, 1), (0, 2), (1, 0))):
    for _k in range(3):
        _VEE_BILINEAR[27 * _i + 9 * _k + 3 * _j + _k, _a] += 1.0
        _VEE_BILINEAR[27 * _j + 9 * _k + 3 * _i + _k, _a] -= 1.0
# columns of the errors in z for the wrench rows (hand h, component c): position errors
# at 3 h + c, orientation errors at 6 + 3 h + c - 3
_ERROR_COLUMNS = np.array([3 * h + c if c < 3 else 3 + 3 * h + c for h in (0, 1) for c in range(6)])
_NULL_EPS = 1e-12
_clip = np._core.umath.clip if hasattr(np, "_core") else np.clip
# ufuncs by local name, outputs positional (compute runs every control period)
_add, _subtract, _multiply = np.add, np.subtract, np.multiply
NULL_VECTOR_UPDATE_STEPS = 4
"""The arms' null vectors (the batched 6x6 determinants, about 15 us per update) are
recomputed every this many :meth:`ImpedanceController.compute` calls (and at the first).
Between updates the Jacobian turns by about ``|qdot| * 3 ms`` (0.3 % at 1 rad/s), so the
posture torque (about 1 Nm) leaks a few mNm into the task: far below the noise."""


def _minor_index() -> tuple[np.ndarray, np.ndarray]:
    """Flat indices into J (2, 6, 14) of two 7-DoF arms giving, per arm and removed column
    i, the 6x6 block of the arm's other six columns, and the cofactor signs (-1)^i."""
    n_dof = 2 * _ARM_DOF
    index = np.empty((2, _ARM_DOF, 6, 6), dtype=np.intp)
    for arm, removed in itertools.product(range(2), range(_ARM_DOF)):
        cols = [arm * _ARM_DOF + c for c in range(_ARM_DOF) if c != removed]
        for row in range(6):
            index[arm, removed, row] = [(arm * 6 + row) * n_dof + c for c in cols]
    signs = np.array([(-1.0) ** i for i in range(_ARM_DOF)])
    return index, np.tile(signs, (2, 1))


@dataclass(frozen=True, eq=False)
class ControlOutput:
    """One control step's result. From :meth:`ImpedanceController.compute` the arrays are the
    controller's buffers, overwritten by its next call (copy what you keep).

    * ``tau`` (n,) [Nm]: joint torques after clipping to the limits, arm-joint order
    * ``tau_unclipped`` (n,) [Nm]: the same before clipping
    * ``wrench`` (2, 6): task wrench per hand (force [N], moment [Nm]) at the TCP, world axes
    * ``position_error`` (2, 3) [m]: desired minus measured TCP position per hand
    * ``velocity`` (2, 6): measured TCP twist per hand (v [m/s], omega [rad/s]), ``J qdot``
    """

    tau: np.ndarray
    tau_unclipped: np.ndarray
    wrench: np.ndarray
    position_error: np.ndarray
    velocity: np.ndarray
    torque_limits: np.ndarray

    @property
    def saturated(self) -> bool:
        """True when at least one joint torque was clipped."""
        return bool(np.any(np.abs(self.tau_unclipped) > self.torque_limits))


class ImpedanceController:
    """The impedance law with preallocated buffers for a 1 kHz loop.

    ``posture`` (n) [rad] is the null-space posture, ``torque_limits`` (n) [Nm] the bounds
    the torques are clipped to, ``arm_sizes`` the joints of the left and the right arm
    (``n = n_L + n_R``). ``set_hand_stiffness_scale`` scales a hand's task stiffness (0:
    compliant hand, gravity compensation and damping only).
    """

    def __init__(
        self,
        gains: ImpedanceGains,
        posture: np.ndarray,
        torque_limits: np.ndarray,
        arm_sizes: tuple[int, int] = (7, 7),
    ) -> None:
        n_l, n_r = (int(v) for v in arm_sizes)
        if n_l < 1 or n_r < 1:
            raise ConfigurationError(f"arm sizes must be positive, got {arm_sizes}")
        n_dof = n_l + n_r
        self.arm_sizes = (n_l, n_r)
        self.n_dof = n_dof
        posture_arr = np.array(posture, dtype=float)
        if posture_arr.shape != (n_dof,) or not np.all(np.isfinite(posture_arr)):
            raise ConfigurationError(
                f"posture must be {n_dof} finite angles [rad], got {posture_arr}"
            )
        limits = np.array(torque_limits, dtype=float)
        if limits.shape != (n_dof,) or not np.all(np.isfinite(limits) & (limits > 0)):
            raise ConfigurationError(
                f"torque limits must be {n_dof} finite numbers > 0 [Nm], got {limits}"
            )
        self.gains = gains
        self._posture = posture_arr
        self._fast_null = n_l == n_r == _ARM_DOF
        self._limits = limits
        self._neg_limits = -self._limits
        k_hand = np.array(
            [gains.translational_stiffness] * 3 + [0.5 * gains.rotational_stiffness] * 3
        )  # 0.5: the stored orientation error is vee(E - E^T) = 2 sin(theta) axis
        self._k_hand = k_hand
        self._k = np.tile(k_hand, 2)
        self._d = np.tile(
            [gains.translational_damping] * 3 + [gains.rotational_damping] * 3, 2
        ).astype(float)
        self._dff = self._d.copy()  # feed-forward damping, zero for a compliant hand
        # wrench = G z with z = (e, v, v_d) (36,) and G = [diag(K), -diag(D), diag(D_ff)]
        self._gain_matrix = np.zeros((12, 36))
        self._z_has_velocity = False
        self._kn = gains.nullspace_stiffness
        self._dn = gains.nullspace_damping
        if self._fast_null:
            self._minor_index, self._minor_signs = _minor_index()
        # buffers. z = (position errors (2, 3), orientation errors (2, 3), v, v_d)
        self._z = np.zeros(36)
        self._e_pos = self._z[:6].reshape(2, 3)
        self._e_rot = self._z[6:12].reshape(2, 3)
        self._v = self._z[12:24]
        self._vd = self._z[24:36]
        self._vd_rows = self._vd.reshape(2, 6)
        #: (2, 6) view of the controller's target twists: a caller that writes the twists
        #: here (and passes this array to :meth:`compute`) saves a copy.
        self.target_velocity_buffer = self._vd_rows
        self._neg_kn = -gains.nullspace_stiffness
        self._kn_posture = gains.nullspace_stiffness * posture_arr
        # rotation error as one bilinear form: products R_d[i, k] R[j, l] (2, 3, 3, 3, 3)
        self._rot_products = np.zeros((2, 3, 3, 3, 3))
        self._rot_products_flat = self._rot_products.reshape(2, 81)
        self._rotation_views: tuple[np.ndarray, ...] | None = None
        # y = (wrench (12), q (14), qdot (14), 1), stack = [J; null map^T; null offset]:
        # tau before bias = y @ stack
        self._y = np.zeros(12 + 2 * n_dof + 1)
        self._y[-1] = 1.0
        self._wrench = self._y[:12]
        self._y_q = self._y[12 : 12 + n_dof]
        self._y_qvel = self._y[12 + n_dof : 12 + 2 * n_dof]
        self._stack = np.zeros((12 + 2 * n_dof + 1, n_dof))
        self._stack_jac = self._stack[:12]
        #: (2, 6, 14) view of the controller's Jacobian rows: a caller that writes the
        #: Jacobian here (and passes this array to :meth:`compute`) saves a copy.
        self.jacobian_buffer = self._stack_jac.reshape(2, 6, n_dof)
        #: (14,) view where a caller may write the measured ``qdot`` (and pass it).
        self.qvel_buffer = self._y_qvel
        #: (14,) view where a caller may write the measured ``q`` (and pass it).
        self.q_buffer = self._y_q
        self._null_map_t = self._stack[12 : 12 + 2 * n_dof]
        self._null_offset = self._stack[-1]
        self._tau_raw = np.zeros(n_dof)
        self._tau = np.zeros(n_dof)
        self._minors = np.zeros((2, _ARM_DOF, 6, 6))
        self._dets = np.zeros((2, _ARM_DOF))
        self._null_rows = np.zeros((2, n_dof))
        if self._fast_null:
            # view of the diagonal blocks: row h, columns 7h..7h+6
            self._null = np.lib.stride_tricks.as_strided(
                self._null_rows,
                shape=(2, _ARM_DOF),
                strides=(self._null_rows.strides[0] + _ARM_DOF * 8, 8),
            )
        self._rows_sq = np.zeros((2, n_dof))
        self._ones = np.ones((n_dof, 1))
        self._norm = np.zeros((2, 1))
        self._scaled_rows = np.zeros((2, n_dof))
        self._proj = np.zeros((n_dof, n_dof))
        self._neg_dn = -gains.nullspace_damping
        self._neg_kd = np.array([self._neg_kn, self._neg_dn]).reshape(2, 1, 1)
        self._null_map_pair = self._null_map_t.reshape(2, n_dof, n_dof)
        self._null_age = 0
        self._update_gain_matrix()
        self._output = ControlOutput(
            tau=self._tau,
            tau_unclipped=self._tau_raw,
            wrench=self._wrench.reshape(2, 6),
            position_error=self._e_pos,
            velocity=self._v.reshape(2, 6),
            torque_limits=self._limits,
        )

    @property
    def output(self) -> ControlOutput:
        """The output of the last :meth:`compute` (the controller's buffers)."""
        return self._output

    def set_hand_stiffness_scale(self, left: float, right: float) -> None:
        """Scale each hand's task stiffness (1: nominal, 0: compliant); damping is kept."""
        for value in (left, right):
            if not (np.isfinite(value) and value >= 0):
                raise ConfigurationError(f"stiffness scale must be finite and >= 0, got {value}")
        self._k[:6] = self._k_hand * left
        self._k[6:] = self._k_hand * right
        self._dff[:6] = self._d[:6] if left > 0 else 0.0
        self._dff[6:] = self._d[6:] if right > 0 else 0.0
        self._update_gain_matrix()

    def _update_gain_matrix(self) -> None:
        g = self._gain_matrix
        diag = np.arange(12)
        g[diag, _ERROR_COLUMNS] = self._k
        g[diag, 12 + diag] = -self._d
        g[diag, 24 + diag] = self._dff

    def _general_projector(self, jacobian: np.ndarray) -> None:
        """``P`` = block-diagonal ``I - J_h^+ J_h`` of each arm (SVD pseudo-inverse; singular
        values below 1e-6 of the largest count as zero, so the projector stays bounded)."""
        proj = self._proj
        proj.fill(0.0)
        n_l = self.arm_sizes[0]
        jac = jacobian.reshape(12, self.n_dof)
        for rows, cols in ((slice(0, 6), slice(0, n_l)), (slice(6, 12), slice(n_l, self.n_dof))):
            j = jac[rows, cols]
            proj[cols, cols] = np.eye(j.shape[1]) - np.linalg.pinv(j, rcond=1e-6) @ j

    def _update_null_map(self, jacobian: np.ndarray) -> None:
        """Null vectors of both arms (signed 6x6 minors, written into the diagonal blocks of
        the (2, n) rows) and the posture map ``[-K_n P, -D_n P]``, offset ``K_n P q_n``."""
        n_dof = self.n_dof
        if not self._fast_null:
            self._general_projector(jacobian)
            proj = self._proj
            np.multiply(proj, self._neg_kn, out=self._null_map_t[:n_dof])
            np.multiply(proj, self._neg_dn, out=self._null_map_t[n_dof:])
            _dot(proj, self._kn_posture, out=self._null_offset)
            return
        rows = self._null_rows
        minors = self._minors
        jacobian.take(self._minor_index, out=minors)
        if _DET is not None:
            _DET(minors, signature="d->d", out=self._dets)
            np.multiply(self._dets, self._minor_signs, out=self._null)
        else:  # pragma: no cover
            np.multiply(np.linalg.det(minors), self._minor_signs, out=self._null)
        np.multiply(rows, rows, out=self._rows_sq)
        norm = self._norm
        _dot(self._rows_sq, self._ones, out=norm)
        norm += _NULL_EPS
        np.divide(rows, norm, out=self._scaled_rows)
        # P = sum_h n_h n_h^T / |n_h|^2 (14, 14), symmetric: the map's transposed rows are
        # -K_n P and -D_n P
        proj = self._proj
        _dot(rows.T, self._scaled_rows, out=proj)
        # -K_n P and -D_n P in one product: (2, 1, 1) gains times P, element by element
        np.multiply(proj, self._neg_kd, out=self._null_map_pair)
        _dot(proj, self._kn_posture, out=self._null_offset)

    def compute(
        self,
        jacobian: np.ndarray,
        position: np.ndarray,
        rotation: np.ndarray,
        target_position: np.ndarray,
        target_rotation: np.ndarray,
        q: np.ndarray,
        qvel: np.ndarray,
        bias: np.ndarray,
        target_velocity: np.ndarray | None = None,
    ) -> ControlOutput:
        """Torques for one step.

        ``jacobian`` (2, 6, n) C-contiguous; ``position`` / ``target_position`` (2, 3) [m];
        ``rotation`` / ``target_rotation`` (2, 3, 3); ``q`` [rad], ``qvel`` [rad/s] and
        ``bias`` [Nm] (n,); ``target_velocity`` (2, 6) C-contiguous target twists (v [m/s],
        omega [rad/s]) or ``None`` (at rest); all in task-frame axes and arm-joint order.
        """
        jac = self._stack_jac
        if jacobian is not self.jacobian_buffer:
            _copyto(jac, jacobian.reshape(12, self.n_dof))
        if qvel is not self._y_qvel:
            _copyto(self._y_qvel, qvel)
        if q is not self._y_q:
            _copyto(self._y_q, q)
        # task velocity, errors and target twist in z = (e_pos, e_rot, v, v_d)
        _dot(jac, self._y_qvel, self._v)
        _subtract(target_position, position, self._e_pos)
        prod = self._rot_products
        views = self._rotation_views
        if views is None or views[0] is not target_rotation or views[1] is not rotation:
            # broadcast views, made once for a caller that passes the same buffers
            views = (
                target_rotation,
                rotation,
                target_rotation[:, :, :, None, None],
                rotation[:, None, None],
            )
            self._rotation_views = views
        _multiply(views[2], views[3], prod)
        _dot(self._rot_products_flat, _VEE_BILINEAR, self._e_rot)
        if target_velocity is not None:
            if target_velocity is not self._vd_rows:
                _copyto(self._vd_rows, target_velocity)
            self._z_has_velocity = True
        elif self._z_has_velocity:
            self._vd[:] = 0.0
            self._z_has_velocity = False
        # task wrench K e + D (v_d - v) (D_ff = 0 for a compliant hand), written into y
        _dot(self._gain_matrix, self._z, self._wrench)
        # null-space posture torque P (K_n (q_n - q) - D_n qdot), P = sum_h n_h n_h^T / |n_h|^2,
        # kept between null-vector updates as the map [-K_n P, -D_n P] and K_n P q_n; one
        # product gives J^T wrench plus the posture torque
        if self._null_age == 0:
            self._update_null_map(jac)
        self._null_age = (self._null_age + 1) % NULL_VECTOR_UPDATE_STEPS
        tau = self._tau_raw
        _dot(self._y, self._stack, tau)
        _add(tau, bias, tau)
        # one ufunc: max(min(tau, limit), -limit) element by element, as two calls would
        _clip(tau, self._neg_limits, self._limits, self._tau)
        return self._output


def impedance_torques(
    gains: ImpedanceGains,
    posture: np.ndarray,
    torque_limits: np.ndarray,
    arm_sizes: tuple[int, int],
    jacobian: np.ndarray,
    position: np.ndarray,
    rotation: np.ndarray,
    target_position: np.ndarray,
    target_rotation: np.ndarray,
    q: np.ndarray,
    qvel: np.ndarray,
    bias: np.ndarray,
    target_velocity: np.ndarray | None = None,
) -> ControlOutput:
    """Pure form of :meth:`ImpedanceController.compute`: fresh arrays, nothing kept."""
    ctrl = ImpedanceController(gains, posture, torque_limits, arm_sizes)
    out = ctrl.compute(
        np.ascontiguousarray(jacobian, dtype=float),
        np.asarray(position, dtype=float),
        np.asarray(rotation, dtype=float),
        np.asarray(target_position, dtype=float),
        np.asarray(target_rotation, dtype=float),
        np.asarray(q, dtype=float),
        np.asarray(qvel, dtype=float),
        np.asarray(bias, dtype=float),
        None
        if target_velocity is None
        else np.ascontiguousarray(target_velocity, dtype=float).reshape(2, 6),
    )
    return ControlOutput(
        tau=out.tau.copy(),
        tau_unclipped=out.tau_unclipped.copy(),
        wrench=out.wrench.copy(),
        position_error=out.position_error.copy(),
        velocity=out.velocity.copy(),
        torque_limits=out.torque_limits.copy(),
    )
