"""Desired hand trajectories in SE(3), indexed by the segment phase ``phi`` in [0, 1].

A segment's hand trajectory starts at the hand's start pose (phase 0) and passes through the
demonstrated waypoints, waypoint ``i`` at phase ``t_i / duration``, the last at phase 1.
Between consecutive knots the pose moves along the SE(3) interpolation of
:func:`controller.se3.interpolate` (position on the straight line, orientation on the
geodesic) timed by the minimum-jerk profile ``s(u) = 10u^3 - 15u^4 + 6u^5``: velocity and
acceleration are zero at every knot, so the hand comes to rest at each waypoint and at both
ends of the segment (piecewise minimum-jerk; it hits each waypoint exactly at its time).

Everything is precomputed: one evaluation is a bisection over the knots, a few float
operations and one (4,) x (4, 16) product, writing a fresh 4x4 array
(:meth:`HandTrajectory.at`) or into a caller's buffer (:meth:`HandTrajectory.at_into`, the
control loop's form: no allocation).

Examples
--------
>>> import numpy as np
>>> from spatial_graph.model import Pose, Waypoint
>>> start = Pose((0.3, 0.2, 0.0))
>>> traj = HandTrajectory(start.matrix(), [Waypoint(2.0, Pose((0.3, 0.2, -0.2)))], 2.0)
>>> traj.at(0.5)[:3, 3].round(6).tolist()
[0.3, 0.2, -0.1]
>>> np.array_equal(traj.at(1.0), traj.end)
True
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Sequence

import numpy as np

from controller.numpy_fast import dot as _dot
from controller.se3 import hat, inverse, is_rotation, so3_log
from spatial_graph.errors import ConfigurationError, ErrorCode, TaskError
from spatial_graph.model import Segment, Task, Waypoint
from spatial_graph.vocabulary import Hand

__all__ = [
    "TrajectoryError",
    "min_jerk",
    "HandTrajectory",
    "RelativeTrajectory",
    "relative_trajectory",
    "TaskPlan",
]


#: Relative tolerance on "the last waypoint is at the segment's duration".
_END_TOL = 1e-9


class TrajectoryError(TaskError):
    """A trajectory cannot be built from its input (bad duration, times, poses, waypoints)."""


def min_jerk(u: float) -> float:
    """Minimum-jerk time scaling ``10u^3 - 15u^4 + 6u^5`` of ``u`` in [0, 1] (0 -> 0, 1 -> 1,
    zero first and second derivative at both ends).

    >>> min_jerk(0.0), min_jerk(0.5), min_jerk(1.0)
    (0.0, 0.5, 1.0)
    """
    return u * u * u * (10.0 + u * (-15.0 + 6.0 * u))


def _checked_pose(xi: np.ndarray, what: str, segment: int | None, hand: Hand | None) -> np.ndarray:
    m = np.array(xi, dtype=float)
    ok = (
        m.shape == (4, 4)
        and bool(np.all(np.isfinite(m)))
        and is_rotation(m[:3, :3], tol=1e-6)
        and np.array_equal(m[3], [0.0, 0.0, 0.0, 1.0])
    )
    if not ok:
        raise TrajectoryError(
            ErrorCode.NUMERIC,
            f"{what} is not a finite 4x4 homogeneous pose with an orthonormal rotation",
            segment,
            hand,
        )
    return m


class HandTrajectory:
    """One hand's desired pose ``xi_d(phi)`` (world frame) over one segment.

    ``start`` is the pose at phase 0 (4x4, world); ``waypoints`` are the demonstrated global
    poses at times ``t`` [s] in (0, ``duration``], strictly increasing, the last at
    ``duration``. Without waypoints the trajectory holds ``start`` for the whole segment.
    ``segment`` (1-based) and ``hand`` only label the errors.

    Raises :class:`TrajectoryError` (code ``numeric`` or ``waypoints``) on bad input.

    >>> traj = HandTrajectory(np.eye(4), [], 1.0)
    >>> np.array_equal(traj.at(0.7), np.eye(4))
    True
    """

    __slots__ = (
        "duration",
        "knots",
        "_coeffs",
        "_poses",
        "_start",
        "_end",
        "_start_flat",
        "_end_flat",
        "_c",
        "_rows",
        "_thetas",
        "constant",
    )

    def __init__(
        self,
        start: np.ndarray,
        waypoints: Sequence[Waypoint],
        duration: float,
        *,
        segment: int | None = None,
        hand: Hand | None = None,
    ) -> None:
        duration = float(duration)
        if not (math.isfinite(duration) and duration > 0.0):
            raise TrajectoryError(
                ErrorCode.NUMERIC,
                f"duration must be finite and > 0 s, got {duration}",
                segment,
                hand,
            )
        poses = [_checked_pose(start, "the start pose", segment, hand)]
        knots = [0.0]
        previous_t = 0.0
        for i, wp in enumerate(waypoints):
            t = float(wp.t)
            if not (math.isfinite(t) and previous_t < t <= duration * (1.0 + _END_TOL)):
                raise TrajectoryError(
                    ErrorCode.NUMERIC,
                    f"waypoint {i + 1}: t = {t} s must be increasing within (0, {duration}] s",
                    segment,
                    hand,
                )
            previous_t = t
            knots.append(min(t / duration, 1.0))
            poses.append(_checked_pose(wp.pose.matrix(), f"waypoint {i + 1}", segment, hand))
        if len(knots) > 1 and abs(previous_t - duration) > _END_TOL * duration:
            raise TrajectoryError(
                ErrorCode.NUMERIC,
                f"the last waypoint is at t = {previous_t} s, not at the duration {duration} s",
                segment,
                hand,
            )
        if len(knots) == 1:  # no waypoints: hold the start pose
            knots.append(1.0)
            poses.append(poses[0].copy())
        knots[-1] = 1.0
        self.duration = duration
        #: Phases of the knots: 0, t_1 / duration, ..., 1.
        self.knots: tuple[float, ...] = tuple(knots)
        stack = np.array(poses)
        stack.flags.writeable = False
        self._poses = stack
        self._coeffs = _interval_coefficients(stack)
        self._start = stack[0]
        self._end = stack[-1]
        self._start_flat = self._start.reshape(16)
        self._end_flat = self._end.reshape(16)
        self._c = np.ones(4)  # scratch of at_into: (1, sin, 1 - cos, s)
        # per interval the (4, 16) rows and the angle, looked up once (at_into is hot)
        self._rows = tuple(self._coeffs[i, :4] for i in range(len(self._coeffs)))
        self._thetas = tuple(float(self._coeffs[i, 4, 0]) for i in range(len(self._coeffs)))
        #: Whether every knot pose is the start pose (the trajectory holds one pose: the
        #: same value, bitwise, at every phase).
        self.constant: bool = bool(np.all(stack == stack[0]))

    @property
    def start(self) -> np.ndarray:
        """Pose at phase 0 (read-only 4x4, world)."""
        return self._start

    @property
    def end(self) -> np.ndarray:
        """Pose at phase 1, the last waypoint (read-only 4x4, world)."""
        return self._end

    @property
    def knot_poses(self) -> np.ndarray:
        """The poses at the knots, shape (n + 1, 4, 4), read-only: start, then waypoints."""
        return self._poses

    def at(self, phi: float) -> np.ndarray:
        """Desired pose ``xi_d(phi)`` (a new 4x4 array, world) at phase ``phi``, clipped to
        [0, 1]. Exact at the knots. Raises ``ConfigurationError`` (a ``ValueError``) for a
        NaN phase.

        >>> HandTrajectory(np.eye(4), [], 1.0).at(2.0).shape
        (4, 4)
        """
        out = np.empty(16)
        self.at_into(phi, out)
        return out.reshape(4, 4)

    def at_into(self, phi: float, out: np.ndarray) -> None:
        """The pose of :meth:`at` written into ``out``, a C-contiguous float (16,) array
        (the flattened 4x4 pose), with no allocation: the control loop's form. Exact at the
        knots (the start and end poses are copied). Raises ``ConfigurationError`` (a
        ``ValueError``) for a NaN phase.

        >>> out = np.zeros(16)
        >>> HandTrajectory(np.eye(4), [], 1.0).at_into(0.4, out)
        >>> np.array_equal(out.reshape(4, 4), np.eye(4))
        True
        """
        if phi >= 1.0:
            np.copyto(out, self._end_flat)
            return
        if phi <= 0.0:
            np.copyto(out, self._start_flat)
            return
        if phi != phi:
            raise ConfigurationError("phase is NaN")
        knots = self.knots
        i = bisect_right(knots, phi) - 1
        k0 = knots[i]
        u = (phi - k0) / (knots[i + 1] - k0)
        s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
        theta_s = s * self._thetas[i]
        c = self._c
        c[1] = math.sin(theta_s)
        c[2] = 1.0 - math.cos(theta_s)
        c[3] = s
        _dot(c, self._rows[i], out)


def _interval_coefficients(poses: np.ndarray) -> np.ndarray:
    """Per interval i a (5, 16) block: rows 0-3 such that ``[1, sin(s th), 1 - cos(s th), s]
    @ rows`` is the flattened pose at fraction s, row 4 holding the angle ``th`` [rad]."""
    n = len(poses) - 1
    out = np.zeros((n, 5, 16))
    for i in range(n):
        xi_a, xi_b = poses[i], poses[i + 1]
        r_a = xi_a[:3, :3]
        w = so3_log(r_a.T @ xi_b[:3, :3])
        theta = float(np.linalg.norm(w))
        k = hat(w / theta) if theta > 0.0 else np.zeros((3, 3))
        m1 = np.zeros((4, 4))
        m1[:3, :3] = r_a @ k
        m2 = np.zeros((4, 4))
        m2[:3, :3] = r_a @ k @ k
        m3 = np.zeros((4, 4))
        m3[:3, 3] = xi_b[:3, 3] - xi_a[:3, 3]
        out[i, 0] = xi_a.ravel()
        out[i, 1] = m1.ravel()
        out[i, 2] = m2.ravel()
        out[i, 3] = m3.ravel()
        out[i, 4, 0] = theta
    out.flags.writeable = False
    return out


class RelativeTrajectory:
    """Desired relative pose ``xi_rel(phi) = inv(xi_L,d(phi)) xi_R,d(phi)``: the right hand
    in the frame of the left hand, from both hands' demonstrated global trajectories
    evaluated at the same phase (as the task file format defines it).

    >>> from spatial_graph.model import Pose
    >>> left = HandTrajectory(Pose((0.0, 0.2, 0.0)).matrix(), [], 1.0)
    >>> right = HandTrajectory(Pose((0.0, -0.2, 0.0)).matrix(), [], 1.0)
    >>> relative_trajectory(left, right).at(0.3)[:3, 3].round(6).tolist()
    [0.0, -0.4, 0.0]
    """

    __slots__ = ("left", "right")

    def __init__(self, left: HandTrajectory, right: HandTrajectory) -> None:
        self.left = left
        self.right = right

    def at(self, phi: float) -> np.ndarray:
        """``xi_rel(phi)`` (new 4x4, right in left)."""
        return inverse(self.left.at(phi)) @ self.right.at(phi)


def relative_trajectory(left: HandTrajectory, right: HandTrajectory) -> RelativeTrajectory:
    """The relative trajectory (right in left) of two hands' trajectories of one segment."""
    return RelativeTrajectory(left, right)


class TaskPlan:
    """Both hands' desired trajectories for every segment of a task, built once.

    For each segment and hand the start pose is the end pose of that hand's previous
    segment (``task.start_left`` / ``task.start_right`` for the first); a hand that does not
    act (trajectory and goal unspecified) carries no waypoints and holds its last pose.
    Raises :class:`TrajectoryError` with 1-based ``segment`` and ``hand`` on bad input: an
    acting hand without waypoints or a non-acting hand with waypoints (code ``waypoints``),
    bad times, durations or poses (code ``numeric``).

    >>> from spatial_graph.model import HandSpec, Pose, Segment, Task
    >>> from spatial_graph.vocabulary import Category, SpatialType as S
    >>> wp = Waypoint(1.0, Pose((0.4, 0.3, 0.0)))
    >>> seg = Segment("push", Category.UNI_L, 1.0, HandSpec(S.GLOBAL, S.GLOBAL, (wp,)),
    ...               HandSpec(S.UNSPECIFIED, S.UNSPECIFIED))
    >>> plan = TaskPlan(Task("t", Pose((0.3, 0.2, 0.0)), Pose((0.3, -0.2, 0.0)), (seg,)))
    >>> plan.desired(0, Hand.LEFT, 1.0)[:3, 3].tolist()
    [0.4, 0.3, 0.0]
    >>> float(plan.desired(0, Hand.RIGHT, 0.5)[1, 3])
    -0.2
    """

    __slots__ = ("task", "_trajectories", "_relative")

    def __init__(self, task: Task) -> None:
        self.task = task
        last = {Hand.LEFT: task.start_left.matrix(), Hand.RIGHT: task.start_right.matrix()}
        trajectories: list[tuple[HandTrajectory, HandTrajectory]] = []
        for k, segment in enumerate(task.segments):
            pair = []
            for hand in (Hand.LEFT, Hand.RIGHT):
                traj = _segment_trajectory(segment, k + 1, hand, last[hand])
                last[hand] = traj.end
                pair.append(traj)
            trajectories.append((pair[0], pair[1]))
        self._trajectories = tuple(trajectories)
        self._relative = tuple(RelativeTrajectory(left, right) for left, right in trajectories)

    def __len__(self) -> int:
        return len(self._trajectories)

    def trajectory(self, segment: int, hand: Hand) -> HandTrajectory:
        """The trajectory of ``hand`` in the 0-based ``segment``."""
        pair = self._trajectories[segment]
        return pair[0] if hand is Hand.LEFT else pair[1]

    def pair(self, segment: int) -> tuple[HandTrajectory, HandTrajectory]:
        """(left, right) trajectories of the 0-based ``segment``."""
        return self._trajectories[segment]

    def relative(self, segment: int) -> RelativeTrajectory:
        """The desired relative trajectory (right in left) of the 0-based ``segment``."""
        return self._relative[segment]

    def desired(self, segment: int, hand: Hand, phi: float) -> np.ndarray:
        """``xi_h,d(phi)`` of ``hand`` in the 0-based ``segment`` (new 4x4, world)."""
        return self.trajectory(segment, hand).at(phi)


def _segment_trajectory(
    segment: Segment, index: int, hand: Hand, start: np.ndarray
) -> HandTrajectory:
    spec = segment.hand(hand)
    if spec.acts and not spec.waypoints:
        raise TrajectoryError(
            ErrorCode.WAYPOINTS,
            "an acting hand needs at least one waypoint",
            index,
            hand,
            segment.name,
        )
    if not spec.acts and spec.waypoints:
        raise TrajectoryError(
            ErrorCode.WAYPOINTS,
            "a hand with unspecified trajectory and goal takes no waypoints",
            index,
            hand,
            segment.name,
        )
    try:
        return HandTrajectory(start, spec.waypoints, segment.duration, segment=index, hand=hand)
    except TrajectoryError as e:  # add the segment's name to the location
        raise TrajectoryError(e.code, e.message, index, hand, segment.name) from None
