"""The demo (:func:`bimanual.demo.demo`) on its real runs: in the held-pin run the push in
the ``sym`` segment moves both hands together (the pin makes them one body) under the pause
threshold, so nothing pauses, no leader switch fires, the rolling goes on and the rolling
pin survives; in the second run (no pin) the push on the follower switches the leader to the
right hand, pauses both hands and they resume; the report prints no empty table and explains
both runs from their own events."""

from __future__ import annotations

import re

import pytest

from bimanual.demo import (
    DEMO_PUSH,
    DEMO_SWITCH_FOLDER,
    DEMO_SWITCH_PUSH,
    DemoResult,
    demo,
    demo_push,
    demo_switch_push,
)
from petrinet_bim.modes import Mode
from sim.runner import MODE_CODES
from spatial_graph.vocabulary import Hand

pytestmark = pytest.mark.slow  # simulates the demo tasks on TALOS


@pytest.fixture(scope="module")
def demo_cli(tmp_path_factory: pytest.TempPathFactory) -> tuple[int, str, DemoResult]:
    """``bimanual demo --out DIR`` run once for the module, as a user runs it: its exit
    code, its stdout and the :class:`DemoResult` the command got from the library."""
    import contextlib
    import io

    import bimanual.demo as library
    from bimanual.cli import main

    results: list[DemoResult] = []

    def recording(*args, **kwargs):  # type: ignore[no-untyped-def]
        results.append(demo(*args, **kwargs))
        return results[-1]

    out = tmp_path_factory.mktemp("demo")
    stdout = io.StringIO()
    with pytest.MonkeyPatch.context() as patch, contextlib.redirect_stdout(stdout):
        patch.setattr(library, "demo", recording)
        code = main(["demo", "--out", str(out)])
    return code, stdout.getvalue(), results[0]


@pytest.fixture(scope="module")
def demo_run(demo_cli: tuple[int, str, DemoResult]) -> DemoResult:
    return demo_cli[2]


def test_the_command_exits_0_and_says_where_the_report_is(
    demo_cli: tuple[int, str, DemoResult],
) -> None:
    code, stdout, result = demo_cli
    assert code == 0 and str(result.report.resolve()) in stdout
    assert "1/4" in stdout and "4/4" in stdout
    text = result.report.read_text()
    assert "| roll-dough-objects | 4 | valid |" in text.replace("`", "")
    assert "![internal force](internal-force.png)" in text
    for png in ("spatial_graph.png", "petri_net.png", "positions.png", "computed.png"):
        assert (result.report.parent / png).stat().st_size > 0


def _sym_segment(result: DemoResult) -> int:
    return result.run.segment_categories.index("sym")


def test_demo_completes_and_is_ok(demo_run: DemoResult) -> None:
    assert demo_run.ok
    for run in (demo_run.run, demo_run.switch_run):
        assert run.outcome == "completed"
        assert run.completed
    assert not demo_run.switch_run.objects  # the second run holds no pin


def test_the_held_pin_moves_both_hands_together_under_the_pause_threshold(
    demo_run: DemoResult,
) -> None:
    """The push on the leader moves both hands (the pin carries the follower along), each
    by a similar amount, and no hand reaches the pause threshold: both stay active through
    the push."""
    run = demo_run.run
    k = _sym_segment(demo_run)
    pause, _ = run.segment_thresholds[k]
    window = (run.t >= DEMO_PUSH.t0) & (run.t < DEMO_PUSH.t1)
    assert (run.segment[window] == k).all()  # the push acts in the sym segment
    e_left, e_right = run.e_abs[window].max(axis=0)
    assert e_left > 0.01 and e_right > 0.01  # both hands yield
    assert abs(e_left - e_right) < 0.005  # together
    assert run.e_sched[window].max() < pause
    assert not [e for e in run.events.events if e.kind.startswith(("pause", "resume"))]
    active = MODE_CODES[Mode.ACTIVE]
    assert (run.mode[window] == active).all()  # the rolling goes on


def test_no_leader_switch_while_the_pin_holds_the_follower_to_the_leader(
    demo_run: DemoResult,
) -> None:
    """The pushed hand leads, and the follower's error never exceeds the leader's by
    anything near the switch margin (20 mm): the pin keeps their relative pose."""
    run = demo_run.run
    assert not [e for e in run.events.events if e.kind.startswith("switch")]
    window = (run.t >= DEMO_PUSH.t0) & (run.t < DEMO_PUSH.t1)
    assert (run.leader[window] == 0).all()
    assert (run.e_sched[window, 1] - run.e_sched[window, 0]).max() < 0.005


def test_the_pin_survives_the_push(demo_run: DemoResult) -> None:
    (pin,) = [o for o in demo_run.run.objects if o.obj.name == "rolling-pin"]
    assert not pin.slipped and not pin.dropped
    assert pin.column("f_int").max() < pin.obj.max_force


def test_report_has_the_event_table_and_explains_it(demo_run: DemoResult) -> None:
    text = demo_run.report.read_text()
    rows = re.findall(r"^\| (\d+\.\d{3}) \| `s\d+\.(\w+)` \|", text, flags=re.M)
    assert [kind for _, kind in rows] == ["switch_to_R", "pause_R", "resume"]
    first = text.split("## 6.")[0]
    assert "No pause, resume or leader-switch transition fired in this run" in first
    assert "- No hand paused" in first
    assert "The held rolling-pin makes the pair one body" in first
    assert "No leader switch fired" in first
    assert "following the leader's target through the grasp's relative pose" in first
    assert "paused both hands" not in first
    assert "The rolling-pin survived the push" in text
    assert "100 N up (+z) on the left wrist" in text


def test_report_prints_no_empty_table(demo_run: DemoResult) -> None:
    lines = demo_run.report.read_text().splitlines()
    for i, line in enumerate(lines):
        if re.fullmatch(r"\|(-+\|)+", line):  # a table's separator row
            assert i + 1 < len(lines) and lines[i + 1].startswith("|"), lines[i - 1]


def test_demo_writes_the_plots_and_the_events(demo_run: DemoResult) -> None:
    folder = demo_run.report.parent
    for name in ("positions.png", "errors.png", "internal-force.png", "events.csv"):
        assert (folder / name).stat().st_size > 0


def test_the_push_on_the_follower_switches_the_leader_then_pauses_both_hands(
    demo_run: DemoResult,
) -> None:
    """Without the pin, the push on the right wrist (the follower) makes the right hand the
    leader, its pause stops both hands, and they resume, all in the ``sym`` segment."""
    run = demo_run.switch_run
    k = run.segment_categories.index("sym")
    fired = [e for e in run.events.events if e.kind.startswith(("pause", "resume", "switch"))]
    assert [e.kind for e in fired] == ["switch_to_R", "pause_R", "resume"]
    assert all(e.segment == k for e in fired)
    switch, pause, resume = fired
    assert DEMO_SWITCH_PUSH.t0 <= switch.t < pause.t < DEMO_SWITCH_PUSH.t1 < resume.t
    assert switch.e_right > switch.e_left + 0.02  # the follower passed the leader by the margin
    paused = MODE_CODES[Mode.PAUSED]
    row = int((run.t < pause.t + 0.01).sum())
    assert run.mode[row, 0] == paused and run.mode[row, 1] == paused  # both hands stopped
    assert run.leader[row] == 1  # the right hand leads after the switch


def test_the_second_run_writes_its_own_files(demo_run: DemoResult) -> None:
    import json

    from sim.render import rendering_unavailable

    sub = demo_run.report.parent / DEMO_SWITCH_FOLDER
    for name in ("summary.json", "trace.csv", "events.csv", "positions.png", "errors.png"):
        assert (sub / name).stat().st_size > 0
    assert json.loads((sub / "summary.json").read_text())["completed"] is True
    if rendering_unavailable() is not None:
        assert "Not rendered here" in demo_run.report.read_text().split("## 6.")[1]
        return
    assert (sub / "robot.png").stat().st_size > 0
    assert (sub / "robot.gif").stat().st_size > 0


def test_report_explains_the_leader_switch_run(demo_run: DemoResult) -> None:
    text = demo_run.report.read_text()
    assert "## 6. A leader switch on talos" in text
    second = text.split("## 6.")[1]
    assert "100 N down (-z) on the right wrist" in second
    assert "`s2.switch_to_R`" in second and "`s2.pause_R`" in second
    assert "the right hand leads" in second
    assert "the follower when the push began" in second
    assert "the held pin makes the two hands one body" in second
    assert "Without the pin the push moves the pushed hand alone" in second
    assert "without the grasp slipping" in second
    for name in ("positions", "errors"):
        assert f"]({DEMO_SWITCH_FOLDER}/{name}.png)" in second
    assert "No leader switch fired" not in second


def test_demo_push_scales_with_the_profile() -> None:
    p = demo_push(40.0)
    assert p.hand is Hand.LEFT and (p.t0, p.t1) == (DEMO_PUSH.t0, DEMO_PUSH.t1)
    assert p.force == pytest.approx((0.0, 0.0, 40.0))
    assert demo_push(100.0) == DEMO_PUSH
    q = demo_switch_push(40.0)
    assert q.hand is Hand.RIGHT and (q.t0, q.t1) == (DEMO_SWITCH_PUSH.t0, DEMO_SWITCH_PUSH.t1)
    assert q.force == pytest.approx((0.0, 0.0, -40.0))
    assert demo_switch_push(100.0) == DEMO_SWITCH_PUSH


def test_a_run_without_events_gets_a_sentence_not_an_empty_table() -> None:
    """The former demo push, 100 N down, stays under the pause threshold on TALOS: the
    report says so in words instead of printing the event table's header over nothing."""
    import bimanual
    from bimanual.demo import DEMO_TASK, _simulation_section

    check = bimanual.validate(bimanual.bundled_task(DEMO_TASK), robot="talos")
    push = bimanual.Perturbation("left", 8.0, 9.5, (0.0, 0.0, -100.0))
    run = bimanual.simulate(check, [push], seed=0)
    assert check.task is not None and run.completed
    lines = _simulation_section(run, check.task, push)
    assert "| t [s] | transition | e_L [mm] | e_R [mm] |" not in lines
    assert any(line.startswith("No pause, resume or leader-switch transition") for line in lines)
    assert any(line.startswith("- No hand paused") for line in lines)
