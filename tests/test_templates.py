"""Every template, per category: every check and its category properties hold."""

from __future__ import annotations

import pytest
from _netgen import ALL_KINDS

from petrinet_bim.analysis import CHECKS, category_formulas, check_all
from petrinet_bim.formulas import check
from petrinet_bim.net import Role
from petrinet_bim.reachability import explore
from petrinet_bim.templates import category_net
from spatial_graph.model import Thresholds
from spatial_graph.vocabulary import Category, Sync


def _template(kind, segment=0):
    return category_net(
        kind.category, Thresholds(), segment, grounding=kind.grounding, sync=kind.sync
    )


@pytest.mark.parametrize(
    "kind", ALL_KINDS, ids=lambda k: f"{k.category.value}-{k.grounding}-{k.sync}"
)
def test_every_check_holds(kind):
    results = {r.name: r for r in check_all(explore(_template(kind)))}
    assert list(results) == list(CHECKS)
    for name in CHECKS:
        if (
            name == "category_properties"
            and kind.category is Category.LOOSELY
            and kind.sync is Sync.NONE
        ):
            assert results[name].holds is None  # loosely/none has no coupling to state
            continue
        assert results[name].holds is True, results[name].detail


@pytest.mark.parametrize(
    "kind", ALL_KINDS, ids=lambda k: f"{k.category.value}-{k.grounding}-{k.sync}"
)
def test_category_formulas_each_hold(kind):
    net = _template(kind)
    space = explore(net)
    for _, what, f in category_formulas(net):
        assert check(space, f).holds, what


@pytest.mark.parametrize(
    "kind", ALL_KINDS, ids=lambda k: f"{k.category.value}-{k.grounding}-{k.sync}"
)
def test_interface_places(kind):
    net = _template(kind, 3)
    ready = {p for p, _ in net.initial}
    done = {p for p, _ in net.final}
    assert ready == {"s3.L1", "s3.R1"} and done == {"s3.L4", "s3.R4"}
    for t in net.transitions:
        assert not ready & set(t.outputs) and not done & set(t.inputs)
        assert t.segment == 3 and t.category is kind.category


def test_unspecified_hand_has_no_active_or_paused_place():
    net = category_net(Category.UNI_L, Thresholds())
    right = {p.role for p in net.places if p.hand is not None and p.hand.value == "right"}
    assert right == {Role.READY, Role.COMPLETED}
