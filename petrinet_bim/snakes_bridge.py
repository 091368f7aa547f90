"""Our :class:`~petrinet_bim.net.PetriNet` as a SNAKES net, and SNAKES' own state graph.

SNAKES is the net library of record; its ``StateGraph`` is the independent reference the
explicit explorer of :mod:`petrinet_bim.reachability` is cross-checked against (tests and
``benchmarks/nets.py``). Tokens are black dots, arc weight ``w`` is ``w`` dots, and guards
are dropped: they are free choices of the environment, and nothing of ours ever becomes a
SNAKES expression (so no string reaches ``eval``).

Examples
--------
>>> from petrinet_bim.compose import SegmentKind, compose_kinds
>>> from spatial_graph.vocabulary import Category
>>> net = compose_kinds([SegmentKind(Category.SYM)])
>>> count, markings = snakes_state_space(net)
>>> count, sorted(markings)[0]
(6, (('s0.L1', 1), ('s0.R1', 1)))
"""

from __future__ import annotations

import snakes.nets as sn

from petrinet_bim.net import Marking, PetriNet

__all__ = ["to_snakes", "snakes_state_space", "snakes_state_count"]


def _arc(weight: int) -> sn.ArcAnnotation:
    if weight == 1:
        return sn.Value(sn.dot)
    return sn.MultiArc([sn.Value(sn.dot)] * weight)


def to_snakes(net: PetriNet) -> sn.PetriNet:
    """A SNAKES place/transition net with the same places, arcs and initial marking
    (guards dropped: free choice)."""
    out = sn.PetriNet(net.name)
    initial = dict(net.initial)
    for p in net.places:
        out.add_place(sn.Place(p.name, [sn.dot] * initial.get(p.name, 0)))
    for t in net.transitions:
        out.add_transition(sn.Transition(t.name))
        for p, w in t.pre:
            out.add_input(p, t.name, _arc(w))
        for p, w in t.post:
            out.add_output(p, t.name, _arc(w))
    return out


def snakes_state_space(net: PetriNet) -> tuple[int, set[Marking]]:
    """SNAKES' ``StateGraph`` of ``net``: the state count and the set of markings (as our
    :data:`~petrinet_bim.net.Marking` tuples). Only for bounded nets: SNAKES does not stop
    on an unbounded one."""
    graph = sn.StateGraph(to_snakes(net))
    graph.build()
    markings: set[Marking] = set()
    for state in graph:
        graph.goto(state)
        m = graph.net.get_marking()
        markings.add(tuple(sorted((p, len(tokens)) for p, tokens in m.items() if len(tokens))))
    return len(graph), markings


def snakes_state_count(net: PetriNet) -> int:
    """Number of states of SNAKES' ``StateGraph`` of ``net`` (builds the whole graph)."""
    graph = sn.StateGraph(to_snakes(net))
    graph.build()
    return len(graph)
