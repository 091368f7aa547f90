"""Small SE(3)/SO(3) helpers on numpy arrays, cheap enough for a 1 kHz loop.

Poses ``xi`` are 4x4 homogeneous matrices (rotation block ``xi[:3, :3]``, position
``xi[:3, 3]`` in metres); rotations are 3x3 orthonormal matrices with det +1; a rotation
vector ``w`` is axis times angle [rad]. Nothing here allocates more than the 3- or 4-sized
result it returns.

Examples
--------
>>> import numpy as np
>>> xi = make_pose(so3_exp(np.array([0.0, 0.0, np.pi / 2])), np.array([1.0, 0.0, 0.0]))
>>> np.allclose(inverse(xi) @ xi, np.eye(4))
True
>>> round(translation_error(xi, np.eye(4)), 6)
1.0
>>> round(rotation_error(xi, np.eye(4)), 6)
1.570796
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "hat",
    "vee",
    "so3_exp",
    "so3_log",
    "make_pose",
    "inverse",
    "interpolate",
    "translation_error",
    "rotation_error",
    "orientation_error_in_world",
    "is_rotation",
]

#: Below this angle [rad] the series expansions of exp/log replace the closed forms.
_SMALL_ANGLE = 1e-6


def hat(w: np.ndarray) -> np.ndarray:
    """The skew-symmetric 3x3 matrix ``[w]x`` of a 3-vector (``hat(w) @ v == cross(w, v)``).

    >>> hat(np.array([1.0, 2.0, 3.0])).tolist()
    [[0.0, -3.0, 2.0], [3.0, 0.0, -1.0], [-2.0, 1.0, 0.0]]
    """
    x, y, z = float(w[0]), float(w[1]), float(w[2])
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def vee(m: np.ndarray) -> np.ndarray:
    """The 3-vector of the skew-symmetric part of a 3x3 matrix (inverse of :func:`hat`).

    >>> vee(hat(np.array([1.0, 2.0, 3.0]))).tolist()
    [1.0, 2.0, 3.0]
    """
    return 0.5 * np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])


def so3_exp(w: np.ndarray) -> np.ndarray:
    """Rotation matrix of a rotation vector ``w`` [rad] (Rodrigues' formula).

    >>> np.allclose(so3_exp(np.array([0.0, 0.0, np.pi])), np.diag([-1.0, -1.0, 1.0]))
    True
    """
    x, y, z = float(w[0]), float(w[1]), float(w[2])
    theta2 = x * x + y * y + z * z
    theta = math.sqrt(theta2)
    if theta < _SMALL_ANGLE:
        a = 1.0 - theta2 / 6.0  # sin(theta) / theta
        b = 0.5 - theta2 / 24.0  # (1 - cos(theta)) / theta^2
    else:
        a = math.sin(theta) / theta
        b = (1.0 - math.cos(theta)) / theta2
    return np.array(
        [
            [1.0 - b * (y * y + z * z), -a * z + b * x * y, a * y + b * x * z],
            [a * z + b * x * y, 1.0 - b * (x * x + z * z), -a * x + b * y * z],
            [-a * y + b * x * z, a * x + b * y * z, 1.0 - b * (x * x + y * y)],
        ]
    )


def so3_log(rotation: np.ndarray) -> np.ndarray:
    """Rotation vector [rad] of a rotation matrix, angle in [0, pi].

    Accurate near 0 and near pi (where the axis is read from the symmetric part; at exactly
    pi either of the two opposite vectors is a valid answer).

    >>> w = np.array([0.1, -0.2, 0.3])
    >>> np.allclose(so3_log(so3_exp(w)), w)
    True
    """
    r = np.asarray(rotation, dtype=float)
    s = vee(r)  # sin(theta) * axis
    sin_theta = math.sqrt(float(s @ s))
    cos_theta = 0.5 * (float(r[0, 0] + r[1, 1] + r[2, 2]) - 1.0)
    theta = math.atan2(sin_theta, cos_theta)
    if theta < _SMALL_ANGLE:
        return s * (1.0 + theta * theta / 6.0)
    if theta < math.pi - 1e-3:
        return s * (theta / sin_theta)
    # Near pi: the symmetric part is cos I + (1 - cos) k k^T; read k off its largest column.
    b = (0.5 * (r + r.T) - cos_theta * np.eye(3)) / (1.0 - cos_theta)
    i = int(np.argmax(np.diag(b)))
    k = b[:, i] / math.sqrt(max(float(b[i, i]), 1e-300))
    k /= float(np.linalg.norm(k))
    if float(k @ s) < 0.0:  # pick the sign that agrees with the antisymmetric part
        k = -k
    return k * theta


def make_pose(rotation: np.ndarray, position: np.ndarray) -> np.ndarray:
    """The 4x4 homogeneous matrix of a rotation and a position [m].

    >>> make_pose(np.eye(3), np.array([1.0, 2.0, 3.0]))[:3, 3].tolist()
    [1.0, 2.0, 3.0]
    """
    xi = np.eye(4)
    xi[:3, :3] = rotation
    xi[:3, 3] = position
    return xi


def inverse(xi: np.ndarray) -> np.ndarray:
    """The inverse of a homogeneous pose: ``[R^T, -R^T p]`` (no general 4x4 inversion).

    >>> xi = make_pose(so3_exp(np.array([0.3, 0.0, 0.0])), np.array([0.0, 1.0, 0.0]))
    >>> np.allclose(inverse(xi), np.linalg.inv(xi))
    True
    """
    out = np.empty((4, 4))
    rt = xi[:3, :3].T
    out[:3, :3] = rt
    out[:3, 3] = -(rt @ xi[:3, 3])
    out[3] = (0.0, 0.0, 0.0, 1.0)
    return out


def interpolate(xi_a: np.ndarray, xi_b: np.ndarray, s: float) -> np.ndarray:
    """The pose a fraction ``s`` of the way from ``xi_a`` to ``xi_b``.

    Position is interpolated linearly, orientation along the geodesic (slerp:
    ``R_a exp(s log(R_a^T R_b))``); ``s = 0`` gives ``xi_a``, ``s = 1`` gives ``xi_b``.

    >>> b = make_pose(so3_exp(np.array([0.0, 0.0, 1.0])), np.array([2.0, 0.0, 0.0]))
    >>> mid = interpolate(np.eye(4), b, 0.5)
    >>> np.allclose(mid[:3, 3], [1.0, 0.0, 0.0]), round(rotation_error(mid, np.eye(4)), 6)
    (True, 0.5)
    """
    r_a = xi_a[:3, :3]
    w = so3_log(r_a.T @ xi_b[:3, :3])
    return make_pose(r_a @ so3_exp(s * w), xi_a[:3, 3] + s * (xi_b[:3, 3] - xi_a[:3, 3]))


def translation_error(xi_a: np.ndarray, xi_b: np.ndarray) -> float:
    """Distance [m] between the positions of two poses in the same frame.

    >>> translation_error(make_pose(np.eye(3), np.array([0.0, 3.0, 4.0])), np.eye(4))
    5.0
    """
    dx = float(xi_a[0, 3] - xi_b[0, 3])
    dy = float(xi_a[1, 3] - xi_b[1, 3])
    dz = float(xi_a[2, 3] - xi_b[2, 3])
    return math.sqrt(dx * dx + dy * dy + dz * dz)


def rotation_error(xi_a: np.ndarray, xi_b: np.ndarray) -> float:
    """Angle [rad] in [0, pi] of the rotation between the orientations of two poses.

    Computed as ``atan2`` of the sine and cosine parts of ``R_a^T R_b``, so it stays exact
    for tiny angles (``arccos`` of the trace would not).

    >>> round(rotation_error(make_pose(so3_exp(np.array([1e-9, 0, 0])), np.zeros(3)),
    ...                      np.eye(4)) * 1e9, 6)
    1.0
    """
    m = xi_a[:3, :3].T @ xi_b[:3, :3]
    s = vee(m)
    cos_theta = 0.5 * (float(m[0, 0] + m[1, 1] + m[2, 2]) - 1.0)
    return math.atan2(math.sqrt(float(s @ s)), cos_theta)


def orientation_error_in_world(xi_target: np.ndarray, xi_measured: np.ndarray) -> np.ndarray:
    """Rotation vector [rad], in world axes, that turns the measured into the target
    orientation: ``log(R_target R_measured^T)``. Zero when the orientations agree.

    >>> xi_t = make_pose(so3_exp(np.array([0.0, 0.2, 0.0])), np.zeros(3))
    >>> np.allclose(orientation_error_in_world(xi_t, np.eye(4)), [0.0, 0.2, 0.0])
    True
    """
    return so3_log(xi_target[:3, :3] @ xi_measured[:3, :3].T)


def is_rotation(rotation: np.ndarray, tol: float = 1e-9) -> bool:
    """True if ``rotation`` is a finite 3x3 orthonormal matrix with det +1 (to ``tol``).

    >>> is_rotation(np.eye(3)), is_rotation(np.diag([1.0, 1.0, -1.0]))
    (True, False)
    """
    r = np.asarray(rotation, dtype=float)
    if r.shape != (3, 3) or not np.all(np.isfinite(r)):
        return False
    return bool(
        np.allclose(r.T @ r, np.eye(3), atol=tol) and abs(np.linalg.det(r) - 1.0) <= tol * 10
    )
