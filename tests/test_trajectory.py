"""Tests of hand trajectories, the relative trajectory and the task plan."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from controller.se3 import inverse, is_rotation, rotation_error, translation_error
from controller.trajectory import (
    HandTrajectory,
    TaskPlan,
    TrajectoryError,
    min_jerk,
    relative_trajectory,
)
from spatial_graph.errors import ErrorCode, TaskError
from spatial_graph.model import HandSpec, Pose, Segment, Task, Waypoint
from spatial_graph.vocabulary import Category, Hand
from spatial_graph.vocabulary import SpatialType as S

coords = st.floats(-1.0, 1.0)
angles = st.floats(-3.1, 3.1)
pose_st = st.builds(
    lambda p, r: Pose.from_rpy(p, r),
    st.tuples(coords, coords, coords),
    st.tuples(angles, angles, angles),
)
duration_st = st.floats(0.1, 20.0)


@st.composite
def trajectories(draw: st.DrawFn) -> tuple[Pose, tuple[Waypoint, ...], float]:
    duration = draw(duration_st)
    fractions = draw(st.lists(st.floats(0.05, 0.95), max_size=3, unique=True))
    times = sorted({round(f * duration, 6) for f in fractions} - {duration}) + [duration]
    wps = tuple(Waypoint(t, draw(pose_st)) for t in times)
    return draw(pose_st), wps, duration


@given(trajectories())
def test_starts_at_start_and_hits_each_waypoint_at_its_time(
    case: tuple[Pose, tuple[Waypoint, ...], float],
) -> None:
    start, wps, duration = case
    traj = HandTrajectory(start.matrix(), wps, duration)
    np.testing.assert_array_equal(traj.at(0.0), start.matrix())
    for wp in wps:
        np.testing.assert_allclose(traj.at(wp.t / duration), wp.pose.matrix(), atol=1e-12)
    np.testing.assert_array_equal(traj.at(1.0), wps[-1].pose.matrix())


@given(trajectories(), st.floats(0.0, 1.0))
def test_rotations_stay_orthonormal(
    case: tuple[Pose, tuple[Waypoint, ...], float], phi: float
) -> None:
    start, wps, duration = case
    xi = HandTrajectory(start.matrix(), wps, duration).at(phi)
    assert is_rotation(xi[:3, :3], tol=1e-9)
    np.testing.assert_array_equal(xi[3], [0.0, 0.0, 0.0, 1.0])


@given(trajectories(), st.floats(0.0, 1.0))
def test_continuous_in_phase(case: tuple[Pose, tuple[Waypoint, ...], float], phi: float) -> None:
    start, wps, duration = case
    traj = HandTrajectory(start.matrix(), wps, duration)
    h = 1e-7
    a, b = traj.at(phi), traj.at(min(phi + h, 1.0))
    # Minimum-jerk speed is at most 1.875 x the mean speed over an interval.
    step = traj.knots
    shortest = min(k1 - k0 for k0, k1 in zip(step, step[1:], strict=False))
    assert translation_error(a, b) <= 2 * 1.875 * 3.5 * h / shortest + 1e-12
    assert rotation_error(a, b) <= 2 * 1.875 * np.pi * h / shortest + 1e-7


@given(trajectories())
def test_zero_velocity_at_both_ends(case: tuple[Pose, tuple[Waypoint, ...], float]) -> None:
    start, wps, duration = case
    traj = HandTrajectory(start.matrix(), wps, duration)
    h = 1e-4
    # Position moves O(h^3) near a knot of a minimum-jerk interval.
    shortest = min(k1 - k0 for k0, k1 in zip(traj.knots, traj.knots[1:], strict=False))
    bound = 10 * 3.5 * (h / shortest) ** 3 + 1e-12
    assert translation_error(traj.at(0.0), traj.at(h)) <= bound
    assert translation_error(traj.at(1.0), traj.at(1.0 - h)) <= bound


def test_min_jerk_profile() -> None:
    assert min_jerk(0.0) == 0.0 and min_jerk(1.0) == 1.0
    assert min_jerk(0.5) == 0.5
    us = np.linspace(0.0, 1.0, 101)
    assert np.all(np.diff([min_jerk(u) for u in us]) >= 0.0)


def test_midpoint_of_single_waypoint_is_halfway() -> None:
    start = Pose((0.0, 0.0, 0.0))
    traj = HandTrajectory(
        start.matrix(), [Waypoint(4.0, Pose.from_rpy((1, 0, 0), (0, 0, 1.0)))], 4.0
    )
    mid = traj.at(0.5)
    np.testing.assert_allclose(mid[:3, 3], [0.5, 0.0, 0.0], atol=1e-12)
    assert abs(rotation_error(mid, start.matrix()) - 0.5) < 1e-12


def test_without_waypoints_holds_start() -> None:
    start = Pose.from_rpy((0.1, 0.2, 0.3), (0.1, 0.2, 0.3)).matrix()
    traj = HandTrajectory(start, [], 2.0)
    for phi in (0.0, 0.3, 1.0):
        np.testing.assert_array_equal(traj.at(phi), start)


def test_phase_is_clipped_and_nan_rejected() -> None:
    traj = HandTrajectory(np.eye(4), [Waypoint(1.0, Pose((1.0, 0.0, 0.0)))], 1.0)
    np.testing.assert_array_equal(traj.at(-0.5), np.eye(4))
    np.testing.assert_array_equal(traj.at(1.5), traj.end)
    with pytest.raises(ValueError, match="NaN"):
        traj.at(float("nan"))


def test_results_are_fresh_arrays() -> None:
    traj = HandTrajectory(np.eye(4), [Waypoint(1.0, Pose((1.0, 0.0, 0.0)))], 1.0)
    a = traj.at(1.0)
    a[0, 3] = 99.0
    assert traj.at(1.0)[0, 3] == 1.0
    with pytest.raises(ValueError):
        traj.end[0, 3] = 5.0


@pytest.mark.parametrize(
    ("times", "duration"),
    [
        ((1.0, 1.0, 2.0), 2.0),
        ((0.0, 2.0), 2.0),
        ((1.0,), 2.0),
        ((1.0, 3.0), 2.0),
        ((float("nan"),), 1.0),
    ],
)
def test_bad_times_are_numeric_errors(times: tuple[float, ...], duration: float) -> None:
    wps = [Waypoint(t, Pose((0.0, 0.0, 0.0))) for t in times]
    with pytest.raises(TrajectoryError) as info:
        HandTrajectory(np.eye(4), wps, duration, segment=2, hand=Hand.LEFT)
    assert info.value.code is ErrorCode.NUMERIC
    assert info.value.segment == 2 and info.value.hand is Hand.LEFT


@pytest.mark.parametrize("duration", [0.0, -1.0, float("inf"), float("nan")])
def test_bad_duration(duration: float) -> None:
    with pytest.raises(TrajectoryError, match="duration"):
        HandTrajectory(np.eye(4), [], duration)


def test_bad_pose_rejected() -> None:
    bad = Pose((0.0, 0.0, 0.0), (1.0, 1.0, 0.0, 0.0))  # not a unit quaternion
    with pytest.raises(TaskError) as info:
        HandTrajectory(np.eye(4), [Waypoint(1.0, bad)], 1.0)
    assert info.value.code is ErrorCode.NUMERIC
    with pytest.raises(TrajectoryError):
        HandTrajectory(np.diag([1.0, 1.0, -1.0, 1.0]), [], 1.0)


@given(trajectories(), trajectories(), st.floats(0.0, 1.0))
def test_relative_trajectory_is_right_in_left(
    a: tuple[Pose, tuple[Waypoint, ...], float],
    b: tuple[Pose, tuple[Waypoint, ...], float],
    phi: float,
) -> None:
    left = HandTrajectory(a[0].matrix(), a[1], a[2])
    right = HandTrajectory(b[0].matrix(), b[1], b[2])
    xi_rel = relative_trajectory(left, right).at(phi)
    np.testing.assert_allclose(left.at(phi) @ xi_rel, right.at(phi), atol=1e-9)


def _spec(*poses: tuple[float, float, float], duration: float = 2.0) -> HandSpec:
    n = len(poses)
    wps = tuple(Waypoint(duration * (i + 1) / n, Pose(p)) for i, p in enumerate(poses))
    return HandSpec(S.GLOBAL, S.GLOBAL, wps)


_UNSPEC = HandSpec(S.UNSPECIFIED, S.UNSPECIFIED)


def _task(*segments: Segment) -> Task:
    return Task("t", Pose((0.3, 0.2, 0.0)), Pose((0.3, -0.2, 0.0)), segments)


def test_plan_chains_segments_and_holds_unspecified_hands() -> None:
    s1 = Segment("a", Category.UNI_L, 2.0, _spec((0.4, 0.3, 0.0)), _UNSPEC)
    s2 = Segment(
        "b",
        Category.UNCOORD_BI,
        1.0,
        _spec((0.5, 0.3, 0.1), duration=1.0),
        _spec((0.4, -0.3, 0.1), duration=1.0),
    )
    s3 = Segment("c", Category.UNI_R, 3.0, _UNSPEC, _spec((0.2, -0.1, 0.0), duration=3.0))
    plan = TaskPlan(_task(s1, s2, s3))
    assert len(plan) == 3
    np.testing.assert_array_equal(plan.desired(0, Hand.LEFT, 0.0), Pose((0.3, 0.2, 0.0)).matrix())
    for k in (1, 2):
        for hand in Hand:
            np.testing.assert_array_equal(
                plan.trajectory(k, hand).start, plan.trajectory(k - 1, hand).end
            )
    # The unspecified right hand of segment 1 holds the task's start pose.
    for phi in (0.0, 0.5, 1.0):
        np.testing.assert_array_equal(
            plan.desired(0, Hand.RIGHT, phi), Pose((0.3, -0.2, 0.0)).matrix()
        )
    # ... and the unspecified left hand of segment 3 holds its end pose of segment 2.
    np.testing.assert_array_equal(plan.desired(2, Hand.LEFT, 0.7), Pose((0.5, 0.3, 0.1)).matrix())
    np.testing.assert_allclose(
        plan.relative(1).at(1.0),
        inverse(Pose((0.5, 0.3, 0.1)).matrix()) @ Pose((0.4, -0.3, 0.1)).matrix(),
    )


def test_plan_rejects_acting_hand_without_waypoints() -> None:
    seg = Segment(
        "a", Category.UNCOORD_BI, 2.0, _spec((0.4, 0.3, 0.0)), HandSpec(S.GLOBAL, S.GLOBAL)
    )
    with pytest.raises(TrajectoryError) as info:
        TaskPlan(_task(seg))
    assert info.value.code is ErrorCode.WAYPOINTS
    assert info.value.segment == 1 and info.value.hand is Hand.RIGHT


def test_plan_rejects_waypoints_on_unspecified_hand() -> None:
    wps = _spec((0.4, 0.3, 0.0)).waypoints
    seg = Segment(
        "a",
        Category.UNI_R,
        2.0,
        HandSpec(S.UNSPECIFIED, S.UNSPECIFIED, wps),
        _spec((0.4, -0.3, 0.0)),
    )
    with pytest.raises(TrajectoryError) as info:
        TaskPlan(_task(seg))
    assert info.value.code is ErrorCode.WAYPOINTS and info.value.hand is Hand.LEFT


def test_plan_errors_name_the_segment() -> None:
    bad = HandSpec(S.GLOBAL, S.GLOBAL, (Waypoint(1.0, Pose((0.4, 0.3, 0.0))),))  # not at 2 s
    seg = Segment("reach", Category.UNI_L, 2.0, bad, _UNSPEC)
    with pytest.raises(TrajectoryError) as info:
        TaskPlan(_task(seg))
    assert info.value.code is ErrorCode.NUMERIC
    assert (info.value.segment, info.value.segment_name, info.value.hand) == (1, "reach", Hand.LEFT)
