from __future__ import annotations

from dataclasses import replace

import pytest
from _netgen import kinds
from hypothesis import given, settings

from petrinet_bim.compose import SegmentKind, compose_kinds
from petrinet_bim.soundness import check_soundness, decompose
from spatial_graph.vocabulary import Category, Grounding


@settings(max_examples=40, deadline=None)
@given(kinds)
def test_random_sequences_are_safe_deadlock_free_and_sound(ks):
    report = check_soundness(compose_kinds(ks), method="explicit")
    assert report.sound, report.failures()
    assert report.verdict("safe") and report.verdict("deadlock_free")


@settings(max_examples=40, deadline=None)
@given(kinds)
def test_compositional_verdict_agrees_with_the_full_check(ks):
    net = compose_kinds(ks)
    assert decompose(net) is not None
    full = check_soundness(net, method="explicit")
    comp = check_soundness(net, method="compositional")
    assert comp.method == "compositional"
    assert {c.name: c.holds for c in comp.checks} == {c.name: c.holds for c in full.checks}


def test_auto_uses_compositional_for_long_tasks():
    net = compose_kinds([SegmentKind(Category.UNCOORD_BI)] * 240)
    report = check_soundness(net)
    assert report.method == "compositional" and report.sound and report.states is None


def test_broken_net_is_not_decomposed_and_fails_explicitly():
    net = compose_kinds([SegmentKind(Category.SYM, Grounding.SHARED)] * 30)
    broken = replace(net, transitions=tuple(t for t in net.transitions if t.name != "s7.resume"))
    assert decompose(broken) is None
    report = check_soundness(broken)
    assert report.method == "explicit"
    names = [n for n, _ in report.failures()]
    assert "deadlock_free" in names and "completes" in names
    assert any("s7.L3" in d for _, d in report.failures())


def test_compositional_refuses_foreign_nets():
    net = compose_kinds([SegmentKind(Category.SYM)])
    with pytest.raises(ValueError):
        check_soundness(replace(net, transitions=net.transitions[1:]), method="compositional")


def test_report_json_shape():
    j = check_soundness(compose_kinds([SegmentKind(Category.UNI_R)])).to_json()
    assert set(j) == {"states", "edges", "method", "seconds", "checks", "counterexamples"}
    assert j["counterexamples"] == {}
