"""What the hands hold, made valid by construction: releases between two objects, and
rigid waypoints where both hands hold one object.

Two rules of a task file concern holds (``bimanual validate``, code ``object``):

* a hand that holds one object and then another needs a segment in between in which it
  holds nothing: :func:`insert_releases` carves a short release (``release_s``, 0.1 s by
  default) off the end of the segment before the change, where the recording shows none;
* while both hands hold one object, their relative pose may change by at most 5 mm and
  0.05 rad between the segment's entry and any waypoint: a recording's noise alone (2 mm
  and 1 degree per axis) breaks that. :func:`rigid_holds` fits one relative pose per held
  span (consecutive segments holding one object in both hands) from the recorded samples,
  the mean of ``inv(xi_L) xi_R``, and writes the partner hand's waypoints, and its pose
  entering the span, through it.

Examples
--------
>>> import numpy as np
>>> mean_rotation(np.array([np.eye(3), np.eye(3)])).round(6).tolist()
[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from spatial_graph.demonstration import Demonstration
from spatial_graph.infer.decision import InferredSegment
from spatial_graph.model import HandSpec, Pose, Segment, Task, Waypoint
from spatial_graph.vocabulary import Hand

__all__ = [
    "RELEASE_S",
    "Release",
    "insert_releases",
    "mean_rotation",
    "relative_pose_fit",
    "rigid_holds",
]

#: Length of a release inserted where a hand's object changes without one [s].
RELEASE_S = 0.1
_HANDS = (Hand.LEFT, Hand.RIGHT)


@dataclasses.dataclass(frozen=True)
class Release:
    """A release inserted at ``t_s`` [s] for ``hands``, which switch from the objects
    ``before`` to ``after`` there without one."""

    t_s: float
    hands: tuple[Hand, ...]
    before: tuple[str, ...]
    after: tuple[str, ...]

    def note(self) -> str:
        """One line for the notes of ``bimanual infer``."""
        what = ", ".join(
            f"the {h.value} hand switches from {b!r} to {a!r}"
            for h, b, a in zip(self.hands, self.before, self.after, strict=True)
        )
        return (
            f"release inserted at {self.t_s:g} s: {what} without a release in the recording; "
            f"the {RELEASE_S:g} s before it holds nothing in that hand"
        )


def _switching(before: InferredSegment, after: InferredSegment) -> list[Hand]:
    return [
        h
        for h in _HANDS
        if before.hold.get(h) is not None
        and after.hold.get(h) is not None
        and before.hold.get(h) != after.hold.get(h)
    ]


def insert_releases(
    segments: Sequence[InferredSegment],
    spans: Sequence[tuple[int, int]],
    t: np.ndarray,
    release_s: float = RELEASE_S,
) -> tuple[list[InferredSegment], list[tuple[int, int]], list[Release]]:
    """``segments`` (with their sample ``spans``) with a release segment wherever a hand's
    object changes from one segment to the next: the last ``release_s`` [s] (at least one
    sample) of the segment before, same category and types, the switching hands holding
    nothing; or, where that segment is a single sample, the first of the segment after.

    Where neither neighbour has two samples to give, no release fits (the object columns
    change faster than the recording samples): the switch is left, and the task's
    validation reports it, so nothing is written.
    """
    segs = list(segments)
    sp = list(spans)
    releases: list[Release] = []
    k = 1
    while k < len(segs):
        hands = _switching(segs[k - 1], segs[k])
        if not hands:
            k += 1
            continue
        (a0, b0), (a1, b1) = sp[k - 1], sp[k]
        release = Release(
            float(t[a1]),
            tuple(hands),
            tuple(str(segs[k - 1].hold[h]) for h in hands),
            tuple(str(segs[k].hold[h]) for h in hands),
        )
        if b0 - a0 >= 2:
            cut = max(a0 + 1, int(np.searchsorted(t, t[a1] - release_s - 1e-9, side="left")))
            cut = min(cut, b0 - 1)
            parent, lo, hi, piece_span = segs[k - 1], a0, cut, (cut, b0)
            keep_span = (lo, hi)
            before = dataclasses.replace(parent, end_s=float(t[hi]))
            piece = _release_piece(parent, hands, float(t[cut]), parent.end_s, release)
            segs[k - 1 : k] = [before, piece]
            sp[k - 1 : k] = [keep_span, piece_span]
        elif b1 - a1 >= 2:
            parent = segs[k]
            cut = min(b1 - 1, int(np.searchsorted(t, t[a1] + release_s, side="left")))
            cut = max(cut, a1 + 1)
            piece = _release_piece(parent, hands, parent.start_s, float(t[cut]), release)
            after = dataclasses.replace(parent, start_s=float(t[cut]))
            segs[k : k + 1] = [piece, after]
            sp[k : k + 1] = [(a1, cut), (cut, b1)]
        else:  # no room for a release: validation reports the switch (nothing written)
            k += 1
            continue
        releases.append(release)
        k += 2
    return segs, sp, releases


def _release_piece(
    parent: InferredSegment, hands: list[Hand], start_s: float, end_s: float, release: Release
) -> InferredSegment:
    """A copy of ``parent`` over ``start_s..end_s`` whose switching ``hands`` hold nothing."""
    hold = {h: (None if h in hands else parent.hold.get(h)) for h in _HANDS}
    evidence = {**parent.evidence, "release": release.note()}
    return dataclasses.replace(parent, start_s=start_s, end_s=end_s, hold=hold, evidence=evidence)


def _matrices(poses: np.ndarray) -> np.ndarray:
    """(N, 4, 4) homogeneous matrices of (N, 6) rows ``x y z roll pitch yaw``."""
    out = np.zeros((len(poses), 4, 4))
    for i, row in enumerate(poses):
        out[i] = Pose.from_rpy(row[:3], row[3:]).matrix()
    return out


def mean_rotation(rotations: np.ndarray) -> np.ndarray:
    """The rotation nearest (Frobenius) to the mean of the (N, 3, 3) ``rotations``: the
    chordal mean, by an SVD projection of their sum."""
    u, _, vt = np.linalg.svd(np.sum(rotations, axis=0))
    d = np.sign(np.linalg.det(u @ vt))
    return u @ np.diag([1.0, 1.0, d]) @ vt


def relative_pose_fit(demo: Demonstration, lo: int, hi: int, anchor: Hand) -> np.ndarray:
    """The 4x4 pose of the partner hand in ``anchor``'s frame fitted to samples ``lo:hi``
    of ``demo``: the mean position and the chordal mean rotation of ``inv(xi_a) xi_p``."""
    a = _matrices((demo.left if anchor is Hand.LEFT else demo.right)[lo:hi])
    p = _matrices((demo.right if anchor is Hand.LEFT else demo.left)[lo:hi])
    rel = np.linalg.inv(a) @ p
    out = np.eye(4)
    out[:3, :3] = mean_rotation(rel[:, :3, :3])
    out[:3, 3] = rel[:, :3, 3].mean(axis=0)
    return out


def _held_runs(segments: Sequence[InferredSegment]) -> list[tuple[int, int, str]]:
    """Maximal runs ``(first, stop, object)`` of consecutive segments (indices, stop
    exclusive) in which both hands hold one object."""
    out: list[tuple[int, int, str]] = []
    for k, seg in enumerate(segments):
        left, right = seg.hold.get(Hand.LEFT), seg.hold.get(Hand.RIGHT)
        if left is None or left != right:
            continue
        if out and out[-1][1] == k and out[-1][2] == left:
            out[-1] = (out[-1][0], k + 1, left)
        else:
            out.append((k, k + 1, left))
    return out


def _spec(seg: Segment, hand: Hand) -> HandSpec:
    return seg.left if hand is Hand.LEFT else seg.right


def _with_spec(seg: Segment, hand: Hand, spec: HandSpec) -> Segment:
    return dataclasses.replace(seg, **{hand.value: spec})


def _entry_source(task: Task, first: int, hand: Hand) -> int | None:
    """Index of the last segment before ``first`` in which ``hand`` has waypoints (its
    pose entering segment ``first`` is that segment's last one), ``None`` for the start."""
    for k in range(first - 1, -1, -1):
        if _spec(task.segments[k], hand).waypoints:
            return k
    return None


def _entry_pose(task: Task, first: int, hand: Hand) -> np.ndarray:
    k = _entry_source(task, first, hand)
    if k is None:
        return (task.start_left if hand is Hand.LEFT else task.start_right).matrix()
    return _spec(task.segments[k], hand).waypoints[-1].pose.matrix()


def _set_entry(task: Task, first: int, hand: Hand, pose: np.ndarray) -> Task:
    """``task`` with ``hand``'s pose entering segment ``first`` set to ``pose``."""
    k = _entry_source(task, first, hand)
    new = Pose.from_matrix(pose)
    if k is None:
        return dataclasses.replace(task, **{f"start_{hand.value}": new})
    seg = task.segments[k]
    spec = _spec(seg, hand)
    waypoints = (*spec.waypoints[:-1], Waypoint(spec.waypoints[-1].t, new))
    segments = list(task.segments)
    segments[k] = _with_spec(seg, hand, dataclasses.replace(spec, waypoints=waypoints))
    return dataclasses.replace(task, segments=tuple(segments))


def _locked(task: Task, inferred: Sequence[InferredSegment], first: int, hand: Hand) -> bool:
    """Whether ``hand``'s pose entering segment ``first`` is a waypoint of an earlier held
    span (changing it would bend that span)."""
    k = _entry_source(task, first, hand)
    if k is None:
        return False
    hold = inferred[k].hold
    return hold.get(Hand.LEFT) is not None and hold.get(Hand.LEFT) == hold.get(Hand.RIGHT)


def rigid_holds(
    task: Task,
    demo: Demonstration,
    inferred: Sequence[InferredSegment],
    spans: Sequence[tuple[int, int]],
) -> Task:
    """``task`` (built from ``inferred``, whose sample ``spans`` it has) with every held
    span rigid: one relative pose fitted per span (:func:`relative_pose_fit`), the partner
    hand's waypoints in the span and its pose entering it written through the anchor hand's
    (the left, or the right where the left's entry is a waypoint of an earlier held span).
    Where both entries are (two held spans with nothing but idle hands between), the
    relative pose at the entry is kept instead, so the earlier span stays rigid too."""
    for first, stop, _ in _held_runs(inferred):
        lo, hi = spans[first][0], spans[stop - 1][1]
        anchor = Hand.RIGHT if _locked(task, inferred, first, Hand.RIGHT) else Hand.LEFT
        partner = anchor.other
        entry = _entry_pose(task, first, anchor)
        if _locked(task, inferred, first, partner):
            rel = np.linalg.inv(entry) @ _entry_pose(task, first, partner)
        else:
            rel = relative_pose_fit(demo, lo, hi, anchor)
            task = _set_entry(task, first, partner, entry @ rel)
        segments = list(task.segments)
        for k in range(first, stop):
            seg = segments[k]
            lead = _spec(seg, anchor)
            spec = _spec(seg, partner)
            by_time = {round(w.t, 9): w.pose.matrix() for w in lead.waypoints}
            waypoints = tuple(
                Waypoint(w.t, Pose.from_matrix(by_time[round(w.t, 9)] @ rel))
                if round(w.t, 9) in by_time
                else w
                for w in spec.waypoints
            )
            segments[k] = _with_spec(seg, partner, dataclasses.replace(spec, waypoints=waypoints))
        task = dataclasses.replace(task, segments=tuple(segments))
    return task
