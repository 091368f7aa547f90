"""Shared hypothesis strategies of segment kinds for the net tests."""

from __future__ import annotations

from hypothesis import strategies as st

from petrinet_bim.compose import SegmentKind
from spatial_graph.vocabulary import Category, Grounding, Sync

ALL_KINDS: tuple[SegmentKind, ...] = (
    *(SegmentKind(c) for c in Category if c not in (Category.SYM, Category.LOOSELY)),
    *(SegmentKind(Category.SYM, grounding=g) for g in Grounding),
    *(SegmentKind(Category.LOOSELY, sync=s) for s in Sync),
)

kinds = st.lists(st.sampled_from(ALL_KINDS), min_size=1, max_size=12)
