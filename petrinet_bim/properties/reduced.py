"""``EF s`` and ``AG s`` past the explicit cap: a stubborn-set reduced search that
preserves the reachability of the state predicate ``s``.

Both questions are one reachability question: ``EF s`` holds when a marking satisfying
``s`` is reachable (that marking's firing sequence is the witness), ``AG s`` fails when
one satisfying ``!s`` is (the counterexample). ``s`` is a state formula without temporal
operators over :class:`~petrinet_bim.properties.syntax.Marked`,
:class:`~petrinet_bim.properties.syntax.Tokens`,
:class:`~petrinet_bim.properties.syntax.Fireable`, ``true``, ``false`` and the
connectives. Also read: ``A G s`` (LTL, the same as ``AG s``; its counterexample is
extended to a lasso) and the negation of any of these.

The search
----------
In every marking ``m`` that does not satisfy the target ``φ`` the search fires the
enabled transitions of a stubborn set ``S(m)`` (the closure of
:mod:`petrinet_bim.stubborn`, which gives Valmari's D1 and D2: a transition of ``S``
that fires after transitions outside ``S`` could have fired first, to the same marking;
an enabled one stays enabled along transitions outside ``S``) seeded with an **up-set**
``U(m)``: transitions of which every path from ``m`` to a marking satisfying ``φ``
fires at least one. ``U`` is built on the negation normal form of ``φ`` (``φ`` false in
``m``):

- ``tokens(P) <= n`` (or ``<``) false: the sum must drop: the transitions whose effect on
  the sum over ``P`` is negative; ``>=``/``>``: those whose effect is positive; ``= n``:
  one of the two, as the sum lies above or below ``n``; ``!= n``: every transition that
  changes the sum;
- ``fireable(ts)`` false (every ``t`` of ``ts`` disabled): for each ``t`` the
  transitions that add tokens to one input place of ``t`` lacking tokens (``t`` cannot
  become enabled otherwise); ``!fireable(ts)`` false (some ``t`` enabled): for one
  enabled ``t`` the transitions that take tokens from one of its input places;
- ``a & b`` false: the up-set of one false conjunct (it must become true), the smallest;
  ``a | b`` false: the union of the up-sets of all the disjuncts (one must become
  true); ``false``: the empty set (nothing makes it true).

Why it is sound (the up-set argument of :func:`~petrinet_bim.stubborn.reduced_safe`,
with Valmari's visibility condition replaced by the marking-dependent up-set, which is
stronger where it matters and needs no cycle proviso): let ``m`` be a marking the search
expands, ``φ`` false in ``m``, and ``σ`` a shortest path from ``m`` to a marking
satisfying ``φ``. ``σ`` fires a transition of ``U(m) ⊆ S(m)``; let ``t`` be the first
transition of ``S(m)`` on it, ``σ = w t v`` with ``w`` outside ``S(m)``. By D1, ``t w v``
is a path from ``m`` to the same marking, so ``t`` is enabled in ``m``, the search fires
it, and ``m·t`` is one step closer to ``φ``. By induction on that distance the search,
which expands every marking it finds, reaches a marking satisfying ``φ`` whenever one is
reachable. Ignoring (a transition postponed forever around a cycle) cannot hide the
target because the argument runs along a shortest path, not along the reduced graph's
cycles, and the up-set is recomputed in every marking. Every path the search reports is
a firing sequence of the full net.

What it does not decide: a formula with ``deadlock`` (whether no transition is enabled
is not visible to an up-set of single transitions), nested temporal operators, other
CTL/LTL properties: :func:`reduced_reachability` returns ``None`` and
:func:`unsupported_reason` says why. A search that passes ``max_states`` markings gives
a result with ``holds`` ``None`` and a ``reason``.

Examples
--------
>>> from petrinet_bim.net import PetriNet, Place, Transition
>>> from petrinet_bim.properties.syntax import AG, EF, And, Marked, Not
>>> n = 12  # twelve independent steps a_i -> b_i: 4096 markings in full
>>> places = tuple(Place(f"{x}{i}") for i in range(n) for x in "ab")
>>> steps = tuple(Transition(f"t{i}", ((f"a{i}", 1),), ((f"b{i}", 1),)) for i in range(n))
>>> net = PetriNet("steps", places, steps, tuple((f"a{i}", 1) for i in range(n)))
>>> r = reduced_reachability(net, EF(And((Marked("b3"), Marked("b7")))))
>>> r.holds, r.method, r.witness.firing_sequence
(True, 'reduced', ('t3', 't7'))
>>> reduced_reachability(net, AG(Not(Marked("b11")))).counterexample.firing_sequence
('t11',)
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from petrinet_bim.limits import DEFAULT_MAX_STATES
from petrinet_bim.net import PetriNet
from petrinet_bim.properties.result import PropertyResult, Trace
from petrinet_bim.properties.syntax import (
    AG,
    EF,
    AllPaths,
    And,
    Deadlock,
    FalseF,
    Fireable,
    Formula,
    Globally,
    Iff,
    Implies,
    Marked,
    Not,
    Or,
    PropertyError,
    Tokens,
    TrueF,
    kind,
)
from petrinet_bim.stubborn import _Net

__all__ = ["reduced_reachability", "unsupported_reason"]

_FLIP = {"<": ">=", "<=": ">", "=": "!=", "!=": "=", ">=": "<", ">": "<="}


# ----------------------------------------------------------------------------- predicates


@dataclass(frozen=True)
class _Const:
    value: bool


@dataclass(frozen=True)
class _Tok:
    """``sum(m[i] for i in places) op n``; ``up``/``down``: the transitions that raise,
    lower that sum."""

    places: tuple[int, ...]
    op: str
    n: int
    up: tuple[int, ...]
    down: tuple[int, ...]


@dataclass(frozen=True)
class _Fire:
    """Some transition of ``ts`` enabled (``any_enabled``) or none (not ``any_enabled``)."""

    ts: tuple[int, ...]
    any_enabled: bool


@dataclass(frozen=True)
class _Junction:
    conj: bool
    args: tuple[_Pred, ...]


_Pred = _Const | _Tok | _Fire | _Junction


class _Marking(dict):  # type: ignore[type-arg]
    """A sparse marking of the stubborn-set explorer (place index -> tokens, empty places
    left out) that reads 0 for an empty place and hashes by its content, so the searches
    below index it like a vector and keep it as a key."""

    __slots__ = ()

    def __missing__(self, key: int) -> int:
        return 0

    def __hash__(self) -> int:  # type: ignore[override]
        return hash(frozenset(self.items()))


def _compare(v: int, op: str, n: int) -> bool:
    if op == "<":
        return v < n
    if op == "<=":
        return v <= n
    if op == "=":
        return v == n
    if op == "!=":
        return v != n
    if op == ">=":
        return v >= n
    return v > n


class _Compiler:
    """A state formula in negation normal form over the net's indices."""

    def __init__(self, x: _Net) -> None:
        self.x = x
        net = x.net
        self.tindex = {t.name: i for i, t in enumerate(net.transitions)}
        self.pnames = {p.name for p in net.places}

    def tok(self, places: tuple[str, ...], op: str, n: int) -> _Pred:
        for p in places:
            if p not in self.pnames:
                raise PropertyError(f"the formula names place {p!r}, which the net lacks")
        idx = tuple(self.x.net.place_index(p) for p in places)
        members = set(idx)
        up, down = [], []
        for t, delta in enumerate(self.x.delta):
            d = sum(v for i, v in delta if i in members)
            if d > 0:
                up.append(t)
            elif d < 0:
                down.append(t)
        return _Tok(idx, op, n, tuple(up), tuple(down))

    def fire(self, names: tuple[str, ...], positive: bool) -> _Pred:
        for t in names:
            if t not in self.tindex:
                raise PropertyError(f"the formula names transition {t!r}, which the net lacks")
        return _Fire(tuple(self.tindex[t] for t in names), positive)

    def nnf(self, f: Formula, positive: bool = True) -> _Pred:
        if isinstance(f, TrueF):
            return _Const(positive)
        if isinstance(f, FalseF):
            return _Const(not positive)
        if isinstance(f, Marked):
            return self.tok((f.place,), ">=" if positive else "<", 1)
        if isinstance(f, Tokens):
            return self.tok(f.places, f.op if positive else _FLIP[f.op], f.n)
        if isinstance(f, Fireable):
            return self.fire(f.transitions, positive)
        if isinstance(f, Not):
            return self.nnf(f.arg, not positive)
        if isinstance(f, And | Or):
            conj = isinstance(f, And) == positive
            return _Junction(conj, tuple(self.nnf(a, positive) for a in f.args))
        if isinstance(f, Implies):
            return self.nnf(Or((Not(f.left), f.right)), positive)
        if isinstance(f, Iff):
            both = And((f.left, f.right))
            neither = And((Not(f.left), Not(f.right)))
            return self.nnf(Or((both, neither)), positive)
        raise PropertyError(f"not a formula without temporal operators: {f}")  # pragma: no cover


class _Checker:
    """Evaluates a predicate in a marking vector and builds its up-set there."""

    def __init__(self, x: _Net, pred: _Pred) -> None:
        self.x = x
        self.pred = pred

    def holds(self, p: _Pred, m: tuple[int, ...]) -> bool:
        if isinstance(p, _Tok):
            return _compare(sum(m[i] for i in p.places), p.op, p.n)
        if isinstance(p, _Fire):
            return any(self.x.enabled(m, t) for t in p.ts) == p.any_enabled
        if isinstance(p, _Junction):
            if p.conj:
                return all(self.holds(a, m) for a in p.args)
            return any(self.holds(a, m) for a in p.args)
        return p.value

    def up(self, p: _Pred, m: tuple[int, ...]) -> set[int]:
        """Transitions of which every path from ``m`` making ``p`` true (``p`` false in
        ``m``) fires one."""
        x = self.x
        if isinstance(p, _Tok):
            v = sum(m[i] for i in p.places)
            if p.op in ("<", "<="):
                return set(p.down)
            if p.op in (">", ">="):
                return set(p.up)
            if p.op == "=":
                return set(p.up if v < p.n else p.down)
            return set(p.up) | set(p.down)  # "!=": the sum equals n and must change
        if isinstance(p, _Fire):
            out: set[int] = set()
            if p.any_enabled:  # all disabled: one of them must get its lacking tokens
                for t in p.ts:
                    lacking = [i for i, w in x.pre[t] if m[i] < w]
                    scapegoat = min(lacking, key=lambda i: len(x.producers[i]))
                    out.update(x.producers[scapegoat])
                return out
            # some enabled: each enabled one must lose an input token; pick the cheapest
            best: set[int] | None = None
            for t in p.ts:
                if x.enabled(m, t):
                    s = {u for i, _ in x.pre[t] for u in x.consumers[i] if _lowers(x, u, i)}
                    if best is None or len(s) < len(best):
                        best = s
            assert best is not None  # the atom is false: some transition is enabled
            return best
        if isinstance(p, _Junction):
            if p.conj:
                sets = [self.up(a, m) for a in p.args if not self.holds(a, m)]
                return min(sets, key=len)
            out = set()
            for a in p.args:
                out |= self.up(a, m)
            return out
        return set()  # false stays false


def _lowers(x: _Net, t: int, place: int) -> bool:
    return any(i == place and d < 0 for i, d in x.delta[t])


# ----------------------------------------------------------------------------- front end


def _shape(formula: Formula) -> tuple[Formula, bool, bool, bool] | str:
    """``(s, search_for_s, flip, ltl)``: search for ``s`` (``EF``) or ``!s`` (``AG``);
    ``flip`` when the formula is the negation of that; or the reason it is not handled."""
    flip = False
    f = formula
    while isinstance(f, Not):
        flip, f = not flip, f.arg
    ltl = False
    if isinstance(f, AllPaths):
        if not isinstance(f.path, Globally):
            return "only A G s of the LTL properties is a reachability question"
        ltl, s, positive = True, f.path.arg, False
    elif isinstance(f, EF):
        s, positive = f.arg, True
    elif isinstance(f, AG):
        s, positive = f.arg, False
    else:
        return "only EF s, AG s and A G s (and their negations) are reachability questions"
    reason = _state_reason(s)
    if reason:
        return reason
    return s, positive, flip, ltl


def _state_reason(s: Formula) -> str | None:
    if isinstance(s, Deadlock):
        return (
            "the formula tests deadlock, which the up-set of the reduced search cannot "
            "follow soundly"
        )
    if isinstance(s, Marked | Tokens | Fireable | TrueF | FalseF):
        return None
    if isinstance(s, Not):
        return _state_reason(s.arg)
    if isinstance(s, And | Or):
        return next((r for a in s.args if (r := _state_reason(a))), None)
    if isinstance(s, Implies | Iff):
        return _state_reason(s.left) or _state_reason(s.right)
    return f"{s} nests a temporal operator inside the reachability question"


def unsupported_reason(formula: Formula) -> str | None:
    """Why :func:`reduced_reachability` returns ``None`` for ``formula``, or ``None`` when
    it decides it."""
    shape = _shape(formula)
    return shape if isinstance(shape, str) else None


def _lasso(x: _Net, m: tuple[int, ...], budget: int) -> tuple[tuple[int, ...], int | None] | None:
    """A run from ``m``: fire the first enabled transition until a marking repeats (a
    lasso) or none is enabled (a dead end, stuttered forever); ``None`` past ``budget``
    steps."""
    seen = {m: 0}
    seq: list[int] = []
    for _ in range(budget):
        en = x.all_enabled(m)
        if not en:
            return tuple(seq), len(seq)
        m = _Marking(x.fire(m, en[0]))
        seq.append(en[0])
        if m in seen:
            return tuple(seq), seen[m]
        seen[m] = len(seq)
    return None


def reduced_reachability(
    net: PetriNet, formula: Formula, max_states: int = DEFAULT_MAX_STATES
) -> PropertyResult | None:
    """``EF s``, ``AG s``, ``A G s`` (or a negation of one) by the reduced search of the
    module docstring; ``None`` for another formula (see :func:`unsupported_reason`).

    The result has method ``"reduced"``; a holding ``EF`` carries the ``witness``, a
    failing ``AG`` the ``counterexample`` (finite paths to the marking found; for ``A G
    s`` extended to a lasso when one is found within the cap); ``holds`` is ``None``, with
    a ``reason``, when the search passes ``max_states`` markings. A place or transition
    the net lacks raises :class:`~petrinet_bim.properties.syntax.PropertyError`.
    """
    shape = _shape(formula)
    if isinstance(shape, str):
        return None
    s, positive, flip, ltl = shape
    start = time.perf_counter()
    x = _Net(net)
    checker = _Checker(x, _Compiler(x).nnf(s, positive))
    pred = checker.pred
    k = kind(formula)

    def result(found: bool | None, path: tuple[int, ...] = (), reason: str | None = None):
        seconds = time.perf_counter() - start
        if found is None:
            return PropertyResult(formula, k, None, None, "reduced", seconds, reason=reason)
        holds = found == positive  # EF holds when found; AG holds when not found
        trace = None
        if found:
            names = tuple(net.transitions[t].name for t in path)
            trace = Trace(names, None)
            if ltl:
                m = _Marking(x.m0)
                for t in path:
                    m = _Marking(x.fire(m, t))
                tail = _lasso(x, m, max(max_states - len(parent), 0))
                if tail is None:
                    trace, reason = None, "no lasso found within the cap after the bad prefix"
                else:
                    more, loop = tail
                    trace = Trace(
                        names + tuple(net.transitions[t].name for t in more),
                        None if loop is None else len(names) + loop,
                    )
        if flip:
            holds = not holds
        witness, counter = (trace, None) if holds else (None, trace)
        return PropertyResult(formula, k, holds, None, "reduced", seconds, witness, counter, reason)

    m0 = _Marking(x.m0)
    parent: dict[_Marking, tuple[_Marking | None, int]] = {m0: (None, -1)}
    if checker.holds(pred, m0):
        return result(True)
    queue = [m0]
    for m in queue:  # breadth first: the queue grows while it is iterated
        ups = checker.up(pred, m)
        if not ups:
            continue  # nothing can make the target true from here
        for t in x.closure(m, sorted(ups)):
            m2 = _Marking(x.fire(m, t))
            if m2 in parent:
                continue
            if len(parent) >= max_states:
                return result(
                    None,
                    reason=f"not decided: the reduced search stopped at the cap of "
                    f"{max_states} markings",
                )
            parent[m2] = (m, t)
            if checker.holds(pred, m2):
                path: list[int] = []
                cur: tuple[int, ...] | None = m2
                while cur is not None:
                    prev, tt = parent[cur]
                    if prev is not None:
                        path.append(tt)
                    cur = prev
                return result(True, tuple(reversed(path)))
            queue.append(m2)
    return result(False)
