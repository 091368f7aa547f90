"""Category-based motion generation (paper Sec. IV, Eqs. 1 and 2).

Each control step the scheduler's :class:`~petrinet_bim.modes.StepResult` (segment, mode
and phase gating per hand, the ``sym`` leader), both phases and both measured TCP poses
``xi_L,c``, ``xi_R,c`` (4x4, world) go in; :class:`MotionTargets` comes out: the computed
target ``xi_h`` that the impedance controller tracks, the demonstrated desired pose
``xi_h,d(phi_h)``, whether the hand is compliant, and ``xi_rel`` (right in left).

Rules, per hand and its current segment (decided once per task, see :class:`Role`):

* ``uncoord_bi``, the acting hand of ``uni_l`` / ``uni_r``: global, ``xi_h = xi_h,d`` (Eq. 1).
* ``asym_r_dom``: the left leads, ``xi_L = xi_L,d``; the right follows the left's measured
  pose, ``xi_R = xi_L,c xi_rel`` (Eq. 2). ``asym_l_dom`` mirrored:
  ``xi_L = xi_R,c inv(xi_rel)``, ``xi_R = xi_R,d``.
* ``sym`` with ``leader-switch`` grounding (also when a segment has no grounding): the
  asymmetric rule with the scheduler's current leader; the left leads when the step names
  none (as at the start on ARMAR-6).
* ``sym`` with ``shared`` grounding: both hands relative to an object frame between them,
  ``xi_o,d(phi)`` with position the midpoint of the two desired positions (its orientation,
  the half-way slerp of the two, cancels out below). The object frame used is ``xi_o``:
  ``xi_o,d`` translated (world axes) by ``alpha (m_c - m_d)``, where ``m_c`` / ``m_d`` are
  the measured / desired midpoints and ``alpha = MotionParams.shared_correction``, and the
  targets are ``xi_h = xi_o inv(xi_o,d) xi_h,d``, i.e. each desired pose shifted by the same
  ``alpha (m_c - m_d)``. Why: with per-hand stiffness ``K`` this gives the pair the
  common-mode (object) stiffness ``K (1 - alpha)`` and keeps the differential (relative)
  stiffness ``K``: the two hands yield to a push together, as one held object would, while
  the object frame stays grounded on its global trajectory (``alpha < 1``; ``alpha = 1``
  would leave the common mode with no stiffness and drift). Orientation is not corrected.
* ``loosely``: a hand whose trajectory or goal is relative follows the other hand's
  measured pose by Eq. (2); a hand with global types tracks ``xi_h,d``.
* A hand whose trajectory and goal are both unspecified is **compliant** in every mode: the
  impedance law must give it no task-space stiffness (gravity compensation and damping
  only); its target is its measured pose (zero error), its desired pose is the plan's held
  pose.
* ``READY`` (waiting for a joint start) and ``COMPLETED`` (waiting for the other hand) hold
  the hand's target of the previous step (``previous``), except a ``COMPLETED`` follower: its
  goal is relative to the leader, so it keeps following (Eq. 2 at its final phase) while it
  waits for the leader to finish the segment; on the first step, with no
  previous targets, they hold ``xi_h,d`` at the given phase. ``PAUSED`` computes its target
  like ``ACTIVE``: its phase is frozen by the caller (``advances=False``), so a global hand
  holds ``xi_h,d`` of the frozen phase and a follower keeps following.

* **Held pairs.** While both hands hold one object in a coupled segment, the task controller
  passes the relative pose the grasp made (``relative`` of :meth:`MotionGenerator.targets_into`):
  it replaces the demonstrated ``xi_rel``, and the follower follows the leader's *target*
  ``xi_R = xi_L xi_rel`` (mirrored for a left follower) instead of its measured pose: the
  object holds the relative pose, and the follower's stiffness joins the leader's on the
  pair's absolute motion. ``shared`` keeps its midpoint and composes the right target
  from the left one. Without ``relative`` nothing of the above changes.

``xi_rel`` is evaluated at the follower's phase and segment where a hand follows
(``inv(xi_L,d(phi_f)) xi_R,d(phi_f)``), elsewhere from the two desired poses
``inv(xi_L,d(phi_L)) xi_R,d(phi_R)``.

Two forms of one step: :meth:`MotionGenerator.targets` returns a frozen
:class:`MotionTargets` of read-only arrays (the reference form); the control loop's form,
:meth:`MotionGenerator.targets_into`, computes the same values into the preallocated
:class:`MotionBuffers` (no allocation, rigid-transform inverses, a hand's desired pose not
re-evaluated while its segment and phase stay the same).

Examples
--------
>>> import numpy as np
>>> from spatial_graph.model import HandSpec, Pose, Segment, Task, Waypoint
>>> from spatial_graph.vocabulary import Category, SpatialType as S
>>> from petrinet_bim.modes import HandStatus, Mode, StepResult
>>> down = lambda y: (Waypoint(2.0, Pose((0.35, y, -0.1))),)
>>> seg = Segment("carry", Category.ASYM_R_DOM, 2.0, HandSpec(S.GLOBAL, S.GLOBAL, down(0.2)),
...               HandSpec(S.RELATIVE, S.RELATIVE, down(-0.2)))
>>> task = Task("t", Pose((0.35, 0.2, 0.1)), Pose((0.35, -0.2, 0.1)), (seg,))
>>> gen = MotionGenerator(task)
>>> active = HandStatus(0, Mode.ACTIVE, True)
>>> step = StepResult(active, active, None, (), False)
>>> xi_L_c = Pose((0.36, 0.2, 0.0)).matrix()          # left pushed 1 cm in +x
>>> out = gen.targets(step, 0.5, 0.5, xi_L_c, Pose((0.35, -0.2, 0.0)).matrix())
>>> out.right[:3, 3].round(6).tolist()                # follows the measured left hand
[0.36, -0.2, 0.0]
>>> out.left[:3, 3].round(6).tolist()                 # the leader tracks its desired pose
[0.35, 0.2, 0.0]
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from controller.numpy_fast import copyto as _copyto
from controller.numpy_fast import dot as _dot
from controller.trajectory import TaskPlan
from petrinet_bim.modes import Mode, StepResult
from spatial_graph.errors import ConfigurationError, ErrorCode, TaskError
from spatial_graph.model import Segment, Task
from spatial_graph.vocabulary import Category, Grounding, Hand, SpatialType

__all__ = [
    "MotionError",
    "Role",
    "MotionParams",
    "MotionTargets",
    "MotionBuffers",
    "Phases",
    "advance_phase",
    "MotionGenerator",
]


# numpy calls by local name (dot and copyto without array-function dispatch), outputs
# positional: targets_into runs every control period
_matmul, _negative = np.matmul, np.negative


class MotionError(TaskError):
    """A task whose segments give the motion generator no well-defined rule."""


class Role(str, Enum):
    """How a hand's target is computed in a segment."""

    GLOBAL = "global"  #: xi_h = xi_h,d (Eq. 1)
    FOLLOWER = "follower"  #: relative to the other hand's measured pose (Eq. 2)
    COMPLIANT = "compliant"  #: no task-space stiffness; target = measured pose
    LEADER_SWITCH = "leader-switch"  #: sym: GLOBAL if this hand leads, else FOLLOWER
    SHARED = "shared"  #: sym: relative to the corrected object frame between the hands


@dataclass(frozen=True)
class MotionParams:
    """Parameters of the motion generator.

    ``shared_correction`` [-], in [0, 1): fraction ``alpha`` of the measured object-frame
    (midpoint) deviation by which a ``sym`` / ``shared`` segment shifts the object frame;
    0 grounds the object frame rigidly on its global trajectory.

    >>> MotionParams(shared_correction=1.0)
    Traceback (most recent call last):
    ...
    spatial_graph.errors.ConfigurationError: shared_correction must be finite and in [0, 1), got 1.0
    """

    shared_correction: float = 0.5

    def __post_init__(self) -> None:
        a = self.shared_correction
        if not (isinstance(a, int | float) and math.isfinite(a) and 0.0 <= a < 1.0):
            raise ConfigurationError(f"shared_correction must be finite and in [0, 1), got {a}")


@dataclass(frozen=True, eq=False)
class MotionTargets:
    """One control step's output of the motion generator (all 4x4 arrays read-only).

    ``left`` / ``right``: computed targets ``xi_L``, ``xi_R`` (world); ``left_desired`` /
    ``right_desired``: demonstrated desired poses ``xi_L,d``, ``xi_R,d`` (world);
    ``xi_rel``: desired relative pose, right in left; ``compliant_*``: the hand must get no
    task-space stiffness; ``leader``: the hand that led in a leader-follower rule (``None``
    where no hand follows).
    """

    left: np.ndarray
    right: np.ndarray
    left_desired: np.ndarray
    right_desired: np.ndarray
    xi_rel: np.ndarray
    compliant_left: bool
    compliant_right: bool
    leader: Hand | None = None

    def target(self, hand: Hand) -> np.ndarray:
        """The computed target ``xi_h`` of ``hand``."""
        return self.left if hand is Hand.LEFT else self.right

    def desired(self, hand: Hand) -> np.ndarray:
        """The desired pose ``xi_h,d`` of ``hand``."""
        return self.left_desired if hand is Hand.LEFT else self.right_desired

    def compliant(self, hand: Hand) -> bool:
        """Whether ``hand`` is compliant (no task-space stiffness)."""
        return self.compliant_left if hand is Hand.LEFT else self.compliant_right


def advance_phase(phi: float, dt: float, duration: float, advances: bool) -> float:
    """The phase after one control step of ``dt`` [s] in a segment of ``duration`` [s]:
    ``phi + dt / duration`` if ``advances``, else ``phi``; clipped to 1.

    >>> advance_phase(0.5, 0.001, 2.0, True), advance_phase(0.5, 0.001, 2.0, False)
    (0.5005, 0.5)
    >>> advance_phase(0.9999, 0.001, 1.0, True)
    1.0
    """
    if not advances:
        return phi
    phi += dt / duration
    return 1.0 if phi > 1.0 else phi


@dataclass(frozen=True)
class Phases:
    """Both hands' phases in [0, 1] and the 0-based segments they belong to."""

    left_segment: int = 0
    left: float = 0.0
    right_segment: int = 0
    right: float = 0.0

    def mapping(self) -> dict[Hand, float]:
        """``{hand: phi_h}``, the shape the scheduler's guards read.

        >>> Phases(0, 0.25, 0, 1.0).mapping()[Hand.RIGHT]
        1.0
        """
        return {Hand.LEFT: self.left, Hand.RIGHT: self.right}


class MotionBuffers:
    """Preallocated poses of :meth:`MotionGenerator.targets_into`, all in one (11, 4, 4)
    block ``poses`` (4x4 views, world frame):

    * ``measured`` (rows 0, 1): input, the measured ``xi_L,c``, ``xi_R,c`` (the caller
      writes their rotation and position blocks; the last row stays ``(0, 0, 0, 1)``);
    * ``targets`` (rows 2, 3): the computed targets ``xi_L``, ``xi_R``;
    * ``desired`` (rows 4, 5): the desired poses ``xi_L,d``, ``xi_R,d``;
    * ``xi_rel`` (row 6): the desired relative pose, right in left;
    * ``previous`` (rows 7, 8): the targets of the call before (what a waiting hand holds);
    * rows 9, 10: scratch.

    Rows 0-6 are contiguous so that a caller can record one step with one slice
    (``poses[:7]``). ``flat`` is the same block as (11, 16). Use one buffer per control loop
    and write nothing into it but ``measured``: the generator keeps track of what
    ``desired`` holds. ``has_targets`` is ``False`` until the first call.

    >>> b = MotionBuffers()
    >>> b.poses.shape, b.targets.shape, b.xi_rel.shape, b.has_targets
    ((11, 4, 4), (2, 4, 4), (4, 4), False)
    """

    __slots__ = (
        "poses",
        "flat",
        "measured",
        "targets",
        "desired",
        "xi_rel",
        "previous",
        "has_targets",
        "_keys",
        "_rows",
        "_flat_rows",
        "_inverses",
        "_neg",
    )

    def __init__(self) -> None:
        self.poses = np.tile(np.eye(4), (11, 1, 1))
        self.flat = self.poses.reshape(11, 16)
        self.measured = self.poses[0:2]
        self.targets = self.poses[2:4]
        self.desired = self.poses[4:6]
        self.xi_rel = self.poses[6]
        self.previous = self.poses[7:9]
        self.has_targets = False
        # (segment, phase) of each hand's pose in ``desired`` (None: not evaluated yet)
        self._keys: list[tuple[int, float] | None] = [None, None]
        # views made once (indexing costs more than the small products it feeds)
        self._rows = tuple(self.poses[i] for i in range(11))
        self._flat_rows = tuple(self.flat[i] for i in range(11))
        self._neg = np.zeros(3)  # scratch: R^T p
        inv = self.poses[9]
        # (R^T, p) views of desired left, scratch and xi_rel; (rotation, position) of row 9
        self._inverses = tuple(
            (self.poses[i, :3, :3].T, self.poses[i, :3, 3], inv[:3, :3], inv[:3, 3])
            for i in (4, 10, 6)
        )

    def _inverse_into_scratch(self, which: int) -> None:
        """:func:`controller.se3.inverse` of desired left (0), row 10 (1) or ``xi_rel`` (2)
        into row 9 (whose last row stays ``(0, 0, 0, 1)``): ``[R^T, -R^T p]``."""
        rt, p, out_rot, out_pos = self._inverses[which]
        _copyto(out_rot, rt)
        neg = self._neg
        _dot(rt, p, neg)
        _negative(neg, out_pos)


def _frozen(a: np.ndarray) -> np.ndarray:
    """A read-only copy of ``a``."""
    c = a.copy()
    c.flags.writeable = False
    return c


def _roles(segment: Segment, index: int) -> tuple[Role, Role]:
    """(left, right) roles of one segment (``index`` is 1-based, for errors)."""
    cat = segment.category
    roles: list[Role]
    if cat in (Category.UNI_L, Category.UNI_R, Category.UNCOORD_BI):
        roles = [Role.GLOBAL, Role.GLOBAL]
    elif cat is Category.ASYM_R_DOM:
        roles = [Role.GLOBAL, Role.FOLLOWER]
    elif cat is Category.ASYM_L_DOM:
        roles = [Role.FOLLOWER, Role.GLOBAL]
    elif cat is Category.SYM:
        role = Role.SHARED if segment.grounding is Grounding.SHARED else Role.LEADER_SWITCH
        roles = [role, role]
    else:  # loosely: per hand from its spatial types
        rel = SpatialType.RELATIVE
        roles = [
            Role.FOLLOWER if rel in (spec.trajectory, spec.goal) else Role.GLOBAL
            for spec in (segment.left, segment.right)
        ]
        if roles == [Role.FOLLOWER, Role.FOLLOWER]:
            raise MotionError(
                ErrorCode.UNDERSPECIFIED,
                "loosely: both hands are relative to each other, nothing grounds them",
                index,
                None,
                segment.name,
            )
    for i, spec in enumerate((segment.left, segment.right)):
        if not spec.acts:
            roles[i] = Role.COMPLIANT
    return roles[0], roles[1]


class MotionGenerator:
    """Category-based motion generation for one task; build once, call :meth:`targets`
    (or its in-place form :meth:`targets_into`) every control step.

    Precomputes the :class:`~controller.trajectory.TaskPlan` and each segment's
    :class:`Role` per hand. Raises :class:`~controller.trajectory.TrajectoryError` or
    :class:`MotionError` (both :class:`~spatial_graph.errors.TaskError`) for a task it
    cannot execute.
    """

    __slots__ = ("task", "plan", "params", "_roles", "_pairs", "_durations", "_n")

    def __init__(self, task: Task, params: MotionParams | None = None) -> None:
        self.task = task
        self.params = params if params is not None else MotionParams()
        self.plan = TaskPlan(task)
        self._roles = tuple(_roles(s, k + 1) for k, s in enumerate(task.segments))
        self._pairs = tuple(self.plan.pair(k) for k in range(len(task.segments)))
        self._durations = tuple(float(s.duration) for s in task.segments)
        self._n = len(task.segments)

    def role(self, segment: int, hand: Hand) -> Role:
        """The :class:`Role` of ``hand`` in the 0-based ``segment`` (before leader
        resolution for ``sym``)."""
        return self._roles[segment][0 if hand is Hand.LEFT else 1]

    def advance(self, phases: Phases, step: StepResult, dt: float) -> Phases:
        """Integrate both phases over one control step of ``dt`` [s]: a hand that entered a
        new segment starts at phase 0; then ``phi += dt / duration`` where the scheduler
        lets it advance, clipped to 1.

        >>> from spatial_graph.model import HandSpec, Pose, Segment, Task, Waypoint
        >>> from spatial_graph.vocabulary import Category, SpatialType as S
        >>> from petrinet_bim.modes import HandStatus, Mode, StepResult
        >>> g = HandSpec(S.GLOBAL, S.GLOBAL, (Waypoint(2.0, Pose((0.0, 0.0, 0.0))),))
        >>> seg = Segment("s", Category.UNCOORD_BI, 2.0, g, g)
        >>> gen = MotionGenerator(Task("t", Pose((0, 0, 0)), Pose((0, 0, 0)), (seg, seg)))
        >>> step = StepResult(HandStatus(0, Mode.ACTIVE, True), HandStatus(1, Mode.ACTIVE, True),
        ...                   None, (), False)
        >>> gen.advance(Phases(0, 0.5, 0, 1.0), step, 0.01)
        Phases(left_segment=0, left=0.505, right_segment=1, right=0.005)
        """
        phi_l, phi_r = self.advance_phases(
            step, phases.left_segment, phases.left, phases.right_segment, phases.right, dt
        )
        return Phases(step.left.segment, phi_l, step.right.segment, phi_r)

    def advance_phases(
        self,
        step: StepResult,
        segment_left: int,
        phi_left: float,
        segment_right: int,
        phi_right: float,
        dt: float,
    ) -> tuple[float, float]:
        """:meth:`advance` on plain values (the control loop's form): the phases (left,
        right) after one step from phases ``phi_*`` in segments ``segment_*`` (the new
        segments are the step's)."""
        sl, sr = step.left, step.right
        kl, kr = sl.segment, sr.segment
        n = self._n
        if not 0 <= kl < n:
            self._check(kl)
        if not 0 <= kr < n:
            self._check(kr)
        phi_l = phi_left if kl == segment_left else 0.0
        phi_r = phi_right if kr == segment_right else 0.0
        if sl.advances:
            phi_l += dt / self._durations[kl]
            if phi_l > 1.0:
                phi_l = 1.0
        if sr.advances:
            phi_r += dt / self._durations[kr]
            if phi_r > 1.0:
                phi_r = 1.0
        return phi_l, phi_r

    def _check(self, k: int) -> None:
        if not 0 <= k < self._n:  # invariant: steps come from this task's own scheduler
            raise IndexError(f"segment index {k} outside 0..{self._n - 1}")

    def targets(
        self,
        step: StepResult,
        phi_left: float,
        phi_right: float,
        xi_left_measured: np.ndarray,
        xi_right_measured: np.ndarray,
        previous: MotionTargets | None = None,
        relative: np.ndarray | None = None,
    ) -> MotionTargets:
        """Targets for one control step.

        ``step``: the scheduler's output for this step (segment, mode per hand, leader);
        ``phi_left`` / ``phi_right``: phases in [0, 1] within each hand's segment;
        ``xi_left_measured`` / ``xi_right_measured``: measured TCP poses ``xi_h,c`` (4x4,
        world); ``previous``: this generator's output of the last step (``None`` at the
        first), whose targets a ``READY`` or ``COMPLETED`` hand holds; ``relative``: the
        grasp's relative pose the coupled rules track (:meth:`targets_into`).

        This is :meth:`targets_into` on fresh buffers, returning read-only copies (a held
        hand gets ``previous``'s own array back); the control loop calls
        :meth:`targets_into` directly and reuses its buffers.
        """
        b = MotionBuffers()
        b.measured[0] = xi_left_measured
        b.measured[1] = xi_right_measured
        if previous is not None:
            b.targets[0] = previous.left
            b.targets[1] = previous.right
            b.has_targets = True
        compliant_l, compliant_r, leader = self.targets_into(step, phi_left, phi_right, b, relative)
        out = []
        for k, held in enumerate(
            (
                None if previous is None else previous.left,
                None if previous is None else previous.right,
            )
        ):
            # a hand holding its previous target gets that very (read-only) array back
            if held is not None and np.array_equal(b.targets[k], held):
                out.append(held)
            else:
                out.append(_frozen(b.targets[k]))
        return MotionTargets(
            out[0],
            out[1],
            _frozen(b.desired[0]),
            _frozen(b.desired[1]),
            _frozen(b.xi_rel),
            compliant_l,
            compliant_r,
            leader,
        )

    @staticmethod
    def _hand_targets(
        b: MotionBuffers,
        role_l: Role,
        role_r: Role,
        hold_l: bool,
        hold_r: bool,
        had_targets: bool,
        delta: np.ndarray | None,
    ) -> None:
        """Each hand's target by its role (module docs), left then right: the part of
        :meth:`targets_into` after ``xi_rel``, before the held-pair corrections."""
        meas_l, meas_r, tg_l, tg_r, des_l, des_r, rel, _, _, inv, _ = b._rows
        if role_l is Role.COMPLIANT:
            _copyto(tg_l, meas_l)
        elif hold_l:
            if not had_targets:
                _copyto(tg_l, des_l)
            # else: the target still holds the previous one
        elif role_l is Role.FOLLOWER:
            b._inverse_into_scratch(2)
            _matmul(meas_r, inv, tg_l)
        else:
            _copyto(tg_l, des_l)
            if delta is not None:
                tg_l[:3, 3] += delta

        if role_r is Role.COMPLIANT:
            _copyto(tg_r, meas_r)
        elif hold_r:
            if not had_targets:
                _copyto(tg_r, des_r)
        elif role_r is Role.FOLLOWER:
            _matmul(meas_l, rel, tg_r)
        else:
            _copyto(tg_r, des_r)
            if delta is not None:
                tg_r[:3, 3] += delta

    def targets_into(
        self,
        step: StepResult,
        phi_left: float,
        phi_right: float,
        buffers: MotionBuffers,
        relative: np.ndarray | None = None,
    ) -> tuple[bool, bool, Hand | None]:
        """The motion rules of the module docstring, written into ``buffers`` (no
        allocation: the 1 kHz loop's form; :meth:`targets` wraps it).

        ``buffers.measured`` holds this step's measured poses on entry; on return
        ``buffers.targets``, ``buffers.desired`` and ``buffers.xi_rel`` hold the step's
        ``left`` / ``right``, ``left_desired`` / ``right_desired`` and ``xi_rel`` and
        ``buffers.previous`` the targets of the call before (a ``READY`` or ``COMPLETED``
        hand holds them, as :meth:`targets` holds ``previous``; at the first call with
        these buffers it holds ``xi_h,d``). Returns ``(compliant_left, compliant_right,
        leader)`` as in :class:`MotionTargets`.

        ``relative`` (4x4, optional): the relative pose (right in left) the coupled rules
        track instead of the demonstrated ``xi_rel``, written into ``buffers.xi_rel``: the
        grasp as made while both hands hold one object
        (:class:`controller.task_controller.TaskController` passes it). It applies where a
        hand follows, and to ``shared``, whose right target then becomes the left one
        composed with ``relative`` (the midpoint kept); global, compliant and waiting
        hands are unaffected. ``None`` (the default): the rules as above, unchanged.

        >>> from spatial_graph.model import HandSpec, Pose, Segment, Task, Waypoint
        >>> from spatial_graph.vocabulary import Category, SpatialType as S
        >>> from petrinet_bim.modes import HandStatus, Mode, StepResult
        >>> down = lambda y: (Waypoint(2.0, Pose((0.35, y, -0.1))),)
        >>> seg = Segment("carry", Category.ASYM_R_DOM, 2.0,
        ...               HandSpec(S.GLOBAL, S.GLOBAL, down(0.2)),
        ...               HandSpec(S.RELATIVE, S.RELATIVE, down(-0.2)))
        >>> gen = MotionGenerator(Task("t", Pose((0.35, 0.2, 0.1)), Pose((0.35, -0.2, 0.1)),
        ...                            (seg,)))
        >>> active = HandStatus(0, Mode.ACTIVE, True)
        >>> b = MotionBuffers()
        >>> b.measured[0] = Pose((0.36, 0.2, 0.0)).matrix()
        >>> b.measured[1] = Pose((0.35, -0.2, 0.0)).matrix()
        >>> gen.targets_into(StepResult(active, active, None, (), False), 0.5, 0.5, b)
        (False, False, <Hand.LEFT: 'left'>)
        >>> b.targets[1, :3, 3].round(6).tolist()
        [0.36, -0.2, 0.0]
        """
        sl, sr = step.left, step.right
        kl, kr = sl.segment, sr.segment
        if not (0 <= kl < self._n and 0 <= kr < self._n):  # invariant, as in _check
            raise IndexError(f"segment index ({kl}, {kr}) outside 0..{self._n - 1}")
        b = buffers
        rows, flat = b._rows, b._flat_rows
        meas_l, meas_r, tg_l, tg_r, des_l, des_r, rel, _, _, inv, scratch = rows
        had_targets = b.has_targets
        if had_targets:
            _copyto(b.previous, b.targets)
        keys = b._keys
        traj_l = self._pairs[kl][0]
        traj_r = self._pairs[kr][1]
        # a trajectory that holds one pose has the same value at every phase
        key_l = (kl, -1.0 if traj_l.constant else phi_left)
        key_r = (kr, -1.0 if traj_r.constant else phi_right)
        if keys[0] != key_l:
            traj_l.at_into(phi_left, flat[4])
            keys[0] = key_l
        if keys[1] != key_r:
            traj_r.at_into(phi_right, flat[5])
            keys[1] = key_r
        role_l = self._roles[kl][0]
        role_r = self._roles[kr][1]

        leader: Hand | None = None
        if role_l is Role.LEADER_SWITCH or role_r is Role.LEADER_SWITCH:
            lead = step.leader if step.leader is not None else Hand.LEFT
            if role_l is Role.LEADER_SWITCH:
                role_l = Role.GLOBAL if lead is Hand.LEFT else Role.FOLLOWER
            if role_r is Role.LEADER_SWITCH:
                role_r = Role.GLOBAL if lead is Hand.RIGHT else Role.FOLLOWER

        same = kl == kr and phi_left == phi_right
        if role_r is Role.FOLLOWER:
            leader = Hand.LEFT
            if same:
                b._inverse_into_scratch(0)
            else:
                self._pairs[kr][0].at_into(phi_right, flat[10])
                b._inverse_into_scratch(1)
            _matmul(inv, des_r, rel)
        elif role_l is Role.FOLLOWER:
            leader = Hand.RIGHT
            b._inverse_into_scratch(0)
            if same:
                _matmul(inv, des_r, rel)
            else:
                self._pairs[kl][1].at_into(phi_left, flat[10])
                _matmul(inv, scratch, rel)
        else:
            b._inverse_into_scratch(0)
            _matmul(inv, des_r, rel)
        coupled = relative is not None and (
            role_l is Role.FOLLOWER
            or role_r is Role.FOLLOWER
            or (role_l is Role.SHARED and role_r is Role.SHARED)
        )
        if coupled:
            np.copyto(rel, relative)  # the grasp as made replaces the demonstration

        mode_l, mode_r = sl.mode, sr.mode
        hold_l = mode_l is Mode.READY or (mode_l is Mode.COMPLETED and role_l is not Role.FOLLOWER)
        hold_r = mode_r is Mode.READY or (mode_r is Mode.COMPLETED and role_r is not Role.FOLLOWER)

        delta = None
        if role_l is Role.SHARED and role_r is Role.SHARED and kl == kr:
            a = self.params.shared_correction
            delta = (0.5 * a) * ((meas_l[:3, 3] + meas_r[:3, 3]) - (des_l[:3, 3] + des_r[:3, 3]))

        if (
            role_l is Role.GLOBAL
            and role_r is Role.GLOBAL
            and not hold_l
            and not hold_r
            and delta is None
        ):
            # both hands track their desired poses: one copy of the two (the common case)
            _copyto(b.targets, b.desired)
        else:
            self._hand_targets(b, role_l, role_r, hold_l, hold_r, had_targets, delta)
        if coupled and delta is not None and not (hold_l or hold_r):
            # shared: the right target is the left one composed with the grasp's relative
            # pose, both shifted by half the change so that their midpoint (the object
            # frame) stays where the shared rule put it
            old_r = tg_r[:3, 3].copy()
            np.matmul(tg_l, rel, out=tg_r)
            half = 0.5 * (old_r - tg_r[:3, 3])
            tg_l[:3, 3] += half
            tg_r[:3, 3] += half
        elif coupled:
            # held: the object keeps the relative pose, so the follower follows the
            # leader's target, not its measured pose, and adds its stiffness to the pair's
            # absolute motion (a push on one hand moves the pair by F / 2K, not F / K)
            if role_r is Role.FOLLOWER and not hold_r:
                np.matmul(tg_l, rel, out=tg_r)
            elif role_l is Role.FOLLOWER and not hold_l:
                b._inverse_into_scratch(2)
                np.matmul(tg_r, inv, out=tg_l)
        b.has_targets = True
        return role_l is Role.COMPLIANT, role_r is Role.COMPLIANT, leader
