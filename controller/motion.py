"""Category-based motion generation (paper Sec. IV, Eqs. 1 and 2; DESIGN sections 4, 5).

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

``xi_rel`` is evaluated at the follower's phase and segment where a hand follows
(``inv(xi_L,d(phi_f)) xi_R,d(phi_f)``), elsewhere from the two desired poses
``inv(xi_L,d(phi_L)) xi_R,d(phi_R)``.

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

from controller.se3 import inverse
from controller.trajectory import TaskPlan
from petrinet_bim.modes import Mode, StepResult
from spatial_graph.errors import ErrorCode, TaskError
from spatial_graph.model import Segment, Task
from spatial_graph.vocabulary import Category, Grounding, Hand, SpatialType

__all__ = [
    "MotionError",
    "Role",
    "MotionParams",
    "MotionTargets",
    "Phases",
    "advance_phase",
    "MotionGenerator",
]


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
    ValueError: shared_correction must be finite and in [0, 1), got 1.0
    """

    shared_correction: float = 0.5

    def __post_init__(self) -> None:
        a = self.shared_correction
        if not (isinstance(a, int | float) and math.isfinite(a) and 0.0 <= a < 1.0):
            raise ValueError(f"shared_correction must be finite and in [0, 1), got {a}")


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
    every control step.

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
        sl, sr = step.left, step.right
        phi_l = phases.left if sl.segment == phases.left_segment else 0.0
        phi_r = phases.right if sr.segment == phases.right_segment else 0.0
        self._check(sl.segment)
        self._check(sr.segment)
        return Phases(
            sl.segment,
            advance_phase(phi_l, dt, self._durations[sl.segment], sl.advances),
            sr.segment,
            advance_phase(phi_r, dt, self._durations[sr.segment], sr.advances),
        )

    def _check(self, k: int) -> None:
        if not 0 <= k < self._n:
            raise IndexError(f"segment index {k} outside 0..{self._n - 1}")

    def targets(
        self,
        step: StepResult,
        phi_left: float,
        phi_right: float,
        xi_left_measured: np.ndarray,
        xi_right_measured: np.ndarray,
        previous: MotionTargets | None = None,
    ) -> MotionTargets:
        """Targets for one control step.

        ``step``: the scheduler's output for this step (segment, mode per hand, leader);
        ``phi_left`` / ``phi_right``: phases in [0, 1] within each hand's segment;
        ``xi_left_measured`` / ``xi_right_measured``: measured TCP poses ``xi_h,c`` (4x4,
        world); ``previous``: this generator's output of the last step (``None`` at the
        first), whose targets a ``READY`` or ``COMPLETED`` hand holds.
        """
        sl, sr = step.left, step.right
        kl, kr = sl.segment, sr.segment
        if not (0 <= kl < self._n and 0 <= kr < self._n):
            raise IndexError(f"segment index ({kl}, {kr}) outside 0..{self._n - 1}")
        role_l = self._roles[kl][0]
        role_r = self._roles[kr][1]
        xi_ld = self._pairs[kl][0].at(phi_left)
        xi_rd = self._pairs[kr][1].at(phi_right)

        leader: Hand | None = None
        if role_l is Role.LEADER_SWITCH or role_r is Role.LEADER_SWITCH:
            lead = step.leader if step.leader is not None else Hand.LEFT
            if role_l is Role.LEADER_SWITCH:
                role_l = Role.GLOBAL if lead is Hand.LEFT else Role.FOLLOWER
            if role_r is Role.LEADER_SWITCH:
                role_r = Role.GLOBAL if lead is Hand.RIGHT else Role.FOLLOWER

        # xi_rel: at the follower's segment and phase where a hand follows.
        if role_r is Role.FOLLOWER:
            leader = Hand.LEFT
            if kl == kr and phi_left == phi_right:
                xi_rel = inverse(xi_ld) @ xi_rd
            else:
                xi_rel = inverse(self._pairs[kr][0].at(phi_right)) @ xi_rd
        elif role_l is Role.FOLLOWER:
            leader = Hand.RIGHT
            if kl == kr and phi_left == phi_right:
                xi_rel = inverse(xi_ld) @ xi_rd
            else:
                xi_rel = inverse(xi_ld) @ self._pairs[kl][1].at(phi_left)
        else:
            xi_rel = inverse(xi_ld) @ xi_rd

        mode_l, mode_r = sl.mode, sr.mode
        # A follower whose phase is done keeps following until the segment completes
        # jointly (its goal is relative to the leader); other waiting hands hold.
        hold_l = mode_l is Mode.READY or (mode_l is Mode.COMPLETED and role_l is not Role.FOLLOWER)
        hold_r = mode_r is Mode.READY or (mode_r is Mode.COMPLETED and role_r is not Role.FOLLOWER)

        delta = None
        if role_l is Role.SHARED and role_r is Role.SHARED and kl == kr:
            a = self.params.shared_correction
            delta = (0.5 * a) * (
                (xi_left_measured[:3, 3] + xi_right_measured[:3, 3]) - (xi_ld[:3, 3] + xi_rd[:3, 3])
            )

        if role_l is Role.COMPLIANT:
            left = np.array(xi_left_measured, dtype=float)
        elif hold_l:
            left = previous.left if previous is not None else xi_ld
        elif role_l is Role.FOLLOWER:
            left = xi_right_measured @ inverse(xi_rel)
        elif delta is not None:
            left = xi_ld.copy()
            left[:3, 3] += delta
        else:
            left = xi_ld

        if role_r is Role.COMPLIANT:
            right = np.array(xi_right_measured, dtype=float)
        elif hold_r:
            right = previous.right if previous is not None else xi_rd
        elif role_r is Role.FOLLOWER:
            right = xi_left_measured @ xi_rel
        elif delta is not None:
            right = xi_rd.copy()
            right[:3, 3] += delta
        else:
            right = xi_rd

        left.flags.writeable = False
        right.flags.writeable = False
        xi_ld.flags.writeable = False
        xi_rd.flags.writeable = False
        xi_rel.flags.writeable = False
        return MotionTargets(
            left,
            right,
            xi_ld,
            xi_rd,
            xi_rel,
            role_l is Role.COMPLIANT,
            role_r is Role.COMPLIANT,
            leader,
        )
