from __future__ import annotations

from _netgen import ALL_KINDS
from hypothesis import given, settings
from hypothesis import strategies as st

from petrinet_bim.compose import compose_kinds
from petrinet_bim.net import PetriNet, Place, Transition
from petrinet_bim.reachability import explore
from petrinet_bim.snakes_bridge import snakes_state_space, to_snakes


@settings(max_examples=20, deadline=None)
@given(st.lists(st.sampled_from(ALL_KINDS), min_size=1, max_size=4))
def test_explorer_and_snakes_agree_on_markings(ks):
    net = compose_kinds(ks)
    space = explore(net)
    count, markings = snakes_state_space(net)
    assert count == len(space)
    assert markings == {space.marking(s) for s in range(len(space))}


def test_weighted_bounded_net_agrees():
    net = PetriNet(
        "w",
        (Place("a"), Place("b")),
        (Transition("t", (("a", 2),), (("b", 1),)), Transition("u", (("b", 1),), (("a", 2),))),
        (("a", 4),),
    )
    space = explore(net)
    count, markings = snakes_state_space(net)
    assert count == len(space) == 3
    assert markings == {space.marking(s) for s in range(len(space))}


def test_guards_are_not_snakes_expressions():
    net = compose_kinds(list(ALL_KINDS))
    sn = to_snakes(net)
    assert all(str(t.guard) == "True" for t in sn.transition())
