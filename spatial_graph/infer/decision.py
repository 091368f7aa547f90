"""Per segment: the category, its confidence, the alternatives and the evidence in numbers.

A segment's **confidence** in a category is the mean of the per-sample posteriors
(:func:`~spatial_graph.infer.evidence.category_posteriors`) over the segment, each sample
weighted by its duration and by the probability that some hand moves in it (a sample where
both hands rest says nothing about the category).
Which categories a segment may take:

* one object in both hands for the whole segment: only a category that keeps the hands
  rigid (:data:`SHARED_HOLD_CATEGORIES`: ``sym`` and the asymmetric ones);
* ``sym`` only where the smoothed relative pose stays within ``rigid_mm`` and
  ``rigid_deg`` of its mean (or one object is held in both hands): two hands whose relative
  pose changes by more than noise leaves are not one rigid body.

Categories within ``ambiguity_ratio`` (objects named) or ``kinematic_ambiguity_ratio``
(none named) of the best are **close**, at most :data:`MAX_READINGS` of them, best first;
where kinematics alone cannot decide, a reading is added:

* hands moving as one (the coupled motion class dominates) without object names may be
  ``sym`` or two free hands moving in parallel: ``uncoord_bi`` is added;
* both asymmetric categories close: no leader shown, ``uncoord_bi`` is added;
* one hand moving alone (``uni_*`` the best): a follower whose leader rests moves the
  same, so that asymmetric category is added.

A segment with more than one close category is **ambiguous**. Where the recording names no
objects, ``prefer`` picks: ``"free"`` (default) the least coupled close category
(:data:`COUPLING_LEVEL`); ``"coupled"``, where the hands moved as one, the most coupled
(elsewhere the best); ties go to the higher confidence. Where objects are named, the best
category is taken. An ambiguous segment lists exactly its close readings as alternatives
(at most two), and its evidence holds ``readings`` (best first), ``chosen_by`` and one
``ambiguity`` line, ``"sym 0.70 / uncoord_bi 0.05: parallel motion (...); chose
uncoord_bi (--prefer free)"``, so a chosen category with a low confidence is never left
unexplained. Any other segment lists every category with a confidence of at least
``report_min``.

Spatial types follow from the category (its Table II defaults); ``loosely``, which has
none, gets ``(global, relative)`` for the hand whose motion is better explained in the
other hand's frame and ``(global, global)`` for the other, so a written task is spatially
valid by construction. ``sym`` gets the grounding ``leader-switch`` (a demonstration does
not show how a pushed pair should react). ``loosely`` gets its sync mode from when the
hands start and stop moving within the segment (together: within ``sync_tolerance_s``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np

from spatial_graph.errors import ConfigurationError
from spatial_graph.infer.evidence import (
    CATEGORIES,
    COUPLING_LEVEL,
    HOLD_PATTERNS,
    MOTION_CLASSES,
    EvidenceModel,
    explained,
    gap_log_odds,
    hold_patterns,
    motion_probabilities,
)
from spatial_graph.infer.features import Features
from spatial_graph.vocabulary import (
    DEFAULT_TYPES,
    Category,
    Grounding,
    Hand,
    SpatialType,
    Sync,
)

__all__ = ["Prefer", "DecisionParams", "InferredSegment", "decide_segment"]

Prefer = Literal["free", "coupled"]
Types = tuple[SpatialType, SpatialType]


@dataclass(frozen=True)
class DecisionParams:
    """``ambiguity_ratio``: a category whose confidence is at least this share of the
    best one's is close, where the recording names objects; ``kinematic_ambiguity_ratio``
    the same where it names none (the readings of two moving hands then differ only by
    small frame cues, so a weaker one is still plausible); ``report_min``: the least
    confidence listed as an alternative; ``sync_tolerance_s`` [s]: hands starting
    (stopping) within this of each other start (stop) together; ``onset_fraction``: a
    hand starts (stops) moving where its speed crosses this share of its peak speed in
    the segment."""

    ambiguity_ratio: float = 0.5
    kinematic_ambiguity_ratio: float = 0.25
    rigid_mm: float = 15.0
    rigid_deg: float = 6.0
    report_min: float = 0.05
    sync_tolerance_s: float = 0.25
    onset_fraction: float = 0.2

    def __post_init__(self) -> None:
        for name in ("ambiguity_ratio", "kinematic_ambiguity_ratio"):
            value = getattr(self, name)
            if not 0.0 < value <= 1.0:
                raise ConfigurationError(f"{name} must be in (0, 1], got {value!r}")
        if not 0.0 < self.onset_fraction < 1.0:
            raise ConfigurationError(
                f"onset_fraction must be in (0, 1), got {self.onset_fraction!r}"
            )
        if not 0.0 <= self.report_min < 1.0:
            raise ConfigurationError(f"report_min must be in [0, 1), got {self.report_min!r}")


@dataclass(frozen=True)
class InferredSegment:
    """One inferred segment: times [s] (``start_s`` exclusive as in a task's cut, except
    for the first), category, each hand's (trajectory, goal) types, grounding/sync, what
    each hand holds (``None``: nothing or not recorded), confidence, alternatives
    ``((category, confidence), ...)`` (best first, the chosen one excluded), whether the
    kinematics left the choice open, and the evidence (plain numbers, JSON-ready)."""

    start_s: float
    end_s: float
    category: Category
    left: Types
    right: Types
    grounding: Grounding | None
    sync: Sync | None
    hold: Mapping[Hand, str | None]
    confidence: float
    alternatives: tuple[tuple[Category, float], ...]
    ambiguous: bool
    evidence: Mapping[str, object]

    @property
    def duration(self) -> float:
        """``end_s - start_s`` [s]."""
        return self.end_s - self.start_s

    def to_json(self) -> dict[str, object]:
        """The segment entry of ``bimanual infer --json``."""
        out: dict[str, object] = {
            "start_s": round(self.start_s, 4),
            "end_s": round(self.end_s, 4),
            "category": self.category.value,
            "left": {"trajectory": self.left[0].value, "goal": self.left[1].value},
            "right": {"trajectory": self.right[0].value, "goal": self.right[1].value},
        }
        if self.grounding is not None:
            out["grounding"] = self.grounding.value
        if self.sync is not None:
            out["sync"] = self.sync.value
        out["hold"] = {h.value: self.hold.get(h) for h in (Hand.LEFT, Hand.RIGHT)}
        out["confidence"] = round(self.confidence, 3)
        out["ambiguous"] = self.ambiguous
        out["alternatives"] = [
            {"category": c.value, "confidence": round(p, 3)} for c, p in self.alternatives
        ]
        out["evidence"] = dict(self.evidence)
        return out


def _majority(names: tuple[str | None, ...], weights: np.ndarray) -> str | None:
    totals: dict[str | None, float] = {}
    for name, w in zip(names, weights, strict=True):
        totals[name] = totals.get(name, 0.0) + float(w)
    best = max(totals.items(), key=lambda kv: (kv[1], kv[0] is not None))
    return best[0]


def _relative_variation(features: Features, a: int, b: int) -> dict[str, float]:
    """Largest deviation of the smoothed relative pose from its segment mean."""
    p = features.relative_position[a:b]
    q = features.relative_quat[a:b]
    position = float(np.max(np.linalg.norm(p - p.mean(axis=0), axis=1)))
    mean_q = q.mean(axis=0)
    mean_q /= np.linalg.norm(mean_q)
    dots = np.clip(np.abs(q @ mean_q), 0.0, 1.0)
    angle = float(np.max(2.0 * np.arccos(dots)))
    return {"position_mm": round(1e3 * position, 2), "angle_deg": round(np.degrees(angle), 2)}


def _moving_span(
    speed: np.ndarray, t: np.ndarray, model: EvidenceModel, fraction: float
) -> tuple[float, float] | None:
    """When a hand starts and stops moving within a segment: the first and last sample
    where its speed reaches ``fraction`` of its peak (at least half ``move_speed``, above
    the noise), or ``None`` for a hand whose peak stays below ``move_speed``. A threshold
    relative to each hand's own peak times a slow hand as well as a fast one."""
    peak = float(np.max(speed)) if len(speed) else 0.0
    if not peak >= model.move_speed:  # a NaN peak too: no sample reaches a threshold of it
        return None
    idx = np.flatnonzero(speed >= max(fraction * peak, 0.5 * model.move_speed))
    return float(t[idx[0]]), float(t[idx[-1]])


def _sync(spans: dict[Hand, tuple[float, float] | None], tolerance: float) -> tuple[Sync, dict]:
    left, right = spans[Hand.LEFT], spans[Hand.RIGHT]
    if left is None or right is None:
        return Sync.NONE, {"onset_gap_s": None, "offset_gap_s": None}
    onset = abs(left[0] - right[0])
    offset = abs(left[1] - right[1])
    start, end = onset <= tolerance, offset <= tolerance
    sync = Sync.BOTH if start and end else Sync.START if start else Sync.END if end else Sync.NONE
    return sync, {"onset_gap_s": round(onset, 3), "offset_gap_s": round(offset, 3)}


def _split_by_gap(conf: np.ndarray, gap_m: float, model: EvidenceModel) -> np.ndarray:
    """``conf`` with the mass of ``uncoord_bi`` and ``loosely`` re-split by how far apart
    the hands end (:func:`gap_log_odds`): their per-sample evidence differs only by the
    approach, and where the hands end tells a goal next to the other hand from a task of its
    own. The total of the two, and every other category, are unchanged."""
    i, j = CATEGORIES.index(Category.LOOSELY), CATEGORIES.index(Category.UNCOORD_BI)
    total = conf[i] + conf[j]
    if total <= 0.0:
        return conf
    logit = math.log(max(conf[i], 1e-12)) - math.log(max(conf[j], 1e-12))
    logit += float(gap_log_odds(gap_m, model))
    p = 1.0 / (1.0 + math.exp(-logit))
    out = conf.copy()
    out[i], out[j] = total * p, total * (1.0 - p)
    return out


#: Categories in which both hands may hold one object: the hands act together, so the
#: written waypoints keep their relative pose rigid (``uni_*`` leaves one hand idle,
#: ``uncoord_bi`` and ``loosely`` move them independently).
SHARED_HOLD_CATEGORIES = frozenset({Category.SYM, Category.ASYM_L_DOM, Category.ASYM_R_DOM})
#: The asymmetric category whose follower moves like each unimanual category's hand.
_FOLLOWER_OF = {Category.UNI_L: Category.ASYM_L_DOM, Category.UNI_R: Category.ASYM_R_DOM}
#: Most readings an ambiguous segment lists: the chosen one and two alternatives.
MAX_READINGS = 3


def _close(
    features: Features,
    conf: np.ndarray,
    order: list[int],
    dominant: str,
    params: DecisionParams,
) -> tuple[list[int], str | None]:
    """The close categories (indices, best first, at most :data:`MAX_READINGS`) and why
    kinematics cannot decide between them, where that is a known case."""
    best = order[0]
    ratio = (
        params.ambiguity_ratio
        if features.objects is not None
        else (params.kinematic_ambiguity_ratio)
    )
    close = [i for i in order if conf[i] >= ratio * conf[best]]
    uncoord = CATEGORIES.index(Category.UNCOORD_BI)
    note = None
    if features.objects is None and dominant == "coupled":
        note = "parallel motion (sym, or two free hands moving alike: no objects named)"
    asym = {CATEGORIES.index(Category.ASYM_L_DOM), CATEGORIES.index(Category.ASYM_R_DOM)}
    if features.objects is None and asym <= set(close[:MAX_READINGS]):
        note = note or (
            "each hand moved as much with the other as the other with it: which hand leads "
            "is not shown, and two free hands whose motions share a component look the same"
        )
    close = close[:MAX_READINGS]
    if note is not None and uncoord not in close:
        close = [*close[: MAX_READINGS - 1], uncoord]
    lone = {"left": Category.UNI_L, "right": Category.UNI_R}.get(dominant)
    if features.objects is None and lone is not None and CATEGORIES[best] is lone:
        # a follower whose leader rests moves exactly like a hand on its own
        follower = CATEGORIES.index(_FOLLOWER_OF[lone])
        note = note or (
            f"one hand moved alone: {lone.value}, or {_FOLLOWER_OF[lone].value} with a "
            "resting leader (no objects named)"
        )
        if follower not in close:
            close = [*close[: MAX_READINGS - 1], follower]
    return close, note


def _ambiguity_line(
    conf: np.ndarray,
    close: list[int],
    chosen: int,
    note: str | None,
    how: str,
    objects: bool,
) -> str:
    """``"sym 0.62 / uncoord_bi 0.30: parallel motion; chose uncoord_bi (--prefer free)"``:
    the readings best first, why they tie, and what chose."""
    ranked = " / ".join(
        f"{CATEGORIES[i].value} {conf[i]:.2f}" for i in sorted(close, key=lambda i: -conf[i])
    )
    why = note or "the kinematics fit these readings about as well"
    by = {"objects": "what the hands hold", "confidence": "the best reading"}.get(how, f"--{how}")
    line = f"{ranked}: {why}; chose {CATEGORIES[chosen].value} ({by})"
    if objects:
        line += ", the object columns being part of the evidence"
    return line


def decide_segment(
    features: Features,
    posteriors: np.ndarray,
    model: EvidenceModel,
    a: int,
    b: int,
    *,
    start_s: float,
    end_s: float,
    prefer: Prefer = "free",
    params: DecisionParams | None = None,
) -> InferredSegment:
    """The :class:`InferredSegment` of samples ``a:b`` (module docstring)."""
    params = params or DecisionParams()
    classes = motion_probabilities(features, model)[a:b]
    w = features.dt[a:b]
    w = w / w.sum()
    motion = w @ classes
    # still samples say nothing about the category: weigh the samples by P(moving)
    wc = features.dt[a:b] * (1.0 - classes[:, 0] + 1e-3)
    conf = (wc / wc.sum()) @ posteriors[a:b]
    gap_m = float(np.linalg.norm(features.relative_position[b - 1]))
    conf = _split_by_gap(conf, gap_m, model)
    order = [int(i) for i in np.argsort(-conf)]
    patterns = hold_patterns(features)
    hold: dict[Hand, str | None] = {Hand.LEFT: None, Hand.RIGHT: None}
    if features.objects is not None:
        for h in (Hand.LEFT, Hand.RIGHT):
            hold[h] = _majority(features.objects[h][a:b], w)
    # what the segment is written holding decides, so the written task is consistent
    shared = hold[Hand.LEFT] is not None and hold[Hand.LEFT] == hold[Hand.RIGHT]
    # one object in both hands: only a category that keeps them rigid can hold it; and
    # hands whose relative pose changes beyond what noise explains are not one rigid body
    variation = _relative_variation(features, a, b)
    rigid = (
        variation["position_mm"] <= params.rigid_mm and variation["angle_deg"] <= params.rigid_deg
    )
    candidates = [
        i
        for i in order
        if (CATEGORIES[i] in SHARED_HOLD_CATEGORIES if shared else True)
        and (rigid or shared or CATEGORIES[i] is not Category.SYM)
    ]
    best = candidates[0]
    dominant = MOTION_CLASSES[int(np.argmax(motion))]
    close, parallel_note = _close(features, conf, candidates, dominant, params)
    ambiguous = len(close) > 1
    by_prefer = (
        ambiguous and features.objects is None and (prefer == "free" or dominant == "coupled")
    )
    if by_prefer:
        sign = -1 if prefer == "free" else 1
        chosen = max(close, key=lambda i: (sign * COUPLING_LEVEL[CATEGORIES[i]], conf[i]))
    else:
        chosen = best
    category = CATEGORIES[chosen]
    if ambiguous:
        # an ambiguous segment lists exactly its close readings (at most two besides the
        # chosen one), so the reader sees what else it may be and nothing more
        alternatives = tuple((CATEGORIES[i], float(conf[i])) for i in close if i != chosen)
    else:
        alternatives = tuple(
            (CATEGORIES[i], float(conf[i]))
            for i in order
            if i != chosen and conf[i] >= params.report_min
        )
    t = features.t[a:b]
    speed = {h: features.speed[h][a:b] for h in (Hand.LEFT, Hand.RIGHT)}
    spans = {
        h: _moving_span(speed[h], t, model, params.onset_fraction) for h in (Hand.LEFT, Hand.RIGHT)
    }
    sync_mode, sync_evidence = _sync(spans, params.sync_tolerance_s)
    in_other = {h: features.speed_in_other[h][a:b] for h in (Hand.LEFT, Hand.RIGHT)}
    # speed-weighted approach: how much each hand heads for the other one
    heading = {h: float(w @ (speed[h] * features.approach[h][a:b])) for h in speed}
    # explained: weighted where both hands move (elsewhere the frames differ by a constant)
    both = classes[:, 3] + classes[:, 4]
    wm = w * both / max(float(w @ both), 1e-9)
    if category is Category.LOOSELY:
        # the hand that heads for the other one aims at a goal relative to it
        relative = Hand.RIGHT if heading[Hand.RIGHT] >= heading[Hand.LEFT] else Hand.LEFT
        types = {
            relative: (SpatialType.GLOBAL, SpatialType.RELATIVE),
            relative.other: (SpatialType.GLOBAL, SpatialType.GLOBAL),
        }
    else:
        types = dict(DEFAULT_TYPES[category])
    evidence: dict[str, object] = {
        "left_speed_mps": round(float(w @ speed[Hand.LEFT]), 4),
        "right_speed_mps": round(float(w @ speed[Hand.RIGHT]), 4),
        "coupling_speed_mps": round(float(w @ features.coupling_speed[a:b]), 4),
        **(
            {"relative_drift_mps": round(float(w @ features.drift[a:b]), 4)}
            if features.drift is not None
            else {}
        ),
        "relative_pose_variation": variation,
        "left_in_right_frame_speed_mps": round(float(w @ in_other[Hand.LEFT]), 4),
        "right_in_left_frame_speed_mps": round(float(w @ in_other[Hand.RIGHT]), 4),
        "explained": {h.value: round(float(wm @ explained(features, h)[a:b]), 3) for h in speed},
        "approach": {h.value: round(float(heading[h] / (w @ speed[h] + 1e-9)), 3) for h in speed},
        "end_gap_m": round(gap_m, 4),
        "motion": {
            name: round(float(m), 3) for name, m in zip(MOTION_CLASSES, motion, strict=True)
        },
        "objects_given": features.objects is not None,
        **sync_evidence,
    }
    if patterns is not None:
        share = {p: 0.0 for p in HOLD_PATTERNS}
        for p, wi in zip(patterns[a:b], w, strict=True):
            share[p] += float(wi)
        evidence["hold_patterns"] = {p: round(v, 3) for p, v in share.items() if v > 0}
    if ambiguous:
        how = (
            "objects"
            if features.objects is not None
            else f"prefer {prefer}"
            if by_prefer
            else "confidence"
        )
        evidence["ambiguity"] = _ambiguity_line(
            conf, close, chosen, parallel_note, how, features.objects is not None
        )
        evidence["chosen_by"] = how
        evidence["readings"] = [
            {"category": CATEGORIES[i].value, "confidence": round(float(conf[i]), 3)}
            for i in sorted(close, key=lambda i: -conf[i])
        ]
    if shared and best != order[0]:
        evidence["shared_hold"] = (
            f"both hands hold one object: {category.value} keeps them rigid, "
            f"{CATEGORIES[order[0]].value} ({conf[order[0]]:.2f}) would not"
        )
    return InferredSegment(
        start_s=start_s,
        end_s=end_s,
        category=category,
        left=types[Hand.LEFT],
        right=types[Hand.RIGHT],
        grounding=Grounding.LEADER_SWITCH if category is Category.SYM else None,
        sync=sync_mode if category is Category.LOOSELY else None,
        hold=hold,
        confidence=float(conf[chosen]),
        alternatives=alternatives,
        ambiguous=ambiguous,
        evidence=evidence,
    )
