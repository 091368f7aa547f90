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
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from spatial_graph.infer.features import Features
from spatial_graph.vocabulary import Category, Hand

__all__ = [
    "CATEGORIES",
    "MOTION_CLASSES",
    "HOLD_PATTERNS",
    "COUPLING_LEVEL",
    "EvidenceModel",
    "motion_probabilities",
    "hold_patterns",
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
_PRIOR: dict[Category, float] = {c: (0.4 if c is Category.LOOSELY else 1.0) for c in CATEGORIES}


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
    #: Weight of the "explained in the leader's frame" factor for asymmetric categories,
    #: in [0, 1] (0: ignore it); applied where the leader moves.
    follower_weight: float = 0.9
    motion: Mapping[Category, tuple[float, ...]] = field(default_factory=lambda: _frozen(_MOTION))
    hold: Mapping[Category, tuple[float, ...]] = field(default_factory=lambda: _frozen(_HOLD))
    prior: Mapping[Category, float] = field(default_factory=lambda: MappingProxyType(_PRIOR))

    def __post_init__(self) -> None:
        for name in ("move_speed", "move_width", "couple_speed", "couple_width"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive finite number [m/s], got {value!r}")
        if not 0.0 <= self.follower_weight <= 1.0:
            raise ValueError(f"follower_weight must be in [0, 1], got {self.follower_weight!r}")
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


def _follower_factor(
    features: Features, follower: Hand, weight: float, model: EvidenceModel
) -> np.ndarray:
    """In [1 - weight, 1]: how well the follower's motion is explained in the leader's
    frame, where the leader moves (1 where it rests: its frame is then the world's).

    ``explained = (world - in_leader) / (world + in_leader)`` is near 1 for a hand carried
    along by the other, 0 for a hand as fast in both frames and negative for one that moves
    against the other; the factor is ``1 - weight * P(leader moves) * (1 - explained) / 2``.
    """
    world = features.speed[follower]
    other = features.speed_in_other[follower]
    explained = (world - other) / (world + other + 1e-3)  # in (-1, 1)
    leader_speed = features.speed[follower.other]
    moving = _sigmoid((leader_speed - model.move_speed) / model.move_width)
    return 1.0 - weight * moving * 0.5 * (1.0 - explained)


def category_likelihoods(features: Features, model: EvidenceModel) -> np.ndarray:
    """(N, 7) unnormalised likelihoods per sample, columns :data:`CATEGORIES`."""
    motion = motion_probabilities(features, model)
    table = np.array([model.motion[c] for c in CATEGORIES])  # (7, 5)
    like = motion @ table.T
    follower = {Category.ASYM_L_DOM: Hand.LEFT, Category.ASYM_R_DOM: Hand.RIGHT}
    for c, hand in follower.items():
        j = CATEGORIES.index(c)
        like[:, j] *= _follower_factor(features, hand, model.follower_weight, model)
    patterns = hold_patterns(features)
    if patterns is not None:
        hold = np.array([model.hold[c] for c in CATEGORIES])  # (7, 5)
        index = np.array([HOLD_PATTERNS.index(p) for p in patterns])
        like *= hold[:, index].T
    return like


def category_posteriors(features: Features, model: EvidenceModel) -> np.ndarray:
    """(N, 7) per-sample posteriors (rows sum to 1), columns :data:`CATEGORIES`."""
    prior = np.array([model.prior[c] for c in CATEGORIES])
    post = category_likelihoods(features, model) * prior
    return post / post.sum(axis=1, keepdims=True)
