from __future__ import annotations

import random
from array import array

import networkx as nx
import pytest

import petrinet_bim.reachability as reach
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


# -- the numpy level-by-level explorer of narrow nets against the one-firing-at-a-time one


_FIELDS = (
    "encoding",
    "markings",
    "offsets",
    "edge_transition",
    "edge_target",
    "parent",
    "parent_transition",
    "bounded",
    "unbounded_at",
    "truncated",
    "expanded_states",
    "cap",
)


def _random_net(rng: random.Random, n_places: int, n_trans: int) -> PetriNet:
    places = tuple(Place(f"p{i}") for i in range(n_places))
    ts = []
    for k in range(n_trans):
        pre = rng.sample(range(n_places), rng.choice([0, 1, 1, 1, 2, 2, 3]))
        post = rng.sample(range(n_places), rng.choice([0, 1, 1, 2, 2, 3]))
        ts.append(
            Transition(f"t{k}", tuple((f"p{i}", 1) for i in pre), tuple((f"p{i}", 1) for i in post))
        )
    marked = rng.sample(range(n_places), rng.randint(1, min(n_places, 4)))
    return PetriNet("r", places, tuple(ts), tuple((f"p{i}", 1) for i in marked))


def _parallel_net(rng: random.Random, branches: int, length: int) -> PetriNet:
    """Split, ``branches`` parallel chains (some with a loop back), join: wide BFS levels."""
    places = [Place("i"), Place("o")]
    places += [Place(f"b{b}_{k}") for b in range(branches) for k in range(length + 1)]
    ends = tuple((f"b{b}_{length}", 1) for b in range(branches))
    ts = [
        Transition("split", (("i", 1),), tuple((f"b{b}_0", 1) for b in range(branches))),
        Transition("join", ends, (("o", 1),)),
    ]
    steps = []
    for b in range(branches):
        for k in range(length):
            steps.append(Transition(f"s{b}_{k}", ((f"b{b}_{k}", 1),), ((f"b{b}_{k + 1}", 1),)))
        if rng.random() < 0.5:
            steps.append(Transition(f"back{b}", ((f"b{b}_{length}", 1),), ((f"b{b}_0", 1),)))
    rng.shuffle(steps)
    return PetriNet("par", tuple(places), tuple(ts + steps), (("i", 1),))


def _explored(net: PetriNet, **kw: object) -> tuple:
    try:
        space = explore(net, **kw)  # type: ignore[arg-type]
    except StateSpaceTooLarge as e:
        return ("too large", str(e), e.marking, e.sequence)
    return tuple(
        list(v) if isinstance(v, (list, array)) else v for v in (getattr(space, f) for f in _FIELDS)
    )


@pytest.mark.parametrize("seed", range(4))
def test_narrow_numpy_explorer_matches_the_firing_loop(seed, monkeypatch):
    # every field, state numbering and edge order included, on random nets (safe, unsafe:
    # counts, capped: partial or raising) and wide concurrent ones, with the numpy path
    # forced on small levels, tiny chunks and the argsort grouping in turn
    rng = random.Random(seed)
    for it in range(60):
        if it % 3 == 0:
            net = _parallel_net(rng, rng.randint(2, 7), rng.randint(1, 4))
        else:
            net = _random_net(rng, rng.randint(3, 60), rng.randint(1, 40))
        monkeypatch.setattr(reach, "VECTOR_FRONTIER", rng.choice([1, 2, 5, 100]))
        monkeypatch.setattr(reach, "VECTOR_CELLS", rng.choice([1, 7, 1 << 21]))
        monkeypatch.setattr(reach, "PACK_BITS", rng.choice([0, 64]))
        monkeypatch.setattr(reach, "CATCH_UP", rng.choice([0, 3, 2000]))
        cap = rng.randint(1, 300)
        for kw in ({}, {"max_states": cap, "partial": True}, {"max_states": cap}):
            monkeypatch.setattr(reach, "NARROW_PLACES", 0)
            wide = _explored(net, **kw)
            monkeypatch.setattr(reach, "NARROW_PLACES", 60)
            assert _explored(net, **kw) == wide, (seed, it, kw)
