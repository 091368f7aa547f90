"""ImpedanceGains validates every field and keeps units in its messages."""

from __future__ import annotations

import math
from dataclasses import fields

import pytest

from controller.gains import GAIN_RANGES, GainsError, ImpedanceGains
from spatial_graph.errors import ConfigurationError


def test_defaults_are_valid_and_frozen() -> None:
    g = ImpedanceGains()
    assert g.translational_stiffness == 2500.0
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


def test_gains_errors_are_configuration_errors() -> None:
    with pytest.raises(ConfigurationError):
        ImpedanceGains(rotational_damping=-1.0)


def test_the_profile_gains_are_impedance_gains_under_the_profile_keys() -> None:
    from controller.profile import GAIN_KEYS, GainSettings

    assert GainSettings().impedance_gains() == ImpedanceGains()
    assert sorted(GAIN_KEYS.values()) == sorted(f.name for f in fields(ImpedanceGains))
    for key, name in GAIN_KEYS.items():
        assert getattr(GainSettings(), key) == getattr(ImpedanceGains(), name)
        assert getattr(GainSettings(**{key: 50}).impedance_gains(), name) == 50.0


def test_the_bundled_talos_profile_has_the_default_gains() -> None:
    from controller.profile import load_profile

    assert load_profile("talos").impedance_gains() == ImpedanceGains()


@pytest.mark.parametrize("field", sorted(GAIN_RANGES))
@pytest.mark.parametrize("where", ["low", "high"])
def test_a_gain_outside_its_plausible_range_is_refused_naming_it(field: str, where: str) -> None:
    low, high = GAIN_RANGES[field]
    value = 0.0 if where == "low" else high * 10.0
    with pytest.raises(GainsError, match=rf"{field} \[.*\] is .*outside the plausible range"):
        ImpedanceGains(**{field: value})
    ImpedanceGains(**{field: low})  # the bounds themselves are plausible
    ImpedanceGains(**{field: high})


def test_the_bundled_profiles_gains_are_well_inside_the_ranges() -> None:
    """A factor of ten at least from either bound, so that a retuned profile has room."""
    from controller.profile import bundled_profile_names, load_profile

    for robot in bundled_profile_names():
        gains = load_profile(robot).impedance_gains()
        for field, (low, high) in GAIN_RANGES.items():
            value = getattr(gains, field)
            assert 10 * low <= value <= high / 10, (robot, field, value)


@pytest.mark.parametrize("value", ["0.0", "1e300"])
def test_a_profile_with_an_absurd_stiffness_is_refused_at_load_naming_the_key(
    tmp_path, value: str
) -> None:  # type: ignore[no-untyped-def]
    """All-zero gains left the hands limp and 'completed'; 1e300 stalled with 'out of
    reach': both are refused when the profile is read, the line naming gains.stiffness."""
    from pathlib import Path

    from controller.profile import load_profile
    from spatial_graph.errors import RobotError

    text = Path(load_profile("talos").source_dir, "talos.yaml").read_text()
    text = text.replace("stiffness: 2500.0,", f"stiffness: {value},").replace(
        "name: talos", "name: absurd", 1
    )
    path = tmp_path / "absurd.yaml"
    path.write_text(text)
    with pytest.raises(RobotError, match=r"gains\.stiffness: stiffness \[N/m\] is .* outside"):
        load_profile(path)
