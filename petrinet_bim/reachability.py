"""Explicit state-space exploration of a :class:`~petrinet_bim.net.PetriNet`.

Guards are treated as free choices of the environment: a transition is enabled when its
input places carry enough tokens, whatever its guard says. That is the right reading for
verification, because the environment (errors and phases of the robot) can make any guard
true at some control step.

Two encodings, chosen per net:

- **bits** (1-safe nets with unit arc weights): a marking is one Python ``int`` with bit
  ``i`` set when place ``i`` holds a token. Enabling is ``m & pre == pre``, firing is
  ``(m & ~pre) | post``; a firing that would put a second token on a place proves the net
  is not 1-safe and the exploration restarts with counts.
- **counts** (any other net): a marking is a tuple of token counts. Unboundedness is found
  by the Karp-Miller argument: when a new marking strictly covers one of its ancestors on
  the BFS tree path, the firing sequence between them can be repeated forever, so the net
  is unbounded; the exploration stops there instead of running out of memory. (On an
  unbounded net such a pair exists on some path at finite depth, by Dickson's lemma and
  Koenig's lemma, so the search always terminates.)

A 1-safe net of at most :data:`NARROW_PLACES` places (a marking fits a ``uint64``) is
explored one BFS level at a time in numpy: the enabling tests of a whole level as one
states x transitions table, its targets deduplicated by one sort and looked up in sorted
runs of the markings seen so far. It gives the same state numbering, edges and stops as
the one-firing-at-a-time loop (small levels still take that loop).

Each transition is filed under its lowest-numbered input place and tested only in markings
where that place is marked, so a state costs time in the number of *plausible*
transitions, not all of them. States are numbered in BFS order, so the BFS parent chain of
a state is a shortest firing sequence reaching it.

Examples
--------
>>> from petrinet_bim.compose import SegmentKind, compose_kinds
>>> from spatial_graph.vocabulary import Category
>>> space = explore(compose_kinds([SegmentKind(Category.SYM)]))
>>> space.encoding, space.bounded, len(space), space.edge_count
('bits', True, 6, 13)
>>> g = reachability_graph(compose_kinds([SegmentKind(Category.UNI_L)]))
>>> g.number_of_nodes(), g.graph["initial"]
(8, (('s0.L1', 1), ('s0.R1', 1)))
"""

from __future__ import annotations

import gc
import math
import random
from array import array
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import networkx as nx
import numpy as np

from petrinet_bim.limits import DEFAULT_MAX_STATES  # the default cap on explored states
from petrinet_bim.net import Marking, NetError, PetriNet
from spatial_graph.errors import BimanualError, ErrorCode

__all__ = [
    "StateSpace",
    "ExplorationError",
    "StateSpaceTooLarge",
    "UnboundedNet",
    "explore",
    "reachability_graph",
    "fire",
    "enabled",
    "replay",
    "DEFAULT_MAX_STATES",
    "places_safe_by_semiflows",
    "bit_mask",
    "bit_indices",
]


class ExplorationError(BimanualError):
    """Root of the exploration errors (code ``exploration``); carries a marking and a firing
    sequence reaching it."""

    def __init__(self, message: str, marking: Marking, sequence: tuple[str, ...]) -> None:
        super().__init__(ErrorCode.EXPLORATION, message)
        self.marking = marking
        self.sequence = sequence


class StateSpaceTooLarge(ExplorationError):
    """More reachable markings than the cap allows (the last marking found is attached)."""


class UnboundedNet(ExplorationError):
    """The net is unbounded: ``marking`` strictly covers an ancestor on ``sequence``."""


@dataclass(frozen=True, eq=False)
class StateSpace:
    """The explored reachability graph in compact form.

    States are numbered in BFS order (0 is the initial marking). ``markings[i]`` is state
    ``i`` in the net's ``encoding`` (an ``int`` bit mask for ``"bits"``, a count tuple for
    ``"counts"``). Edges of state ``i`` are ``edge_transition[k]`` / ``edge_target[k]`` for
    ``k`` in ``range(offsets[i], offsets[i + 1])`` (transition indices into
    ``net.transitions``). ``parent`` / ``parent_transition`` give the BFS tree (-1 at the
    root). When ``bounded`` is false the exploration stopped early at state
    ``unbounded_at``; when ``truncated`` is true it stopped at the state cap (see
    :func:`explore`'s ``partial``). In both cases the lists hold the part explored so far:
    every marking in them is reachable and every edge is a real firing, but only states
    ``0 .. expanded - 1`` have all their edges (the others have none listed). ``cap``,
    when set, is the number of states at which a truncated exploration stopped, lower
    than the ``max_states`` asked for when the markings are too wide to hold that many
    (:data:`COUNTS_CELLS`). ``offsets``, ``edge_transition`` and ``edge_target`` are
    sequences of ``int``: lists, or ``array('q')`` from the numpy explorer of narrow nets
    (``np.asarray`` reads those without a copy per item). The lists are owned by this
    object: do not mutate them.
    """

    net: PetriNet
    encoding: str
    markings: list
    offsets: list[int] | array
    edge_transition: list[int] | array
    edge_target: list[int] | array
    parent: list[int]
    parent_transition: list[int]
    bounded: bool = True
    unbounded_at: int | None = None
    truncated: bool = False
    expanded_states: int | None = None
    cap: int | None = None

    def __len__(self) -> int:
        return len(self.markings)

    @property
    def complete(self) -> bool:
        """Every reachable marking was explored with all its edges."""
        return self.bounded and not self.truncated

    @property
    def expanded(self) -> int:
        """States ``0 .. expanded - 1`` have all their outgoing edges listed."""
        return len(self.markings) if self.expanded_states is None else self.expanded_states

    @property
    def edge_count(self) -> int:
        """Number of labelled edges (one per enabled transition per state)."""
        return len(self.edge_transition)

    def marking(self, state: int) -> Marking:
        """State ``state`` as a :data:`~petrinet_bim.net.Marking`."""
        m = self.markings[state]
        places = self.net.places
        if self.encoding == "bits":
            return tuple(sorted((places[i].name, 1) for i in bit_indices(m)))
        return tuple(sorted((places[i].name, n) for i, n in enumerate(m) if n))

    def sequence(self, state: int) -> tuple[str, ...]:
        """A shortest firing sequence (transition names) from the initial marking to
        ``state``."""
        seq: list[str] = []
        while self.parent[state] >= 0:
            seq.append(self.net.transitions[self.parent_transition[state]].name)
            state = self.parent[state]
        return tuple(reversed(seq))

    def successors(self, state: int) -> Iterator[tuple[int, int]]:
        """``(transition index, target state)`` of each edge leaving ``state``."""
        for k in range(self.offsets[state], self.offsets[state + 1]):
            yield self.edge_transition[k], self.edge_target[k]

    def state_of(self, marking: Marking) -> int | None:
        """The state number of ``marking``, or ``None`` when it is not reachable."""
        vec = self.net.marking_vector(marking)
        key: object
        if self.encoding == "bits":
            if any(n > 1 for n in vec):
                return None
            key = bit_mask(i for i, n in enumerate(vec) if n)
        else:
            key = vec
        try:
            return self.markings.index(key)
        except ValueError:
            return None


def bit_mask(indices: Iterable[int]) -> int:
    """The ``int`` with bits ``indices`` set, built in time linear in the mask's size (a
    ``sum`` of ``1 << i`` costs the size of the mask per term: quadratic for a marking of
    a million places).

    >>> bit_mask([0, 3, 9]) == 0b1000001001
    True
    """
    idx = list(indices)
    if len(idx) <= 64:
        out = 0
        for i in idx:
            out |= 1 << i
        return out
    buf = bytearray(max(idx) // 8 + 1)
    for i in idx:
        buf[i >> 3] |= 1 << (i & 7)
    return int.from_bytes(buf, "little")


def bit_indices(mask: int) -> list[int]:
    """The indices of the bits set in ``mask`` (``mask >= 0``), ascending, in time linear
    in its size.

    >>> bit_indices(0b1000001001)
    [0, 3, 9]
    """
    if mask.bit_length() <= 256:
        out = []
        while mask:
            low = mask & -mask
            out.append(low.bit_length() - 1)
            mask ^= low
        return out
    raw = np.frombuffer(mask.to_bytes((mask.bit_length() + 7) // 8, "little"), dtype=np.uint8)
    return np.flatnonzero(np.unpackbits(raw, bitorder="little")).tolist()


def _cut(
    net: PetriNet,
    encoding: str,
    markings: list,
    offsets: list[int],
    et: list[int],
    ed: list[int],
    parent: list[int],
    ptrans: list[int],
    expanded: int,
    **flags: object,
) -> StateSpace:
    """A partial :class:`StateSpace`: the edges of states ``>= expanded`` are dropped and
    ``offsets`` padded so that every state has an (empty) edge range."""
    del offsets[expanded + 1 :]
    del et[offsets[expanded] :]
    del ed[offsets[expanded] :]
    offsets.extend([len(et)] * (len(markings) + 1 - len(offsets)))
    return StateSpace(
        net,
        encoding,
        markings,
        offsets,
        et,
        ed,
        parent,
        ptrans,
        expanded_states=expanded,
        **flags,  # type: ignore[arg-type]
    )


def _unit_safe(net: PetriNet) -> bool:
    if any(n > 1 for _, n in net.initial):
        return False
    return all(w == 1 for t in net.transitions for _, w in (*t.pre, *t.post))


def _safe_places(net: PetriNet, m0: int) -> int:
    """Bit mask of places proved 1-safe by a one-token S-invariant: a set ``S`` of places
    (the places of one hand, grouped by :attr:`Place.hand`) that every transition takes
    as many tokens from as it puts into, with one token initially. Such places can never
    get a second token, so firings into them need no safety test. (Sparse: time linear in
    the places and arcs.)"""
    group_of: dict[int, object] = {}
    groups: dict[object, list[int]] = {}
    for i, p in enumerate(net.places):
        if p.hand is not None:
            group_of[i] = p.hand
            groups.setdefault(p.hand, []).append(i)
    if not groups:
        return 0
    idx = net.place_index
    balanced = dict.fromkeys(groups, True)
    for t in net.transitions:
        count: dict[object, int] = {}
        for p, _ in t.pre:
            g = group_of.get(idx(p))
            if g is not None:
                count[g] = count.get(g, 0) + 1
        for p, _ in t.post:
            g = group_of.get(idx(p))
            if g is not None:
                count[g] = count.get(g, 0) - 1
        for g, c in count.items():
            if c:
                balanced[g] = False
    marked = set(bit_indices(m0))
    safe: list[int] = []
    for g, members in groups.items():
        if balanced[g] and sum(i in marked for i in members) == 1:
            safe.extend(members)
    return bit_mask(safe)


#: Most intermediate rows :func:`_semiflows` keeps before it gives up.
SEMIFLOW_ROWS = 400
#: Most elementary steps (row entries combined, support tests) :func:`_semiflows` spends
#: before it gives up: its cost is bounded whatever the net's size or shape.
SEMIFLOW_WORK = 2_000_000


def _prune(
    rows: list[tuple[dict[int, int], dict[int, int]]], first_new: int, budget: list[int]
) -> list[tuple[dict[int, int], dict[int, int]]] | None:
    """``rows`` less those whose support strictly contains another row's, or equals the
    support of an earlier row; the rows before ``first_new`` are minimal among
    themselves already, so only pairs with a new row are tested. ``None`` when
    ``budget[0]`` (decremented per test) runs out."""
    supports = [frozenset(y) for _, y in rows]
    by_place: dict[int, list[int]] = {}
    for k, sup in enumerate(supports):
        for q in sup:
            by_place.setdefault(q, []).append(k)
    dropped = [False] * len(rows)
    for k in range(first_new, len(rows)):
        sup = supports[k]
        seen: set[int] = set()
        for q in sup:  # a row contained in sup holds some place of sup
            for o in by_place[q]:
                if o == k or o in seen:
                    continue
                seen.add(o)
                budget[0] -= len(supports[o])
                other = supports[o]
                if other < sup or (other == sup and o < k):
                    dropped[k] = True
                    break
                if sup < other or (other == sup and k < o):
                    dropped[o] = True
            if dropped[k]:
                break
            if budget[0] < 0:
                return None
    return [r for r, d in zip(rows, dropped, strict=True) if not d]


def _semiflows(net: PetriNet) -> list[dict[int, int]] | None:
    """The minimal P-semiflows of ``net`` (non-negative place weightings ``y``, as
    ``{place index: weight}``, that no transition changes), or ``None`` when the
    elimination gives up.

    They come from the Farkas (Fourier-Motzkin) elimination on the incidence matrix, with
    rows of non-minimal support dropped. The matrix is sparse (a row holds the transitions
    its places touch), so the cost follows the arcs, not places x transitions; it gives up
    when more than :data:`SEMIFLOW_ROWS` rows build up or after :data:`SEMIFLOW_WORK`
    elementary steps, which keeps the cost small for foreign nets of any shape and size.
    """
    idx = net.place_index
    n_t = len(net.transitions)
    rows: list[tuple[dict[int, int], dict[int, int]]] = [
        ({}, {i: 1}) for i in range(len(net.places))
    ]
    for j, t in enumerate(net.transitions):
        for q, w in t.pre:
            c = rows[idx(q)][0]
            c[j] = c.get(j, 0) - w
        for q, w in t.post:
            c = rows[idx(q)][0]
            c[j] = c.get(j, 0) + w
    for c, _ in rows:
        for j in [j for j, v in c.items() if v == 0]:
            del c[j]
    budget = [SEMIFLOW_WORK]
    for j in range(n_t):
        pos = [r for r in rows if r[0].get(j, 0) > 0]
        neg = [r for r in rows if r[0].get(j, 0) < 0]
        budget[0] -= len(rows)
        if not pos and not neg:
            if len(rows) > SEMIFLOW_ROWS:
                return None
            continue
        new = [r for r in rows if j not in r[0]]
        first_new = len(new)
        if len(pos) * len(neg) > budget[0]:
            return None
        for ca, ya in pos:
            for cb, yb in neg:
                ka, kb = -cb[j], ca[j]
                c = {}
                for x in ca.keys() | cb.keys():
                    v = ka * ca.get(x, 0) + kb * cb.get(x, 0)
                    if v:
                        c[x] = v
                y = {q: ka * ya.get(q, 0) + kb * yb.get(q, 0) for q in ya.keys() | yb.keys()}
                budget[0] -= len(c) + len(y)
                g = math.gcd(*c.values(), *y.values())
                if g > 1:
                    c = {x: v // g for x, v in c.items()}
                    y = {q: v // g for q, v in y.items()}
                new.append((c, y))
        if budget[0] < 0:
            return None
        keep = _prune(new, first_new, budget)
        if keep is None or len(keep) > SEMIFLOW_ROWS:
            return None
        rows = keep
    return [y for _, y in rows]


def _semiflow_safe(net: PetriNet, m0: int) -> int:
    """Bit mask of places proved 1-safe by a P-semiflow ``y`` with ``y . M0 = 1``: every
    reachable marking keeps ``y . M = 1``, so a place with weight at least one never holds
    two tokens. Used for nets without hand places (whose one-token groups
    :func:`_safe_places` already knows)."""
    flows = _semiflows(net)
    if flows is None:
        return 0
    marked = set(bit_indices(m0))
    safe: set[int] = set()
    for y in flows:
        if sum(v for q, v in y.items() if q in marked) == 1:
            safe.update(y)
    return bit_mask(safe)


def places_safe_by_semiflows(net: PetriNet) -> frozenset[str]:
    """The places that no reachable marking can give two tokens, by one-token P-semiflows
    (see :func:`_semiflow_safe`); empty when the elimination gives up.

    >>> from petrinet_bim.net import Place, Transition
    >>> ring = PetriNet("ring", (Place("a"), Place("b")), (Transition("t", (("a", 1),),
    ...     (("b", 1),)), Transition("u", (("b", 1),), (("a", 1),))), (("a", 1),))
    >>> sorted(places_safe_by_semiflows(ring))
    ['a', 'b']
    """
    if any(n > 1 for _, n in net.initial):
        return frozenset()
    m0 = bit_mask(net.place_index(p) for p, _ in net.initial)
    mask = _semiflow_safe(net, m0)
    return frozenset(net.places[i].name for i in bit_indices(mask))


#: Nets of at most this many places take :func:`_explore_bits_narrow`: a marking fits a
#: ``uint64`` and, below ``2**61 - 1``, is its own hash (no collisions in the dictionary).
NARROW_PLACES = 60
#: A BFS level of at least this many states is expanded in numpy, smaller ones in Python
#: (numpy's fixed cost per call outweighs its speed on a handful of states).
VECTOR_FRONTIER = 100
#: Dictionary insertions one small level expanded in numpy is worth (about 100 us): a
#: small level after large ones stays in numpy until the dictionary is cheap to refill.
CATCH_UP = 2000
#: Most (state, transition) cells one numpy expansion step holds (memory bound).
VECTOR_CELLS = 1 << 18
#: A level's targets are sorted packed with their edge positions when both fit this many
#: bits together (one ``sort``), else by a stable ``argsort``.
PACK_BITS = 64


class _NarrowTables:
    """Per-transition masks of a narrow net, in the order the BFS tries transitions:
    first those without input places, then by lowest input place, then net order (the
    order :func:`_explore_bits` lists the edges of a state in)."""

    def __init__(self, net: PetriNet) -> None:
        idx = net.place_index
        rows = []
        for ti, t in enumerate(net.transitions):
            pm = bit_mask(idx(p) for p, _ in t.pre)
            po = bit_mask(idx(p) for p, _ in t.post)
            rank = (pm & -pm).bit_length() if pm else 0  # 0: no input place, first
            rows.append((rank, ti, pm, po & ~pm, pm ^ po))
        rows.sort()
        self.width = len(net.places)
        self.count = len(rows)
        self.pre = np.array([r[2] for r in rows], dtype=np.uint64)
        self.test = np.array([r[3] for r in rows], dtype=np.uint64)
        self.toggle = np.array([r[4] for r in rows], dtype=np.uint64)
        self.trans = np.array([r[1] for r in rows], dtype=np.int64)
        #: (pre, places to test for a second token, toggle, transition), first those
        #: without input places, then per lowest input place
        self.always = [(pm, q, d, t) for r, t, pm, q, d in rows if r == 0]
        self.by_first: list[list[tuple[int, int, int, int]]] = [[] for _ in net.places]
        for r, t, pm, q, d in rows:
            if r:
                self.by_first[r - 1].append((pm, q, d, t))
        self.live = bit_mask(p for p, es in enumerate(self.by_first) if es)


class _Stop(Exception):
    """The BFS stopped while expanding state ``i``: at the state cap (``cap``) or at a
    firing that doubles a token (not ``cap``)."""

    def __init__(self, i: int, cap: bool) -> None:
        self.i = i
        self.cap = cap


class _Built:
    """The growing state space of :func:`_explore_bits_narrow`: per state a Python list
    entry (marking, BFS parent and transition), the edges in chunks (numpy arrays or
    lists, one per level) joined once at the end into ``array('q')``."""

    def __init__(self, m0: int) -> None:
        self.markings: list[int] = [m0]
        self.parent = [-1]
        self.ptrans = [-1]
        self.ends: list = [[0]]  # chunks of offsets[1:], and offsets[0]
        self.et: list = []
        self.ed: list = []
        self.edges = 0

    def arrays(self) -> tuple[array, array, array]:
        """``(offsets, edge_transition, edge_target)`` as ``array('q')`` (one copy each)."""
        out = []
        for chunks in (self.ends, self.et, self.ed):
            a = array("q")
            for c in chunks:  # each chunk copied once, straight from its buffer
                if isinstance(c, list):
                    a.extend(c)
                else:
                    a.frombytes(c.astype(np.int64, copy=False).view(np.uint8))
            out.append(a)
        return out[0], out[1], out[2]


class _Visited:
    """The markings found so far and their state numbers, kept twice, each brought up
    to date only when used: a dictionary (for levels expanded one firing at a time) and
    sorted runs of ``uint64`` markings (for levels expanded in numpy, looked up with
    ``searchsorted``; a run is merged with the one before it once it is at least half
    its size, so there are about ``log2`` of the states many)."""

    def __init__(self, markings: list[int]) -> None:
        self.markings = markings
        self.index = dict(zip(markings, range(len(markings)), strict=True))
        self.in_index = len(markings)
        self.runs: list[tuple[np.ndarray, np.ndarray]] = []
        self.in_runs = 0

    def dictionary(self) -> dict[int, int]:
        """The dictionary, with every state found so far."""
        ms, k = self.markings, self.in_index
        if k < len(ms):
            self.index.update(zip(ms[k:], range(k, len(ms)), strict=True))
            self.in_index = len(ms)
        return self.index

    def lag(self) -> int:
        """States the dictionary does not hold yet."""
        return len(self.markings) - self.in_index

    def add_run(self, keys: np.ndarray, ids: np.ndarray) -> None:
        """Add states ``ids`` of sorted markings ``keys`` (the newest states)."""
        runs = self.runs
        runs.append((keys, ids))
        while len(runs) > 1 and 2 * len(runs[-1][0]) >= len(runs[-2][0]):
            (ka, ia), (kb, ib) = runs[-2], runs.pop()
            at = np.searchsorted(ka, kb)
            runs[-1] = (np.insert(ka, at, kb), np.insert(ia, at, ib))
        self.in_runs += len(keys)

    def lookup(self, keys: np.ndarray) -> np.ndarray:
        """The state number of each of the sorted distinct ``keys`` (-1: not found)."""
        ms, k = self.markings, self.in_runs
        if k < len(ms):
            new = np.array(ms[k:], dtype=np.uint64)
            order = np.argsort(new)
            self.add_run(new[order], order + k)
        out = np.full(len(keys), -1, dtype=np.int64)
        for run, ids in self.runs:
            at = np.searchsorted(run, keys)
            np.minimum(at, len(run) - 1, out=at)
            hit = run[at] == keys
            out[hit] = ids[at[hit]]
        return out


def _expand_python(
    tab: _NarrowTables, lo: int, hi: int, b: _Built, index: dict[int, int], max_states: int
) -> None:
    """Expand states ``lo .. hi - 1`` one firing at a time (small BFS levels)."""
    markings, parent, ptrans = b.markings, b.parent, b.ptrans
    setdefault = index.setdefault
    n = len(markings)
    always, by_first, live = tab.always, tab.by_first, tab.live
    ts: list[int] = []
    js: list[int] = []
    ends: list[int] = []
    base = b.edges
    try:
        for i in range(lo, hi):
            m = markings[i]
            bits = m & live
            group = always
            while True:
                for pm, q, d, t in group:
                    if m & pm != pm:
                        continue
                    if m & q:
                        raise _Stop(i, False)
                    m2 = m ^ d
                    j = setdefault(m2, n)
                    if j == n:
                        if n >= max_states:
                            del index[m2]
                            raise _Stop(i, True)
                        markings.append(m2)
                        parent.append(i)
                        ptrans.append(t)
                        n += 1
                    ts.append(t)
                    js.append(j)
                if not bits:
                    break
                low = bits & -bits
                bits ^= low
                group = by_first[low.bit_length() - 1]
            ends.append(base + len(js))
    finally:  # a stop keeps the edges so far: the cut drops those of unfinished states
        b.et.append(ts)
        b.ed.append(js)
        b.ends.append(ends)
        b.edges += len(js)


def _level_edges(
    tab: _NarrowTables, marks: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(source row, column, target marking, doubles a token)`` of every enabled firing
    of ``marks``, by row, then column (the BFS order of edges)."""
    step = max(1, VECTOR_CELLS // max(1, tab.count))
    parts = []
    for s in range(0, len(marks), step):
        chunk = marks[s : s + step, None]
        flat = np.flatnonzero((chunk & tab.pre) == tab.pre)
        rows, cols = np.divmod(flat, tab.count)
        src = chunk[rows, 0]
        parts.append((rows + s, cols, src ^ tab.toggle[cols], (src & tab.test[cols]) != 0))
    if len(parts) == 1:
        return parts[0]
    return tuple(np.concatenate(p) for p in zip(*parts, strict=True))  # type: ignore[return-value]


def _groups(
    targets: np.ndarray, width: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(distinct targets sorted, position of each one's first edge, edge positions
    sorted by target, where each distinct target starts in them)``: one sort of the
    targets with each edge's position in the low bits when marking and position fit
    :data:`PACK_BITS` together (else a stable ``argsort``)."""
    e = len(targets)
    pos_bits = max(1, e.bit_length())
    if width + pos_bits <= PACK_BITS:
        packed = np.sort((targets << np.uint64(pos_bits)) | np.arange(e, dtype=np.uint64))
        keys = packed >> np.uint64(pos_bits)
        order = (packed & np.uint64((1 << pos_bits) - 1)).astype(np.int64)
    else:
        order = np.argsort(targets, kind="stable")
        keys = targets[order]
    starts = np.flatnonzero(np.concatenate((keys[:1] == keys[:1], keys[1:] != keys[:-1])))
    return keys[starts], order[starts], order, starts


def _expand_numpy(
    tab: _NarrowTables,
    lo: int,
    front: np.ndarray,
    b: _Built,
    seen: _Visited,
    max_states: int,
) -> np.ndarray:
    """Expand the states ``lo ..`` whose markings are ``front`` in numpy, with the same
    numbering, edges and stops as :func:`_expand_python`: the targets are sorted with
    their edge positions, the distinct ones not seen before are the new states, numbered
    by the position of the first edge that reaches each (the order the
    one-firing-at-a-time loop finds them). Returns the new states' markings."""
    n = len(b.markings)
    rows, cols, targets, doubles = _level_edges(tab, front)
    e = len(targets)
    uniq, first, order, starts = _groups(targets, tab.width)
    ids = seen.lookup(uniq)
    new = np.flatnonzero(ids < 0)
    new = new[np.argsort(first[new], kind="stable")]
    at = first[new]  # the edge that finds each new state, ascending
    bad = int(np.argmax(doubles)) if doubles.any() else None
    room = max_states - n
    cut = int(at[room]) if len(new) > room else None
    if bad is not None and (cut is None or bad <= cut):
        raise _Stop(lo + int(rows[bad]), False)
    if cut is not None:
        new, at = new[:room], at[:room]
    ids[new] = np.arange(n, n + len(new))
    target_ids = np.empty(e, dtype=np.int64)
    target_ids[order] = np.repeat(ids, np.diff(np.append(starts, e)))
    fresh = uniq[new]
    b.markings.extend(fresh.tolist())
    b.parent.extend((rows[at] + lo).tolist())
    b.ptrans.extend(tab.trans[cols[at]].tolist())
    ends = np.cumsum(np.bincount(rows, minlength=len(front))) + b.edges
    if cut is not None:
        stop = int(rows[cut])  # the states before it were fully expanded
        m = int(ends[stop - 1] - b.edges) if stop else 0
        b.et.append(tab.trans[cols[:m]])
        b.ed.append(target_ids[:m])
        b.ends.append(ends[:stop])
        b.edges += m
        raise _Stop(lo + stop, True)
    kept = np.sort(new)  # uniq is sorted: so are its new entries taken in index order
    seen.add_run(uniq[kept], ids[kept])
    b.et.append(tab.trans[cols])
    b.ed.append(target_ids)
    b.ends.append(ends)
    b.edges += e
    return fresh


def _explore_bits_narrow(
    net: PetriNet, max_states: int, partial: bool, m0: int
) -> StateSpace | None:
    """:func:`_explore_bits` for nets of at most :data:`NARROW_PLACES` places: the same BFS
    (state numbering, edges, stops), one level at a time, each wide level in numpy.

    A marking is the bit mask itself (it fits a ``uint64``); a level's firings are a
    states x transitions table of ``m & pre == pre`` tests, its targets ``m ^ (pre ^
    post)``. The edge lists (``offsets``, ``edge_transition``, ``edge_target``) are
    ``array('q')``: filled from numpy in one copy, read back by the checks in one copy.
    ``None`` when a firing would double a token (the caller then counts tokens)."""
    tab = _NarrowTables(net)
    b = _Built(m0)
    seen = _Visited(b.markings)
    lo = 0
    small = 0  # consecutive small levels
    front: np.ndarray | None = None  # the markings of the level, when numpy made them
    try:
        while lo < len(b.markings):
            hi = len(b.markings)
            small = small + 1 if hi - lo < VECTOR_FRONTIER else 0
            # a small level goes to Python once bringing the dictionary up to date costs
            # no more than the small levels numpy took meanwhile
            if small and seen.lag() <= CATCH_UP * (small - 1):
                _expand_python(tab, lo, hi, b, seen.dictionary(), max_states)
                seen.in_index = len(b.markings)
                front = None
            else:
                if front is None:
                    front = np.array(b.markings[lo:hi], dtype=np.uint64)
                front = _expand_numpy(tab, lo, front, b, seen, max_states)
            lo = hi
    except _Stop as stop:
        if not stop.cap:
            return None
        offsets, et, ed = b.arrays()
        args = (net, "bits", b.markings, offsets, et, ed, b.parent, b.ptrans)
        if partial:
            return _cut(*args, stop.i, truncated=True)
        full = StateSpace(*args)
        raise StateSpaceTooLarge(
            f"more than {max_states} reachable markings",
            full.marking(stop.i),
            full.sequence(stop.i),
        ) from None
    offsets, et, ed = b.arrays()
    return StateSpace(net, "bits", b.markings, offsets, et, ed, b.parent, b.ptrans)


def _explore_bits(net: PetriNet, max_states: int, partial: bool) -> StateSpace | None:
    """Bit-mask BFS; ``None`` when a firing would double a token (not 1-safe).

    The BFS works on *keys*: the marking in the low ``len(places)`` bits and above them a
    Zobrist hash of it (the XOR of one random 61-bit word per marked place). A firing
    toggles the bits ``pre ^ post`` of the marking and the words of those places, so a
    key is updated by one XOR with a word precomputed per transition. The hash bits are
    there for the dictionary: ``hash(int)`` is the value modulo ``2**61 - 1``, which maps
    bit ``i`` and bit ``i + 61`` to the same residue, so plain bit-mask markings of a net
    with more than 61 places collide in bulk (9,409 markings of a 194-place net share
    1,791 hash values) and every lookup walks a chain of equality tests.
    """
    idx = net.place_index
    np_ = len(net.places)
    m0 = bit_mask(idx(p) for p, _ in net.initial)
    if np_ <= NARROW_PLACES:
        return _explore_bits_narrow(net, max_states, partial, m0)
    safe = _safe_places(net, m0)
    if not any(p.hand is not None for p in net.places):
        safe |= _semiflow_safe(net, m0)
    if np_ * (len(net.transitions) + np_) > DENSE_BITS:
        return _explore_bits_sparse(net, max_states, partial, m0, safe)
    pre_m = [sum(1 << idx(p) for p, _ in t.pre) for t in net.transitions]
    post_m = [sum(1 << idx(p) for p, _ in t.post) for t in net.transitions]
    unsafe = ~safe
    rnd = random.Random(0x5EED)
    words = [rnd.getrandbits(61) << np_ for _ in range(np_)]

    def key(mask: int) -> int:
        k = mask
        while mask:
            low = mask & -mask
            k ^= words[low.bit_length() - 1]
            mask ^= low
        return k

    # Each transition is filed under its lowest input place: (other inputs, places to
    # test for a second token, key toggle, index). A group whose transitions all have one
    # input and need no test takes the fast path (no test at all).
    by_first: list[list[tuple[int, int, int, int]]] = [[] for _ in net.places]
    always: list[tuple[int, int, int, int]] = []
    for ti, (pm, po) in enumerate(zip(pre_m, post_m, strict=True)):
        entry = (pm & (pm - 1), po & ~pm & unsafe, key(pm ^ po), ti)
        if pm:
            by_first[(pm & -pm).bit_length() - 1].append(entry)
        else:
            always.append(entry)
    # fast is None for a fast group of one transition (entries is then its (toggle, index))
    groups: list[tuple[bool | None, tuple[int, ...], tuple]] = []
    live = 0
    for p, es in enumerate(by_first):
        if es:
            live |= 1 << p
        fast = all(need == 0 and q == 0 for need, q, _, _ in es)
        ts = tuple(t for *_, t in es)
        if fast and len(es) == 1:
            groups.append((None, ts, (es[0][2], es[0][3])))
        else:
            groups.append((fast, ts, tuple((d, t) for _, _, d, t in es) if fast else tuple(es)))
    k0 = key(m0)
    keys = [k0]
    index = {k0: 0}
    offsets = [0]
    et: list[int] = []
    ed: list[int] = []
    parent = [-1]
    ptrans = [-1]
    setdefault = index.setdefault
    add_key = keys.append
    add_t = et.append
    ext_t = et.extend
    add_d = ed.append
    add_off = offsets.append
    add_parent = parent.append
    add_ptrans = ptrans.append
    low_mask = (1 << np_) - 1
    n = 1

    class _Cap(Exception):
        """The cap was reached while expanding state ``i``."""

        def __init__(self, i: int) -> None:
            self.i = i

    def too_large(i: int) -> Exception:
        if partial:
            return _Cap(i)
        markings = [k & low_mask for k in keys]
        space = StateSpace(net, "bits", markings, offsets, et, ed, parent, ptrans)
        return StateSpaceTooLarge(
            f"more than {max_states} reachable markings", space.marking(i), space.sequence(i)
        )

    has_always = bool(always)
    try:
        for i, m in enumerate(keys):  # keys grows while it is iterated: that is the BFS queue
            for need, q, d, t in always if has_always else ():
                if m & need != need:
                    continue
                if m & q:
                    return None
                j = setdefault(m ^ d, n)
                if j == n:
                    if n >= max_states:
                        raise too_large(i)
                    add_key(m ^ d)
                    add_parent(i)
                    add_ptrans(t)
                    n += 1
                add_t(t)
                add_d(j)
            bits = m & live
            while bits:
                low = bits & -bits
                bits ^= low
                fast, ts, entries = groups[low.bit_length() - 1]
                if fast is None:  # one transition, no test: the commonest case
                    d, t = entries
                    m2 = m ^ d
                    j = setdefault(m2, n)
                    if j == n:
                        if n >= max_states:
                            raise too_large(i)
                        add_key(m2)
                        add_parent(i)
                        add_ptrans(t)
                        n += 1
                    add_t(t)
                    add_d(j)
                elif fast:
                    ext_t(ts)
                    for d, t in entries:
                        m2 = m ^ d
                        j = setdefault(m2, n)
                        if j == n:
                            if n >= max_states:
                                raise too_large(i)
                            add_key(m2)
                            add_parent(i)
                            add_ptrans(t)
                            n += 1
                        add_d(j)
                else:
                    for need, q, d, t in entries:
                        if m & need != need:
                            continue
                        if m & q:
                            return None
                        m2 = m ^ d
                        j = setdefault(m2, n)
                        if j == n:
                            if n >= max_states:
                                raise too_large(i)
                            add_key(m2)
                            add_parent(i)
                            add_ptrans(t)
                            n += 1
                        add_t(t)
                        add_d(j)
            add_off(len(ed))
    except _Cap as cap:
        markings = [k & low_mask for k in keys]
        return _cut(net, "bits", markings, offsets, et, ed, parent, ptrans, cap.i, truncated=True)
    markings = [k & low_mask for k in keys]
    return StateSpace(net, "bits", markings, offsets, et, ed, parent, ptrans)


#: Above this many places x (transitions + places), :func:`_explore_bits` builds its
#: per-transition masks lazily (:func:`_explore_bits_sparse`): a mask is an ``int`` as
#: wide as the highest place it names, so building one per transition (and one hash word
#: per place) up front costs that many bits (2.5 GB for a chain of 200,000 places).
DENSE_BITS = 1 << 26


def _explore_bits_sparse(
    net: PetriNet, max_states: int, partial: bool, m0: int, safe: int
) -> StateSpace | None:
    """:func:`_explore_bits` for big nets: the same BFS (the same state numbering, edges
    and verdicts), with each transition's masks built the first time it is tested, so
    time and memory follow the part of the net the capped exploration touches, not
    places x transitions. The dictionary key is the marking with a 61-bit Zobrist hash
    above it, as there."""
    idx = net.place_index
    np_ = len(net.places)
    pre_i = [tuple(idx(p) for p, _ in t.pre) for t in net.transitions]
    post_i = [tuple(idx(p) for p, _ in t.post) for t in net.transitions]
    rnd = random.Random(0x5EED)
    words = [rnd.getrandbits(61) for _ in range(np_)]  # small: shifted when used
    by_first: dict[int, list[int]] = {}
    always: list[int] = []
    for ti, pr in enumerate(pre_i):
        if pr:
            by_first.setdefault(min(pr), []).append(ti)
        else:
            always.append(ti)
    live = bit_mask(by_first)
    built: dict[int, tuple[int, int, int]] = {}

    def entry(ti: int) -> tuple[int, int, int]:
        """(other inputs, places to test for a second token, key toggle) of ``ti``."""
        e = built.get(ti)
        if e is None:
            pm, po = bit_mask(pre_i[ti]), bit_mask(post_i[ti])
            h = 0
            for q in set(pre_i[ti]) ^ set(post_i[ti]):
                h ^= words[q]
            e = (pm & (pm - 1), po & ~pm & ~safe, (pm ^ po) | (h << np_))
            built[ti] = e
        return e

    h0 = 0
    for q in bit_indices(m0):
        h0 ^= words[q]
    k0 = m0 | (h0 << np_)
    keys = [k0]
    index = {k0: 0}
    offsets = [0]
    et: list[int] = []
    ed: list[int] = []
    parent = [-1]
    ptrans = [-1]
    low_mask = (1 << np_) - 1
    n = 1
    i = 0
    while i < len(keys):
        m = keys[i]
        firsts = bit_indices(m & live) if m & live else []
        for group in (always, *(by_first[q] for q in firsts)):
            for t in group:
                need, q, d = entry(t)
                if m & need != need:
                    continue
                if m & q:
                    return None
                m2 = m ^ d
                j = index.setdefault(m2, n)
                if j == n:
                    if n >= max_states:
                        markings = [k & low_mask for k in keys]
                        if partial:
                            return _cut(
                                net,
                                "bits",
                                markings,
                                offsets,
                                et,
                                ed,
                                parent,
                                ptrans,
                                i,
                                truncated=True,
                            )
                        space = StateSpace(net, "bits", markings, offsets, et, ed, parent, ptrans)
                        raise StateSpaceTooLarge(
                            f"more than {max_states} reachable markings",
                            space.marking(i),
                            space.sequence(i),
                        )
                    keys.append(m2)
                    parent.append(i)
                    ptrans.append(t)
                    n += 1
                et.append(t)
                ed.append(j)
        offsets.append(len(ed))
        i += 1
    markings = [k & low_mask for k in keys]
    return StateSpace(net, "bits", markings, offsets, et, ed, parent, ptrans)


#: Most token counts the count-vector explorer holds (states x places; 400 MB of
#: references): past it the exploration is capped below ``max_states`` (the space's
#: :attr:`StateSpace.cap` says where), so a net of 200,000 places with a few tokens more
#: than one still stops within memory. Four times as many counts may be copied.
COUNTS_CELLS = 50_000_000


def _explore_counts(net: PetriNet, max_states: int, partial: bool) -> StateSpace:
    """Count-vector BFS with the Karp-Miller covering test against BFS-tree ancestors.

    The test is skipped when P-semiflows cover every place (the net is then structurally
    bounded: no marking strictly covers another reachable one on a path), and otherwise
    only ancestors with fewer tokens are compared (a strictly covered marking has fewer).
    """
    idx = net.place_index
    n = len(net.places)
    flows = _semiflows(net)
    covered = set().union(*flows) if flows else set()
    test_cover = len(covered) < n
    pre = [tuple((idx(p), w) for p, w in t.pre) for t in net.transitions]
    delta = []
    for t in net.transitions:
        d: dict[int, int] = {}
        for p, w in t.pre:
            d[idx(p)] = d.get(idx(p), 0) - w
        for p, w in t.post:
            d[idx(p)] = d.get(idx(p), 0) + w
        delta.append(tuple(sorted((i, v) for i, v in d.items() if v)))
    # a marking is a tuple of n counts: bound the cells held and the cells copied
    cap = min(max_states, max(1, COUNTS_CELLS // max(1, n)))
    copies_left = COUNTS_CELLS * 4 // max(1, n)
    by_first: list[list[int]] = [[] for _ in range(n)]
    always: list[int] = []
    for ti, pr in enumerate(pre):
        if pr:
            by_first[min(i for i, _ in pr)].append(ti)
        else:
            always.append(ti)
    m0 = net.marking_vector(net.initial)
    markings: list[tuple[int, ...]] = [m0]
    index = {m0: 0}
    offsets = [0]
    et: list[int] = []
    ed: list[int] = []
    parent = [-1]
    ptrans = [-1]
    pumped: int | None = None  # a state strictly covering an ancestor: unbounded
    sums = [sum(m0)]
    i = 0
    while i < len(markings):
        m = markings[i]
        cands = list(always)
        for p, c in enumerate(m):
            if c:
                cands.extend(by_first[p])
        for t in cands:
            if all(m[p] >= w for p, w in pre[t]):
                copies_left -= 1
                if copies_left < 0 and pumped is None:
                    if partial:
                        return _cut(
                            net,
                            "counts",
                            markings,
                            offsets,
                            et,
                            ed,
                            parent,
                            ptrans,
                            i,
                            truncated=True,
                            cap=len(markings),
                        )
                    raise StateSpaceTooLarge(
                        f"more than {COUNTS_CELLS * 4} token counts copied "
                        f"(markings of {n} places)",
                        net.marking_of(m),
                        StateSpace(
                            net, "counts", markings, offsets, et, ed, parent, ptrans
                        ).sequence(i),
                    )
                v = list(m)
                for p, d in delta[t]:
                    v[p] += d
                m2 = tuple(v)
                j = index.get(m2)
                if j is None:
                    j = len(markings)
                    index[m2] = j
                    markings.append(m2)
                    parent.append(i)
                    ptrans.append(t)
                    s2 = sum(m2)
                    sums.append(s2)
                    a = i if test_cover else -1
                    while a >= 0 and pumped is None:
                        if sums[a] < s2 and all(
                            x >= y for x, y in zip(m2, markings[a], strict=True)
                        ):
                            pumped = j  # finish expanding state i, then stop
                        a = parent[a]
                    if j >= cap and partial and pumped is None:
                        return _cut(
                            net,
                            "counts",
                            markings,
                            offsets,
                            et,
                            ed,
                            parent,
                            ptrans,
                            i,
                            truncated=True,
                            cap=cap,
                        )
                    if j >= cap and pumped is None:
                        space = StateSpace(net, "counts", markings, offsets, et, ed, parent, ptrans)
                        raise StateSpaceTooLarge(
                            f"more than {cap} reachable markings"
                            + ("" if cap == max_states else f" of {n} places (memory cap)"),
                            space.marking(j),
                            space.sequence(j),
                        )
                et.append(t)
                ed.append(j)
        offsets.append(len(et))
        i += 1
        if pumped is not None:
            return _cut(
                net,
                "counts",
                markings,
                offsets,
                et,
                ed,
                parent,
                ptrans,
                i,
                bounded=False,
                unbounded_at=pumped,
            )
    return StateSpace(net, "counts", markings, offsets, et, ed, parent, ptrans)


def explore(
    net: PetriNet, *, max_states: int = DEFAULT_MAX_STATES, partial: bool = False
) -> StateSpace:
    """The reachability graph of ``net`` in compact form (see the module docstring).

    Returns a :class:`StateSpace` with ``bounded=False`` for an unbounded net. When more
    than ``max_states`` markings are reachable it raises :class:`StateSpaceTooLarge`, or,
    with ``partial``, returns the part explored so far with ``truncated=True`` (memory
    stays bounded by the cap either way).

    >>> from petrinet_bim.compose import SegmentKind, compose_kinds
    >>> from spatial_graph.vocabulary import Category
    >>> part = explore(compose_kinds([SegmentKind(Category.UNCOORD_BI)]), max_states=5,
    ...                partial=True)
    >>> part.truncated, len(part), part.expanded < len(part)
    (True, 5, True)
    """
    enabled_gc = gc.isenabled()
    gc.disable()  # millions of small acyclic objects: the cyclic collector only costs time
    try:
        if _unit_safe(net):
            space = _explore_bits(net, max_states, partial)
            if space is not None:
                return space
        return _explore_counts(net, max_states, partial)
    finally:
        if enabled_gc:
            gc.enable()


def reachability_graph(net: PetriNet, *, max_states: int = DEFAULT_MAX_STATES) -> nx.DiGraph:
    """The reachability graph of ``net`` as a :class:`networkx.DiGraph`.

    Nodes are :data:`~petrinet_bim.net.Marking` tuples (hashable); each edge carries
    ``transitions``, the sorted names of the transitions leading from one marking to the
    other (two transitions with the same arcs, as the two ``sym`` pauses, share an edge).
    Graph attributes: ``initial`` and ``final`` markings and ``net`` (the net's name).
    Raises :class:`UnboundedNet` for an unbounded net and :class:`StateSpaceTooLarge`
    beyond ``max_states`` markings.
    """
    space = explore(net, max_states=max_states)
    if not space.bounded:
        at = space.unbounded_at
        assert at is not None  # set together with bounded=False
        raise UnboundedNet("the net is unbounded", space.marking(at), space.sequence(at))
    g = nx.DiGraph(initial=net.initial, final=net.final, net=net.name)
    nodes = [space.marking(i) for i in range(len(space))]
    g.add_nodes_from(nodes)
    names = [t.name for t in net.transitions]
    labels: dict[tuple[int, int], list[str]] = {}
    for i in range(len(space)):
        for t, j in space.successors(i):
            labels.setdefault((i, j), []).append(names[t])
    g.add_edges_from(
        (nodes[i], nodes[j], {"transitions": tuple(sorted(ts))}) for (i, j), ts in labels.items()
    )
    return g


def enabled(net: PetriNet, marking: Marking) -> tuple[str, ...]:
    """Names of the transitions enabled in ``marking`` (guards as free choice).

    >>> from petrinet_bim.compose import SegmentKind, compose_kinds
    >>> from spatial_graph.vocabulary import Category
    >>> enabled(compose_kinds([SegmentKind(Category.SYM)]), (("s0.L1", 1), ("s0.R1", 1)))
    ('s0.start',)
    """
    have = dict(marking)
    return tuple(t.name for t in net.transitions if all(have.get(p, 0) >= w for p, w in t.pre))


def fire(net: PetriNet, marking: Marking, transition: str) -> Marking:
    """The marking after firing ``transition`` in ``marking``; :class:`NetError` (a
    ``ValueError``) when it is not enabled."""
    t = net.transition(transition)
    have = dict(marking)
    for p, w in t.pre:
        if have.get(p, 0) < w:
            raise NetError(f"transition {transition!r} is not enabled in {marking}")
        have[p] -= w
    for p, w in t.post:
        have[p] = have.get(p, 0) + w
    return tuple(sorted((p, n) for p, n in have.items() if n))


def replay(net: PetriNet, sequence: tuple[str, ...] | list[str]) -> Marking:
    """The marking reached by firing ``sequence`` from the initial marking."""
    m = tuple(sorted(net.initial))
    for name in sequence:
        m = fire(net, m, name)
    return m
