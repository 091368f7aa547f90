"""verify_net: definite verdicts from partial knowledge, the method of each verdict, a
report for nets too large or unbounded, and the workflow-net verdicts."""

from __future__ import annotations

from petrinet_bim.compose import SegmentKind, compose_kinds
from petrinet_bim.net import PetriNet, Place, Transition
from petrinet_bim.reachability import enabled, replay
from petrinet_bim.verify import verify_net
from petrinet_bim.workflow import check_workflow_net
from spatial_graph.vocabulary import Category


def _t(name: str, pre: dict[str, int], post: dict[str, int]) -> Transition:
    return Transition(name, tuple(pre.items()), tuple(post.items()))


def _parallel(n: int) -> PetriNet:
    """A workflow net: split into ``n`` concurrent steps, then join (2**n + 2 markings)."""
    places = (Place("i"), Place("o"), *(Place(f"{x}{k}") for k in range(n) for x in "pq"))
    ts = (
        _t("split", {"i": 1}, {f"p{k}": 1 for k in range(n)}),
        _t("join", {f"q{k}": 1 for k in range(n)}, {"o": 1}),
        *(_t(f"step{k}", {f"p{k}": 1}, {f"q{k}": 1}) for k in range(n)),
    )
    return PetriNet("par", places, ts, (("i", 1),), (("o", 1),))


def test_sound_workflow_net_is_sound_and_workflow():
    r = verify_net(_parallel(4))
    assert r.states == 2**4 + 2 and r.method == "explicit"
    assert r.verdict("sound") is True and r.verdict("deadlock_free") is True
    assert r.workflow is not None and r.workflow.holds is True


def test_past_the_cap_the_reduced_method_decides_deadlock_and_safeness():
    r = verify_net(_parallel(12), max_states=500)
    assert r.states is None and r.states_lower_bound == 500 and "state cap" in (r.reason or "")
    assert r.verdict("deadlock_free") is True and r.verdict("safe") is True
    assert r.verdict("bounded") is True  # 1-safe, hence bounded
    assert r.methods["deadlock_free"] == r.methods["safe"] == "reduced"
    assert r.verdict("completes") is None and r.verdict("sound") is None
    assert r.method == "reduced" and r.reduced_states is not None and r.reduced_states < 500
    off = verify_net(_parallel(12), max_states=500, reduced=False)
    assert off.verdict("deadlock_free") is None and off.methods["deadlock_free"] is None


def test_unbounded_net_is_unsafe_unsound_and_keeps_its_dead_marking():
    # a pumps tokens into b; c -> d dies; every transition fires early
    net = PetriNet(
        "pump",
        tuple(Place(p) for p in "abcdo"),
        (
            _t("grow", {"a": 1}, {"a": 1, "b": 1}),
            _t("stop", {"a": 1}, {"o": 1}),
        ),
        (("a", 1),),
        (("o", 1),),
    )
    r = verify_net(net)
    assert r.verdict("bounded") is False and r.states is None and "unbounded" in (r.reason or "")
    assert r.verdict("safe") is False
    safe = next(c for c in r.checks if c.name == "safe")
    assert replay(net, safe.sequence) == safe.marking and max(n for _, n in safe.marking) >= 2
    assert r.verdict("sound") is False
    assert r.verdict("no_dead_transitions") is True


def test_dead_marking_in_an_unbounded_net_is_reported():
    net = PetriNet(
        "leak",
        tuple(Place(p) for p in "abd"),
        (_t("grow", {"a": 1}, {"a": 1, "b": 1}), _t("die", {"a": 1}, {"d": 1})),
        (("a", 1),),
    )
    r = verify_net(net)
    dead = next(c for c in r.checks if c.name == "deadlock_free")
    assert dead.holds is False and not enabled(net, replay(net, dead.sequence))


def test_task_nets_keep_their_explicit_and_compositional_verdicts():
    net = compose_kinds([SegmentKind(Category.SYM), SegmentKind(Category.UNCOORD_BI)])
    r = verify_net(net)
    assert r.method == "explicit" and r.verdict("sound") is True
    assert all(c.holds is not False for c in r.checks)
    long = verify_net(compose_kinds([SegmentKind(Category.UNCOORD_BI)] * 200))
    assert long.method == "compositional" and long.verdict("sound") is True
    assert check_workflow_net(net).holds is False  # two source places: one per hand


def test_unsound_workflow_net_names_the_failing_part():
    net = PetriNet(
        "stuck",
        tuple(Place(p) for p in "iao"),
        (_t("x", {"i": 1}, {"a": 1}), _t("y", {"i": 1}, {"o": 1})),
        (("i", 1),),
        (("o", 1),),
    )
    r = verify_net(net)
    sound = next(c for c in r.checks if c.name == "sound")
    assert sound.holds is False and "completes" in sound.detail
    assert r.to_json()["details"]["sound"] == sound.detail
