"""The objects experiment against its goals, one seed on TALOS: ours keeps the rolling pin
under the three 100 N pushes, baseline A (validation bypassed) lets it slip."""

from __future__ import annotations

import pytest

from bimanual.experiments.objects import ObjectsConfig, run_one

pytestmark = pytest.mark.slow  # two simulated runs of roll-dough-objects


def test_ours_keeps_the_pin_and_a_lets_it_slip() -> None:
    cfg = ObjectsConfig(seeds=1)
    ours = run_one("categories", 0, cfg, "talos")
    assert ours.outcome == "completed" and ours.validation == "valid"
    assert not ours.slipped and not ours.dropped
    assert ours.internal_force_max_n < 40.0  # the pin's max_force
    assert ours.internal_force_mean_n < 3.0  # near its 2 N squeeze
    assert ours.specs_violated == ()
    a = run_one("A", 0, cfg, "talos")
    assert a.validation == "rejected" and a.slipped
    assert ours.seconds <= 1.03 * a.seconds
