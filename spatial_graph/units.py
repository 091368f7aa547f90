"""Plausibility checks for numbers that are probably in the wrong unit (code ``units``).

Task files are in metres, radians, seconds and kilograms. A number written in millimetres,
centimetres, degrees or grams is still a valid number, so without these checks such a file
validates and then fails far away from the mistake (an inverse kinematics that does not
converge, a phase stop that never triggers). Each check returns a sentence that names the
number, the unit the file format expects and the unit that was probably meant, or None.

The limits are generous on purpose: a bimanual robot's hands work within about a metre of
its base, so :data:`MAX_POSITION_M` (3 m) flags only numbers that cannot be metres; an angle
beyond 2 pi is never needed in a pose; a guard threshold above :data:`MAX_THRESHOLD_M` (0.1 m)
would let a hand be pushed a hand's width away before its phase stops.

A quaternion is written (w, x, y, z). The same numbers in (x, y, z, w) order most often come
from a near-identity rotation, which then reads as a half turn: :func:`quat_order_finding`
flags a quaternion that turns by more than :data:`HALF_TURN_RAD` as written but by less than
:data:`SMALL_TURN_RAD` read as (x, y, z, w). To write a half turn on purpose, use ``rpy`` or
``rotation``.

Examples
--------
>>> print(position_finding((450.0, 150.0, 0.0)))  # doctest: +NORMALIZE_WHITESPACE
position [450, 150, 0] is 474 m from the origin; positions are in metres, so this looks
like millimetres ([0.45, 0.15, 0] m)
>>> position_finding((0.45, 0.15, 0.0)) is None
True
>>> print(angles_finding((45.0, 0.0, 90.0)))  # doctest: +NORMALIZE_WHITESPACE
rpy [45, 0, 90] has an angle beyond 2 pi; angles are in radians, so this looks like
degrees ([0.785, 0, 1.57] rad)
>>> print(threshold_finding("pause", 30.0))  # doctest: +NORMALIZE_WHITESPACE
threshold pause 30 m is above 0.1 m; thresholds are in metres, so this looks like
millimetres (0.03 m)
>>> print(quat_order_finding((0.0, 0.0, 0.0, 1.0)))  # doctest: +NORMALIZE_WHITESPACE
quat [0, 0, 0, 1] is read as (w, x, y, z), a turn of 180 deg; it looks like (x, y, z, w)
order, which is [1, 0, 0, 0] as (w, x, y, z)
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = [
    "MAX_POSITION_M",
    "MAX_THRESHOLD_M",
    "MAX_LENGTH_M",
    "MAX_MASS_KG",
    "MIN_MASS_KG",
    "HALF_TURN_RAD",
    "SMALL_TURN_RAD",
    "position_finding",
    "angles_finding",
    "threshold_finding",
    "length_finding",
    "mass_finding",
    "quat_order_finding",
]

#: Farthest plausible distance of a pose or table from the world origin [m].
MAX_POSITION_M = 3.0
#: Largest plausible guard threshold (pause, resume, margin) [m].
MAX_THRESHOLD_M = 0.1
#: Largest plausible object or table dimension (half-extent, radius) [m].
MAX_LENGTH_M = 3.0
#: Heaviest plausible object for two arms [kg].
MAX_MASS_KG = 100.0
#: Lightest plausible object for two hands to hold [kg]: 1 g (a sheet of paper is 5 g).
#: Lighter bodies are below what MuJoCo's contact solver can move stably (it refuses to
#: compile a scene around a body of 1e-12 kg), and a mass that small is a slip of the unit.
MIN_MASS_KG = 1e-3
#: A quaternion turning by more than this [rad] as written may be in (x, y, z, w) order.
HALF_TURN_RAD = math.radians(150.0)
#: ... if read as (x, y, z, w) it turns by less than this [rad].
SMALL_TURN_RAD = math.radians(30.0)


def _num(value: float) -> str:
    """A number as a person writes it: 3 significant digits, no trailing zeros."""
    if value == 0:
        return "0"
    return f"{value:.3g}"


def _vector(values: Sequence[float]) -> str:
    return "[" + ", ".join(_num(v) for v in values) + "]"


def _metres_guess(value: float, low: float, high: float) -> tuple[str, float] | None:
    """The smaller unit (millimetres first, then centimetres) that brings ``value`` [m]
    into the plausible range [``low``, ``high``], as (unit name, factor to metres)."""
    for name, factor in (("millimetres", 1e-3), ("centimetres", 1e-2)):
        if low <= value * factor <= high:
            return name, factor
    return None


def position_finding(position: Sequence[float]) -> str | None:
    """A sentence when ``position`` [m] lies more than :data:`MAX_POSITION_M` from the origin."""
    if not all(math.isfinite(v) for v in position):
        return None
    distance = math.sqrt(sum(v * v for v in position))
    if distance <= MAX_POSITION_M:
        return None
    text = f"position {_vector(position)} is {_num(distance)} m from the origin"
    for name, factor in (("centimetres", 1e-2), ("millimetres", 1e-3)):
        if name == "centimetres" and distance * factor > 1.5:
            continue  # beyond an arm's reach in cm: mm is the better guess
        if distance * factor <= MAX_POSITION_M:
            scaled = _vector([v * factor for v in position])
            return f"{text}; positions are in metres, so this looks like {name} ({scaled} m)"
    return f"{text}; positions are in metres, and no arm reaches that far"


def angles_finding(rpy: Sequence[float]) -> str | None:
    """A sentence when a roll-pitch-yaw angle [rad] lies beyond 2 pi (probably degrees)."""
    if not all(math.isfinite(v) for v in rpy) or all(abs(v) <= 2 * math.pi for v in rpy):
        return None
    scaled = _vector([math.radians(v) for v in rpy])
    return (
        f"rpy {_vector(rpy)} has an angle beyond 2 pi; angles are in radians, "
        f"so this looks like degrees ({scaled} rad)"
    )


def threshold_finding(name: str, value: float) -> str | None:
    """A sentence when the guard threshold ``name`` [m] is above :data:`MAX_THRESHOLD_M`."""
    if not math.isfinite(value) or value <= MAX_THRESHOLD_M:
        return None
    text = f"threshold {name} {_num(value)} m is above {_num(MAX_THRESHOLD_M)} m"
    guess = _metres_guess(value, 0.002, MAX_THRESHOLD_M)
    if guess is None:
        return (
            f"{text}; thresholds are in metres, and a hand pushed that far is long past "
            "any tracking error a phase stop should wait for"
        )
    unit, factor = guess
    return f"{text}; thresholds are in metres, so this looks like {unit} ({_num(value * factor)} m)"


def length_finding(what: str, value: float) -> str | None:
    """A sentence when a dimension ``what`` [m] is above :data:`MAX_LENGTH_M`."""
    if not math.isfinite(value) or value <= MAX_LENGTH_M:
        return None
    text = f"{what} {_num(value)} m is above {_num(MAX_LENGTH_M)} m"
    guess = _metres_guess(value, 0.005, MAX_LENGTH_M)
    if guess is None:
        return f"{text}; sizes are in metres"
    unit, factor = guess
    return f"{text}; sizes are in metres, so this looks like {unit} ({_num(value * factor)} m)"


def mass_finding(value: float) -> str | None:
    """A sentence when a mass [kg] is above :data:`MAX_MASS_KG` (probably grams) or
    positive and below :data:`MIN_MASS_KG` (an object the simulation cannot hold; a mass
    <= 0 is a ``numeric`` problem of its own).

    >>> print(mass_finding(1e-12))  # doctest: +NORMALIZE_WHITESPACE
    mass 1e-12 kg is below 0.001 kg (1 g), the lightest object the simulation holds;
    masses are in kilograms
    """
    if not math.isfinite(value) or value <= 0:
        return None
    if value < MIN_MASS_KG:
        return (
            f"mass {value:g} kg is below {_num(MIN_MASS_KG)} kg (1 g), the lightest object "
            "the simulation holds; masses are in kilograms"
        )
    if value <= MAX_MASS_KG:
        return None
    return (
        f"mass {_num(value)} kg is above {_num(MAX_MASS_KG)} kg; masses are in kilograms, "
        f"so this looks like grams ({_num(value * 1e-3)} kg)"
    )


def _turn(w: float) -> float:
    """Rotation angle [rad] of a unit quaternion with scalar part ``w``."""
    return 2.0 * math.acos(min(1.0, abs(w)))


def quat_order_finding(quat: Sequence[float]) -> str | None:
    """A sentence when ``quat``, written (w, x, y, z), looks like it is in (x, y, z, w) order."""
    if len(quat) != 4 or not all(math.isfinite(v) for v in quat):
        return None
    norm = math.sqrt(sum(v * v for v in quat))
    if norm == 0:
        return None
    w, x, y, z = (v / norm for v in quat)
    if _turn(w) <= HALF_TURN_RAD or _turn(z) >= SMALL_TURN_RAD:
        return None
    swapped = _vector((quat[3], quat[0], quat[1], quat[2]))
    return (
        f"quat {_vector(quat)} is read as (w, x, y, z), a turn of "
        f"{math.degrees(_turn(w)):.0f} deg; it looks like (x, y, z, w) order, "
        f"which is {swapped} as (w, x, y, z)"
    )
