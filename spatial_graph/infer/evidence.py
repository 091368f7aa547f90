"""The evidence model: from features to per-sample category posteriors.

The kinematics of a sample fall into five **motion classes** (:data:`MOTION_CLASSES`):
both hands still, only the left moving, only the right moving, both moving as one
(coupled: the relative pose does not change) and both moving independently. Their
probabilities come from soft thresholds on the features:
``P(moving_h) = sigmoid((speed_h - move_speed) / move_width)`` and ``P(coupled) =
sigmoid((couple_speed + couple_ratio * mean_speed - coupling_speed) / couple_width)``.

What the hands **hold** falls into five patterns (:data:`HOLD_PATTERNS`): nothing, the left
only, the right only, one object in both hands (shared) and two different objects.

Each category explains a motion class and a hold pattern with the probabilities of
:class:`EvidenceModel` (``motion`` and ``hold`` tables, one row per category), a
naive-Bayes model whose numbers say what a category looks like in a demonstration:
``uni_l`` moves the left hand alone and the right holds nothing; ``sym`` moves both hands
as one, holding one object; an asymmetric category's leader holds the reference object
while the follower acts, either on its own (leader still) or while the leader moves. Where
the leader moves, the asymmetric likelihood is weighted by how much better the follower's
motion is explained in the leader's frame than in the world frame (``follower_weight``,
0.9, chosen on 30 random demonstrations of a seed the benchmark does not use).

The per-sample posterior is ``prior * sum_K P(K | features) P(K | category) * P(hold |
category)`` normalised over the categories (the hold factor is 1 when the recording names
no objects).

Examples
--------
>>> model = EvidenceModel()
>>> model.motion_row(Category.SYM)[MOTION_CLASSES.index("coupled")]
0.79
>>> sorted(HOLD_PATTERNS)
['both-different', 'left', 'none', 'right', 'shared']
"""

from __future__ import annotations

from collections.abc import Mapping
import math
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from spatial_graph.infer.features import Features
from spatial_graph.vocabulary import Category, Hand

__all__ = [
    "CATEGORIES",
    "STATES",
    "MOTION_CLASSES",
    "HOLD_PATTERNS",
    "COUPLING_LEVEL",
    "EvidenceModel",
    "motion_probabilities",
    "hold_patterns",
    "explained",
    "frame_log_factors",
    "state_likelihoods",
    "state_posteriors",
    "collapse",
    "category_likelihoods",
    "category_posteriors",
]

#: The categories in the order of every posterior array's columns.
CATEGORIES: tuple[Category, ...] = (
    Category.UNI_L,
    Category.UNI_R,
    Category.UNCOORD_BI,
    Category.LOOSELY,
    Category.ASYM_L_DOM,
    Category.ASYM_R_DOM,
    Category.SYM,
)
#: The hidden states of the segmentation: the categories, ``loosely`` once per hand whose
#: goal is relative (``(category, hand)``; ``None`` where a category has one state).
STATES: tuple[tuple[Category, Hand | None], ...] = (
    *((c, None) for c in CATEGORIES if c is not Category.LOOSELY),
    (Category.LOOSELY, Hand.LEFT),
    (Category.LOOSELY, Hand.RIGHT),
)
#: Motion classes, the columns of :func:`motion_probabilities`.
MOTION_CLASSES: tuple[str, ...] = ("still", "left", "right", "coupled", "independent")
#: Hold patterns, the values of :func:`hold_patterns`.
HOLD_PATTERNS: tuple[str, ...] = ("none", "left", "right", "shared", "both-different")
#: How tightly a category couples the hands (used to order ambiguous alternatives):
#: 0 independent, 1 loosely, 2 asymmetric, 3 symmetric.
COUPLING_LEVEL: Mapping[Category, int] = MappingProxyType(
    {
        Category.UNI_L: 0,
        Category.UNI_R: 0,
        Category.UNCOORD_BI: 0,
        Category.LOOSELY: 1,
        Category.ASYM_L_DOM: 2,
        Category.ASYM_R_DOM: 2,
        Category.SYM: 3,
    }
)


def _frozen(d: dict[Category, tuple[float, ...]]) -> Mapping[Category, tuple[float, ...]]:
    return MappingProxyType(d)


#: P(motion class | category), columns :data:`MOTION_CLASSES`.
_MOTION: dict[Category, tuple[float, ...]] = {
    Category.UNI_L: (0.15, 0.80, 0.01, 0.02, 0.02),
    Category.UNI_R: (0.15, 0.01, 0.80, 0.02, 0.02),
    Category.UNCOORD_BI: (0.10, 0.15, 0.15, 0.10, 0.50),
    Category.LOOSELY: (0.10, 0.15, 0.15, 0.10, 0.50),
    # asym_l_dom: the right hand leads (holds the reference), the left follows; the leader
    # rests (only the follower moves) or moves too (both move, coupled or not)
    Category.ASYM_L_DOM: (0.10, 0.40, 0.03, 0.12, 0.35),
    Category.ASYM_R_DOM: (0.10, 0.03, 0.40, 0.12, 0.35),
    Category.SYM: (0.15, 0.02, 0.02, 0.79, 0.02),
}
#: P(hold pattern | category), columns :data:`HOLD_PATTERNS`.
_HOLD: dict[Category, tuple[float, ...]] = {
    Category.UNI_L: (0.50, 0.45, 0.02, 0.01, 0.02),
    Category.UNI_R: (0.50, 0.02, 0.45, 0.01, 0.02),
    Category.UNCOORD_BI: (0.44, 0.22, 0.22, 0.01, 0.11),
    Category.LOOSELY: (0.44, 0.22, 0.22, 0.01, 0.11),
    Category.ASYM_L_DOM: (0.01, 0.01, 0.50, 0.01, 0.47),
    Category.ASYM_R_DOM: (0.01, 0.50, 0.01, 0.01, 0.47),
    Category.SYM: (0.05, 0.02, 0.02, 0.90, 0.01),
}
#: Prior weight per category: loosely and uncoord_bi look alike in the kinematics, so
#: loosely is only ever an alternative unless a user raises this.
_PRIOR: dict[Category, float] = {c: 1.0 for c in CATEGORIES}


@dataclass(frozen=True)
class EvidenceModel:
    """Thresholds and probability tables of the evidence model (module docstring).

    Speeds in [m/s]; ``couple_ratio`` is dimensionless (a share of the hands' mean speed
    that the coupling speed may reach and still count as coupled).
    """

    move_speed: float = 0.012
    move_width: float = 0.003
    couple_speed: float = 0.006
    couple_ratio: float = 0.25
    couple_width: float = 0.003
    #: Frame evidence (:func:`frame_log_factors`): means of :func:`explained` for an
    #: asymmetric follower, its leader and a hand on a task of its own, and their spread.
    explained_follower: float = 0.2
    explained_leader: float = -0.1
    explained_free: float = -0.25
    explained_sigma: float = 0.2
    #: Concentration of a ``loosely`` hand's approach to the other hand (0: no evidence).
    approach_kappa: float = 4.0
    #: Largest log-likelihood factor one sample's frame evidence may contribute [nats].
    llr_clip: float = 3.0
    motion: Mapping[Category, tuple[float, ...]] = field(default_factory=lambda: _frozen(_MOTION))
    hold: Mapping[Category, tuple[float, ...]] = field(default_factory=lambda: _frozen(_HOLD))
    prior: Mapping[Category, float] = field(default_factory=lambda: MappingProxyType(_PRIOR))

    def __post_init__(self) -> None:
        for name in ("move_speed", "move_width", "couple_speed", "couple_width"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive finite number [m/s], got {value!r}")
        for name in ("explained_sigma", "approach_kappa", "llr_clip"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        for name in ("explained_follower", "explained_leader", "explained_free"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and -1.0 < value < 1.0):
                raise ValueError(f"{name} must be in (-1, 1), got {value!r}")
        for table, width in ((self.motion, len(MOTION_CLASSES)), (self.hold, len(HOLD_PATTERNS))):
            for c in CATEGORIES:
                row = table.get(c)
                if row is None or len(row) != width or min(row) <= 0:
                    raise ValueError(f"table row for {c.value} must hold {width} positive numbers")

    def motion_row(self, category: Category) -> tuple[float, ...]:
        """P(motion class | ``category``), in the order of :data:`MOTION_CLASSES`."""
        return tuple(self.motion[category])


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-np.clip(x, -60.0, 60.0)))


def motion_probabilities(features: Features, model: EvidenceModel) -> np.ndarray:
    """(N, 5) probabilities of the motion classes per sample (columns :data:`MOTION_CLASSES`)."""
    s_l = features.speed[Hand.LEFT]
    s_r = features.speed[Hand.RIGHT]
    m_l = _sigmoid((s_l - model.move_speed) / model.move_width)
    m_r = _sigmoid((s_r - model.move_speed) / model.move_width)
    limit = model.couple_speed + model.couple_ratio * 0.5 * (s_l + s_r)
    c = _sigmoid((limit - features.coupling_speed) / model.couple_width)
    return np.column_stack(
        [
            (1 - m_l) * (1 - m_r),
            m_l * (1 - m_r),
            (1 - m_l) * m_r,
            m_l * m_r * c,
            m_l * m_r * (1 - c),
        ]
    )


def hold_patterns(features: Features) -> tuple[str, ...] | None:
    """The hold pattern (:data:`HOLD_PATTERNS`) per sample, ``None`` without object names."""
    if features.objects is None:
        return None
    out = []
    for a, b in zip(features.objects[Hand.LEFT], features.objects[Hand.RIGHT], strict=True):
        if a is None and b is None:
            out.append("none")
        elif b is None:
            out.append("left")
        elif a is None:
            out.append("right")
        else:
            out.append("shared" if a == b else "both-different")
    return tuple(out)


def explained(features: Features, hand: Hand) -> np.ndarray:
    """(N,) in (-1, 1): how much better ``hand``'s motion is explained in the other hand's
    frame than in the world, ``(world - in_other) / (world + in_other)`` (speeds). Near 1
    for a hand carried along by the other, about 0 for one as fast in both frames, negative
    for one that moves on its own while the other moves too."""
    world = features.speed[hand]
    other = features.speed_in_other[hand]
    return (world - other) / (world + other + 1e-3)


def _gauss_llr(x: np.ndarray, mean: float, reference: float, sigma: float) -> np.ndarray:
    """log N(x; mean, sigma) - log N(x; reference, sigma)."""
    return ((x - reference) ** 2 - (x - mean) ** 2) / (2.0 * sigma * sigma)


def frame_log_factors(features: Features, model: EvidenceModel) -> np.ndarray:
    """(N, 8) log-likelihood factors per sample (columns :data:`STATES`) from the frame
    evidence, relative to two hands on tasks of their own (``uncoord_bi``: factor 0).

    * Asymmetric (follower ``f``, leader ``l``), where both hands move independently:
      ``explained(f)`` and ``explained(l)`` are Gaussian around ``explained_follower`` and
      ``explained_leader`` instead of ``explained_free``: the follower is carried along by
      its leader's motion and adds its own, the leader moves on its own.
    * ``loosely`` with relative hand ``h``, where both hands move: ``h`` heads for the other
      hand, its approach density ``kappa e^(kappa a) / (2 sinh kappa)`` on [-1, 1] against
      the uniform density of a hand on a task of its own.

    Each factor is weighted by the probability that its condition holds and clipped to
    ``+-llr_clip`` nats, so no single window decides a segment.
    """
    motion = motion_probabilities(features, model)
    both = motion[:, 3] + motion[:, 4]
    independent = motion[:, 4]
    clip = model.llr_clip
    out = np.zeros((len(features.t), len(STATES)))
    e = {h: explained(features, h) for h in (Hand.LEFT, Hand.RIGHT)}
    sigma, free = model.explained_sigma, model.explained_free
    for c, follower in ((Category.ASYM_L_DOM, Hand.LEFT), (Category.ASYM_R_DOM, Hand.RIGHT)):
        llr = _gauss_llr(e[follower], model.explained_follower, free, sigma) + _gauss_llr(
            e[follower.other], model.explained_leader, free, sigma
        )
        out[:, STATES.index((c, None))] = independent * np.clip(llr, -clip, clip)
    kappa = model.approach_kappa
    norm = math.log(kappa / math.sinh(kappa))
    for h in (Hand.LEFT, Hand.RIGHT):
        llr = norm + kappa * features.approach[h]
        out[:, STATES.index((Category.LOOSELY, h))] = both * np.clip(llr, -clip, clip)
    return out


def state_likelihoods(features: Features, model: EvidenceModel) -> np.ndarray:
    """(N, 8) unnormalised likelihoods per sample, columns :data:`STATES`."""
    motion = motion_probabilities(features, model)
    table = np.array([model.motion[c] for c, _ in STATES])  # (8, 5)
    like = (motion @ table.T) * np.exp(frame_log_factors(features, model))
    patterns = hold_patterns(features)
    if patterns is not None:
        hold = np.array([model.hold[c] for c, _ in STATES])  # (8, 5)
        index = np.array([HOLD_PATTERNS.index(p) for p in patterns])
        like *= hold[:, index].T
    return like


def state_posteriors(features: Features, model: EvidenceModel) -> np.ndarray:
    """(N, 8) per-sample posteriors over :data:`STATES` (rows sum to 1); a category's
    prior is shared equally by its states."""
    share = {c: sum(1 for s, _ in STATES if s is c) for c in CATEGORIES}
    prior = np.array([model.prior[c] / share[c] for c, _ in STATES])
    post = state_likelihoods(features, model) * prior
    return post / post.sum(axis=1, keepdims=True)


def collapse(state_values: np.ndarray) -> np.ndarray:
    """(N, 7) per-category sums of (N, 8) per-state values (columns :data:`CATEGORIES`)."""
    out = np.zeros((len(state_values), len(CATEGORIES)))
    for j, (c, _) in enumerate(STATES):
        out[:, CATEGORIES.index(c)] += state_values[:, j]
    return out


def category_likelihoods(features: Features, model: EvidenceModel) -> np.ndarray:
    """(N, 7) unnormalised likelihoods per sample, columns :data:`CATEGORIES` (a category
    with several states: their mean)."""
    share = np.array([sum(1 for s, _ in STATES if s is c) for c in CATEGORIES], dtype=float)
    return collapse(state_likelihoods(features, model)) / share


def category_posteriors(features: Features, model: EvidenceModel) -> np.ndarray:
    """(N, 7) per-sample posteriors (rows sum to 1), columns :data:`CATEGORIES`."""
    return collapse(state_posteriors(features, model))
