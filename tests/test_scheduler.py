"""Scripted error traces per category reproduce the paper's behaviour (DESIGN section 5)."""

from __future__ import annotations

from itertools import chain, repeat

import pytest

from petrinet_bim.compiled import CompileError, MarkingError
from petrinet_bim.compose import SegmentKind, compose_kinds, task_net
from petrinet_bim.eventlog import replay
from petrinet_bim.modes import Mode
from petrinet_bim.net import PetriNet, Place, Role, Transition
from petrinet_bim.scheduler import NotValidated, Scheduler, TraceStep, run_trace
from petrinet_bim.validation import validate_task
from spatial_graph.bundled import bundled_task_names, load_bundled
from spatial_graph.model import Thresholds
from spatial_graph.vocabulary import Category, Grounding, Hand, Sync, leader_of

L, R = Hand.LEFT, Hand.RIGHT
TH = Thresholds(pause=0.03, resume=0.01, margin=0.02)
DT = 0.01  # [s]
HIGH = 0.05  # above pause [m]
MID = 0.02  # between resume and pause: hysteresis band [m]


def make(*kinds: SegmentKind | Category, durations: tuple[float, ...] | None = None) -> Scheduler:
    """A scheduler over the composed net of ``kinds`` (segments of 0.1 s by default)."""
    ks = [k if isinstance(k, SegmentKind) else SegmentKind(k, thresholds=TH) for k in kinds]
    return Scheduler._unverified(compose_kinds(ks), durations or (0.1,) * len(ks))


def trace(s: Scheduler, *pieces: tuple[int, tuple[float, float]]) -> tuple[TraceStep, ...]:
    """Run ``(steps, (e_L, e_R))`` pieces, then zero errors until done (at most 1000 steps)."""
    errors = chain(*(repeat(e, n) for n, e in pieces), repeat((0.0, 0.0), 1000))
    return run_trace(s, errors, DT)


def modes(step: TraceStep) -> tuple[Mode, Mode]:
    return step.result.left.mode, step.result.right.mode


# -- construction -------------------------------------------------------------------------


def test_scheduler_refuses_anything_but_a_validated_task() -> None:
    task = load_bundled("sym-shared")
    for thing in (task, task_net(task), None):
        with pytest.raises(NotValidated):
            Scheduler(thing)  # type: ignore[arg-type]
    assert issubclass(NotValidated, TypeError)


@pytest.mark.parametrize("name", bundled_task_names())
def test_validated_bundled_tasks_run_to_completion(name: str) -> None:
    task = load_bundled(name)
    s = Scheduler(validate_task(task))
    assert s.durations == tuple(seg.duration for seg in task.segments)
    # A perturbation of each hand in turn in the first second, then clean tracking.
    errors = chain(repeat((HIGH, 0.0), 5), repeat((0.0, HIGH), 5), repeat((0.0, 0.0), 10_000))
    steps = run_trace(s, errors, 0.05)
    assert steps[-1].result.done and s.marking == s.net.final


@pytest.mark.parametrize("name", bundled_task_names())
def test_bundled_task_nets_run_to_completion(name: str) -> None:
    task = load_bundled(name)
    s = Scheduler._unverified(task_net(task), [seg.duration for seg in task.segments])
    steps = run_trace(s, repeat((0.0, 0.0), 10_000), 0.05)
    assert steps[-1].result.done
    assert s.marking == task_net(task).final
    # Unperturbed, the task takes its nominal duration, plus a step per segment boundary.
    assert len(steps) * 0.05 == pytest.approx(task.duration, abs=0.05 * (len(task.segments) + 1))


def test_compile_rejects_nets_the_token_game_cannot_run() -> None:
    places = (Place("a", L, 0, Role.READY), Place("b", R, 0, Role.READY))
    weighted = Transition("t", pre=(("a", 2),), post=(("b", 1),))
    with pytest.raises(CompileError):
        Scheduler._unverified(PetriNet("w", places, (weighted,), (("a", 1), ("b", 1)), ()), (1.0,))
    with pytest.raises(CompileError, match="one token per hand"):
        Scheduler._unverified(PetriNet("one", places, (), (("a", 1),), (("a", 1),)), (1.0,))
    bad = (Place("a", L, None, Role.READY), places[1])
    with pytest.raises(CompileError, match="no hand or segment"):
        Scheduler._unverified(PetriNet("x", bad, (), (("a", 1), ("b", 1)), ()), (1.0,))


def test_a_firing_that_marks_a_place_twice_is_a_marking_error() -> None:
    places = (Place("a", L, 0, Role.READY), Place("b", R, 0, Role.READY))
    t = Transition("bad", pre=(("a", 1),), post=(("b", 1),), segment=0)
    both = (("a", 1), ("b", 1))
    s = Scheduler._unverified(PetriNet("c", places, (t,), both, both), (1.0,))
    with pytest.raises(MarkingError) as err:
        s.step(0.0, 0.0, 0.0, 0.0, 0.0)
    assert err.value.transition == "bad"


# -- sym ----------------------------------------------------------------------------------


@pytest.mark.parametrize("grounding", list(Grounding))
def test_sym_left_perturbation_pauses_both_and_task_resumes(grounding: Grounding) -> None:
    s = make(SegmentKind(Category.SYM, grounding=grounding, thresholds=TH))
    steps = trace(s, (3, (0.0, 0.0)), (5, (HIGH, 0.0)), (5, (MID, 0.0)), (2, (0.0, 0.0)))
    assert [modes(x) for x in steps[:3]] == [(Mode.ACTIVE, Mode.ACTIVE)] * 3
    # Perturbed and in the hysteresis band (still above resume): both held.
    assert all(modes(x) == (Mode.PAUSED, Mode.PAUSED) for x in steps[3:13])
    assert not any(x.result.left.advances or x.result.right.advances for x in steps[3:13])
    assert steps[3].result.fired == ("s0.pause_L",)
    assert modes(steps[13]) == (Mode.ACTIVE, Mode.ACTIVE)
    assert steps[13].result.fired == ("s0.resume",)
    last = steps[-1]
    assert last.result.done and modes(last) == (Mode.COMPLETED, Mode.COMPLETED)
    # Goal synchronisation: both phases were 1 together, after 10 active steps of 0.1 s.
    assert last.phi_left == last.phi_right == 1.0
    assert len(steps) == 10 + 10 + 1


def test_sym_right_perturbation_is_logged_as_pause_r() -> None:
    s = make(Category.SYM)
    steps = trace(s, (2, (0.0, 0.0)), (1, (0.0, HIGH)))
    # Leader-switch grounding: the perturbed right hand also takes over the lead.
    assert steps[2].result.fired == ("s0.pause_R", "s0.switch_to_R")
    assert modes(steps[2]) == (Mode.PAUSED, Mode.PAUSED)
    assert steps[2].result.leader is R


def test_leader_switch_only_beyond_margin() -> None:
    s = make(SegmentKind(Category.SYM, grounding=Grounding.LEADER_SWITCH, thresholds=TH))
    # Right error exceeds left by 0.015 < margin, then by 0.025 > margin (both below pause).
    steps = trace(s, (2, (0.0, 0.015)), (2, (0.0, 0.025)), (2, (0.025, 0.0)), (2, (0.015, 0.0)))
    leaders = [x.result.leader for x in steps[:8]]
    assert leaders == [L, L, R, R, L, L, L, L]
    assert steps[2].result.fired == ("s0.switch_to_R",)
    assert steps[4].result.fired == ("s0.switch_to_L",)
    # No hand paused: the switch is a role change, not a perturbation.
    assert all(modes(x) == (Mode.ACTIVE, Mode.ACTIVE) for x in steps[:8])
    # Completed segment holds no leader token; shared grounding never has a leader.
    assert steps[-1].result.leader is None
    shared = make(SegmentKind(Category.SYM, grounding=Grounding.SHARED, thresholds=TH))
    assert all(x.result.leader is None for x in trace(shared, (3, (0.0, 0.05))))


def test_each_transition_fires_at_most_once_per_step() -> None:
    # A negative margin makes both switch guards hold at equal errors: a ping-pong.
    th = Thresholds(pause=0.03, resume=0.01, margin=-0.01)
    s = make(SegmentKind(Category.SYM, grounding=Grounding.LEADER_SWITCH, thresholds=th))
    r = s.step(0.0, 0.0, 0.0, 0.0, 0.0)
    assert r.fired == ("s0.start", "s0.switch_to_R", "s0.switch_to_L")
    assert r.leader is L
    assert s.step(0.01, 0.0, 0.0, 0.0, 0.0).fired == ("s0.switch_to_R", "s0.switch_to_L")


# -- asym ---------------------------------------------------------------------------------


def test_asym_r_dom_perturbed_leader_pauses_only_itself() -> None:
    assert leader_of(Category.ASYM_R_DOM) is L
    s = make(Category.ASYM_R_DOM)
    steps = trace(s, (2, (0.0, 0.0)), (3, (HIGH, 0.0)))
    held = steps[2:5]
    assert all(modes(x) == (Mode.PAUSED, Mode.ACTIVE) for x in held)
    assert all(x.result.right.advances and not x.result.left.advances for x in held)
    assert steps[-1].result.done
    # The follower kept progressing while the leader was held: it finished 3 steps earlier.
    right_done = next(i for i, x in enumerate(steps) if x.result.right.mode is Mode.COMPLETED)
    left_done = next(i for i, x in enumerate(steps) if x.result.left.mode is Mode.COMPLETED)
    assert left_done - right_done == 3


def test_asym_r_dom_perturbed_follower_pauses_both() -> None:
    s = make(Category.ASYM_R_DOM)
    steps = trace(s, (2, (0.0, 0.0)), (3, (0.0, HIGH)), (2, (0.0, MID)))
    assert all(modes(x) == (Mode.PAUSED, Mode.PAUSED) for x in steps[2:7])
    assert steps[2].result.fired == ("s0.pause_R",)
    # Follower resumes first, then the leader (may resume only while the follower is active).
    assert steps[7].result.fired == ("s0.resume_R", "s0.resume_L")
    assert modes(steps[7]) == (Mode.ACTIVE, Mode.ACTIVE)
    assert steps[-1].result.done


def test_asym_l_dom_is_the_mirror_image() -> None:
    s = make(Category.ASYM_L_DOM)
    steps = trace(s, (2, (0.0, 0.0)), (3, (0.0, HIGH)), (3, (HIGH, 0.0)))
    assert all(modes(x) == (Mode.ACTIVE, Mode.PAUSED) for x in steps[2:5])
    assert all(modes(x) == (Mode.PAUSED, Mode.PAUSED) for x in steps[5:8])


def test_asym_leader_resumes_after_follower_finished() -> None:
    # The leader is held until after the follower finished; it must still resume and finish.
    s = make(Category.ASYM_R_DOM)
    steps = trace(s, (2, (0.0, 0.0)), (20, (HIGH, 0.0)))
    assert steps[12].result.right.mode is Mode.COMPLETED
    assert steps[21].result.left.mode is Mode.PAUSED
    assert steps[22].result.fired == ("s0.resume_L",)
    assert steps[-1].result.done


def test_asym_waiting_follower_pushed_pauses_both() -> None:
    # The leader is held, the follower runs ahead and waits (still following); then the
    # follower is pushed too: both pause until it is released, then the leader resumes.
    s = make(Category.ASYM_R_DOM)
    steps = trace(s, (2, (0.0, 0.0)), (12, (HIGH, 0.0)), (3, (HIGH, HIGH)), (1, (HIGH, 0.0)))
    assert steps[12].result.right.mode is Mode.COMPLETED  # waiting for the leader
    pushed = steps[14]
    assert pushed.result.fired == ("s0.pause_R_waiting_leader_paused",)
    assert all(modes(x) == (Mode.PAUSED, Mode.PAUSED) for x in steps[14:17])
    assert steps[17].result.fired == ("s0.resume_R_waiting",)
    assert steps[17].result.right.mode is Mode.COMPLETED
    assert steps[18].result.fired == ("s0.resume_L",)  # the leader is released last
    assert steps[-1].result.done


# -- uncoordinated and unimanual ----------------------------------------------------------


def test_uncoord_bi_right_completes_while_left_is_held() -> None:
    s = make(Category.UNCOORD_BI)
    steps = trace(s, (1, (0.0, 0.0)), (30, (HIGH, 0.0)))
    assert modes(steps[1]) == (Mode.PAUSED, Mode.ACTIVE)
    assert modes(steps[11]) == (Mode.PAUSED, Mode.COMPLETED)
    assert all(x.result.left.mode is Mode.PAUSED for x in steps[1:31])
    assert steps[-1].result.done and len(steps) == 31 + 10


@pytest.mark.parametrize(("category", "free"), [(Category.UNI_L, R), (Category.UNI_R, L)])
def test_unspecified_hand_passes_at_once_and_is_never_paused(
    category: Category, free: Hand
) -> None:
    s = make(category, Category.UNCOORD_BI)
    steps = trace(s, (1, (0.0, 0.0)), (5, (HIGH, HIGH)))
    first = steps[0].result
    assert f"s0.pass_{free.letter}" in first.fired
    # The free hand is already in segment 1 (and started there: uncoord_bi has no joint start).
    assert first.hand(free).segment == 1 and first.hand(free).mode is Mode.ACTIVE
    assert first.hand(free.other).segment == 0
    # In segment 0 only the acting hand is paused by errors on both.
    assert steps[1].result.hand(free.other).mode is Mode.PAUSED
    assert steps[-1].result.done


def test_unspecified_hand_of_the_last_segment_reports_completed() -> None:
    r = make(Category.UNI_L).step(0.0, 0.0, 1.0, 0.0, 0.0)
    assert r.right == r.right.__class__(0, Mode.COMPLETED, False)
    assert r.left.mode is Mode.ACTIVE and not r.done


# -- cascades and phases ------------------------------------------------------------------


def test_finish_then_start_cascade_in_one_step_with_fresh_phase() -> None:
    s = make(Category.SYM, Category.SYM)
    s.step(0.0, 0.0, 0.0, 0.0, 0.0)
    r = s.step(0.01, 0.0, 0.0, 1.0, 1.0)
    # The finish of segment 0 and the start of segment 1 fire together; segment 1 is not
    # finished by the old phase 1 (the new segment's phase reads 0).
    assert r.fired == ("s0.finish_lead_L", "s1.start")
    assert (r.left.segment, r.left.mode, r.leader) == (1, Mode.ACTIVE, L)
    log = s.event_log()
    assert (log.events[-1].phi_left, log.events[-2].phi_left) == (0.0, 1.0)


def test_quiet_steps_return_the_same_status() -> None:
    s = make(Category.UNCOORD_BI)
    first = s.step(0.0, 0.0, 0.0, 0.0, 0.0)
    a = s.step(0.01, MID, MID, 0.5, 0.5)
    b = s.step(0.02, 0.0, 0.0, 0.6, 0.6)
    assert first.fired and a.fired == () and a is b and a.left == first.left


# -- loosely ------------------------------------------------------------------------------


def _loosely_after_uncoord(sync: Sync) -> tuple[TraceStep, ...]:
    """uncoord_bi then loosely(sync); the left hand is held for 5 steps in each segment."""
    s = make(Category.UNCOORD_BI, SegmentKind(Category.LOOSELY, sync=sync, thresholds=TH))
    return trace(s, (1, (0.0, 0.0)), (5, (HIGH, 0.0)), (10, (0.0, 0.0)), (5, (HIGH, 0.0)))


def test_loosely_none_is_independent() -> None:
    steps = _loosely_after_uncoord(Sync.NONE)
    # Right finishes segment 0 at step 10 and starts segment 1 at once.
    assert steps[10].result.right == steps[10].result.right.__class__(1, Mode.ACTIVE, True)
    assert steps[10].result.left.segment == 0


@pytest.mark.parametrize("sync", [Sync.START, Sync.BOTH])
def test_loosely_start_waits_for_joint_start(sync: Sync) -> None:
    steps = _loosely_after_uncoord(sync)
    right = [x.result.right for x in steps]
    assert right[10].segment == 1 and right[10].mode is Mode.READY and not right[10].advances
    start = next(i for i, x in enumerate(steps) if "s1.start" in x.result.fired)
    assert start == 15  # when the (5 steps delayed) left hand finished segment 0
    assert modes(steps[start]) == (Mode.ACTIVE, Mode.ACTIVE)


@pytest.mark.parametrize("sync", [Sync.END, Sync.BOTH])
def test_loosely_end_waits_for_joint_completion(sync: Sync) -> None:
    steps = _loosely_after_uncoord(sync)
    finish = next(i for i, x in enumerate(steps) if "s1.finish" in x.result.fired)
    done_r = next(i for i, x in enumerate(steps) if "s1.done_R" in x.result.fired)
    assert done_r < finish
    # Waiting right hand reports completed and does not advance; then both complete together.
    waiting = [x.result.right for x in steps[done_r:finish]]
    assert all(h.mode is Mode.COMPLETED and h.segment == 1 and not h.advances for h in waiting)
    assert steps[finish - 1].result.left.mode is not Mode.COMPLETED
    assert steps[finish].result.done


def test_loosely_end_completion_waits_for_the_held_hand() -> None:
    steps = _loosely_after_uncoord(Sync.NONE)
    none_done = [x.result.right.mode for x in steps].index(Mode.COMPLETED)
    ended = _loosely_after_uncoord(Sync.END)
    end_done = [x.result.right.mode for x in ended].index(Mode.COMPLETED)
    # With end sync the right hand reaches its (waiting) completion at the same step but the
    # task finishes only with the left hand; without sync it is done alone.
    assert none_done == end_done
    assert ended[-1].result.fired[-1] == "s1.finish"


# -- event log ----------------------------------------------------------------------------


def test_event_log_records_times_errors_and_replays_to_the_step_markings() -> None:
    s = make(Category.UNI_L, SegmentKind(Category.SYM, thresholds=TH), Category.ASYM_R_DOM)
    markings = [s.marking]
    errors = chain(repeat((0.0, 0.0), 12), repeat((0.0, HIGH), 4), repeat((0.0, 0.0), 100))
    for i, (el, er) in enumerate(errors):
        phi = 1.0 if i % 10 == 9 else 0.5  # crude phases: every tenth step finishes
        s.step(i * DT, el, er, phi, phi)
        markings.append(s.marking)
        if s.done:
            break
    log = s.event_log()
    assert s.done and len(log) > 6
    pause = next(e for e in log.events if e.kind == "pause_R")
    assert (pause.step, pause.t, pause.e_right, pause.segment) == (12, 12 * DT, HIGH, 1)
    replayed = replay(s.net, log, check_guards=True)
    # The marking after the last event of each step is the scheduler's marking after it.
    last_of_step = {e.step: i + 1 for i, e in enumerate(log.events)}
    for step, idx in last_of_step.items():
        assert replayed[idx] == markings[step + 1]
    assert replayed[-1] == s.net.final


@pytest.mark.parametrize("name", ["roll-dough", "sym-leader-switch", "loosely-end", "asym-l-dom"])
def test_the_quiet_step_shortcut_fires_what_the_full_cascade_fires(name: str) -> None:
    """:meth:`Scheduler.step` checks only the enabled transitions' guards before it runs
    the cascade; on errors that pause, resume and switch leaders it gives the same results
    and event log as running the cascade every step."""
    import random

    validated = validate_task(load_bundled(name))
    fast, full = Scheduler(validated), Scheduler(validated)
    rng = random.Random(7)
    phi = [0.0, 0.0]
    seg = [0, 0]
    durations = fast.durations
    for i in range(6000):
        t = i * 0.001
        # mostly small errors, bursts above the pause threshold
        e = [rng.choice((0.0, 0.004, 0.02, 0.05)) if rng.random() < 0.02 else 0.001] * 2
        e[rng.randrange(2)] *= rng.random()
        env = [e[0], e[1], phi[0], phi[1]]
        a = fast.step(t, *env)
        b = full._cascade(t, list(env))
        assert a == b, (i, a, b)
        for h, st in enumerate((a.left, a.right)):
            if st.segment != seg[h]:
                seg[h], phi[h] = st.segment, 0.0
            if st.advances:
                phi[h] = min(1.0, phi[h] + 0.01 / durations[st.segment])
        if a.done:
            break
    assert fast.event_log() == full.event_log()
    assert fast.marked == full.marked
    assert len(fast.event_log().events) > 2
