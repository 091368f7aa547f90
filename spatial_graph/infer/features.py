"""Windowed kinematic features of a demonstration: what the category decision looks at.

Every feature is a per-sample array computed over a centred time window of ``window_s``
seconds, so a researcher can plot it next to the recording and check the decision:

* each hand's **speed** [m/s]: the norm of the local linear fit's slope of its position,
  with its angular speed [rad/s] counted at a lever of ``lever_m`` (a point 10 cm from the
  tool centre point moves that fast when the hand only turns);
* the **coupling speed** [m/s]: how fast the hands move *relative to each other* once their
  common rigid motion is taken out, ``|v_R - v_L - w x (p_R - p_L)|`` with ``w`` the mean of
  both angular velocities, plus the relative angular speed at the same lever. Two hands
  holding one rigid object have a coupling speed of (nearly) zero however the object moves;
  the form avoids the left hand's orientation noise that would enter, multiplied by the
  hands' distance, a derivative of ``inv(xi_L) xi_R``;
* each hand's speed **in the other hand's frame** [m/s] (the motion of ``inv(xi_L) xi_R``
  and of its inverse): where it is well below the hand's world speed, the hand's motion is
  explained by the other hand's (it moves with it);
* each hand's **approach** (dimensionless, in [-1, 1]): the cosine between its velocity
  and the direction to the other hand, ``v_h . (p_o - p_h) / (|v_h| |p_o - p_h|)``. A hand
  whose goal is a pose next to the other hand (``loosely``: pour next to the cup) heads for
  it, so its approach stays near 1 while it moves; a hand on a task of its own heads
  anywhere;
* the **relative pose** ``xi_rel`` (right in left, smoothed) itself, for the variation of
  the relative pose over a segment, and its **drift** [m/s] (:func:`relative_drift`): how
  fast it moves over two windows around each sample, the coupling test with a third of the
  coupling speed's noise.

Local linear regression over a window (a first-order Savitzky-Golay filter for uneven
sampling) gives the smoothed value and the slope at once; it is unbiased for motions that
are linear within the window and reduces white noise of ``sigma`` to about
``sigma * sqrt(12 / n) / window`` in the slope (``n`` samples in the window).

Examples
--------
>>> t = np.linspace(0.0, 2.0, 101)
>>> x = np.column_stack([0.1 * t, np.zeros_like(t), np.zeros_like(t)])
>>> value, slope = local_linear(t, x, 0.5)
>>> bool(np.allclose(slope[:, 0], 0.1)), bool(np.allclose(value, x))
(True, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spatial_graph.demonstration import Demonstration
from spatial_graph.errors import ErrorCode, TaskError
from spatial_graph.model import rpy_to_quat
from spatial_graph.vocabulary import Hand

__all__ = [
    "DEFAULT_WINDOW_S",
    "DEFAULT_LEVER_M",
    "Features",
    "local_linear",
    "relative_drift",
    "compute_features",
]

#: Width of the centred feature window [s].
DEFAULT_WINDOW_S = 0.6
#: Lever at which an angular speed counts as a linear one [m/rad].
DEFAULT_LEVER_M = 0.1


def local_linear(t: np.ndarray, x: np.ndarray, window_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Value and slope of the least-squares line through the samples within
    ``window_s / 2`` of each sample time, per column of ``x`` (N, k); both (N, k).

    Near the ends the window is cut off (fewer samples, still centred on the data there).
    O(N) with cumulative sums, for any sampling times.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    half = 0.5 * window_s
    lo = np.searchsorted(t, t - half - 1e-12, side="left")
    hi = np.searchsorted(t, t + half + 1e-12, side="right")
    tc = t - t.mean()

    def window_sum(a: np.ndarray) -> np.ndarray:
        c = np.concatenate([np.zeros((1, *a.shape[1:])), np.cumsum(a, axis=0)])
        return c[hi] - c[lo]

    n = (hi - lo).astype(float)[:, None]
    s1 = window_sum(tc)[:, None]
    s2 = window_sum(tc * tc)[:, None]
    sx = window_sum(x)
    stx = window_sum(tc[:, None] * x)
    det = n * s2 - s1 * s1
    with np.errstate(invalid="ignore", divide="ignore"):
        slope = np.where(det > 1e-15, (n * stx - s1 * sx) / np.where(det > 1e-15, det, 1.0), 0.0)
    mean_t = s1 / n
    value = sx / n + slope * (tc[:, None] - mean_t)
    return value, slope


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise Hamilton product of (N, 4) quaternions (w, x, y, z)."""
    aw, ax, ay, az = a.T
    bw, bx, by, bz = b.T
    return np.column_stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def _conj(q: np.ndarray) -> np.ndarray:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate the vectors ``v`` (N, 3) by the unit quaternions ``q`` (N, 4)."""
    w = q[:, :1]
    u = q[:, 1:]
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def _hemisphere(q: np.ndarray) -> np.ndarray:
    """Flip signs so consecutive quaternions lie in one hemisphere (smoothing needs it)."""
    q = q.copy()
    signs = np.ones(len(q))
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    flips = np.cumprod(np.where(dots < 0.0, -1.0, 1.0))
    signs[1:] = flips
    return q * signs[:, None]


def _smoothed_pose(
    t: np.ndarray, position: np.ndarray, quat: np.ndarray, window_s: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Smoothed position, unit quaternion, linear and angular velocity (world)."""
    p, v = local_linear(t, position, window_s)
    q_raw, q_dot = local_linear(t, quat, window_s)
    norm = np.linalg.norm(q_raw, axis=1, keepdims=True)
    q = q_raw / np.where(norm > 0, norm, 1.0)
    # world angular velocity: w = 2 q_dot q*, the vector part
    omega = 2.0 * _quat_mul(q_dot / np.where(norm > 0, norm, 1.0), _conj(q))[:, 1:]
    return p, q, v, omega


@dataclass(frozen=True, eq=False)
class Features:
    """Per-sample features of a demonstration (see the module docstring).

    Arrays are (N,) unless noted; speeds in [m/s] (angular speeds counted at ``lever_m``).
    ``approach`` is dimensionless, in [-1, 1]. ``position`` [m], ``velocity`` [m/s] and
    ``angular_velocity`` [rad/s] are each hand's smoothed values (N, 3), world frame.
    ``relative_position`` (N, 3) [m] and ``relative_quat`` (N, 4) are the smoothed
    ``xi_rel`` (right in left). ``objects`` is the demonstration's per-hand object names,
    ``None`` when the recording names none.
    """

    t: np.ndarray
    window_s: float
    lever_m: float
    speed: dict[Hand, np.ndarray]
    coupling_speed: np.ndarray
    speed_in_other: dict[Hand, np.ndarray]
    approach: dict[Hand, np.ndarray]
    position: dict[Hand, np.ndarray]
    velocity: dict[Hand, np.ndarray]
    angular_velocity: dict[Hand, np.ndarray]
    relative_position: np.ndarray
    relative_quat: np.ndarray
    objects: dict[Hand, tuple[str | None, ...]] | None
    #: (N,) [m/s] how fast the smoothed relative pose drifts over two windows around each
    #: sample (:func:`relative_drift`): a slower, less noisy twin of ``coupling_speed``.
    drift: np.ndarray | None = None

    @property
    def dt(self) -> np.ndarray:
        """Time each sample stands for [s] (half the gaps to its neighbours)."""
        t = self.t
        edges = np.concatenate([[t[0]], 0.5 * (t[1:] + t[:-1]), [t[-1]]])
        return np.diff(edges)


def relative_drift(
    t: np.ndarray,
    relative_position: np.ndarray,
    relative_quat: np.ndarray,
    window_s: float,
    lever_m: float,
) -> np.ndarray:
    """(N,) [m/s] the change of the smoothed relative pose between one window before and
    one window after each sample, divided by the time between them: its position change
    combined with its turn at ``lever_m``. Averaged over twice the window, the noise that a
    tracker's orientation leaves (multiplied by the hands' distance) is about a third of
    the coupling speed's, so a constant relative pose shows clearly; the price is a blur
    of one window at each end of a segment. Samples near the ends use what is there."""
    n = len(t)
    lo = np.searchsorted(t, t - window_s, side="left")
    hi = np.minimum(np.searchsorted(t, t + window_s, side="right") - 1, n - 1)
    span = np.maximum(t[hi] - t[lo], 1e-9)
    shift = np.linalg.norm(relative_position[hi] - relative_position[lo], axis=1)
    dots = np.clip(np.abs(np.einsum("ij,ij->i", relative_quat[hi], relative_quat[lo])), 0, 1)
    turn = 2.0 * np.arccos(dots)
    return np.where(hi > lo, np.hypot(shift, lever_m * turn) / span, 0.0)


def compute_features(
    demo: Demonstration, window_s: float = DEFAULT_WINDOW_S, lever_m: float = DEFAULT_LEVER_M
) -> Features:
    """The :class:`Features` of ``demo`` over windows of ``window_s`` [s].

    Raises :class:`TaskError` (``numeric``) for a window that is not a positive finite
    number of seconds.
    """
    if not (isinstance(window_s, int | float) and math.isfinite(window_s) and window_s > 0):
        raise TaskError(
            ErrorCode.NUMERIC, f"feature window must be a positive number of seconds: {window_s!r}"
        )
    t = demo.t
    poses = {}
    for hand, a in ((Hand.LEFT, demo.left), (Hand.RIGHT, demo.right)):
        quat = _hemisphere(np.array([rpy_to_quat(r) for r in a[:, 3:]]))
        poses[hand] = _smoothed_pose(t, a[:, :3], quat, window_s)
    p_l, q_l, v_l, w_l = poses[Hand.LEFT]
    p_r, q_r, v_r, w_r = poses[Hand.RIGHT]
    speed = {
        hand: np.hypot(np.linalg.norm(v, axis=1), lever_m * np.linalg.norm(w, axis=1))
        for hand, (_, _, v, w) in poses.items()
    }
    w_mean = 0.5 * (w_l + w_r)
    v_c = v_r - v_l - np.cross(w_mean, p_r - p_l)
    coupling = np.hypot(np.linalg.norm(v_c, axis=1), lever_m * np.linalg.norm(w_r - w_l, axis=1))
    # each hand in the other hand's (smoothed) frame, and the speed of that motion
    in_other: dict[Hand, np.ndarray] = {}
    rel = {}
    for hand, (p_a, q_a), (p_b, q_b) in (
        (Hand.RIGHT, (p_r, q_r), (p_l, q_l)),
        (Hand.LEFT, (p_l, q_l), (p_r, q_r)),
    ):
        pos = _rotate(_conj(q_b), p_a - p_b)
        quat = _hemisphere(_quat_mul(_conj(q_b), q_a))
        _, v_rel = local_linear(t, pos, window_s)
        _, q_dot = local_linear(t, quat, window_s)
        w_rel = 2.0 * _quat_mul(q_dot, _conj(quat))[:, 1:]
        in_other[hand] = np.hypot(
            np.linalg.norm(v_rel, axis=1), lever_m * np.linalg.norm(w_rel, axis=1)
        )
        rel[hand] = (pos, quat)
    gap = p_r - p_l
    toward = gap / np.maximum(np.linalg.norm(gap, axis=1, keepdims=True), 1e-9)
    approach = {
        Hand.LEFT: np.einsum("ij,ij->i", v_l, toward)
        / np.maximum(np.linalg.norm(v_l, axis=1), 1e-9),
        Hand.RIGHT: -np.einsum("ij,ij->i", v_r, toward)
        / np.maximum(np.linalg.norm(v_r, axis=1), 1e-9),
    }
    objects = None
    if demo.objects is not None:
        objects = {hand: tuple(demo.objects[hand]) for hand in (Hand.LEFT, Hand.RIGHT)}
    rel_p, rel_q = rel[Hand.RIGHT]  # right in left, from the smoothed poses
    return Features(
        t=t,
        window_s=float(window_s),
        lever_m=float(lever_m),
        speed=speed,
        coupling_speed=coupling,
        speed_in_other=in_other,
        approach=approach,
        position={Hand.LEFT: p_l, Hand.RIGHT: p_r},
        velocity={Hand.LEFT: v_l, Hand.RIGHT: v_r},
        angular_velocity={Hand.LEFT: w_l, Hand.RIGHT: w_r},
        relative_position=rel_p,
        relative_quat=rel_q,
        objects=objects,
        drift=relative_drift(t, rel_p, rel_q, window_s, lever_m),
    )
