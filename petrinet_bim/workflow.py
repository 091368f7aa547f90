"""Is a net a workflow net? The structure that classical workflow-net soundness (the
check process-mining tools such as pm4py's Woflan run) presupposes.

A workflow net has exactly one source place ``i`` (no transition puts tokens on it) and
one sink place ``o`` (no transition takes tokens from it), and every place and transition
lies on a directed path from ``i`` to ``o`` (equivalently: adding a transition ``o -> i``
makes the net strongly connected). Its initial marking is one token on ``i``, its final
marking one token on ``o``.

The behavioural verdict ``sound`` of :mod:`petrinet_bim.analysis` (option to complete,
proper completion, no dead transitions) is defined for any net with initial and final
markings: our task nets start with one token per hand and so are not workflow nets in
this strict sense, yet are sound. A process-mining tool calls a net sound only when it is
also a workflow net, which is what :func:`check_workflow_net` adds.

Examples
--------
>>> from petrinet_bim.net import PetriNet, Place, Transition
>>> seq = PetriNet("seq", (Place("i"), Place("o")), (Transition("a", (("i", 1),), (("o", 1),)),),
...                (("i", 1),), (("o", 1),))
>>> check_workflow_net(seq).holds
True
>>> idle = PetriNet("idle", seq.places, (*seq.transitions, Transition("g", (), ())),
...                 seq.initial, seq.final)
>>> r = check_workflow_net(idle)
>>> r.holds, r.detail
(False, 'not on a path from i to o: g')
"""

from __future__ import annotations

from petrinet_bim.analysis import CheckResult
from petrinet_bim.net import PetriNet

__all__ = ["check_workflow_net"]


def _reach(edges: dict[tuple[str, str], set[tuple[str, str]]], start: tuple[str, str]) -> set:
    """The nodes reachable from ``start`` along ``edges`` (``start`` included)."""
    seen = {start}
    stack = [start]
    while stack:
        for nxt in edges[stack.pop()]:
            if nxt not in seen:
                seen.add(nxt)
                stack.append(nxt)
    return seen


def check_workflow_net(net: PetriNet) -> CheckResult:
    """``workflow_net``: true when ``net`` is a workflow net with initial marking ``[i]``
    and final marking ``[o]``; ``None`` for a net without a final marking. The detail
    says what breaks the structure."""
    name = "workflow_net"
    if net.final is None:
        return CheckResult(name, None, "no final marking")
    fed = {p for t in net.transitions for p, _ in t.post}
    drained = {p for t in net.transitions for p, _ in t.pre}
    sources = [p.name for p in net.places if p.name not in fed]
    sinks = [p.name for p in net.places if p.name not in drained]
    if len(sources) != 1 or len(sinks) != 1:
        return CheckResult(
            name,
            False,
            f"{len(sources)} source places ({', '.join(sources[:4])}) and {len(sinks)} sink "
            f"places ({', '.join(sinks[:4])}); a workflow net has one of each",
        )
    i, o = sources[0], sinks[0]
    if tuple(net.initial) != ((i, 1),) or tuple(net.final) != ((o, 1),):
        return CheckResult(
            name, False, f"initial and final markings are not one token on {i} and on {o}"
        )
    succ: dict[tuple[str, str], set[tuple[str, str]]] = {("p", p.name): set() for p in net.places}
    for t in net.transitions:
        node = ("t", t.name)
        succ[node] = {("p", p) for p, _ in t.post}
        for p, _ in t.pre:
            succ[("p", p)].add(node)
    succ[("p", o)].add(("p", i))  # the short-circuit
    pred: dict[tuple[str, str], set[tuple[str, str]]] = {n: set() for n in succ}
    for a, bs in succ.items():
        for b in bs:
            pred[b].add(a)
    both = _reach(succ, ("p", i)) & _reach(pred, ("p", i))
    off = sorted(n for _, n in set(succ) - both)
    if off:
        return CheckResult(name, False, f"not on a path from {i} to {o}: {', '.join(off[:6])}")
    return CheckResult(name, True, f"source {i}, sink {o}")
