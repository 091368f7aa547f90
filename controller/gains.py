"""Validated, frozen gains of the task-space impedance law (:mod:`controller.impedance`).

Why the defaults are what they are (measured on TALOS with ``sim.robot_loop`` holding the nominal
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

**Plausible ranges** (:data:`GAIN_RANGES`): every gain must be positive and within what a
real arm's task-space impedance can have. A gain of zero leaves a hand limp (a run then
"completes" with the hands barely moving), and an absurd one (1e300 N/m) makes the first
torque saturate and the run stall with a misleading cause, so both are refused where the
gains are made, naming the key. The ranges span the impedance controllers of real arms
(KUKA LBR iiwa and Franka Panda allow up to 5000 N/m and 300 Nm/rad; the position-stiff
wrists of a humanoid more) with a factor of ten or more to spare on either side of the
bundled profiles (TALOS 2500 N/m, G1 and PR2 1000 N/m; G1's 0.3 Nms/rad wrist damping is
the bundled value nearest a bound, 30 times above it):

=======================  ===========  ==============
gain                     unit         range
=======================  ===========  ==============
translational_stiffness  N/m          10 to 100,000
rotational_stiffness     Nm/rad       1 to 10,000
translational_damping    Ns/m         1 to 10,000
rotational_damping       Nms/rad      0.01 to 1,000
nullspace_stiffness      Nm/rad       0.01 to 1,000
nullspace_damping        Nms/rad      0.001 to 100
=======================  ===========  ==============

These are TALOS's numbers (the ``talos`` profile); another robot's profile sets its own
``gains``. Torque limits are not gains: they belong to the robot (its model, overridden by the
profile's ``limits.torque``) and reach the controller from :mod:`controller.profile`.

Examples
--------
>>> g = ImpedanceGains()
>>> g.translational_stiffness
2500.0
>>> ImpedanceGains(translational_stiffness=-1.0)
Traceback (most recent call last):
...
controller.gains.GainsError: translational_stiffness [N/m] must be finite and >= 0, got -1.0
>>> ImpedanceGains(translational_stiffness=1e300)  # doctest: +NORMALIZE_WHITESPACE
Traceback (most recent call last):
...
controller.gains.GainsError: translational_stiffness [N/m] is 1e+300, outside the
plausible range 10 to 100000 N/m of a real arm (controller.gains.GAIN_RANGES)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from spatial_graph.errors import ConfigurationError

__all__ = [
    "GAIN_RANGES",
    "GAIN_UNITS",
    "GainsError",
    "ImpedanceGains",
    "check_gain",
    "check_impedance_gain",
]

#: The unit of each field of :class:`ImpedanceGains`, in field order.
GAIN_UNITS: dict[str, str] = {
    "translational_stiffness": "N/m",
    "rotational_stiffness": "Nm/rad",
    "translational_damping": "Ns/m",
    "rotational_damping": "Nms/rad",
    "nullspace_stiffness": "Nm/rad",
    "nullspace_damping": "Nms/rad",
}

#: The plausible range (lowest, highest) of each field of :class:`ImpedanceGains`, in its
#: unit (module docs): a gain outside it is refused.
GAIN_RANGES: dict[str, tuple[float, float]] = {
    "translational_stiffness": (10.0, 1e5),
    "rotational_stiffness": (1.0, 1e4),
    "translational_damping": (1.0, 1e4),
    "rotational_damping": (0.01, 1e3),
    "nullspace_stiffness": (0.01, 1e3),
    "nullspace_damping": (0.001, 100.0),
}


class GainsError(ConfigurationError):
    """An impedance parameter is out of range; the message names the field and its unit."""


def check_gain(name: str, unit: str, value: object) -> float:
    """``value`` as a float when it is a finite number >= 0, else :class:`GainsError` naming
    ``name`` and ``unit``. The one check of every gain, whether given in code or in a robot
    profile (:class:`controller.profile.GainSettings`)."""
    if not isinstance(value, int | float) or isinstance(value, bool):
        raise GainsError(f"{name} [{unit}] must be a number, got {value!r}")
    if not math.isfinite(value) or value < 0:
        raise GainsError(f"{name} [{unit}] must be finite and >= 0, got {value!r}")
    return float(value)


def check_impedance_gain(name: str, value: object, key: str | None = None) -> float:
    """``value`` as a float when it is a valid (:func:`check_gain`) and plausible
    (:data:`GAIN_RANGES`) value of the :class:`ImpedanceGains` field ``name``, else
    :class:`GainsError` naming ``key`` (a profile's key name; default ``name``), the unit
    and the range."""
    unit = GAIN_UNITS[name]
    shown = key or name
    checked = check_gain(shown, unit, value)
    low, high = GAIN_RANGES[name]
    if not low <= checked <= high:
        raise GainsError(
            f"{shown} [{unit}] is {checked:g}, outside the plausible range {low:g} to "
            f"{high:g} {unit} of a real arm (controller.gains.GAIN_RANGES)"
        )
    return checked


@dataclass(frozen=True)
class ImpedanceGains:
    """Gains of ``tau = J^T (K e - D v) + bias + N^T (K_n (q_n - q) - D_n qdot)``, equal for both
    hands and isotropic in each block.

    Fields (all finite and within :data:`GAIN_RANGES`):

    * ``translational_stiffness`` [N/m]
    * ``rotational_stiffness`` [Nm/rad]
    * ``translational_damping`` [Ns/m]
    * ``rotational_damping`` [Nms/rad]
    * ``nullspace_stiffness`` [Nm/rad], pull towards the null-space posture
    * ``nullspace_damping`` [Nms/rad]
    """

    translational_stiffness: float = 2500.0
    rotational_stiffness: float = 200.0
    translational_damping: float = 170.0
    rotational_damping: float = 5.0
    nullspace_stiffness: float = 10.0
    nullspace_damping: float = 1.0

    def __post_init__(self) -> None:
        for name in GAIN_UNITS:
            object.__setattr__(self, name, check_impedance_gain(name, getattr(self, name)))
