"""Big foreign nets: every analysis around a capped exploration stays sparse and bounded.

A net of many places whose exploration is capped (``--max-states``) must cost time and
memory about linear in its file: isolated places (no transitions) and a long chain are
the two shapes of issue 26 (10**6 places, a 200,000-place chain). The nets are generated
here at a size that still shows a quadratic step (the dense semiflow matrix and the
per-transition bit masks took 55 s and gigabytes at 30,000 places); the tests assert
verdicts and exit codes, never a wall time.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from bimanual.nets import verify
from petrinet_bim.net import PetriNet, Place, Transition
from petrinet_bim.reachability import (
    _semiflows,
    bit_indices,
    bit_mask,
    explore,
    places_safe_by_semiflows,
)
from petrinet_bim.stubborn import reduced_deadlock, reduced_safe

PTNET = "http://www.pnml.org/version-2009/grammar/ptnet"


def isolated_pnml(n: int, tokens: bool = True) -> str:
    """``n`` places without transitions, each with one token when ``tokens``."""
    mark = "<initialMarking><text>1</text></initialMarking>" if tokens else ""
    places = "".join(f'<place id="p{i}">{mark}</place>' for i in range(n))
    return f'<pnml><net id="iso" type="{PTNET}"><page id="g">{places}</page></net></pnml>'


def chain_pnml(n: int) -> str:
    """A chain ``p0 -> t0 -> p1 -> ... -> p{n-1}`` with one token on ``p0``."""
    parts = ['<place id="p0"><initialMarking><text>1</text></initialMarking></place>']
    parts += [f'<place id="p{i}"/>' for i in range(1, n)]
    parts += [
        f'<transition id="t{i}"/><arc id="a{i}" source="p{i}" target="t{i}"/>'
        f'<arc id="b{i}" source="t{i}" target="p{i + 1}"/>'
        for i in range(n - 1)
    ]
    return f'<pnml><net id="chain" type="{PTNET}"><page id="g">{"".join(parts)}</page></net></pnml>'


def chain_net(n: int, tokens: int = 1) -> PetriNet:
    places = tuple(Place(f"p{i}") for i in range(n))
    ts = tuple(Transition(f"t{i}", ((f"p{i}", 1),), ((f"p{i + 1}", 1),)) for i in range(n - 1))
    return PetriNet("chain", places, ts, (("p0", tokens),))


def _net(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bimanual.cli", "net", *args],
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_bit_helpers_agree_with_the_plain_loops():
    for idx in ([], [0], [5, 70, 3], list(range(0, 3000, 7))):
        mask = bit_mask(idx)
        assert mask == sum(1 << i for i in set(idx))
        assert bit_indices(mask) == sorted(set(idx))


def test_semiflows_of_a_long_chain_give_up_cheaply_and_isolated_places_are_their_own():
    # the chain: more than SEMIFLOW_ROWS rows after the first step, so no semiflows (the
    # dense version built 30,000 x 29,999 matrix rows first)
    assert _semiflows(chain_net(30_000)) is None
    # no transitions: every place is a semiflow, and a marked one is safe
    net = PetriNet("iso", tuple(Place(f"p{i}") for i in range(30_000)), (), (("p7", 1),))
    flows = _semiflows(net)
    assert flows is not None and len(flows) == 30_000
    assert places_safe_by_semiflows(net) == {"p7"}  # the one place with y . M0 = 1


def test_semiflows_still_found_on_small_nets():
    ring = PetriNet(
        "ring",
        (Place("a"), Place("b"), Place("c")),
        (
            Transition("t", (("a", 1),), (("b", 1),)),
            Transition("u", (("b", 1),), (("c", 1),)),
            Transition("v", (("c", 1),), (("a", 1),)),
        ),
        (("a", 1),),
    )
    assert _semiflows(ring) == [{0: 1, 1: 1, 2: 1}]
    assert places_safe_by_semiflows(ring) == {"a", "b", "c"}


def test_capped_chain_explores_and_verifies_within_the_cap():
    net = chain_net(30_000)
    space = explore(net, max_states=1000, partial=True)
    assert space.encoding == "bits" and space.truncated and len(space) == 1000
    assert space.sequence(999) == tuple(f"t{i}" for i in range(999))
    dead = reduced_deadlock(net, max_states=1000)
    assert dead.holds is None and dead.states == 1000
    assert reduced_safe(net, max_states=1000).holds is None


def test_chain_with_two_tokens_is_capped_by_memory_not_only_by_states():
    # counts encoding (two tokens on p0): markings are tuples of 30,000 counts, so the
    # exploration holds at most COUNTS_CELLS counts and says so
    report = verify(chain_net(30_000, tokens=2), max_states=100_000).report
    assert report is not None and report.verdict("safe") is False  # p0 holds two
    assert report.states is None and "memory cap" in (report.reason or "")


def test_isolated_places_verify_in_one_state():
    net = PetriNet(
        "iso",
        tuple(Place(f"p{i}") for i in range(30_000)),
        (),
        tuple((f"p{i}", 1) for i in range(30_000)),
    )
    report = verify(net, max_states=1000).report
    assert report is not None and report.states == 1
    assert report.verdict("deadlock_free") is False and report.verdict("safe") is True


@pytest.mark.slow  # CLI subprocesses on generated nets of 30,000 places
def test_cli_on_big_foreign_nets(tmp_path: Path):
    iso = tmp_path / "iso.pnml"
    iso.write_text(isolated_pnml(30_000))
    r = _net(str(iso), "--json", "--max-states", "1000")
    out = json.loads(r.stdout)
    assert r.returncode == 1 and out["states"] == 1  # the one marking is dead
    assert out["checks"]["deadlock_free"] is False and out["undecided"] == []
    chain = tmp_path / "chain.pnml"
    chain.write_text(chain_pnml(30_000))
    r = _net(str(chain), "--json", "--max-states", "1000")
    out = json.loads(r.stdout)
    # every check that applies stopped at the cap: nothing is decided, exit 2
    assert r.returncode == 2, r.stderr
    assert out["states"] is None and out["states_lower_bound"] == 1000
    assert set(out["undecided"]) == {"bounded", "safe", "deadlock_free", "no_dead_transitions"}
    assert not any(out["checks"].values())
    text = _net(str(chain), "--max-states", "1000")
    assert text.returncode == 2 and "nothing decided: bounded" in text.stdout
