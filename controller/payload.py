"""Gravity compensation of held objects: the payload term of the impedance law, numpy only.

A hand that holds an object has to carry its weight; without this term the weight pulls the
hand below its target until the impedance's spring makes up for it (8 N on a 1000 N/m spring
is 8 mm of error: holding would look like tracking error). The term adds, per holding hand,
the joint torques of the wrench that supports the hand's share of the object's weight:

    tau_payload = sum_h J_h^T (F_h, r_h x F_h),   F_h = -(m / k) g,   r_h = c - p_h

with ``m`` the object's mass, ``k`` the number of hands holding it now (the weight is shared
equally), ``g`` the gravity vector [m/s^2], ``c`` the object's centre of mass and ``p_h`` the
hand's TCP, both [m] in world axes. The centre of mass is fixed in the TCP frame of each
holding hand (the offset measured when the grasp was made), so a rotating hand carries it
along. For a two-hand grasp of a symmetric object the moments cancel; alone, a hand also
carries the object's moment about its TCP.

The term is profile-independent: it needs only the TCP Jacobians and poses the law already
has. The simulation attaches and detaches objects as its grasps are made, slip or are
released (:meth:`Payload.attach`, :meth:`Payload.detach`); a real robot would do the same
from its grasp state.

Examples
--------
>>> import numpy as np
>>> p = Payload(14)
>>> p.attach(0, "pin", 0.8, np.zeros(3)); p.attach(1, "pin", 0.8, np.zeros(3))
>>> J = np.zeros((2, 6, 14)); J[0, :, :6] = np.eye(6); J[1, :, 7:13] = np.eye(6)
>>> tau = p.torques(J, np.zeros((2, 3)), np.tile(np.eye(3), (2, 1, 1)))
>>> round(float(tau[2]), 3), round(float(tau[9]), 3)   # 0.4 kg * 9.81 m/s^2 up on each hand
(3.924, 3.924)
>>> p.detach(1); round(float(p.torques(J, np.zeros((2, 3)), np.tile(np.eye(3), (2, 1, 1)))[2]), 3)
7.848
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spatial_graph.errors import ConfigurationError

__all__ = ["HeldLoad", "Payload"]


@dataclass(frozen=True)
class HeldLoad:
    """What one hand holds: the object's ``name``, its whole ``mass`` [kg] and its centre of
    mass ``com_in_tcp`` [m] in the hand's TCP frame."""

    name: str
    mass: float
    com_in_tcp: tuple[float, float, float]


class Payload:
    """The held objects of both hands and their gravity-compensation torques (module docs).

    ``n_dof`` is the number of arm joints (the Jacobians' columns), ``gravity`` [m/s^2] the
    gravity vector in task-frame axes.
    """

    def __init__(self, n_dof: int, gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)):
        g = np.asarray(gravity, dtype=float)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            raise ConfigurationError(f"gravity must be 3 finite numbers [m/s^2], got {gravity!r}")
        self._gravity = g
        self._held: list[HeldLoad | None] = [None, None]
        n = int(n_dof)
        self._tau = np.zeros(n)
        # per hand: supporting force [N] (its share of the weight) and centre of mass in
        # its TCP frame [m], refreshed on attach and detach; the wrenches of both hands
        self._force = np.zeros((2, 3))
        self._com = np.zeros((2, 3))
        self._wrench = np.zeros((2, 6))
        self._r = np.zeros((2, 3))
        self._n = n

    @property
    def active(self) -> bool:
        """True while either hand holds something."""
        return self._held[0] is not None or self._held[1] is not None

    def held(self, hand_index: int) -> HeldLoad | None:
        """What hand ``hand_index`` (0 left, 1 right) holds, or ``None``."""
        return self._held[hand_index]

    def attach(self, hand_index: int, name: str, mass: float, com_in_tcp: np.ndarray) -> None:
        """Hand ``hand_index`` now holds object ``name`` of ``mass`` [kg] whose centre of
        mass is at ``com_in_tcp`` [m] in the hand's TCP frame."""
        if hand_index not in (0, 1):
            raise ConfigurationError(f"hand index must be 0 or 1, got {hand_index!r}")
        if not (math.isfinite(mass) and mass > 0):
            raise ConfigurationError(f"object {name!r}: mass must be finite and > 0 [kg]")
        c = np.asarray(com_in_tcp, dtype=float).reshape(3)
        if not np.all(np.isfinite(c)):
            raise ConfigurationError(f"object {name!r}: centre of mass must be finite")
        com = (float(c[0]), float(c[1]), float(c[2]))
        self._held[hand_index] = HeldLoad(name, float(mass), com)
        self._refresh()

    def detach(self, hand_index: int) -> None:
        """Hand ``hand_index`` no longer holds anything."""
        self._held[hand_index] = None
        self._refresh()

    def _refresh(self) -> None:
        """Each hand's share of the weight: an object held by both hands is shared."""
        held = self._held
        for h in (0, 1):
            load = held[h]
            if load is None:
                self._force[h] = 0.0
                self._com[h] = 0.0
                continue
            other = held[1 - h]
            sharing = 2 if other is not None and other.name == load.name else 1
            self._force[h] = -(load.mass / sharing) * self._gravity
            self._com[h] = load.com_in_tcp

    def torques(
        self, jacobian: np.ndarray, tcp_position: np.ndarray, tcp_rotation: np.ndarray
    ) -> np.ndarray:
        """Joint torques [Nm] (arm-joint order) supporting the held weight, for the TCP
        ``jacobian`` (2, 6, n) and poses ``tcp_position`` (2, 3) [m], ``tcp_rotation``
        (2, 3, 3) in world axes. Returns the object's own buffer (copy what you keep)."""
        # r_h = R_h c_h (centre of mass from the TCP, world axes); wrench (F_h, r_h x F_h)
        np.matmul(tcp_rotation, self._com[:, :, None], out=self._r[:, :, None])
        w = self._wrench
        w[:, :3] = self._force
        _cross_into(self._r, self._force, w[:, 3:])
        return np.dot(w.reshape(12), jacobian.reshape(12, self._n), out=self._tau)


def _cross_into(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """Row-wise cross products of two (2, 3) arrays into ``out`` (np.cross is slow on tiny
    arrays)."""
    (a0, a1, a2), (a3, a4, a5) = a.tolist()
    (b0, b1, b2), (b3, b4, b5) = b.tolist()
    out[0] = (a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0)
    out[1] = (a4 * b5 - a5 * b4, a5 * b3 - a3 * b5, a3 * b4 - a4 * b3)
