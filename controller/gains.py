"""Validated, frozen gains of the task-space impedance law (:mod:`controller.impedance`).

Why the defaults are what they are (measured with ``sim.robot_loop`` holding the nominal
posture, 100 N in -z on a wrist body for 2 s; ``tests/test_impedance.py`` checks it):

* **Translational stiffness 2500 N/m.** The reference experiment pushes the left wrist with
  100 N for 4 s; the paper's ARMAR-6 hand yields 38-50 mm. Measured at the nominal posture
  (0.40, +-0.22, 0.10): 40.0 mm on either hand (= F/K), no torque saturated, no contact,
  back to within 0.02 mm 0.7 s after release; 20 N give 8.0 mm. Elsewhere in the bundled
  workspace: (0.50, +-0.25, 0.20) 40.0 mm; with the hands low, (0.45, +-0.22, 0.0) and
  (0.35, +-0.20, 0.0), 38.4-39.6 mm, and there the wrist pitch (arm_*_7, which the identity
  hand orientation already puts at -0.33 rad) reaches -0.64 rad, where the coarse FT-sensor
  mesh touches the forearm just inside the joint's +-0.70 rad range: the real wrist's range
  end, so that contact is kept. Unperturbed hold error is about 0.03 mm (measurement noise).
* **Rotational stiffness 200 Nm/rad.** The push acts at the wrist body's centre of mass,
  0.17 m behind the TCP: a 17 Nm moment about the TCP. At 60 Nm/rad the hand pitched by 16
  degrees and the wrist pitch came within 0.10 rad of its stop; at 200 Nm/rad it pitches
  4.8 degrees and keeps 0.48 rad (the closest joint is then the elbow, 0.40 rad).
* **Damping** close to critical: 170 Ns/m for the hand's effective mass (about 3 kg),
  5 Nms/rad for the hand's rotational inertia (about 0.03 kg m^2); both are integrated
  explicitly at 1 kHz, well inside the stability bound ``D dt / m < 2``.
* **Null-space posture** 10 Nm/rad, 1 Nms/rad towards the nominal posture, projected into
  each arm's one-dimensional null space (elbow swivel); 40 or 100 Nm/rad change none of the
  numbers above (the push has no null-space component: the wrist body is rigid with the TCP).
* **Torque limits** (:data:`TORQUE_LIMITS`). TALOS's URDF efforts (44.6, 22.3, 17.9, 17.9,
  3.0, 6.6, 6.6 Nm for joints 1..7, :data:`URDF_EFFORT_LIMITS`) cannot resist 100 N at the
  wrist: holding the push at the nominal posture takes about 38 Nm at the elbow (joint 4),
  4 Nm at joint 5 and 7 Nm at joint 7. ARMAR-6, the paper's robot, has far stronger arms. We
  therefore simulate a stronger TALOS: shoulder and elbow 120/120/60/60 Nm, wrist 20 Nm;
  under the push the largest use is 63 % (elbow) and 36 % (joint 7). The simulation's motors
  *and* the joints' actuator force ranges use the same limits (``sim.robot``): the URDF
  efforts used to arrive in MuJoCo as joint ``actfrcrange`` and capped the elbow at 17.9 Nm
  whatever the motors allowed, which is why a 100 N push once collapsed the arm into the
  shoulder stop (150-350 mm) even with "200 Nm" limits.

Examples
--------
>>> g = ImpedanceGains()
>>> g.translational_stiffness
2500.0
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

    translational_stiffness: float = 2500.0
    rotational_stiffness: float = 200.0
    translational_damping: float = 170.0
    rotational_damping: float = 5.0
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
