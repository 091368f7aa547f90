"""One Petri-net template per category (paper Fig. 5; ``docs/nets.md`` describes each).

Each template is a small net for one segment ``k`` with places ``s{k}.L1..L4`` and
``s{k}.R1..R4`` (ready, active, paused, completed), plus ``s{k}.L5``/``R5`` (phase done,
waiting) for ``loosely`` with end synchronisation and ``s{k}.lead_L``/``lead_R`` for a
leader-switch ``sym`` segment. Its initial marking is both ready places, its final marking
both completed places. :func:`petrinet_bim.compose.compose` fuses templates into a task net.

Decisions where the paper's figure is lost:

- ``sym``: two pause transitions (one per perturbed hand) with the same arcs, so the event
  log says who was perturbed; one joint resume when both errors are below ``resume``; joint
  finish when both phases are 1 (the shared phase).
- leader switch: the leader token is created by the joint start (left leads first, as on
  ARMAR-6) and consumed by the joint finish, so a completed segment holds no role token;
  while the segment runs ``lead_L + lead_R = L2 + L3`` (one leader token).
- asymmetric: a perturbed follower pauses both hands, also when the leader is already
  paused; the leader may resume only while the follower is not paused, so a paused
  follower always implies a paused leader. "Not paused" is the complement place
  ``s{k}.follow_ok`` (marked from the joint start until the leader finishes, except while
  the follower is paused): reading the follower's active place instead deadlocks when the
  follower finishes while the leader is paused (found by the deadlock check).
  Each hand's phase ends on its own, but the follower's goal is relative to the leader, so
  a follower whose phase is done waits (``s{k}.F5``, still following the leader's measured
  pose) and the segment completes jointly when the leader's phase is done. A waiting
  follower that is pushed pauses both hands as well (``s{k}.F6``, paused while waiting:
  ``follow_ok + F3 + F6 = leader active + leader paused``). Without this a
  follower that ran ahead while its leader was paused (a paused leader does not stop the
  follower) would drop the relative constraint for the rest of the segment, or start the
  next segment while the leader is still carrying the object.
- ``loosely``: ``none`` is ``uncoord_bi``; ``start`` adds the joint start; ``end`` lets each
  hand reach a waiting place when its phase is done and completes both jointly.

Examples
--------
>>> net = category_net(Category.SYM, Thresholds(), 0, grounding=Grounding.LEADER_SWITCH)
>>> sorted(t.kind for t in net.transitions)[:3]
['finish_lead_L', 'finish_lead_R', 'pause_L']
>>> net.initial
(('s0.L1', 1), ('s0.R1', 1))
"""

from __future__ import annotations

from dataclasses import dataclass, field

from petrinet_bim.guards import (
    TRUE,
    Guard,
    conjunction,
    error_above,
    error_below,
    error_exceeds,
    phase_complete,
)
from petrinet_bim.net import PetriNet, Place, Role, Transition
from spatial_graph.model import Thresholds
from spatial_graph.vocabulary import Category, Grounding, Hand, Sync, leader_of

__all__ = ["category_net", "place_name", "ROLE_SUFFIX"]

L, R = Hand.LEFT, Hand.RIGHT

#: Place-name suffix of each hand role (paper Fig. 5 numbering; 5 is our waiting place).
ROLE_SUFFIX: dict[Role, str] = {
    Role.READY: "1",
    Role.ACTIVE: "2",
    Role.PAUSED: "3",
    Role.COMPLETED: "4",
    Role.WAITING: "5",
}


def place_name(segment: int, hand: Hand, role: Role) -> str:
    """Name of a hand place of segment ``segment``: ``s{k}.L2`` is the left hand active."""
    return f"s{segment}.{hand.letter}{ROLE_SUFFIX[role]}"


def lead_place(segment: int, hand: Hand) -> str:
    """Name of the leader-role place of a leader-switch ``sym`` segment."""
    return f"s{segment}.lead_{hand.letter}"


@dataclass
class _Builder:
    """Collects places and transitions of one segment template."""

    segment: int
    category: Category
    places: dict[str, Place] = field(default_factory=dict)
    transitions: list[Transition] = field(default_factory=list)

    def p(self, hand: Hand, role: Role) -> str:
        name = place_name(self.segment, hand, role)
        self.places.setdefault(name, Place(name, hand, self.segment, role))
        return name

    def lead(self, hand: Hand) -> str:
        name = lead_place(self.segment, hand)
        self.places.setdefault(name, Place(name, hand, self.segment, Role.LEAD))
        return name

    def hand_place(self, hand: Hand, suffix: str, role: Role) -> str:
        """A further place of ``hand`` with ``role`` (``s{k}.{L|R}{suffix}``)."""
        name = f"s{self.segment}.{hand.letter}{suffix}"
        self.places.setdefault(name, Place(name, hand, self.segment, role))
        return name

    def other(self, suffix: str) -> str:
        """A segment-internal place that belongs to no hand (role ``OTHER``)."""
        name = f"s{self.segment}.{suffix}"
        self.places.setdefault(name, Place(name, None, self.segment, Role.OTHER))
        return name

    def t(self, kind: str, pre: list[str], post: list[str], guard: Guard = TRUE) -> None:
        self.transitions.append(
            Transition(
                name=f"s{self.segment}.{kind}",
                pre=tuple((p, 1) for p in pre),
                post=tuple((p, 1) for p in post),
                guard=guard,
                segment=self.segment,
                kind=kind,
                category=self.category,
            )
        )

    def net(self) -> PetriNet:
        ready = [self.p(h, Role.READY) for h in (L, R)]
        done = [self.p(h, Role.COMPLETED) for h in (L, R)]
        return PetriNet(
            name=f"s{self.segment}:{self.category.value}",
            places=tuple(self.places.values()),
            transitions=tuple(self.transitions),
            initial=tuple((p, 1) for p in ready),
            final=tuple((p, 1) for p in done),
        )


def _independent_hand(b: _Builder, h: Hand, th: Thresholds, *, start: bool, finish: bool) -> None:
    """Per-hand pause/resume (and optionally start/finish) of the uncoordinated template."""
    r1, a2, p3, c4 = (
        b.p(h, role) for role in (Role.READY, Role.ACTIVE, Role.PAUSED, Role.COMPLETED)
    )
    x = h.letter
    if start:
        b.t(f"start_{x}", [r1], [a2])
    b.t(f"pause_{x}", [a2], [p3], error_above(h, th.pause))
    b.t(f"resume_{x}", [p3], [a2], error_below(h, th.resume))
    if finish:
        b.t(f"finish_{x}", [a2], [c4], phase_complete(h))


def _joint_start(b: _Builder) -> None:
    b.t(
        "start",
        [b.p(L, Role.READY), b.p(R, Role.READY)],
        [b.p(L, Role.ACTIVE), b.p(R, Role.ACTIVE)],
    )


def _joint_end(b: _Builder) -> None:
    """Each hand waits when its phase is done; both complete together."""
    for h in (L, R):
        b.t(f"done_{h.letter}", [b.p(h, Role.ACTIVE)], [b.p(h, Role.WAITING)], phase_complete(h))
    b.t(
        "finish",
        [b.p(L, Role.WAITING), b.p(R, Role.WAITING)],
        [b.p(L, Role.COMPLETED), b.p(R, Role.COMPLETED)],
    )


def _uncoord(b: _Builder, th: Thresholds) -> None:
    for h in (L, R):
        _independent_hand(b, h, th, start=True, finish=True)


def _unimanual(b: _Builder, th: Thresholds, acting: Hand) -> None:
    _independent_hand(b, acting, th, start=True, finish=True)
    free = acting.other
    b.t(f"pass_{free.letter}", [b.p(free, Role.READY)], [b.p(free, Role.COMPLETED)])


def _sym(b: _Builder, th: Thresholds, grounding: Grounding) -> None:
    both_active = [b.p(L, Role.ACTIVE), b.p(R, Role.ACTIVE)]
    both_paused = [b.p(L, Role.PAUSED), b.p(R, Role.PAUSED)]
    both_ready = [b.p(L, Role.READY), b.p(R, Role.READY)]
    both_done = [b.p(L, Role.COMPLETED), b.p(R, Role.COMPLETED)]
    for h in (L, R):
        b.t(f"pause_{h.letter}", both_active, both_paused, error_above(h, th.pause))
    b.t(
        "resume",
        both_paused,
        both_active,
        conjunction(error_below(L, th.resume), error_below(R, th.resume)),
    )
    finish_guard = conjunction(phase_complete(L), phase_complete(R))
    if grounding is Grounding.LEADER_SWITCH:
        lead = {h: b.lead(h) for h in (L, R)}
        b.t("start", both_ready, [*both_active, lead[L]])
        for h in (L, R):
            b.t(
                f"switch_to_{h.letter}",
                [lead[h.other]],
                [lead[h]],
                error_exceeds(h, h.other, th.margin),
            )
        for h in (L, R):
            b.t(f"finish_lead_{h.letter}", [*both_active, lead[h]], both_done, finish_guard)
    else:
        b.t("start", both_ready, both_active)
        b.t("finish", both_active, both_done, finish_guard)


def _asym(b: _Builder, th: Thresholds, leader: Hand) -> None:
    f = leader.other
    lr, la, lp, lc = (
        b.p(leader, r) for r in (Role.READY, Role.ACTIVE, Role.PAUSED, Role.COMPLETED)
    )
    fr, fa, fp, fc = (b.p(f, r) for r in (Role.READY, Role.ACTIVE, Role.PAUSED, Role.COMPLETED))
    ok = b.other("follow_ok")  # complement of fp while the leader runs: ok + fp = la + lp
    lx, fx = leader.letter, f.letter
    b.t(
        "start",
        [lr, fr] if leader is L else [fr, lr],
        [*([la, fa] if leader is L else [fa, la]), ok],
    )
    b.t(f"pause_{lx}", [la], [lp], error_above(leader, th.pause))
    b.t(f"resume_{lx}", [lp, ok], [la, ok], error_below(leader, th.resume))
    b.t(f"pause_{fx}", [la, fa, ok], [lp, fp], error_above(f, th.pause))
    b.t(f"pause_{fx}_leader_paused", [lp, fa, ok], [lp, fp], error_above(f, th.pause))
    b.t(f"resume_{fx}", [lp, fp], [lp, fa, ok], error_below(f, th.resume))
    fw = b.p(f, Role.WAITING)
    b.t(f"done_{fx}", [fa], [fw], phase_complete(f))
    b.t("finish", [la, ok, fw], [lc, fc], phase_complete(leader))
    # a waiting follower is still constrained: pushed, it pauses both hands too
    fwp = b.hand_place(f, "6", Role.PAUSED)
    b.t(f"pause_{fx}_waiting", [la, ok, fw], [lp, fwp], error_above(f, th.pause))
    b.t(f"pause_{fx}_waiting_leader_paused", [lp, ok, fw], [lp, fwp], error_above(f, th.pause))
    b.t(f"resume_{fx}_waiting", [lp, fwp], [lp, fw, ok], error_below(f, th.resume))


def _loosely(b: _Builder, th: Thresholds, sync: Sync) -> None:
    joint_start = sync in (Sync.START, Sync.BOTH)
    joint_end = sync in (Sync.END, Sync.BOTH)
    if joint_start:
        _joint_start(b)
    for h in (L, R):
        _independent_hand(b, h, th, start=not joint_start, finish=not joint_end)
    if joint_end:
        _joint_end(b)


def category_net(
    category: Category,
    thresholds: Thresholds,
    segment: int = 0,
    *,
    grounding: Grounding | None = None,
    sync: Sync | None = None,
) -> PetriNet:
    """The template net of ``category`` for 0-based segment index ``segment``.

    ``grounding`` applies to ``sym`` (default leader-switch), ``sync`` to ``loosely``
    (default ``none``); both are ignored elsewhere.
    """
    b = _Builder(segment, category)
    # Create the four hand places of both hands first so place order is stable.
    for h in (L, R):
        for role in (Role.READY, Role.ACTIVE, Role.PAUSED, Role.COMPLETED):
            b.p(h, role)
    if category is Category.UNCOORD_BI:
        _uncoord(b, thresholds)
    elif category is Category.UNI_L:
        _unimanual(b, thresholds, L)
    elif category is Category.UNI_R:
        _unimanual(b, thresholds, R)
    elif category is Category.SYM:
        _sym(b, thresholds, grounding or Grounding.LEADER_SWITCH)
    elif category in (Category.ASYM_L_DOM, Category.ASYM_R_DOM):
        leader = leader_of(category)
        assert leader is not None  # both asymmetric categories have a leader
        _asym(b, thresholds, leader)
    else:
        _loosely(b, thresholds, sync or Sync.NONE)
    # Drop hand places no transition touches (the unspecified hand's active/paused).
    used = {p for t in b.transitions for p, _ in (*t.pre, *t.post)}
    b.places = {n: p for n, p in b.places.items() if n in used}
    return b.net()
