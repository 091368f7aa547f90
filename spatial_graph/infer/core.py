"""``infer``: a demonstration in, segments with categories (and a task) out.

The steps, each a function of its own module that a researcher can call and tune:

1. :func:`~spatial_graph.infer.features.compute_features`: windowed speeds, the coupling
   speed and each hand's speed in the other hand's frame;
2. :func:`~spatial_graph.infer.evidence.category_posteriors`: per sample, how well each
   category explains the motion class and what the hands hold;
3. :func:`~spatial_graph.infer.segmentation.segment`: a Viterbi labelling with a cost per
   switch, short segments merged, boundaries moved to hold changes or to where the hands
   are slowest;
4. :func:`~spatial_graph.infer.decision.decide_segment`: per segment the category (or,
   where the kinematics leave it open, the one ``prefer`` asks for), the confidence, the
   alternatives, the spatial types and the evidence.

Examples
--------
>>> import numpy as np
>>> from spatial_graph.demonstration import Demonstration
>>> t = np.linspace(0.0, 4.0, 201)
>>> u = np.clip(t / 2.0, 0.0, 1.0)
>>> s = u**3 * (10 - 15 * u + 6 * u**2)                  # left reaches in 2 s
>>> v = np.clip((t - 2.0) / 2.0, 0.0, 1.0)
>>> r = v**3 * (10 - 15 * v + 6 * v**2)                  # then the right, in 2 s
>>> rng = np.random.default_rng(0)
>>> left = np.column_stack([0.4 + 0.1 * s, np.full_like(t, 0.2), np.zeros((201, 4))])
>>> right = np.column_stack([0.4 + 0.1 * r, np.full_like(t, -0.2), np.zeros((201, 4))])
>>> left[:, :3] += rng.normal(0, 5e-4, (201, 3)); right[:, :3] += rng.normal(0, 5e-4, (201, 3))
>>> result = infer(Demonstration(t, left, right))
>>> [(seg.category.value, round(seg.end_s, 1)) for seg in result.segments]
[('uni_l', 2.0), ('uni_r', 4.0)]
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from spatial_graph.demonstration import Demonstration, SegmentCut, task_from_demonstration
from spatial_graph.errors import ErrorCode, TaskError
from spatial_graph.infer.decision import (
    SHARED_HOLD_CATEGORIES,
    DecisionParams,
    InferredSegment,
    Prefer,
    decide_segment,
)
from spatial_graph.infer.evidence import (
    CATEGORIES,
    EvidenceModel,
    collapse,
    exit_rewards,
    state_posteriors,
)
from spatial_graph.infer.features import DEFAULT_WINDOW_S, Features, compute_features
from spatial_graph.infer.holds import Release, insert_releases, rigid_holds
from spatial_graph.infer.segmentation import SegmentationParams, segment
from spatial_graph.model import Task
from spatial_graph.vocabulary import Category, Hand

__all__ = ["Inference", "infer", "check_demonstration", "MIN_SAMPLES"]

#: Fewest samples a demonstration needs.
MIN_SAMPLES = 10
_PREFER = ("free", "coupled")


@dataclass(frozen=True, eq=False)
class Inference:
    """What :func:`infer` found: the segments, the features and per-sample posteriors
    (columns :data:`~spatial_graph.infer.evidence.CATEGORIES`), and the settings used."""

    demonstration: Demonstration
    segments: tuple[InferredSegment, ...]
    features: Features
    posteriors: np.ndarray
    prefer: Prefer
    #: Each segment's samples ``(start, stop)`` (stop exclusive).
    spans: tuple[tuple[int, int], ...] = ()
    #: Releases inserted where a hand's object changes without one
    #: (:func:`~spatial_graph.infer.holds.insert_releases`).
    releases: tuple[Release, ...] = ()

    @property
    def objects_given(self) -> bool:
        """Whether the recording named what the hands hold."""
        return self.demonstration.objects is not None

    def category_at(self, t: np.ndarray) -> list[Category]:
        """The inferred category at each time of ``t`` [s] (segment ends inclusive)."""
        ends = np.array([s.end_s for s in self.segments])
        idx = np.clip(
            np.searchsorted(ends, np.asarray(t, dtype=float), side="left"), 0, len(ends) - 1
        )
        return [self.segments[int(i)].category for i in idx]

    def cuts(self) -> list[SegmentCut]:
        """The segments as :class:`~spatial_graph.demonstration.SegmentCut` values."""
        names: dict[str, int] = {}
        out = []
        for seg in self.segments:
            base = seg.category.value
            names[base] = names.get(base, 0) + 1
            out.append(
                SegmentCut(
                    t_end=seg.end_s,
                    category=seg.category,
                    name=f"{base} {names[base]}",
                    left=seg.left,
                    right=seg.right,
                    grounding=seg.grounding,
                    sync=seg.sync,
                )
            )
        return out

    def task(self, name: str = "inferred", step: float = 0.5) -> Task:
        """The task of the inferred segments: waypoints every ``step`` seconds, the types,
        groundings and syncs inferred (see :func:`task_from_demonstration`), and where both
        hands hold one object, the partner hand written through one fitted relative pose
        (:func:`~spatial_graph.infer.holds.rigid_holds`), so the object stays rigid."""
        task = task_from_demonstration(self.demonstration, self.cuts(), name=name, step=step)
        return rigid_holds(task, self.demonstration, self.segments, self.spans)

    def to_json(self) -> dict[str, object]:
        """``{"segments": [...], "objects_given", "prefer"}`` (``valid`` and ``problems``
        are added by whoever validates the task)."""
        return {
            "segments": [s.to_json() for s in self.segments],
            "objects_given": self.objects_given,
            "prefer": self.prefer,
        }


def check_demonstration(demo: Demonstration, window_s: float, model: EvidenceModel) -> None:
    """Raise :class:`TaskError` for a demonstration nothing can be inferred from: too few
    samples or shorter than two feature windows (``numeric``), a hand whose pose is the
    same in every row, as a lost tracker leaves it (``numeric``, with the hand), or no
    motion at all (``no-action``)."""
    n = len(demo.t)
    span = demo.end_time - demo.start_time
    named = f"demonstration {demo.source}: " if demo.source else ""
    if n < MIN_SAMPLES or span < 2 * window_s:
        raise TaskError(
            ErrorCode.NUMERIC,
            f"{named or 'demonstration '}too short to infer from: {n} rows over {span:g} s; "
            f"needs at least {MIN_SAMPLES} rows and {2 * window_s:g} s (two feature windows)",
        )
    for hand, poses in ((Hand.LEFT, demo.left), (Hand.RIGHT, demo.right)):
        if np.all(poses == poses[0]):
            raise TaskError(
                ErrorCode.NUMERIC,
                f"{named}the {hand.value} hand's pose is identical in all {n} rows: a "
                "recorded hand "
                "always jitters, so its tracker was probably lost",
                hand=hand,
            )


def _no_motion(features: Features, model: EvidenceModel, source: str | None) -> None:
    fastest = {h: float(np.max(features.speed[h])) for h in (Hand.LEFT, Hand.RIGHT)}
    if max(fastest.values()) < model.move_speed:
        named = f"demonstration {source}: " if source else ""
        raise TaskError(
            ErrorCode.NO_ACTION,
            f"{named}neither hand moves in the demonstration: the fastest speeds are "
            f"left {fastest[Hand.LEFT]:.4f} m/s and right {fastest[Hand.RIGHT]:.4f} m/s, "
            f"below the {model.move_speed:g} m/s that counts as moving",
        )


def _by_preference(segment: InferredSegment) -> bool:
    return str(segment.evidence.get("chosen_by", "")).startswith("prefer")


_AMBIGUITY_KEYS = ("ambiguity", "chosen_by", "readings")


def _adopt_short(
    segments: list[InferredSegment],
    spans: list[tuple[int, int]],
    posteriors: np.ndarray,
    min_segment_s: float,
) -> list[InferredSegment]:
    """Segments shorter than ``min_segment_s`` (a hold block too short to merge, as a
    grasp recorded just after a phase began leaves) take the category, types and readings
    of the longer neighbour whose category their samples' posteriors favour; they keep
    their own times, holds and evidence. A neighbour whose category cannot hold what the
    short segment holds in both hands is passed over."""
    out = list(segments)
    for k, seg in enumerate(segments):
        if seg.duration >= min_segment_s or len(segments) == 1:
            continue
        a, b = spans[k]
        options = [
            segments[j]
            for j in (k - 1, k + 1)
            if 0 <= j < len(segments) and segments[j].duration >= min_segment_s
        ]
        both = seg.hold.get(Hand.LEFT)
        if both is not None and both == seg.hold.get(Hand.RIGHT):
            options = [o for o in options if o.category in SHARED_HOLD_CATEGORIES]
        if not options:
            continue
        pick = max(
            options, key=lambda o: float(posteriors[a:b, CATEGORIES.index(o.category)].sum())
        )
        evidence = {key: v for key, v in seg.evidence.items() if key not in _AMBIGUITY_KEYS}
        evidence.update({key: v for key, v in pick.evidence.items() if key in _AMBIGUITY_KEYS})
        evidence["short"] = (
            f"{seg.duration:.2f} s between two changes of what the hands hold, shorter than "
            f"the {min_segment_s:g} s minimum: decided with its neighbour "
            f"({pick.start_s:.2f}-{pick.end_s:.2f} s)"
        )
        conf = float(np.mean(posteriors[a:b, CATEGORIES.index(pick.category)]))
        out[k] = dataclasses.replace(
            pick,
            start_s=seg.start_s,
            end_s=seg.end_s,
            hold=seg.hold,
            evidence=evidence,
            confidence=conf,
        )
    return out


def infer(
    demo: Demonstration,
    *,
    min_segment_s: float | None = None,
    prefer: Prefer = "free",
    window_s: float = DEFAULT_WINDOW_S,
    model: EvidenceModel | None = None,
    segmentation: SegmentationParams | None = None,
    decision: DecisionParams | None = None,
) -> Inference:
    """Segments, categories and spatial types of ``demo`` (module docstring).

    ``min_segment_s`` [s] overrides ``segmentation.min_segment_s``; ``prefer`` is
    ``"free"`` or ``"coupled"`` (what an ambiguous segment becomes). Raises
    :class:`TaskError` for a demonstration nothing can be inferred from
    (:func:`check_demonstration`) and for bad settings (``schema``/``numeric``).
    """
    if prefer not in _PREFER:
        raise TaskError(ErrorCode.SCHEMA, f"prefer must be one of {', '.join(_PREFER)}: {prefer!r}")
    model = model or EvidenceModel()
    segmentation = segmentation or SegmentationParams()
    if min_segment_s is not None:
        if not (isinstance(min_segment_s, int | float) and math.isfinite(min_segment_s)):
            raise TaskError(
                ErrorCode.NUMERIC, f"min segment must be a number of seconds: {min_segment_s!r}"
            )
        if min_segment_s < 0:
            raise TaskError(ErrorCode.NUMERIC, f"min segment must be >= 0 s, got {min_segment_s:g}")
        segmentation = dataclasses.replace(segmentation, min_segment_s=float(min_segment_s))
    if not (isinstance(window_s, int | float) and math.isfinite(window_s) and window_s > 0):
        raise TaskError(ErrorCode.NUMERIC, f"feature window must be > 0 s: {window_s!r}")
    check_demonstration(demo, window_s, model)
    features = compute_features(demo, window_s)
    _no_motion(features, model, demo.source)
    states = state_posteriors(features, model)
    posteriors = collapse(states)
    log_states = np.log(np.maximum(states, 1e-12))
    pieces = segment(features, log_states, segmentation, exit_rewards(features, model))
    t = features.t

    def decide(a: int, b: int) -> InferredSegment:
        end = float(t[b]) if b < len(t) else float(t[-1])
        return decide_segment(
            features,
            posteriors,
            model,
            a,
            b,
            start_s=float(t[a]),
            end_s=end,
            prefer=prefer,
            params=decision,
        )

    spans = [(a, b) for a, b, _ in pieces]
    segments = [decide(a, b) for a, b in spans]
    # neighbours decided alike by the evidence (two states of one category, or a
    # segment-level re-decision) are one segment, unless what a hand holds changes between
    # them; a segment that ``prefer`` decided keeps the boundaries its motion gave it
    k = 1
    while k < len(segments):
        before, after = segments[k - 1], segments[k]
        if (
            before.category is after.category
            and dict(before.hold) == dict(after.hold)
            and not _by_preference(before)
            and not _by_preference(after)
        ):
            spans[k - 1 : k + 1] = [(spans[k - 1][0], spans[k][1])]
            segments[k - 1 : k + 1] = [decide(*spans[k - 1])]
        else:
            k += 1
    segments = _adopt_short(segments, spans, posteriors, segmentation.min_segment_s)
    # a hand whose object changes between two segments releases the first one in between
    segments, spans, releases = insert_releases(segments, spans, t)
    return Inference(
        demo, tuple(segments), features, posteriors, prefer, tuple(spans), tuple(releases)
    )
