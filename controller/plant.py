"""The plant interface: what a robot, simulated or real, offers the controller.

The control loop (:class:`controller.loop.ControlLoop`, which runs
:class:`controller.task_controller.TaskController`) needs, once per control period, the
measured state and the kinematics at that state, and hands back joint torques. A
:class:`Plant` provides exactly that, in three calls per period:

1. :meth:`Plant.sense` fills a :class:`SensedState` (time, measured TCP poses, joint angles
   and velocities, the TCP Jacobians and the bias torques holding the arms);
2. :meth:`Plant.apply` sets the joint torques [Nm];
3. :meth:`Plant.step` lets one control period pass (integrates physics, or waits for the
   next cycle of a real robot).

Besides these the loop reads :attr:`Plant.time` at the start of each period, asks
:meth:`Plant.health` every :data:`controller.loop.HEALTH_EVERY_STEPS` periods (and once at
the end of a completed run) whether the state is still physical, and calls
:meth:`Plant.tcp_poses` once before the first period (the poses held until the first
targets are computed). Further capabilities are optional, looked up once when a loop is
built:

* :class:`GraspingPlant`: :meth:`~GraspingPlant.hold` and :meth:`~GraspingPlant.release`,
  called when a hand enters or leaves a run of segments that hold an object (close or open
  a gripper; weld an object in simulation); ``hold`` may answer that the hand is not at
  the object (:class:`controller.loop.GraspMiss`: the run stalls);
* :class:`DropWatchingPlant`: :meth:`~DropWatchingPlant.dropped`, whether an object has
  fallen (:class:`controller.loop.Drop`: the run ends ``dropped``), the one hook called
  every period, and only for a task whose segments hold objects;
* :class:`StallExplainingPlant`: :meth:`~StallExplainingPlant.explain_stall`, the likely
  cause of a stall in words (contacts, joint limits), called once when the loop stops a
  stalled run.

``sim.plant.MujocoPlant`` implements all of it on MuJoCo (kinematics come from MuJoCo's own
computation of the current state); :class:`controller.pinocchio_plant.PinocchioPlant` is a
rigid-body plant without contacts or objects. A real robot's plant would read its encoders
and fill the kinematics from :class:`controller.robot_model.ArmModel` (Pinocchio), which is
why the state carries the kinematics as plain arrays: no simulator type crosses this
boundary (docs/real-robot.md).

Examples
--------
>>> s = SensedState.zeros(14)
>>> s.jacobian.shape, s.q.shape, s.tcp_rotation.shape
((2, 6, 14), (14,), (2, 3, 3))
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

if TYPE_CHECKING:
    from controller.loop import Drop, GraspMiss, HoldEvent

__all__ = ["DropWatchingPlant", "GraspingPlant", "Plant", "SensedState", "StallExplainingPlant"]


@dataclass(eq=False)
class SensedState:
    """One period's measurement, in task-frame axes and arm-joint order. Mutable on
    purpose: its arrays are buffers a plant overwrites each period (no allocation).

    * ``time`` [s]
    * ``tcp_position`` (2, 3) [m], ``tcp_rotation`` (2, 3, 3): measured TCP poses (left, right)
    * ``q`` (n,) [rad], ``qvel`` (n,) [rad/s]: arm joint angles and velocities
    * ``jacobian`` (2, 6, n): world-aligned TCP Jacobians (rows v [m/s], omega [rad/s])
    * ``bias`` (n,) [Nm]: torques that hold the arms against gravity (and Coriolis forces)
    * ``grasp_wrench`` (2, 6): the wrench each hand's grasp exerts on the object it holds
      (force [N], then moment [Nm] about the object's centre of mass, world axes), what a
      wrist force-torque sensor measures, moved to the object; zeros for a hand that holds
      nothing (and on a plant that cannot measure it)
    """

    time: float
    tcp_position: np.ndarray
    tcp_rotation: np.ndarray
    q: np.ndarray
    qvel: np.ndarray
    jacobian: np.ndarray
    bias: np.ndarray
    grasp_wrench: np.ndarray = field(default_factory=lambda: np.zeros((2, 6)))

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
    """A two-armed robot under torque control: :meth:`sense`, :meth:`apply` and
    :meth:`step` once per period, in that order (module docs)."""

    @property
    def time(self) -> float:
        """Time [s] of the state the next :meth:`sense` reads (the run starts at 0; it
        advances by one control period per :meth:`step`)."""
        ...

    def sense(self) -> SensedState:
        """The measured state at :attr:`time`, with its kinematics. The returned object may
        be the same buffer every period (filled in place)."""
        ...

    def apply(self, tau: np.ndarray) -> None:
        """Set the arm joint torques [Nm] (arm-joint order) for the coming period. ``tau``
        is the controller's buffer: copy it, do not keep it."""
        ...

    def step(self) -> None:
        """Let one control period pass (integrate, or wait for the next cycle)."""
        ...

    def tcp_poses(self) -> np.ndarray:
        """(2, 4, 4) TCP poses (left, right) of the current state, task frame, positions
        [m]: without measurement noise where the plant can tell. Called once, before the
        first period."""
        ...

    def health(self) -> str | None:
        """``None`` while the state is physical; otherwise what is wrong, in one sentence
        (the run stops as ``diverged``). Called every few periods: keep it to microseconds."""
        ...


@runtime_checkable
class GraspingPlant(Protocol):
    """A plant that can grasp objects (optional, module docs). Each hook is called between
    :meth:`Plant.apply` and :meth:`Plant.step` of the period where a hand enters or leaves
    a run of segments holding an object; releases come before grasps, left before right."""

    def hold(self, event: HoldEvent) -> GraspMiss | None:
        """Grasp ``event.object`` with hand ``event.hand_index`` (0 left, 1 right) now;
        ``None`` when the grasp is made, else why the hand cannot take the object (it is not
        at its grasp point: the loop ends the run ``stalled``)."""
        ...

    def release(self, event: HoldEvent) -> None:
        """Let go of ``event.object`` with hand ``event.hand_index`` now."""
        ...


@runtime_checkable
class StallExplainingPlant(Protocol):
    """A plant that can say why a hand stopped progressing (optional, module docs)."""

    def explain_stall(self, hand_index: int, targets: np.ndarray) -> str | None:
        """The likely cause, in one sentence, of a stall of hand ``hand_index`` (0 left,
        1 right) whose (2, 4, 4) current targets are ``targets`` [m]; ``None``: no idea
        (the loop then gives a generic cause)."""
        ...


@runtime_checkable
class DropWatchingPlant(Protocol):
    """A plant that can tell when an object has fallen (optional, module docs)."""

    def dropped(self) -> Drop | None:
        """The first object that has fallen (a grasp slipped, or a released object fell
        off what it was put on), or ``None``; called after every :meth:`Plant.step` of a
        task that holds objects, so keep it to an attribute read."""
        ...
