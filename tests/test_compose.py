from __future__ import annotations

from _netgen import kinds
from hypothesis import given, settings

from petrinet_bim.analysis import hand_places
from petrinet_bim.compose import SegmentKind, compose_kinds
from petrinet_bim.reachability import explore, reachability_graph
from petrinet_bim.soundness import decompose
from spatial_graph.vocabulary import Category, Hand


@settings(max_examples=30, deadline=None)
@given(kinds)
def test_fusion_keeps_one_token_per_hand_and_decomposes(ks):
    net = compose_kinds(ks)
    n = len(ks)
    assert net.initial == (("s0.L1", 1), ("s0.R1", 1))
    assert net.final == ((f"s{n - 1}.L4", 1), (f"s{n - 1}.R4", 1))
    assert len(decompose(net)) == n
    space = explore(net)
    for h in Hand:
        hp = set(hand_places(net, h))
        for s in range(len(space)):
            assert sum(c for p, c in space.marking(s) if p in hp) == 1


def test_completed_place_is_the_next_ready_place():
    net = compose_kinds([SegmentKind(Category.UNI_L), SegmentKind(Category.UNI_R)])
    names = {p.name for p in net.places}
    assert "s0.L4" not in names and "s1.L1" in names
    assert ("s1.L1", 1) in net.transition("s0.finish_L").post


def test_hands_drift_apart_across_uncoordinated_segments():
    net = compose_kinds([SegmentKind(Category.UNCOORD_BI)] * 3)
    g = reachability_graph(net)
    assert (("s0.R1", 1), ("s2.L2", 1)) in g  # left two segments ahead of right
