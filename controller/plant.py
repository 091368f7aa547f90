"""The plant interface: what a robot, simulated or real, offers the controller.

The control loop (:class:`controller.task_controller.TaskController`) needs, once per
control period, the measured state and the kinematics at that state, and hands back joint
torques. A :class:`Plant` provides exactly that, in three calls per period:

1. :meth:`Plant.sense` fills a :class:`SensedState` (time, measured TCP poses, joint angles
   and velocities, the TCP Jacobians and the bias torques holding the arms);
2. :meth:`Plant.apply` sets the joint torques [Nm];
3. :meth:`Plant.step` lets one control period pass (integrates physics, or waits for the
   next cycle of a real robot).

``sim.plant.MujocoPlant`` implements it on MuJoCo (kinematics come from MuJoCo's own
computation of the current state). A real robot's plant would read its encoders and fill the
kinematics from :class:`controller.robot_model.ArmModel` (Pinocchio), which is why the state
carries the kinematics as plain arrays: no simulator type crosses this boundary.

Examples
--------
>>> s = SensedState.zeros(14)
>>> s.jacobian.shape, s.q.shape, s.tcp_rotation.shape
((2, 6, 14), (14,), (2, 3, 3))
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["Plant", "SensedState"]


@dataclass(eq=False)
class SensedState:
    """One period's measurement, in task-frame axes and arm-joint order. Mutable on
    purpose: its arrays are buffers a plant overwrites each period (no allocation).

    * ``time`` [s]
    * ``tcp_position`` (2, 3) [m], ``tcp_rotation`` (2, 3, 3): measured TCP poses (left, right)
    * ``q`` (n,) [rad], ``qvel`` (n,) [rad/s]: arm joint angles and velocities
    * ``jacobian`` (2, 6, n): world-aligned TCP Jacobians (rows v [m/s], omega [rad/s])
    * ``bias`` (n,) [Nm]: torques that hold the arms against gravity (and Coriolis forces)
    """

    time: float
    tcp_position: np.ndarray
    tcp_rotation: np.ndarray
    q: np.ndarray
    qvel: np.ndarray
    jacobian: np.ndarray
    bias: np.ndarray

    @classmethod
    def zeros(cls, n: int) -> SensedState:
        """A state of ``n`` arm joints with zero arrays (identity rotations)."""
        return cls(
            time=0.0,
            tcp_position=np.zeros((2, 3)),
            tcp_rotation=np.tile(np.eye(3), (2, 1, 1)),
            q=np.zeros(n),
            qvel=np.zeros(n),
            jacobian=np.zeros((2, 6, n)),
            bias=np.zeros(n),
        )


@runtime_checkable
class Plant(Protocol):
    """A two-armed robot under torque control, one call of each method per period."""

    @property
    def time(self) -> float:
        """Time [s] of the state the next :meth:`sense` reads."""
        ...

    def sense(self) -> SensedState:
        """The measured state at :attr:`time`, with its kinematics."""
        ...

    def apply(self, tau: np.ndarray) -> None:
        """Set the arm joint torques [Nm] (arm-joint order) for the coming period."""
        ...

    def step(self) -> None:
        """Let one control period pass."""
        ...
