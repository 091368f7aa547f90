"""The ``reduced`` method: deadlock and safeness verdicts from stubborn-set reduced state
spaces, for nets whose full reachability graph is too large to explore.

In each marking the search fires only the enabled transitions of a *stubborn set*
``S``, built by closing a seed set under two rules (P/T nets, arc weights allowed):

- an enabled ``t`` in ``S`` brings every transition that takes tokens from one of ``t``'s
  input places (they could disable ``t`` or be disabled by it);
- a disabled ``t`` in ``S`` brings every transition that adds tokens to one *scapegoat*
  input place of ``t`` that lacks tokens (only they can enable ``t``).

Then (D1) a transition of ``S`` that fires after a sequence of transitions outside ``S``
could have fired first, reaching the same marking, and (D2) an enabled transition of
``S`` stays enabled along any sequence outside ``S``. Valmari's theorem: a search that
fires, in every marking with enabled transitions, the enabled transitions of a stubborn
set containing at least one of them reaches every reachable dead marking. Concurrency is
what it removes: ``n`` independent transitions give ``2**n`` interleaving markings but a
reduced path of ``n + 1``.

Safeness is a reachability question per place ``p`` (can ``p`` get a second token?).
Every path to such a marking fires a transition that adds tokens to ``p`` (an *up-set*),
so a search whose stubborn sets contain all of them reaches such a marking whenever one
is reachable: take a shortest path to it; its first transition in ``S`` (there is one,
the up-set lies in ``S``) can by (D1) be fired first, which shortens the path by one.
The search stops at the first marking with two tokens on any place, which is a
counterexample in its own right. Places that a one-token P-semiflow already proves safe
(:func:`~petrinet_bim.reachability.places_safe_by_semiflows`) need no search at all. A
net in which no place can get a second token is 1-safe and therefore bounded.

Every counterexample is a firing sequence of the full net. Each search is breadth-first
(short counterexamples) and stops at ``max_states`` markings, giving ``None``.

Examples
--------
>>> from petrinet_bim.net import PetriNet, Place, Transition
>>> n = 12  # twelve independent steps a_i -> b_i: 4096 markings in full
>>> places = tuple(Place(f"{x}{i}") for i in range(n) for x in "ab")
>>> steps = tuple(Transition(f"t{i}", ((f"a{i}", 1),), ((f"b{i}", 1),)) for i in range(n))
>>> net = PetriNet("steps", places, steps, tuple((f"a{i}", 1) for i in range(n)))
>>> dead = reduced_deadlock(net)
>>> dead.holds, dead.states, len(dead.sequence)
(False, 13, 12)
>>> safe = reduced_safe(net)
>>> safe.holds, safe.states < 100
(True, True)
"""

from __future__ import annotations

from dataclasses import dataclass

from petrinet_bim.net import Marking, PetriNet, normalise
from petrinet_bim.reachability import DEFAULT_MAX_STATES, places_safe_by_semiflows

__all__ = ["ReducedVerdict", "reduced_deadlock", "reduced_safe"]


@dataclass(frozen=True)
class ReducedVerdict:
    """Verdict of check ``name`` (``"deadlock_free"`` or ``"safe"``) by the reduced
    method: ``states`` markings explored in all; on failure the offending ``marking`` and
    a firing sequence from the initial marking reaching it; ``None`` when a search hit
    the cap."""

    name: str
    holds: bool | None
    states: int
    detail: str = ""
    marking: Marking | None = None
    sequence: tuple[str, ...] = ()


#: A marking in the searches: ``{place index: tokens}`` with the marked places only, so
#: a state costs its tokens, not the net's places (a chain of 200,000 places has markings
#: of one entry). Its key in the search tables is ``frozenset(m.items())``.
_Sparse = dict[int, int]
_Key = frozenset[tuple[int, int]]


class _Net:
    """Index structures of a net for the stubborn-set closure (sparse: time and memory
    linear in the places and arcs)."""

    def __init__(self, net: PetriNet) -> None:
        idx = net.place_index
        n = len(net.places)
        self.net = net
        self.pre = [tuple((idx(p), w) for p, w in t.pre) for t in net.transitions]
        self.delta = []
        consumers: list[list[int]] = [[] for _ in range(n)]
        producers: list[list[int]] = [[] for _ in range(n)]
        for ti, t in enumerate(net.transitions):
            d: dict[int, int] = {}
            for p, w in t.pre:
                d[idx(p)] = d.get(idx(p), 0) - w
                consumers[idx(p)].append(ti)
            for p, w in t.post:
                d[idx(p)] = d.get(idx(p), 0) + w
            self.delta.append(tuple(sorted((i, v) for i, v in d.items() if v)))
            for i in sorted(i for i, v in d.items() if v > 0):
                producers[i].append(ti)
        self.consumers = [tuple(c) for c in consumers]
        self.producers = [tuple(p) for p in producers]
        self.always = tuple(ti for ti, pr in enumerate(self.pre) if not pr)
        m0: _Sparse = {}
        for p, c in net.initial:
            if c:
                m0[idx(p)] = m0.get(idx(p), 0) + c
        self.m0 = m0

    def enabled(self, m: _Sparse, t: int) -> bool:
        return all(m.get(p, 0) >= w for p, w in self.pre[t])

    def fire(self, m: _Sparse, t: int) -> _Sparse:
        v = dict(m)
        for p, d in self.delta[t]:
            c = v.get(p, 0) + d
            if c:
                v[p] = c
            else:
                del v[p]
        return v

    def closure(self, m: _Sparse, seeds: tuple[int, ...] | list[int]) -> list[int]:
        """The enabled transitions of the stubborn set closed from ``seeds`` in ``m``."""
        S = set(seeds)
        stack = list(S)
        out = []
        while stack:
            t = stack.pop()
            lacking = [p for p, w in self.pre[t] if m.get(p, 0) < w]
            if lacking:
                scapegoat = min(lacking, key=lambda p: len(self.producers[p]))
                more = self.producers[scapegoat]
            else:
                out.append(t)
                more = tuple(u for p, _ in self.pre[t] for u in self.consumers[p])
            for u in more:
                if u not in S:
                    S.add(u)
                    stack.append(u)
        return sorted(out)

    def all_enabled(self, m: _Sparse) -> list[int]:
        cands = set(self.always)
        for p in m:
            cands.update(self.consumers[p])
        return sorted(t for t in cands if self.enabled(m, t))

    def marking(self, m: _Sparse) -> Marking:
        places = self.net.places
        return tuple(sorted((places[i].name, c) for i, c in m.items() if c))


def _key(m: _Sparse) -> _Key:
    return frozenset(m.items())


def _sequence(net: PetriNet, parent: dict, m: _Key) -> tuple[str, ...]:
    seq = []
    while True:
        prev, t = parent[m]
        if prev is None:
            break
        seq.append(net.transitions[t].name)
        m = prev
    return tuple(reversed(seq))


def _fmt(m: Marking) -> str:
    return "{" + ", ".join(p if n == 1 else f"{p}:{n}" for p, n in m) + "}"


def reduced_deadlock(net: PetriNet, *, max_states: int = DEFAULT_MAX_STATES) -> ReducedVerdict:
    """``deadlock_free`` by a stubborn-set search: ``False`` with the first dead marking
    other than the net's final marking, ``True`` when the search ends without one,
    ``None`` past ``max_states`` markings."""
    x = _Net(net)
    final = None
    if net.final is not None:
        final = _key({net.place_index(p): c for p, c in normalise(net.final)})
    parent: dict[_Key, tuple[_Key | None, int]] = {_key(x.m0): (None, -1)}
    queue = [x.m0]
    for m in queue:  # the queue grows while it is iterated: breadth first
        en = x.all_enabled(m)
        if not en:
            k = _key(m)
            if k != final:
                marking, seq = x.marking(m), _sequence(net, parent, k)
                detail = f"dead marking {_fmt(marking)} after [{', '.join(seq)}]"
                return ReducedVerdict("deadlock_free", False, len(parent), detail, marking, seq)
            continue
        best: list[int] | None = None
        for t in en:
            s = x.closure(m, (t,))
            if best is None or len(s) < len(best):
                best = s
                if len(best) == 1:
                    break
        assert best  # the seed is enabled and in its own closure
        km = _key(m)
        for t in best:
            m2 = x.fire(m, t)
            k2 = _key(m2)
            if k2 not in parent:
                if len(parent) >= max_states:
                    return ReducedVerdict(
                        "deadlock_free",
                        None,
                        len(parent),
                        f"not decided: the reduced search stopped at the cap of {max_states}",
                    )
                parent[k2] = (km, t)
                queue.append(m2)
    return ReducedVerdict("deadlock_free", True, len(parent), "no dead marking (reduced search)")


def reduced_safe(net: PetriNet, *, max_states: int = DEFAULT_MAX_STATES) -> ReducedVerdict:
    """``safe`` (at most one token per place in every reachable marking) by one
    stubborn-set search per place that can gain tokens: ``False`` with the first marking
    found with two tokens on a place, ``True`` when no search finds one, ``None`` when
    the searches together pass ``max_states`` markings."""
    x = _Net(net)
    if any(c > 1 for c in x.m0.values()):
        m0 = x.marking(x.m0)
        return ReducedVerdict(
            "safe", False, 1, f"two or more tokens on a place in {_fmt(m0)} after []", m0, ()
        )
    total = 0
    proved = places_safe_by_semiflows(net)
    for place, ups in zip(net.places, x.producers, strict=True):
        if not ups or place.name in proved:
            continue  # p never gains a token, or a one-token semiflow bounds it by one
        parent: dict[_Key, tuple[_Key | None, int]] = {_key(x.m0): (None, -1)}
        queue = [x.m0]
        for m in queue:
            km = _key(m)
            for t in x.closure(m, ups):
                m2 = x.fire(m, t)
                k2 = _key(m2)
                if k2 in parent:
                    continue
                parent[k2] = (km, t)
                if total + len(parent) > max_states:
                    return ReducedVerdict(
                        "safe",
                        None,
                        total + len(parent),
                        f"not decided: the reduced searches stopped at the cap of {max_states}",
                    )
                if any(c > 1 for c in m2.values()):
                    marking, seq = x.marking(m2), _sequence(net, parent, k2)
                    detail = (
                        f"two or more tokens on a place in {_fmt(marking)} after [{', '.join(seq)}]"
                    )
                    return ReducedVerdict("safe", False, total + len(parent), detail, marking, seq)
                queue.append(m2)
        total += len(parent)
    how = "reduced search" if total else "one-token P-semiflows"
    return ReducedVerdict("safe", True, total, f"no place can get a second token ({how})")
