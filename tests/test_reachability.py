from __future__ import annotations

import networkx as nx
import pytest

from petrinet_bim.compose import SegmentKind, compose_kinds
from petrinet_bim.net import PetriNet, Place, Transition
from petrinet_bim.reachability import (
    StateSpaceTooLarge,
    UnboundedNet,
    enabled,
    explore,
    fire,
    reachability_graph,
    replay,
)
from spatial_graph.vocabulary import Category


def _net(transitions, initial, places=("a", "b", "c")) -> PetriNet:
    return PetriNet("t", tuple(Place(p) for p in places), tuple(transitions), initial)


def test_uncoord_state_count_is_product_of_hand_positions():
    # one hand: ready, active, paused, completed -> 4 positions per hand, independent
    space = explore(compose_kinds([SegmentKind(Category.UNCOORD_BI)]))
    assert len(space) == 16
    assert space.encoding == "bits"


def test_bfs_parents_give_shortest_sequences_that_replay():
    net = compose_kinds([SegmentKind(Category.SYM), SegmentKind(Category.UNCOORD_BI)])
    space = explore(net)
    g = reachability_graph(net)
    for s in range(len(space)):
        seq = space.sequence(s)
        assert replay(net, seq) == space.marking(s)
        assert len(seq) == nx.shortest_path_length(g, net.initial, space.marking(s))


def test_graph_nodes_are_hashable_markings_with_labelled_edges():
    net = compose_kinds([SegmentKind(Category.SYM)])
    g = reachability_graph(net)
    assert net.initial in g and net.final in g
    labels = {t for _, _, d in g.edges(data=True) for t in d["transitions"]}
    assert labels == {t.name for t in net.transitions}
    # the two sym pauses have the same arcs and share one edge
    assert any(len(d["transitions"]) == 2 for _, _, d in g.edges(data=True))


def test_unsafe_bounded_net_falls_back_to_counts():
    # t puts a second token on b
    net = _net([Transition("t", (("a", 1),), (("b", 1),))], (("a", 1), ("b", 1)))
    space = explore(net)
    assert space.encoding == "counts" and space.bounded
    assert space.marking(1) == (("b", 2),)


def test_unbounded_net_is_found_by_covering_not_memory():
    net = _net([Transition("grow", (("a", 1),), (("a", 1), ("b", 1)))], (("a", 1),))
    space = explore(net)
    assert not space.bounded
    assert space.marking(space.unbounded_at) == (("a", 1), ("b", 1))
    with pytest.raises(UnboundedNet) as err:
        reachability_graph(net)
    assert err.value.sequence == ("grow",)


def test_state_cap_raises_with_a_marking():
    net = compose_kinds([SegmentKind(Category.UNCOORD_BI)] * 4)
    with pytest.raises(StateSpaceTooLarge) as err:
        explore(net, max_states=20)
    assert replay(net, err.value.sequence) == err.value.marking


def test_fire_and_enabled_respect_weights():
    net = _net([Transition("t", (("a", 2),), (("c", 1),))], (("a", 1),))
    assert enabled(net, (("a", 1),)) == ()
    assert enabled(net, (("a", 2),)) == ("t",)
    assert fire(net, (("a", 3),), "t") == (("a", 1), ("c", 1))
    with pytest.raises(ValueError):
        fire(net, (("a", 1),), "t")


def test_source_transition_makes_net_unbounded():
    net = _net([Transition("src", (), (("a", 1),))], ())
    assert not explore(net).bounded
