"""Internal-force regulation of an object held in both hands (cooperative manipulation).

While both hands hold one object the pair and the object form one closed chain. In the
symmetric formulation of cooperative manipulation its motion splits into the *absolute*
motion (the object's, where the pair goes) and the *relative* motion (one hand against the
other, which the grasps forbid), and the grasps' wrenches ``w_L``, ``w_R`` (what each hand
exerts on the object, :attr:`controller.plant.SensedState.grasp_wrench`) split into

* the **net** wrench ``w_L + w_R``, which carries and accelerates the object, and
* the **internal** wrench ``(w_L - w_R) / 2``, which cancels between the hands: it squeezes,
  stretches or shears the object without moving it. Its force part is ``f_int``.

**Why the impedance alone crushes what it holds.** Each hand's impedance resists a
displacement of its own target, so a push ``F`` on one hand of a rigidly coupled pair is
resisted by both: with equal stiffness each hand takes ``F / 2``, the unpushed one through
the object, which therefore carries ``f_int = F / 2`` (50 N for a 100 N push: more than a
rolling pin's 40 N). Where the unpushed hand leads and the pushed one follows its measured
pose (a ``sym`` leader or an ``asym`` dominant hand), the leader resists all of it:
``f_int = F``. And a relative target that differs from the relative pose the grasp made (the
demonstration, not the grasp) becomes a constant squeeze ``K * error``.

**The law.** The impedance stays as it is on the absolute motion; the task controller takes
the relative target from the grasp as made; and this law adds one force ``u`` [N] with
opposite signs to the two hands' task forces (``+u`` on the left TCP, ``-u`` on the right),
which moves nothing (it cancels in the net force) and changes only the internal force:

    a     = (p_R - p_L) / |p_R - p_L|          the grasp axis, left grasp to right one
    f_sq  = s a                                the squeeze setpoint, s = HeldObject.squeeze
    e     = f_sq - f_int                        f_int = (w_L - w_R)[:3] / 2
    I    <- clip(I + k_i dt e, u_max)           integral, clipped (no wind-up)
    u     = clip(k_p e + I, u_max)              clipped to |u| <= u_max
    tau  += J_L,v^T u - J_R,v^T u               on the torques, before their limits

Statics of a rigid pair (the weld barely gives): the hands' own forces ``f_L``, ``f_R``
reach the object as ``w_L = F_L + f_L``, ``w_R = F_R + f_R`` with the pushes ``F_h``, so
``f_int = (F_L - F_R) / 2 + (f_L^imp - f_R^imp) / 2 + u``. The proportional term alone
divides the push's share by ``1 + k_p``; the integral drives the error to zero within about
``(1 + k_p) / k_i`` seconds: in steady state ``u = f_sq - (F_L - F_R) / 2 - (f_L^imp -
f_R^imp) / 2``, i.e. the pushed hand resists its own push and the object keeps its squeeze.
The law is compliant on the relative motion (a force loop, no stiffness against the weld)
and leaves the absolute impedance alone (``u`` cancels in the net force).

Gains (:class:`InternalForceGains`) and why. Through a stiff grasp the internal force
answers the law's force almost at once: in MuJoCo the weld (``sim.scene.GRASP_SOLREF``,
10 ms, critically damped) is a constraint solved each step, and the measured ``f_int`` of
the next period moves by ``g u`` with ``g`` about 0.8-1 (the rest goes into the hands'
springs). With one period of delay the loop is then a discrete one, ``f(n+1) = g u(n) +
d(n)``, and its poles solve ``z^2 + (a + b - 1) z - b = 0`` with ``a = g k_i dt``, ``b = g
k_p``: stable for ``a + 2 b < 2``. A proportional gain above ``1 / g`` oscillates at the
Nyquist frequency (``k_p = 2`` did, slipping the pin in 12 ms), so the law is mainly
integral: ``k_i = 300 /s``, ``k_p = 0.1`` give ``a = 0.27``, ``b = 0.09`` at ``g = 0.9``,
poles 0.76 and -0.12, a time constant of about 4 ms, and a gain margin of 4 in ``g``. A
push's share of the load therefore leaves the object within some 10 ms, before the slip
detector's 5 ms above ``max_force`` can add up for pushes of 100 N. ``u_max = 150 N`` bounds
what the law asks of an arm (more than any bundled push; the torque limits clip the rest).
The law runs only while both grasps measure a load
(:class:`~controller.task_controller.TaskController`), so a slipped hand is not driven
against nothing.

Examples
--------
A push of 40 N along +x on the left hand of a rigid pair squeezing 2 N along -y (left hand
at y = +0.2): the integral settles at the force that takes the push off the object.

>>> import numpy as np
>>> law = InternalForceLaw(InternalForceGains(), 14, 0.001)
>>> p = np.array([[0.4, 0.2, 0.0], [0.4, -0.2, 0.0]])
>>> u = np.zeros(3)
>>> for _ in range(2000):
...     f_int = np.array([20.0, -0.0, 0.0]) + u      # rigid pair: F / 2 + u
...     w = np.zeros((2, 6)); w[0, :3] = f_int; w[1, :3] = -f_int
...     u = law.update(w, p, 2.0).copy()
>>> np.round(internal_force(w), 3).tolist()
[0.0, -2.0, 0.0]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from controller.gains import check_gain
from spatial_graph.errors import ConfigurationError

__all__ = [
    "FORCE_GAIN_UNITS",
    "InternalForceGains",
    "InternalForceLaw",
    "grasp_axis",
    "internal_force",
]

#: The unit of each field of :class:`InternalForceGains`, in field order.
FORCE_GAIN_UNITS: dict[str, str] = {
    "proportional": "-",
    "integral": "1/s",
    "limit_n": "N",
}


@dataclass(frozen=True)
class InternalForceGains:
    """Gains of the internal-force law (module docs), all finite and >= 0.

    * ``proportional`` [-]: ``k_p``, force error to force
    * ``integral`` [1/s]: ``k_i``, force error to the rate of force
    * ``limit_n`` [N]: ``u_max``, the largest force the law adds to a hand

    >>> InternalForceGains(integral=-1.0)
    Traceback (most recent call last):
    ...
    controller.gains.GainsError: integral [1/s] must be finite and >= 0, got -1.0
    """

    proportional: float = 0.1
    integral: float = 300.0
    limit_n: float = 150.0

    def __post_init__(self) -> None:
        for name, unit in FORCE_GAIN_UNITS.items():
            object.__setattr__(self, name, check_gain(name, unit, getattr(self, name)))


def internal_force(grasp_wrench: np.ndarray) -> np.ndarray:
    """``f_int = (w_L - w_R)[:3] / 2`` [N] of the (2, 6) grasp wrenches (force part).

    >>> internal_force(np.array([[0, 3.0, 0, 0, 0, 0], [0, -1.0, 0, 0, 0, 0]])).tolist()
    [0.0, 2.0, 0.0]
    """
    w = np.asarray(grasp_wrench, dtype=float).reshape(2, 6)
    return 0.5 * (w[0, :3] - w[1, :3])


def grasp_axis(tcp_position: np.ndarray) -> np.ndarray:
    """The unit vector from the left TCP to the right one, (2, 3) positions [m]; zeros when
    they (nearly) coincide.

    >>> grasp_axis(np.array([[0.4, 0.2, 0.0], [0.4, -0.2, 0.0]])).tolist()
    [0.0, -1.0, 0.0]
    """
    p = np.asarray(tcp_position, dtype=float).reshape(2, 3)
    d = p[1] - p[0]
    n = math.sqrt(float(d @ d))
    return d / n if n > 1e-6 else np.zeros(3)


def _clipped(x: float, y: float, z: float, limit: float) -> tuple[float, float, float]:
    """``(x, y, z)`` scaled to norm at most ``limit``."""
    n = math.sqrt(x * x + y * y + z * z)
    if n > limit:
        c = limit / n
        return x * c, y * c, z * c
    return x, y, z


class InternalForceLaw:
    """The PI law on the internal force of an object in two grasps (module docs).

    ``gains`` the :class:`InternalForceGains`, ``n_dof`` the arm joints (the Jacobians'
    columns), ``dt`` [s] the control period. :meth:`reset` at each new two-handed hold;
    :meth:`update` once per period with the measured grasp wrenches; :meth:`torques` maps
    the last ``u`` to joint torques.
    """

    def __init__(self, gains: InternalForceGains, n_dof: int, dt: float) -> None:
        if not (math.isfinite(dt) and dt > 0):
            raise ConfigurationError(f"control period dt must be finite and > 0 [s], got {dt}")
        self.gains = gains
        self.dt = float(dt)
        self._n = int(n_dof)
        self._integral = np.zeros(3)
        self._u = np.zeros(3)
        self._wrench = np.zeros(12)
        self._tau = np.zeros(self._n)
        self.error = np.zeros(3)
        """The last force error ``f_sq - f_int`` [N]."""

    @property
    def u(self) -> np.ndarray:
        """The last force [N] added to the left hand (and subtracted from the right)."""
        return self._u

    def reset(self) -> None:
        """Forget the integral (a new hold starts from the grasp's own load)."""
        self._integral.fill(0.0)
        self._u.fill(0.0)
        self.error.fill(0.0)

    def update(
        self, grasp_wrench: np.ndarray, tcp_position: np.ndarray, squeeze: float
    ) -> np.ndarray:
        """One period: the force ``u`` [N] (world axes) for the measured (2, 6) grasp
        wrenches, the (2, 3) TCP positions [m] and the squeeze setpoint [N]. Returns the
        law's own buffer."""
        # on plain floats: a handful of numpy calls on 3-vectors cost more than the law
        g = self.gains
        (a0, a1, a2, _, _, _), (b0, b1, b2, _, _, _) = grasp_wrench.tolist()
        (l0, l1, l2), (r0, r1, r2) = tcp_position.tolist()
        d0, d1, d2 = r0 - l0, r1 - l1, r2 - l2
        n = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        k = squeeze / n if n > 1e-6 else 0.0
        e0 = k * d0 - 0.5 * (a0 - b0)
        e1 = k * d1 - 0.5 * (a1 - b1)
        e2 = k * d2 - 0.5 * (a2 - b2)
        i0, i1, i2 = self._integral.tolist()
        ki = g.integral * self.dt
        i0, i1, i2 = _clipped(i0 + ki * e0, i1 + ki * e1, i2 + ki * e2, g.limit_n)
        self._integral[:] = (i0, i1, i2)
        kp = g.proportional
        self.error[:] = (e0, e1, e2)
        self._u[:] = _clipped(kp * e0 + i0, kp * e1 + i1, kp * e2 + i2, g.limit_n)
        return self._u

    def torques(self, jacobian: np.ndarray) -> np.ndarray:
        """Joint torques [Nm] of ``+u`` at the left TCP and ``-u`` at the right one, for the
        (2, 6, n) TCP Jacobians. Returns the law's own buffer."""
        w = self._wrench
        w[0:3] = self._u
        np.negative(self._u, out=w[6:9])
        return np.dot(w, jacobian.reshape(12, self._n), out=self._tau)
