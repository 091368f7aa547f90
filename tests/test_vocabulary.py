"""Tests of the vocabulary and the paper's tables as data."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from spatial_graph.vocabulary import (
    CONTRADICTORY,
    DEFAULT_TYPES,
    GROUPS,
    PERMUTATIONS,
    TABLE_III,
    Category,
    Group,
    Hand,
    SpatialType,
    allowed_categories,
    group_of,
    leader_of,
)


def test_nine_permutations_three_contradictory() -> None:
    assert len(set(PERMUTATIONS)) == 9
    assert len(CONTRADICTORY) == 3
    assert all(p in PERMUTATIONS for p in CONTRADICTORY)
    assert all(group_of(*p) is None for p in CONTRADICTORY)
    assert {p for p in PERMUTATIONS if group_of(*p) is not None} == set(GROUPS)


def test_groups_by_goal() -> None:
    for (edge, node), group in GROUPS.items():
        expected = {
            SpatialType.UNSPECIFIED: {Group.A},
            SpatialType.GLOBAL: {Group.B},
            SpatialType.RELATIVE: {Group.C, Group.D},
        }[node]
        assert group in expected
        assert (group is Group.D) == (edge is SpatialType.RELATIVE)


def test_table_iii_is_complete_and_mirror_symmetric() -> None:
    assert set(TABLE_III) == {(r, left) for r in Group for left in Group}
    for (right, left), cats in TABLE_III.items():
        assert {c.mirrored() for c in cats} == set(TABLE_III[(left, right)])


def test_defaults_fit_table_iii() -> None:
    for category, types in DEFAULT_TYPES.items():
        left = group_of(*types[Hand.LEFT])
        right = group_of(*types[Hand.RIGHT])
        assert left is not None and right is not None
        assert category in allowed_categories(right, left)
    assert Category.LOOSELY not in DEFAULT_TYPES


def test_parse_alias_and_error() -> None:
    assert Category.parse("uncoord_bim") is Category.UNCOORD_BI
    assert Category.parse("sym") is Category.SYM
    with pytest.raises(ValueError, match="valid: uni_l"):
        Category.parse("bimanual")


@given(st.sampled_from(list(Category)))
def test_mirror_is_an_involution(category: Category) -> None:
    assert category.mirrored().mirrored() is category


def test_leaders_are_the_non_dominant_hand() -> None:
    assert leader_of(Category.ASYM_R_DOM) is Hand.LEFT
    assert leader_of(Category.ASYM_L_DOM) is Hand.RIGHT
    assert leader_of(Category.SYM) is None
    assert Hand.LEFT.other is Hand.RIGHT and Hand.RIGHT.letter == "R"
