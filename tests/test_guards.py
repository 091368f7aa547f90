"""Tests of the structured guards."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from petrinet_bim.guards import (
    TRUE,
    conjunction,
    error_above,
    error_below,
    error_exceeds,
    phase_complete,
)
from spatial_graph.vocabulary import Hand

L, R = Hand.LEFT, Hand.RIGHT
err = st.floats(0.0, 1.0)


@given(err, err)
def test_hysteresis_bands_never_overlap(e: float, pause_extra: float) -> None:
    resume, pause = 0.01, 0.01 + pause_extra + 1e-6
    errors, phases = {L: e, R: 0.0}, {L: 0.0, R: 0.0}
    assert not (
        error_above(L, pause).holds(errors, phases) and error_below(L, resume).holds(errors, phases)
    )


@given(err, err, st.floats(0.0, 0.1))
def test_leader_switch_needs_the_margin(e_l: float, e_r: float, margin: float) -> None:
    g = error_exceeds(R, L, margin)
    assert g.holds({L: e_l, R: e_r}, {L: 0, R: 0}) == (e_r > e_l + margin)


def test_phase_complete_and_conjunction() -> None:
    g = conjunction(phase_complete(L), phase_complete(R))
    assert g.holds({L: 0, R: 0}, {L: 1.0, R: 1.0})
    assert not g.holds({L: 0, R: 0}, {L: 1.0, R: 0.99})
    assert str(g) == "phi_L = 1 and phi_R = 1"
    assert TRUE.is_true and TRUE.holds({}, {})
    assert str(error_exceeds(R, L, 0.02)) == "e_R > e_L + 0.02"
