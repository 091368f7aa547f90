"""Tests of the SE(3)/SO(3) helpers: Lie-group laws and agreement with closed forms."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from controller.se3 import (
    hat,
    interpolate,
    inverse,
    is_rotation,
    make_pose,
    orientation_error_in_world,
    rotation_error,
    so3_exp,
    so3_log,
    translation_error,
    vee,
)

coords = st.floats(-2.0, 2.0)
vec3 = st.tuples(coords, coords, coords).map(np.array)
# Rotation vectors with angle below pi (where log is unique).
rotvec = st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)).map(
    lambda v: np.array(v) * 1.8
)
poses = st.tuples(rotvec, vec3).map(lambda rp: make_pose(so3_exp(rp[0]), rp[1]))


@given(rotvec)
def test_exp_is_a_rotation(w: np.ndarray) -> None:
    assert is_rotation(so3_exp(w))


@given(rotvec)
def test_log_inverts_exp(w: np.ndarray) -> None:
    np.testing.assert_allclose(so3_log(so3_exp(w)), w, atol=1e-9)


@given(vec3, st.floats(0.0, 1e-7))
def test_exp_log_small_angles(axis: np.ndarray, angle: float) -> None:
    n = np.linalg.norm(axis)
    w = axis / n * angle if n > 1e-3 else np.array([angle, 0.0, 0.0])
    np.testing.assert_allclose(so3_log(so3_exp(w)), w, atol=1e-15)


@given(vec3, st.floats(math.pi - 1e-3, math.pi))
def test_log_near_pi(axis: np.ndarray, angle: float) -> None:
    n = np.linalg.norm(axis)
    if n < 1e-3:
        axis, n = np.array([0.0, 0.0, 1.0]), 1.0
    r = so3_exp(axis / n * angle)
    w = so3_log(r)
    assert abs(np.linalg.norm(w) - angle) < 1e-7
    np.testing.assert_allclose(so3_exp(w), r, atol=1e-7)


@given(vec3, vec3)
def test_hat_is_cross_product(w: np.ndarray, v: np.ndarray) -> None:
    np.testing.assert_allclose(hat(w) @ v, np.cross(w, v), atol=1e-12)
    np.testing.assert_allclose(vee(hat(w)), w)


@given(poses)
def test_inverse_matches_general_inverse(xi: np.ndarray) -> None:
    np.testing.assert_allclose(inverse(xi), np.linalg.inv(xi), atol=1e-9)
    np.testing.assert_allclose(inverse(xi) @ xi, np.eye(4), atol=1e-9)


@given(poses, poses)
def test_interpolate_endpoints(a: np.ndarray, b: np.ndarray) -> None:
    np.testing.assert_allclose(interpolate(a, b, 0.0), a, atol=1e-12)
    np.testing.assert_allclose(interpolate(a, b, 1.0), b, atol=1e-9)


@given(poses, poses, st.floats(0.0, 1.0))
def test_interpolate_stays_on_geodesic(a: np.ndarray, b: np.ndarray, s: float) -> None:
    mid = interpolate(a, b, s)
    assert is_rotation(mid[:3, :3])
    total = rotation_error(a, b)
    assert abs(rotation_error(a, mid) - s * total) < 1e-7
    assert abs(rotation_error(mid, b) - (1.0 - s) * total) < 1e-7


@given(poses, poses)
def test_errors_are_symmetric_and_zero_on_equal(a: np.ndarray, b: np.ndarray) -> None:
    assert translation_error(a, a) == 0.0
    assert rotation_error(a, a) < 1e-7
    assert translation_error(a, b) == translation_error(b, a)
    assert abs(translation_error(a, b) - np.linalg.norm(a[:3, 3] - b[:3, 3])) < 1e-12
    assert abs(rotation_error(a, b) - rotation_error(b, a)) < 1e-9


@given(rotvec, poses)
def test_orientation_error_in_world_turns_measured_into_target(
    w: np.ndarray, xi_measured: np.ndarray
) -> None:
    xi_target = make_pose(so3_exp(w) @ xi_measured[:3, :3], xi_measured[:3, 3])
    np.testing.assert_allclose(orientation_error_in_world(xi_target, xi_measured), w, atol=1e-8)


def test_is_rotation_rejects_bad_matrices() -> None:
    assert not is_rotation(np.diag([1.0, 1.0, -1.0]))
    assert not is_rotation(2.0 * np.eye(3))
    assert not is_rotation(np.full((3, 3), np.nan))
    assert not is_rotation(np.eye(4))
