"""ImpedanceGains validates every field and keeps units in its messages."""

from __future__ import annotations

import math

import pytest

from controller.gains import TORQUE_LIMITS, GainsError, ImpedanceGains


def test_defaults_are_valid_and_frozen() -> None:
    g = ImpedanceGains()
    assert g.torque_limits == TORQUE_LIMITS
    with pytest.raises(AttributeError):
        g.translational_stiffness = 1.0  # type: ignore[misc]


@pytest.mark.parametrize(
    "field",
    [
        "translational_stiffness",
        "rotational_stiffness",
        "translational_damping",
        "rotational_damping",
        "nullspace_stiffness",
        "nullspace_damping",
    ],
)
@pytest.mark.parametrize("value", [-1.0, math.nan, math.inf, True, "1"])
def test_bad_scalar_is_rejected(field: str, value: object) -> None:
    with pytest.raises(GainsError, match=field):
        ImpedanceGains(**{field: value})  # type: ignore[arg-type]


def test_integers_become_floats() -> None:
    assert isinstance(ImpedanceGains(translational_stiffness=1000).translational_stiffness, float)


@pytest.mark.parametrize(
    "limits", [(1.0,) * 13, (1.0,) * 13 + (0.0,), (1.0,) * 13 + (math.nan,), 5]
)
def test_bad_torque_limits_are_rejected(limits: object) -> None:
    with pytest.raises(GainsError, match="torque_limits"):
        ImpedanceGains(torque_limits=limits)  # type: ignore[arg-type]
