from __future__ import annotations

import pytest
from _netgen import kinds
from hypothesis import given, settings
from hypothesis import strategies as st

from petrinet_bim.compose import compose_kinds
from petrinet_bim.net import PetriNet, Place, Transition
from petrinet_bim.pnml import (
    PTNET,
    PnmlError,
    PnmlRefused,
    from_pnml,
    read_pnml,
    to_pnml,
    write_pnml,
)
from petrinet_bim.soundness import check_soundness

_names = st.text(st.characters(min_codepoint=0x21, max_codepoint=0x7E), min_size=1, max_size=8)


@st.composite
def foreign_nets(draw) -> PetriNet:
    places = draw(st.lists(_names, min_size=1, max_size=6, unique=True))
    tnames = draw(st.lists(_names, max_size=5, unique=True))
    arcs = st.lists(
        st.tuples(st.sampled_from(places), st.integers(1, 3)), max_size=3, unique_by=lambda a: a[0]
    )
    transitions = tuple(Transition(t, tuple(draw(arcs)), tuple(draw(arcs))) for t in tnames)
    initial = tuple(
        sorted(draw(st.dictionaries(st.sampled_from(places), st.integers(1, 3))).items())
    )
    return PetriNet(draw(_names), tuple(Place(p) for p in places), transitions, initial)


@settings(max_examples=30, deadline=None)
@given(kinds)
def test_round_trip_of_task_nets_is_identical(ks):
    net = compose_kinds(ks)
    assert from_pnml(to_pnml(net)) == net


@settings(max_examples=50, deadline=None)
@given(foreign_nets())
def test_round_trip_of_foreign_nets_is_identical(net):
    assert from_pnml(to_pnml(net)) == net


def test_file_round_trip_and_verdict(
    tmp_path,
):
    from _netgen import ALL_KINDS

    net = compose_kinds(list(ALL_KINDS))
    write_pnml(net, tmp_path / "n.pnml")
    back = read_pnml(tmp_path / "n.pnml")
    assert back == net
    assert check_soundness(back).sound
    assert not list(tmp_path.glob(".*tmp"))


def _doc(body: str) -> str:
    ns = "http://www.pnml.org/version-2009/grammar/pnml"
    return f'<pnml xmlns="{ns}"><net id="n" type="{PTNET}"><page id="g">{body}</page></net></pnml>'


@pytest.mark.parametrize(
    "doc",
    [
        _doc('<place id="p"><object type="pickle">cos\nsystem\n(S\'id\'\ntR.</object></place>'),
        _doc('<declare>import os; os.system("id")</declare>'),
        '<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol1 "&lol;&lol;&lol;">'
        '<!ENTITY lol2 "&lol1;&lol1;&lol1;">]><pnml>&lol2;</pnml>',
        '<!DOCTYPE x SYSTEM "file:///etc/passwd"><pnml/>',
        "<pnml>" + "<a>" * 100 + "</a>" * 100 + "</pnml>",
    ],
    ids=["pickle-object", "declare", "entity-bomb", "external-doctype", "deep"],
)
def test_malicious_files_are_refused(doc):
    with pytest.raises(PnmlRefused):
        from_pnml(doc)


@pytest.mark.parametrize(
    "doc",
    [
        "<pnml><net",
        '<pnml><net id="n" type="http://example.org/coloured"/></pnml>',
        _doc('<place id="p"/><place id="p"/>'),
        _doc('<place id="p"/><place id="q"/><arc id="a" source="p" target="q"/>'),
        _doc('<place id="p"><initialMarking><text>-1</text></initialMarking></place>'),
    ],
)
def test_malformed_files_are_errors(doc):
    with pytest.raises(PnmlError):
        from_pnml(doc)


def test_foreign_pnml_with_reference_and_weights():
    doc = _doc(
        '<place id="a"><initialMarking><text>2</text></initialMarking></place><place id="b"/>'
        '<transition id="t"/><referencePlace id="ra" ref="a"/>'
        '<arc id="x" source="ra" target="t"><inscription><text>2</text></inscription></arc>'
        '<arc id="y" source="t" target="b"/>'
    )
    net = from_pnml(doc)
    assert net.transition("t").pre == (("a", 2),) and net.initial == (("a", 2),)
    assert net.final is None
