"""Behavioural checks of a net over its explored state space, networkx style: plain
functions ``check_x(space) -> CheckResult``.

Each check returns a :class:`CheckResult` with the verdict and, on failure, a
counterexample: the offending marking and a shortest firing sequence from the initial
marking that reaches it (states are numbered in BFS order, so the lowest-numbered offending
state has the least depth). :func:`require` turns a failed result into a
:class:`CheckFailed` exception carrying the same data, for callers that use a check as an
assertion. A verdict of ``None`` means "not applicable" (no final marking, no hand places)
or "not decided".

An unbounded net, or an exploration stopped at the state cap, leaves a partial state
space: every marking in it is reachable and every edge is a real firing, but not every
marking is there. The checks still give every verdict that part proves, and ``None`` only
where it proves nothing:

- an unbounded net is unsafe (a witness pumps the covering sequence until a place holds
  two tokens), and it is not ``sound``: repeating a pumping sequence from a marking that
  can complete leaves extra tokens beside the final marking;
- a dead marking among the fully expanded states fails ``deadlock_free`` and, with a final
  marking, ``completes``;
- a marking with two tokens on a place fails ``safe``, one covering the final marking with
  extra tokens fails ``proper_completion``;
- when every transition has fired, ``no_dead_transitions`` holds.

The checks (``docs/nets.md`` explains them):

- ``bounded``: the Karp-Miller covering test of the explorer found no pumping sequence;
- ``safe``: no reachable marking has two tokens on a place;
- ``deadlock_free``: no dead marking other than the final one;
- ``completes``: option to complete, the final marking is reachable from every reachable
  marking;
- ``proper_completion``: a marking that covers the final marking is the final marking;
- ``no_dead_transitions``: every transition fires in some reachable marking;
- ``invariants``: the P-invariants one token per hand (sum over a hand's ready, active,
  paused, waiting and completed places is 1) and one leader token
  (``lead_L + lead_R = L2 + L3`` in a leader-switch ``sym`` segment);
- ``category_properties``: the state formulas of :func:`category_formulas`;
- ``sound``: workflow-net soundness, for a net with a final marking: option to complete,
  proper completion and no dead transitions (``None`` without a final marking).

Examples
--------
>>> from petrinet_bim.compose import SegmentKind, compose_kinds
>>> from petrinet_bim.reachability import explore
>>> from spatial_graph.vocabulary import Category
>>> net = compose_kinds([SegmentKind(Category.ASYM_R_DOM), SegmentKind(Category.UNCOORD_BI)])
>>> results = check_all(explore(net))
>>> [r.name for r in results if not r.holds]
[]
>>> [str(f) for _, _, f in category_formulas(net)][:1]
['AG (!(s0.L2 & s0.R1) & !(s0.R2 & s0.L1))']
"""

from __future__ import annotations

import gc
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from petrinet_bim.formulas import (
    AG,
    EF,
    And,
    Formula,
    Marked,
    Not,
    Or,
    _Ctx,
    check,
    iff,
    implies,
)
from petrinet_bim.net import Marking, PetriNet, Role
from petrinet_bim.reachability import StateSpace, fire
from spatial_graph.errors import BimanualError, ErrorCode, UnknownKey
from spatial_graph.vocabulary import Category, Hand, is_tightly_coupled, leader_of

__all__ = [
    "CHECKS",
    "CheckResult",
    "CheckFailed",
    "require",
    "verdict",
    "check_bounded",
    "check_safe",
    "check_deadlock_free",
    "check_completes",
    "check_proper_completion",
    "check_no_dead_transitions",
    "check_invariants",
    "check_category_properties",
    "check_sound",
    "SOUND_PARTS",
    "UNDECIDED",
    "check_all",
    "category_formulas",
    "hand_places",
    "leader_invariants",
    "segment_place",
]

#: Check names in report order (the keys of ``bimanual net --json``'s ``checks``).
CHECKS: tuple[str, ...] = (
    "bounded",
    "safe",
    "deadlock_free",
    "completes",
    "proper_completion",
    "no_dead_transitions",
    "invariants",
    "category_properties",
    "sound",
)
#: How the detail of a check that applies but was not decided begins.
UNDECIDED = "not decided"
#: The three parts of workflow-net soundness.
SOUND_PARTS: tuple[str, ...] = ("completes", "proper_completion", "no_dead_transitions")

_HAND_ROLES = (Role.READY, Role.ACTIVE, Role.PAUSED, Role.COMPLETED, Role.WAITING)


@dataclass(frozen=True)
class CheckResult:
    """Verdict of one check; ``marking``/``sequence`` is the counterexample of a failure."""

    name: str
    holds: bool | None
    detail: str = ""
    marking: Marking | None = None
    sequence: tuple[str, ...] = ()

    @property
    def undecided(self) -> bool:
        """The check applies but was not decided (an exploration stopped at its cap or
        on an unbounded net): ``holds`` is ``None`` and the detail says ``not decided``.
        A ``None`` for a check that does not apply (no final marking, no hand places) is
        not undecided."""
        return self.holds is None and self.detail.startswith(UNDECIDED)

    def counterexample(self) -> dict[str, object] | None:
        """``{"marking": {place: tokens}, "firing_sequence": [...]}`` of a failure."""
        if self.holds is not False or self.marking is None:
            return None
        return {"marking": dict(self.marking), "firing_sequence": list(self.sequence)}


class CheckFailed(BimanualError, AssertionError):
    """A check used as an assertion failed (code ``check``; still an ``AssertionError``);
    carries the offending marking and sequence."""

    def __init__(self, result: CheckResult) -> None:
        super().__init__(ErrorCode.CHECK, f"{result.name}: {result.detail}")
        self.result = result
        self.marking = result.marking
        self.sequence = result.sequence


def require(result: CheckResult) -> CheckResult:
    """``result`` unchanged when it holds or is not applicable, else :class:`CheckFailed`."""
    if result.holds is False:
        raise CheckFailed(result)
    return result


def verdict(checks: Iterable[CheckResult], name: str) -> bool | None:
    """The verdict (``holds``) of the check called ``name`` among ``checks``; ``None``:
    not applicable or not checked. :class:`~spatial_graph.errors.UnknownKey` (a ``KeyError``)
    when no check has that name. Shared by the reports of :mod:`petrinet_bim.verify` and
    :mod:`petrinet_bim.soundness`.

    >>> verdict([CheckResult("bounded", True), CheckResult("safe", None)], "safe") is None
    True
    """
    for c in checks:
        if c.name == name:
            return c.holds
    raise UnknownKey(repr(name))  # str() as the KeyError(name) it was


def _fail(space: StateSpace, name: str, state: int, what: str) -> CheckResult:
    m = space.marking(state)
    seq = space.sequence(state)
    detail = f"{what} {_fmt(m)} after [{', '.join(seq)}]"
    return CheckResult(name, False, detail, m, seq)


def _fmt(m: Marking) -> str:
    return "{" + ", ".join(p if n == 1 else f"{p}:{n}" for p, n in m) + "}"


def _unchecked(name: str, space: StateSpace | None = None) -> CheckResult:
    if space is not None and space.truncated:
        why = f"the exploration stopped at the cap of {len(space)} states"
    else:
        why = "the net is unbounded"
    return CheckResult(name, None, f"not decided: {why}")


def _expanded_dead(space: StateSpace) -> list[int]:
    """The dead states among the fully expanded ones, in BFS order."""
    off = np.array(space.offsets[: space.expanded + 1], dtype=np.int64)
    return np.flatnonzero(np.diff(off) == 0).tolist()


def _final_vector(space: StateSpace) -> object:
    """The final marking in the space's encoding (``None`` without one)."""
    final = space.net.final
    if final is None:
        return None
    vec = space.net.marking_vector(final)
    if space.encoding == "bits":
        if any(n > 1 for n in vec):
            return -1  # no 1-safe marking equals it
        return sum(1 << i for i, n in enumerate(vec) if n)
    return vec


def _first_dead(space: StateSpace) -> int | None:
    """The first dead state other than the final marking among the expanded ones."""
    fin = _final_vector(space)
    for s in _expanded_dead(space):
        if space.markings[s] != fin:
            return s
    return None


def _pumped(space: StateSpace) -> tuple[Marking, tuple[str, ...]]:
    """For an unbounded space: a reachable marking with two tokens on a place and its
    firing sequence, by repeating the sequence from the covered ancestor to the covering
    marking (it adds at least one token to some place each time)."""
    j = space.unbounded_at
    assert j is not None  # set together with bounded=False
    mj = space.markings[j]
    a = space.parent[j]
    while a >= 0 and not all(x >= y for x, y in zip(mj, space.markings[a], strict=True)):
        a = space.parent[a]
    seq = list(space.sequence(j))
    cycle = seq[len(space.sequence(a)) :] if a >= 0 else seq
    m = space.marking(j)
    for _ in range(3):  # the growing place holds two tokens after two rounds at most
        if any(n > 1 for _, n in m):
            break
        for t in cycle:
            m = fire(space.net, m, t)
        seq += cycle
    return m, tuple(seq)


def check_bounded(space: StateSpace) -> CheckResult:
    """Boundedness, from the explorer's covering test."""
    if space.truncated:
        return _unchecked("bounded", space)
    if space.bounded:
        return CheckResult("bounded", True)
    at = space.unbounded_at
    assert at is not None  # set together with bounded=False
    return _fail(space, "bounded", at, "marking strictly covers an earlier one on its path:")


def check_safe(space: StateSpace) -> CheckResult:
    """1-safeness: at most one token per place in every reachable marking."""
    if space.encoding == "bits":
        if space.truncated:
            return _unchecked("safe", space)
        return CheckResult("safe", True)
    for s, m in enumerate(space.markings):
        if any(c > 1 for c in m):
            return _fail(space, "safe", s, "two or more tokens on a place in")
    if space.truncated:
        return _unchecked("safe", space)
    if not space.bounded:
        m, seq = _pumped(space)
        detail = f"unbounded: two or more tokens on a place in {_fmt(m)} after [{', '.join(seq)}]"
        return CheckResult("safe", False, detail, m, seq)
    return CheckResult("safe", True)


def check_deadlock_free(space: StateSpace, *, _ctx: _Ctx | None = None) -> CheckResult:
    """No reachable marking without enabled transitions other than the final marking."""
    if not space.complete:
        s = _first_dead(space)
        if s is not None:
            return _fail(space, "deadlock_free", s, "dead marking")
        return _unchecked("deadlock_free", space)
    ctx = _ctx or _Ctx(space)
    fin = ctx.final_state()
    # dead states: no edges, so equal consecutive offsets (found in C)
    dead = np.flatnonzero(np.diff(ctx.offsets()) == 0).tolist()
    for s in dead:
        if s != fin:
            return _fail(space, "deadlock_free", s, "dead marking")
    return CheckResult("deadlock_free", True)


def check_completes(space: StateSpace, *, _ctx: _Ctx | None = None) -> CheckResult:
    """Option to complete: the final marking is reachable from every reachable marking."""
    if space.net.final is None:
        return CheckResult("completes", None, "no final marking")
    if not space.complete:
        s = _first_dead(space)
        if s is not None:
            return _fail(space, "completes", s, "final marking unreachable from dead marking")
        return _unchecked("completes", space)
    ctx = _ctx or _Ctx(space)
    fin = ctx.final_state()
    if fin is None:
        return _fail(space, "completes", 0, "final marking unreachable from")
    bad = ctx.backward([fin]).find(0)
    if bad >= 0:
        return _fail(space, "completes", bad, "final marking unreachable from")
    return CheckResult("completes", True)


def check_proper_completion(space: StateSpace, *, _ctx: _Ctx | None = None) -> CheckResult:
    """A reachable marking covering the final marking equals it (no tokens left over)."""
    final = space.net.final
    if final is None:
        return CheckResult("proper_completion", None, "no final marking")
    vec = space.net.marking_vector(final)
    s: int | None
    if space.encoding == "bits" and not any(p.hand is not None for p in space.net.places):
        # a foreign net: no formula needs the per-place state sets, so one scan is cheaper
        fm = sum(1 << i for i, n in enumerate(vec) if n)
        if any(n > 1 for n in vec):
            s = None  # no 1-safe marking covers two tokens on a place
        else:
            s = _first_strict_cover(space.markings, fm)
    elif space.encoding == "bits":
        fm = sum(1 << i for i, n in enumerate(vec) if n)
        ctx = _ctx or _Ctx(space)
        atoms = ctx.atoms()
        names = [p.name for p in space.net.places]
        covers = ctx.all
        for i, n in enumerate(vec):
            if n:
                covers &= atoms.get(names[i], 0)
        s = None
        while covers:
            low = covers & -covers
            t = low.bit_length() - 1
            if space.markings[t] != fm:
                s = t
                break
            covers ^= low
    else:
        hits = (
            s
            for s, m in enumerate(space.markings)
            if m != vec and all(a >= b for a, b in zip(m, vec, strict=True))
        )
        s = next(hits, None)
    if s is not None:
        return _fail(
            space, "proper_completion", s, "marking covers the final one with extra tokens:"
        )
    if not space.complete:
        return _unchecked("proper_completion", space)
    return CheckResult("proper_completion", True)


def _first_strict_cover(markings: list[int], fm: int) -> int | None:
    """The first state whose bit-mask marking covers ``fm`` and differs from it (the
    ``&`` of every marking in C; markings are distinct, so ``fm`` itself is one hit)."""
    covered = list(map(fm.__and__, markings))
    start = 0
    while True:
        try:
            s = covered.index(fm, start)
        except ValueError:
            return None
        if markings[s] != fm:
            return s
        start = s + 1


def check_no_dead_transitions(space: StateSpace) -> CheckResult:
    """Every transition is enabled in some reachable marking."""
    n_t = len(space.net.transitions)
    et = np.asarray(space.edge_transition, dtype=np.int64)  # one copy of an array('q')
    fired = np.bincount(et, minlength=n_t).tolist() if et.size else [0] * n_t
    dead = [t.name for t, k in zip(space.net.transitions, fired, strict=True) if not k]
    if dead and not space.complete:
        r = _unchecked("no_dead_transitions", space)
        return CheckResult(r.name, None, f"{r.detail}; not fired so far: {', '.join(dead[:10])}")
    if dead:
        return CheckResult("no_dead_transitions", False, "never enabled: " + ", ".join(dead))
    return CheckResult("no_dead_transitions", True)


def hand_places(net: PetriNet, hand: Hand) -> tuple[str, ...]:
    """The places that hold ``hand``'s token (ready, active, paused, waiting, completed)."""
    return tuple(p.name for p in net.places if p.hand is hand and p.role in _HAND_ROLES)


def _place_table(net: PetriNet) -> dict[tuple[int, Hand, Role], str]:
    table: dict[tuple[int, Hand, Role], str] = {}
    for p in net.places:
        if p.segment is not None and p.hand is not None:
            table.setdefault((p.segment, p.hand, p.role), p.name)
    return table


def segment_place(
    net: PetriNet,
    segment: int,
    hand: Hand,
    role: Role,
    *,
    _table: dict[tuple[int, Hand, Role], str] | None = None,
) -> str | None:
    """The place of ``hand`` in ``role`` for segment ``segment`` of a composed net.

    A completed place of all but the last segment is fused with the next ready place, so
    it is found under that name.
    """
    table = _table if _table is not None else _place_table(net)
    name = table.get((segment, hand, role))
    if name is None and role is Role.COMPLETED:
        return table.get((segment + 1, hand, Role.READY))
    return name


def leader_invariants(net: PetriNet) -> list[tuple[int, tuple[str, str], tuple[str, ...]]]:
    """Per leader-switch segment: ``(segment, (lead_L, lead_R), (L2, L3))``; the invariant
    is ``lead_L + lead_R = L2 + L3``."""
    table = _place_table(net)
    segments = sorted({k for (k, _, r) in table if r is Role.LEAD})
    out = []
    for k in segments:
        ll, lr = table.get((k, Hand.LEFT, Role.LEAD)), table.get((k, Hand.RIGHT, Role.LEAD))
        run = tuple(
            n
            for r in (Role.ACTIVE, Role.PAUSED)
            if (n := segment_place(net, k, Hand.LEFT, r, _table=table)) is not None
        )
        if ll is not None and lr is not None:
            out.append((k, (ll, lr), run))
    return out


def _counts(atoms: dict[str, int], places: list[str], all_: int) -> tuple[int, int]:
    """``(once, twice)``: bit sets of the states with at least one, at least two tokens
    on ``places`` (a place listed twice counts twice), for a 1-safe state space."""
    once = twice = 0
    for p in places:
        a = atoms.get(p, 0)
        twice |= once & a
        once |= a
    return once & all_, twice & all_


def _lowest(bits: int) -> int:
    return (bits & -bits).bit_length() - 1


def check_invariants(space: StateSpace, *, _ctx: _Ctx | None = None) -> CheckResult:
    """One token per hand and one leader token in every reachable marking."""
    net = space.net
    hands = [(h, hand_places(net, h)) for h in (Hand.LEFT, Hand.RIGHT)]
    hands = [(h, ps) for h, ps in hands if ps]
    leaders = leader_invariants(net)
    if not hands and not leaders:
        return CheckResult("invariants", None, "no hand or leader places")
    if not space.complete:
        return _unchecked("invariants", space)
    idx = net.place_index
    if space.encoding == "bits":
        # on bit sets over the states: a marking breaks a hand invariant when no place of
        # the hand, or two of them, are marked; the lowest such state is the first one
        ctx = _ctx or _Ctx(space)
        atoms = ctx.atoms()
        all_ = ctx.all
        first: tuple[int, int] | None = None
        for order, (_, ps) in enumerate(hands):
            once, twice = _counts(atoms, list(ps), all_)
            bad = (all_ ^ once) | twice
            if bad and (first is None or _lowest(bad) < first[0]):
                first = (_lowest(bad), order)
        if first is not None:
            s, order = first
            h = hands[order][0]
            return _fail(space, "invariants", s, f"{h.value} hand does not hold one token in")
        for k, (ll, lr), run in leaders:
            l_once, l_twice = _counts(atoms, [ll, lr], all_)
            r_once, r_twice = _counts(atoms, list(run), all_)
            # lead = 2; lead = 0 and running >= 1; lead = 1 and running != 1
            bad = (
                l_twice
                | ((all_ ^ l_once) & r_once)
                | ((l_once ^ l_twice) & ((all_ ^ r_once) | r_twice))
            )
            if bad:
                return _fail(
                    space, "invariants", _lowest(bad), f"segment {k + 1}: not one leader token in"
                )
        return CheckResult("invariants", True)
    vecs = [(h, [idx(p) for p in ps]) for h, ps in hands]
    for s, m in enumerate(space.markings):
        for h, ids in vecs:
            if sum(m[i] for i in ids) != 1:
                return _fail(space, "invariants", s, f"{h.value} hand does not hold one token in")
    for k, (ll, lr), run in leaders:
        a, b = idx(ll), idx(lr)
        rs = [idx(p) for p in run]
        for s in range(len(space)):
            m = space.markings[s]
            lead = m[a] + m[b]
            running = sum(m[i] for i in rs)
            if lead > 1 or lead != running:
                return _fail(space, "invariants", s, f"segment {k + 1}: not one leader token in")
    return CheckResult("invariants", True)


def category_formulas(net: PetriNet) -> list[tuple[int, str, Formula]]:
    """The category properties (``docs/nets.md``) for each segment of a composed net, as
    ``(segment, description, formula)``.

    - ``sym``: ``AG (L3 <-> R3)``; with leader switch also ``EF lead_R`` (the role can pass);
    - tightly coupled (``sym``, asymmetric): ``AG !(L2 & R1) & !(R2 & L1)``;
    - ``uncoord_bi``: ``EF (L3 & R2)`` and ``EF (R3 & L2)``;
    - asymmetric: ``AG (follower paused -> leader paused)``;
    - ``uni_l``/``uni_r``: ``EF (acting ready & other completed)``: the unspecified hand is
      released at once;
    - ``loosely`` with joint start: as tightly coupled; with joint completion:
      ``AG !(L4 & (R1 | R2 | R3 | R5))`` and mirrored.

    Every formula is an ``EF`` over one segment's places, or an ``AG`` over its internal
    places, or an ``AG !g`` with ``g`` monotone (no negation): the shapes the compositional
    verdict of :mod:`petrinet_bim.soundness` transfers from segment nets to the task net.
    """
    cats: dict[int, Category] = {}
    for t in net.transitions:
        if t.segment is not None and t.category is not None:
            cats.setdefault(t.segment, t.category)
    out: list[tuple[int, str, Formula]] = []
    L, R = Hand.LEFT, Hand.RIGHT

    table = _place_table(net)
    by_segment: dict[int, set[str]] = {}
    for t in net.transitions:
        if t.segment is not None:
            by_segment.setdefault(t.segment, set()).add(t.kind)

    def p(k: int, h: Hand, role: Role) -> Formula | None:
        name = segment_place(net, k, h, role, _table=table)
        return None if name is None else Marked(name)

    for k in sorted(cats):
        c = cats[k]
        if c is Category.SYM:
            l3, r3 = p(k, L, Role.PAUSED), p(k, R, Role.PAUSED)
            if l3 and r3:
                out.append((k, "sym: L paused iff R paused", AG(iff(l3, r3))))
            lead_r = table.get((k, R, Role.LEAD))
            if lead_r:
                out.append(
                    (k, "sym: the leader role can pass to the right hand", EF(Marked(lead_r)))
                )
        if is_tightly_coupled(c):
            l2, r1 = p(k, L, Role.ACTIVE), p(k, R, Role.READY)
            r2, l1 = p(k, R, Role.ACTIVE), p(k, L, Role.READY)
            if l2 and r1 and r2 and l1:
                f = AG(And((Not(And((l2, r1))), Not(And((r2, l1))))))
                out.append((k, "tightly coupled: no hand active while the other is ready", f))
        if c is Category.UNCOORD_BI:
            for h in (L, R):
                a, b = p(k, h, Role.PAUSED), p(k, h.other, Role.ACTIVE)
                if a and b:
                    out.append(
                        (
                            k,
                            f"uncoord_bi: {h.value} can pause while the other is active",
                            EF(And((a, b))),
                        )
                    )
        if c in (Category.UNI_L, Category.UNI_R):
            acting = Hand.LEFT if c is Category.UNI_L else Hand.RIGHT
            a1, f4 = p(k, acting, Role.READY), p(k, acting.other, Role.COMPLETED)
            if a1 and f4:
                what = f"{c.value}: the unspecified hand is released at once"
                out.append((k, what, EF(And((a1, f4)))))
        if c is Category.LOOSELY:
            kinds = by_segment.get(k, set())
            ps = {(h, r): p(k, h, r) for h in (L, R) for r in Role}
            if "start" in kinds and all(
                ps[h, r] for h in (L, R) for r in (Role.READY, Role.ACTIVE)
            ):
                f = AG(
                    And(
                        (
                            Not(And((ps[L, Role.ACTIVE], ps[R, Role.READY]))),  # type: ignore[arg-type]
                            Not(And((ps[R, Role.ACTIVE], ps[L, Role.READY]))),  # type: ignore[arg-type]
                        )
                    )
                )
                out.append((k, "loosely: joint start", f))
            if "finish" in kinds:
                parts: list[Formula] = []
                for h in (L, R):
                    done = ps[h, Role.COMPLETED]
                    busy = tuple(
                        x
                        for r in (Role.READY, Role.ACTIVE, Role.PAUSED, Role.WAITING)
                        if (x := ps[h.other, r]) is not None
                    )
                    if done and busy:
                        parts.append(Not(And((done, Or(busy)))))
                if parts:
                    out.append((k, "loosely: joint completion", AG(And(tuple(parts)))))
        leader = leader_of(c)
        if leader is not None:
            # every paused place of the follower (paused while active or while waiting)
            fps = tuple(
                Marked(pl.name)
                for pl in net.places
                if pl.segment == k and pl.hand is leader.other and pl.role is Role.PAUSED
            )
            lp = p(k, leader, Role.PAUSED)
            if fps and lp:
                fp = fps[0] if len(fps) == 1 else Or(fps)
                out.append(
                    (
                        k,
                        "asymmetric: a paused follower implies a paused leader",
                        AG(implies(fp, lp)),
                    )
                )
    return out


def check_category_properties(space: StateSpace, *, _ctx: _Ctx | None = None) -> CheckResult:
    """Every formula of :func:`category_formulas` holds in the initial marking."""
    formulas = category_formulas(space.net)
    if not formulas:
        return CheckResult("category_properties", None, "no category segments")
    if not space.complete:
        return _unchecked("category_properties", space)
    ctx = _ctx or _Ctx(space)
    for k, what, f in formulas:
        r = check(space, f, _ctx=ctx)
        if not r.holds:
            detail = f"segment {k + 1}: {what} ({f}) fails"
            if isinstance(f, AG):
                detail += f" in {_fmt(r.marking)} after [{', '.join(r.sequence)}]"
                return CheckResult("category_properties", False, detail, r.marking, r.sequence)
            return CheckResult("category_properties", False, detail + ": no reachable witness")
    return CheckResult("category_properties", True, f"{len(formulas)} formulas hold")


def check_sound(net: PetriNet, results: list[CheckResult] | tuple[CheckResult, ...]) -> CheckResult:
    """Workflow-net soundness from the verdicts of its parts (:data:`SOUND_PARTS`): false
    when one fails, or when the net is unbounded (a net that can complete properly from
    everywhere is bounded); true when all three hold; the detail names the failing parts.
    """
    if net.final is None:
        return CheckResult("sound", None, "no final marking")
    by_name = {r.name: r for r in results}
    parts = [by_name[p] for p in SOUND_PARTS if p in by_name]
    failed = [r.name for r in parts if r.holds is False]
    if failed:
        return CheckResult("sound", False, "fails: " + ", ".join(failed))
    bounded = by_name.get("bounded")
    if bounded is not None and bounded.holds is False:
        return CheckResult(
            "sound",
            False,
            "unbounded: a net that can always complete properly is bounded",
        )
    if len(parts) == len(SOUND_PARTS) and all(r.holds for r in parts):
        return CheckResult("sound", True)
    undecided = [r.name for r in parts if r.holds is None]
    return CheckResult("sound", None, "not decided: " + ", ".join(undecided))


def check_all(space: StateSpace) -> list[CheckResult]:
    """All checks of :data:`CHECKS`, in that order, sharing one formula context."""
    enabled_gc = gc.isenabled()
    gc.disable()  # the checks build many small acyclic lists: the cyclic collector only costs
    try:
        return _check_all(space)
    finally:
        if enabled_gc:
            gc.enable()


def _check_all(space: StateSpace) -> list[CheckResult]:
    ctx = _Ctx(space)
    results = [
        check_bounded(space),
        check_safe(space),
        check_deadlock_free(space, _ctx=ctx),
        check_completes(space, _ctx=ctx),
        check_proper_completion(space, _ctx=ctx),
        check_no_dead_transitions(space),
        check_invariants(space, _ctx=ctx),
        check_category_properties(space, _ctx=ctx),
    ]
    return [*results, check_sound(space.net, results)]
