"""Tests of the PetriNet value type."""

from __future__ import annotations

import pytest

from petrinet_bim.net import NetError, PetriNet, Place, Transition, normalise


def _net(**kw: object) -> PetriNet:
    args: dict[str, object] = dict(
        name="n",
        places=(Place("a"), Place("b")),
        transitions=(Transition("t", (("a", 1),), (("b", 1),)),),
        initial=(("a", 1),),
    )
    args.update(kw)
    return PetriNet(**args)  # type: ignore[arg-type]


def test_marking_conversions() -> None:
    net = _net()
    assert net.marking_vector({"b": 2}) == (0, 2)
    assert net.marking_of((1, 3)) == (("a", 1), ("b", 3))
    assert normalise([("b", 1), ("a", 1), ("b", 1), ("c", 0)]) == (("a", 1), ("b", 2))


@pytest.mark.parametrize(
    "kw",
    [
        {"places": (Place("a"), Place("a"))},
        {"transitions": (Transition("t", (("x", 1),), ()),)},
        {"transitions": (Transition("t", (("a", 0),), ()),)},
        {"initial": (("zz", 1),)},
        {"transitions": (Transition("t", (), ()), Transition("t", (), ()))},
    ],
)
def test_broken_nets_are_refused(kw: dict[str, object]) -> None:
    with pytest.raises(NetError):
        _net(**kw)


def test_nets_are_values() -> None:
    assert _net() == _net()
    assert hash(_net()) == hash(_net())
