"""Tests of the immutable task model: poses, rotations, mirroring."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from spatial_graph.model import (
    HandSpec,
    Pose,
    Segment,
    Task,
    Waypoint,
    matrix_to_quat,
    quat_to_matrix,
    rpy_to_quat,
)
from spatial_graph.vocabulary import Category, SpatialType

angles = st.floats(-3.0, 3.0)
coords = st.floats(-1.0, 1.0)


@given(st.tuples(angles, angles, angles))
def test_rpy_is_xyz_extrinsic(rpy: tuple[float, float, float]) -> None:
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    np.testing.assert_allclose(quat_to_matrix(rpy_to_quat(rpy)), rz @ ry @ rx, atol=1e-12)


@given(st.tuples(angles, angles, angles), st.tuples(coords, coords, coords))
def test_matrix_round_trip(
    rpy: tuple[float, float, float], pos: tuple[float, float, float]
) -> None:
    pose = Pose.from_rpy(pos, rpy)
    again = Pose.from_matrix(pose.matrix())
    np.testing.assert_allclose(again.matrix(), pose.matrix(), atol=1e-9)
    rot = pose.matrix()[:3, :3]
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(quat_to_matrix(matrix_to_quat(rot)), rot, atol=1e-9)


@given(st.tuples(angles, angles, angles), st.tuples(coords, coords, coords))
def test_mirror_is_a_proper_involution(
    rpy: tuple[float, float, float], pos: tuple[float, float, float]
) -> None:
    pose = Pose.from_rpy(pos, rpy)
    m = pose.mirrored()
    assert m.position == pytest.approx((pos[0], -pos[1], pos[2]))
    assert np.linalg.det(m.matrix()[:3, :3]) == pytest.approx(1.0)
    np.testing.assert_allclose(m.mirrored().matrix(), pose.matrix(), atol=1e-9)


def _task() -> Task:
    g, u = SpatialType.GLOBAL, SpatialType.UNSPECIFIED
    wp = (Waypoint(2.0, Pose((0.4, 0.3, 0.1))),)
    seg = Segment("push", Category.UNI_L, 2.0, HandSpec(g, g, wp), HandSpec(u, u))
    return Task("t", Pose((0.4, 0.22, 0.1)), Pose((0.4, -0.22, 0.1)), (seg,))


def test_task_mirror_swaps_hands_and_categories() -> None:
    task = _task()
    mirrored = task.mirrored()
    seg = mirrored.segments[0]
    assert seg.category is Category.UNI_R
    assert not seg.left.acts and seg.right.acts
    assert seg.right.waypoints[0].pose.position == pytest.approx((0.4, -0.3, 0.1))
    assert mirrored.start_left.position == pytest.approx((0.4, 0.22, 0.1))
    assert mirrored.mirrored() == task or mirrored.mirrored().segments == task.segments
    assert task.duration == 2.0


def test_model_values_are_frozen() -> None:
    task = _task()
    with pytest.raises(dataclasses.FrozenInstanceError):
        task.name = "other"  # type: ignore[misc]


def test_a_mirrored_object_is_grasped_where_the_mirror_image_of_the_other_hand_grasps() -> None:
    from spatial_graph.model import GraspOffsets, HeldObject, ObjectShape
    from spatial_graph.objects import grasp_point
    from spatial_graph.vocabulary import Hand

    given = Pose.from_rpy((0.02, 0.0, -0.01), (0.1, 0.2, 0.3))
    tray = HeldObject(
        "tray",
        ObjectShape.BOX,
        (0.15, 0.25, 0.01),
        1.0,
        40.0,
        at=Pose.from_rpy((0.4, 0.05, 0.0), (np.pi / 2, 0.0, 0.3)),
        grasp=GraspOffsets(left=given),
    )
    mirrored = tray.mirrored()
    twice = mirrored.mirrored()
    assert twice.at is not None and np.allclose(twice.at.matrix(), tray.at.matrix())  # type: ignore[union-attr]
    assert twice.grasp.left is not None and np.allclose(twice.grasp.left.matrix(), given.matrix())
    for hand, other in ((Hand.LEFT, Hand.RIGHT), (Hand.RIGHT, Hand.LEFT)):
        ours = grasp_point(tray, hand, True, tray.at)  # type: ignore[arg-type]
        theirs = grasp_point(mirrored, other, True, mirrored.at)  # type: ignore[arg-type]
        assert np.allclose(ours.mirrored().position, theirs.position, atol=1e-12)
    # the offset the file gives keeps its orientation too
    ours = grasp_point(tray, Hand.LEFT, True, tray.at).mirrored().matrix()  # type: ignore[arg-type]
    theirs = grasp_point(mirrored, Hand.RIGHT, True, mirrored.at).matrix()  # type: ignore[arg-type]
    assert np.allclose(ours, theirs, atol=1e-12)
