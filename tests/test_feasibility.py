"""Kinematic feasibility along the nominal plan: the issue's three cases, the bundled tasks,
the timing of the nominal plan against the real scheduler, and the start pose."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from controller.feasibility import (
    MAX_PLAN_S,
    check_feasibility,
    collision_model,
    nominal_plan,
    timeline,
)
from controller.profile import bundled_profile_names
from petrinet_bim.scheduler import Scheduler
from petrinet_bim.validation import validate_task
from spatial_graph.bundled import bundled_task_names, load_bundled
from spatial_graph.errors import ConfigurationError, ErrorCode
from spatial_graph.loader import load_task
from spatial_graph.model import Pose
from spatial_graph.vocabulary import Hand
from tests._category_specs import ROBOT_EXCEPTIONS

DATA = Path(__file__).parent / "data" / "infeasible"


def _codes(report) -> list[tuple[str, int | None, str | None]]:  # type: ignore[no-untyped-def]
    return [(p.code.value, p.segment, p.hand.value if p.hand else None) for p in report.problems]


def test_a_target_out_of_reach_is_unreachable_with_the_distance() -> None:
    report = check_feasibility(load_task(DATA / "out-of-reach.yaml"), "talos")
    reach = [p for p in report.problems if p.code is ErrorCode.UNREACHABLE]
    assert [(p.segment, p.hand) for p in reach] == [(1, Hand.LEFT)]
    msg = reach[0].message
    assert "(1.40, 0.22, 0.15)" in msg and "m beyond reach" in msg
    worst = float(msg.rsplit(" is ", 1)[1].split(" m")[0])
    assert 0.3 < worst < 0.8  # the far waypoint is tens of centimetres beyond the arm
    assert 0.0 < reach[0].time <= 3.0


def test_arms_passing_through_each_other_collide_in_segment_2() -> None:
    report = check_feasibility(load_task(DATA / "arms-swap.yaml"), "talos")
    collisions = [p for p in report.problems if p.code is ErrorCode.COLLISION]
    assert collisions and {p.segment for p in collisions} == {2}
    assert "collides with" in collisions[0].message
    assert 1.0 <= collisions[0].time <= 1.5


def test_a_handover_too_close_makes_the_grippers_touch() -> None:
    report = check_feasibility(load_task(DATA / "handover-close.yaml"), "talos")
    assert _codes(report) == [("collision", 2, "left")]
    assert report.problems[0].message.count("gripper") == 2


@pytest.mark.slow  # every task on every robot
@pytest.mark.parametrize("robot", bundled_profile_names())
def test_every_bundled_task_is_feasible_on_every_bundled_robot(robot: str) -> None:
    """Every bundled task but the robot's :data:`ROBOT_EXCEPTIONS`, which stay infeasible
    (their reason holds)."""
    for name in bundled_task_names():
        report = check_feasibility(load_bundled(name), robot)
        if (robot, name) in ROBOT_EXCEPTIONS:
            assert not report.feasible, (robot, name, ROBOT_EXCEPTIONS[robot, name])
            continue
        assert report.feasible, (name, [p.describe() for p in report.problems])
        assert report.robot == robot and report.samples > 0


def test_an_unreachable_start_is_reported_without_a_segment() -> None:
    task = load_bundled("uni-l")
    far = type(task)(task.name, Pose((1.5, 0.22, 0.1)), task.start_right, task.segments)
    report = check_feasibility(far, "talos", collisions=False)
    start = [p for p in report.problems if p.segment is None]
    assert start and start[0].code is ErrorCode.UNREACHABLE and start[0].hand is Hand.LEFT
    assert "start pose" in start[0].message and start[0].time == 0.0


def test_a_fast_motion_is_too_fast_with_joint_and_limit() -> None:
    task = load_bundled("uni-l")
    seg = task.segments[0]
    fast = type(seg)(seg.name, seg.category, 0.3, seg.left.__class__(
        seg.left.trajectory, seg.left.goal,
        tuple(type(w)(w.t * 0.3 / seg.duration, w.pose) for w in seg.left.waypoints),
    ), seg.right, seg.thresholds, seg.grounding, seg.sync)  # fmt: skip
    report = check_feasibility(
        type(task)(task.name, task.start_left, task.start_right, (fast,)), "talos"
    )
    fast_problems = [p for p in report.problems if p.code is ErrorCode.TOO_FAST]
    assert fast_problems and fast_problems[0].hand is Hand.LEFT
    assert "rad/s, limit" in fast_problems[0].message


def test_plan_samples_every_20_ms_and_every_waypoint() -> None:
    task = load_bundled("roll-dough")
    plan = nominal_plan(task)
    assert np.diff(plan.t).max() <= 0.02 + 1e-9 and np.diff(plan.t).min() >= 0.999e-3
    spans = timeline(task)
    for k, seg in enumerate(task.segments):
        for i, hand in enumerate((Hand.LEFT, Hand.RIGHT)):
            for w in seg.hand(hand).waypoints:
                t = spans[k][i][0] + w.t
                assert np.abs(plan.t - t).min() < 1e-9
                # the hand is at its waypoint there
                row = int(np.abs(plan.t - t).argmin())
                assert np.allclose(plan.targets[row, i], w.pose.matrix(), atol=1e-9)


@pytest.mark.parametrize("name", ["roll-dough", "scenario-uncoordinated", "loosely-end", "uni-l"])
def test_timeline_matches_an_unperturbed_token_game(name: str) -> None:
    """The nominal plan's timing is the scheduler's with zero errors, phases advancing."""
    task = load_bundled(name)
    sched = Scheduler(validate_task(task))
    dt = 0.001
    phi = [0.0, 0.0]
    seg = [0, 0]
    starts: dict[tuple[int, int], float] = {}
    t = 0.0
    durations = [s.duration for s in task.segments]
    while t < 3 * task.duration:
        res = sched.step(t, 0.0, 0.0, phi[0], phi[1])
        for i, st in enumerate((res.left, res.right)):
            if st.segment != seg[i]:
                seg[i], phi[i] = st.segment, 0.0
            if st.advances:
                starts.setdefault((st.segment, i), t)
                phi[i] = min(1.0, phi[i] + dt / durations[st.segment])
        if res.done:
            break
        t += dt
    spans = timeline(task)
    for (k, i), t0 in starts.items():
        assert abs(spans[k][i][0] - t0) < 0.01, (k, i, spans[k][i], t0)


def test_collision_model_excludes_pairs_touching_at_rest() -> None:
    coll = collision_model("talos")
    pairs = {frozenset(p) for p in coll.pair_links}
    assert frozenset(("torso_2_link", "arm_left_1_link")) not in pairs
    assert frozenset(("gripper_left_base_link", "gripper_right_base_link")) in pairs
    assert coll.levers.shape == (len(coll.pair_links), 14) and (coll.levers >= 0).all()


def test_an_overlong_task_is_refused() -> None:
    task = load_bundled("uni-l")
    seg = task.segments[0]
    long = type(seg)(seg.name, seg.category, MAX_PLAN_S + 1, seg.left.__class__(
        seg.left.trajectory, seg.left.goal,
        tuple(type(w)(w.t * (MAX_PLAN_S + 1) / seg.duration, w.pose) for w in seg.left.waypoints),
    ), seg.right, seg.thresholds, seg.grounding, seg.sync)  # fmt: skip
    with pytest.raises(ConfigurationError, match="at most"):
        check_feasibility(type(task)(task.name, task.start_left, task.start_right, (long,)))


def _miss_of(text: str) -> float:
    """The miss a reach message names, in multiples of the tolerances (1 mm, 0.01 rad)."""
    import re

    deg = re.search(r"stays ([\d.]+) deg \(([\d.]+) rad\)", text)
    dist = re.search(r"(?:is|and) ([\d.]+) (mm|m) (?:beyond reach|from it in position)", text)
    size = 0.0
    if deg:
        size = max(size, float(deg.group(2)) / 0.01)
    if dist:
        metres = float(dist.group(1)) * (1e-3 if dist.group(2) == "mm" else 1.0)
        size = max(size, metres / 1e-3)
    return size


def test_an_orientation_miss_says_so_with_the_angle_and_worst_is_not_smaller() -> None:
    """jar-lid on G1: the right wrist cannot turn the lid as far as the task asks. The
    message said '0.00 m beyond reach', and its 'at worst' figure, solved on position
    alone, could be smaller than the first."""
    report = check_feasibility(load_bundled("jar-lid"), "g1", collisions=False)
    reach = [p for p in report.problems if p.code is ErrorCode.UNREACHABLE]
    assert reach and {p.hand for p in reach} == {Hand.RIGHT}
    for p in reach:
        assert "0.00 m" not in p.message, p.message
        first, _, worst = p.message.partition("; at worst")
        if worst:
            assert _miss_of(worst) > _miss_of(first), p.message
    turned = [p for p in reach if "cannot be reached in orientation" in p.message]
    assert turned and " deg (" in turned[0].message
