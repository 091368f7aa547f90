"""Event log: exact CSV/JSON round trips and replay errors naming the offending entry."""

from __future__ import annotations

import csv
import io
import json
from dataclasses import replace
from itertools import chain, repeat

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from petrinet_bim.compose import SegmentKind, compose_kinds
from petrinet_bim.eventlog import CSV_COLUMNS, Event, EventLog, ReplayError, replay
from petrinet_bim.scheduler import Scheduler, run_trace
from spatial_graph.vocabulary import Category, Grounding

finite = st.floats(allow_nan=False, allow_infinity=False)
events = st.builds(
    Event,
    step=st.integers(0, 10**9),
    t=finite,
    transition=st.text(min_size=1, max_size=20),
    kind=st.text(max_size=20),
    segment=st.one_of(st.none(), st.integers(0, 10**6)),
    e_left=finite,
    e_right=finite,
    phi_left=finite,
    phi_right=finite,
)


@settings(max_examples=50, deadline=None)
@given(st.lists(events, max_size=8))
def test_csv_and_json_round_trip_exactly(evs: list[Event]) -> None:
    log = EventLog("net", tuple(evs))
    assert EventLog.from_csv(log.to_csv(), net="net") == log
    assert EventLog.from_json(log.to_json()) == log


def _run() -> tuple[Scheduler, EventLog]:
    net = compose_kinds(
        [SegmentKind(Category.SYM, grounding=Grounding.LEADER_SWITCH), SegmentKind(Category.UNI_R)]
    )
    s = Scheduler._unverified(net, (0.05, 0.05))
    errors = chain(repeat((0.0, 0.0), 2), repeat((0.05, 0.0), 2), repeat((0.0, 0.0), 100))
    run_trace(s, errors, 0.01)
    return s, s.event_log()


def test_csv_has_a_header_and_one_row_per_fired_transition() -> None:
    s, log = _run()
    rows = list(csv.reader(io.StringIO(log.to_csv(), newline="")))
    assert tuple(rows[0]) == CSV_COLUMNS
    assert [r[2] for r in rows[1:]] == [e.transition for e in log.events]
    assert json.loads(log.to_json())["net"] == s.net.name
    # the files number segments from 1, as the validator's messages do
    seg = CSV_COLUMNS.index("segment")
    assert [int(r[seg]) for r in rows[1:]] == [e.segment + 1 for e in log.events]
    assert [e["segment"] for e in json.loads(log.to_json())["events"]] == [
        e.segment + 1 for e in log.events
    ]
    # sym with 0.05 s: perturbed at steps 2-3, resumed at 4, goal reached at step 7 where
    # the cascade enters uni_r (acting right starts, unspecified left passes) in one step.
    assert [(e.step, e.kind) for e in log.events] == [
        (0, "start"),
        (2, "pause_L"),
        (4, "resume"),
        (7, "finish_lead_L"),
        (7, "start_R"),
        (7, "pass_L"),
        (12, "finish_R"),
    ]
    pause = log.events[1]
    assert (pause.t, pause.e_left, pause.e_right, pause.segment) == (0.02, 0.05, 0.0, 0)


def test_replay_of_an_exported_log_ends_in_the_final_marking() -> None:
    s, log = _run()
    again = EventLog.from_csv(log.to_csv(), net=log.net)
    assert replay(s.net, again, check_guards=True)[-1] == s.net.final == s.marking


def test_replay_names_the_entry_that_does_not_fit() -> None:
    s, log = _run()
    evs = list(log.events)
    # An entry dropped: the next one is not enabled.
    with pytest.raises(ReplayError) as err:
        replay(s.net, replace(log, events=tuple(evs[:1] + evs[2:])))
    assert err.value.index == 1 and err.value.event == evs[2]
    assert "not enabled" in str(err.value)
    # An unknown transition.
    bogus = replace(evs[3], transition="s9.nothing")
    with pytest.raises(ReplayError, match="no transition 's9.nothing'") as err:
        replay(s.net, replace(log, events=(*evs[:3], bogus)))
    assert err.value.index == 3
    # A tampered error value: the pause guard no longer holds on it.
    i = next(k for k, e in enumerate(evs) if e.kind.startswith("pause"))
    tampered = (*evs[:i], replace(evs[i], e_left=0.0, e_right=0.0), *evs[i + 1 :])
    replay(s.net, replace(log, events=tampered))  # arcs alone still fit
    with pytest.raises(ReplayError, match="guard") as err:
        replay(s.net, replace(log, events=tampered), check_guards=True)
    assert err.value.index == i


def test_csv_with_wrong_columns_is_rejected() -> None:
    with pytest.raises(ValueError, match="columns"):
        EventLog.from_csv("a,b\n1,2\n")
