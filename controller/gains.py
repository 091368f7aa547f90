"""Validated, frozen gains of the task-space impedance law (:mod:`controller.impedance`).

Why the defaults are what they are (measured with ``sim.robot_loop`` on the nominal
posture, see ``tests/test_impedance.py`` and the module docstring of ``sim.robot_loop``):

* **Translational stiffness 2000 N/m.** The reference experiment pushes the left wrist with
  100 N for 4 s; the paper's ARMAR-6 hand yields 38-50 mm; 100 N / 2000 N/m = 50 mm at the
  TCP in the linear regime. Measured: a 20 N push displaces the TCP by 10.0 mm (= F/K).
  **Open:** a 100 N push (even 50 N) on the wrist is not held at the nominal posture: the
  shoulder abduction (arm_*_2, range [0, 2.88] rad) is driven into its stop and the wrist
  pitch (arm_*_7, +-0.70 rad) into its limit, and the TCP then settles 150-350 mm away
  (also with 200 Nm limits, so it is not torque saturation alone). Unperturbed, hold
  error is about 0.03 mm (the measurement noise).
* **Rotational stiffness 60 Nm/rad**, soft enough that the 7 Nm wrist can follow it, stiff
  enough to keep the hand orientation within a few degrees under the push.
* **Damping** close to critical for the hand's effective mass (about 3 kg) and the wrist's
  rotational inertia; both are integrated explicitly at 1 kHz, well inside the stability
  bound ``D dt / m < 2``.
* **Null-space posture** 10 Nm/rad, 1 Nms/rad towards the nominal posture, projected into
  each arm's one-dimensional null space (elbow swivel).
* **Torque limits** (:data:`TORQUE_LIMITS`). TALOS's URDF efforts (44.6, 22.3, 17.9, 17.9,
  3.0, 6.6, 6.6 Nm for joints 1..7, :data:`URDF_EFFORT_LIMITS`) cannot resist 100 N at the
  wrist: the elbow needs about 26 Nm for the push alone with the forearm horizontal, and a
  prototype with these limits saturated several joints and yielded about 0.2 m. ARMAR-6, the
  paper's robot, has far stronger arms. We therefore simulate a stronger TALOS: shoulder and
  elbow 120/120/60/60 Nm, wrist 20 Nm (see the open point above: they do not yet make the
  100 N case work). The simulation's motors use the same limits (``sim.robot``).

Examples
--------
>>> g = ImpedanceGains()
>>> g.translational_stiffness
2000.0
>>> ImpedanceGains(translational_stiffness=-1.0)
Traceback (most recent call last):
...
controller.gains.GainsError: translational_stiffness [N/m] must be finite and >= 0, got -1.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from spatial_graph.errors import ErrorCode, TaskError

__all__ = ["GainsError", "ImpedanceGains", "TORQUE_LIMITS", "URDF_EFFORT_LIMITS"]

URDF_EFFORT_LIMITS: tuple[float, ...] = (44.64, 22.32, 17.86, 17.86, 3.0, 6.6, 6.6) * 2
"""TALOS's URDF effort limits [Nm], arm-joint order (left 1..7, right 1..7)."""

TORQUE_LIMITS: tuple[float, ...] = (120.0, 120.0, 60.0, 60.0, 20.0, 20.0, 20.0) * 2
"""Torque limits [Nm] of the simulated arms and of the controller, arm-joint order."""


class GainsError(TaskError):
    """An impedance parameter is out of range; the message names the field and its unit."""

    def __init__(self, message: str) -> None:
        super().__init__(ErrorCode.NUMERIC, message)


def _check_non_negative(name: str, unit: str, value: float) -> None:
    if not isinstance(value, int | float) or isinstance(value, bool):
        raise GainsError(f"{name} [{unit}] must be a number, got {value!r}")
    if not math.isfinite(value) or value < 0:
        raise GainsError(f"{name} [{unit}] must be finite and >= 0, got {value!r}")


@dataclass(frozen=True)
class ImpedanceGains:
    """Gains of ``tau = J^T (K e - D v) + bias + N^T (K_n (q_n - q) - D_n qdot)``, equal for both
    hands and isotropic in each block.

    Fields (all finite, >= 0):

    * ``translational_stiffness`` [N/m]
    * ``rotational_stiffness`` [Nm/rad]
    * ``translational_damping`` [Ns/m]
    * ``rotational_damping`` [Nms/rad]
    * ``nullspace_stiffness`` [Nm/rad], pull towards the null-space posture
    * ``nullspace_damping`` [Nms/rad]
    * ``torque_limits`` [Nm], 14 values > 0 in arm-joint order; torques are clipped to them
    """

    translational_stiffness: float = 2000.0
    rotational_stiffness: float = 60.0
    translational_damping: float = 150.0
    rotational_damping: float = 2.0
    nullspace_stiffness: float = 10.0
    nullspace_damping: float = 1.0
    torque_limits: tuple[float, ...] = field(default=TORQUE_LIMITS)

    def __post_init__(self) -> None:
        units = {
            "translational_stiffness": "N/m",
            "rotational_stiffness": "Nm/rad",
            "translational_damping": "Ns/m",
            "rotational_damping": "Nms/rad",
            "nullspace_stiffness": "Nm/rad",
            "nullspace_damping": "Nms/rad",
        }
        for name, unit in units.items():
            value = getattr(self, name)
            _check_non_negative(name, unit, value)
            object.__setattr__(self, name, float(value))
        try:
            limits = tuple(float(v) for v in self.torque_limits)
        except (TypeError, ValueError):
            raise GainsError(
                f"torque_limits [Nm] must be 14 numbers, got {self.torque_limits!r}"
            ) from None
        if len(limits) != 14:
            raise GainsError(f"torque_limits [Nm] must have 14 values, got {len(limits)}")
        bad = [v for v in limits if not (math.isfinite(v) and v > 0)]
        if bad:
            raise GainsError(f"torque_limits [Nm] must be finite and > 0, got {bad}")
        object.__setattr__(self, "torque_limits", limits)
