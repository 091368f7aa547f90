"""The evidence model: from features to per-sample posteriors over hidden states.

The kinematics of a sample fall into five **motion classes** (:data:`MOTION_CLASSES`):
both hands still, only the left moving, only the right moving, both moving as one
(coupled: the relative pose does not change) and both moving independently. Their
probabilities come from soft thresholds on the features:
``P(moving_h) = sigmoid((speed_h - move_speed) / move_width)`` and ``P(coupled) =
sigmoid((drift_speed + drift_ratio * mean_speed - drift) / couple_width)``, with the
relative pose's drift over two windows (:func:`~spatial_graph.infer.features.relative_drift`;
``coupling_test="speed"`` uses the coupling speed with ``couple_speed`` and
``couple_ratio`` instead, ``"both"`` the product of the two).

What the hands **hold** falls into five patterns (:data:`HOLD_PATTERNS`): nothing, the left
only, the right only, one object in both hands (shared) and two different objects.

The segmentation runs over ten hidden **states** (:data:`STATES`): each category, with
``loosely`` split by the hand whose goal is relative and each asymmetric category split
into "leader still" and "leader moves". A naive-Bayes model says what each looks like:

* ``motion`` (per state) and ``hold`` (per category) tables of :class:`EvidenceModel`:
  ``uni_l`` moves the left hand alone and the right holds nothing; ``sym`` moves both hands
  as one, holding one object; an asymmetric leader holds the reference object while its
  follower acts;
* **frame evidence** (:func:`frame_log_factors`), where both hands move: an asymmetric
  follower is carried along by its leader (:func:`explained` high), a ``loosely`` hand
  heads for the other hand (the *approach* feature near 1), a hand on a task of its own
  does neither;
* where the hands **end** a segment (:func:`exit_rewards`): a ``loosely`` goal is next to
  the other hand, two tasks of their own end apart. This one is a property of a whole
  segment, so the Viterbi pass counts it once, when a segment ends.

The per-sample posterior of a state is ``prior * sum_K P(K | features) P(K | state) *
exp(frame factor) * P(hold | category)`` normalised over the states (the hold factor is 1
when the recording names no objects); a category's posterior is the sum over its states.
The numbers were set on demonstrations from seeds the benchmark does not use.

Examples
--------
>>> model = EvidenceModel()
>>> model.motion_row(Category.SYM)[MOTION_CLASSES.index("coupled")]
0.748
>>> sorted(HOLD_PATTERNS)
['both-different', 'left', 'none', 'right', 'shared']
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from spatial_graph.errors import ConfigurationError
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
    "gap_log_odds",
    "end_gap",
    "exit_rewards",
    "state_likelihoods",
    "state_posteriors",
    "collapse",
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
#: The hidden states of the segmentation, ``(category, variant)``: ``loosely`` once per
#: hand whose goal is relative (``"left"``, ``"right"``), each asymmetric category once with
#: its leader still and once with it moving, the others once (variant ``""``).
STATES: tuple[tuple[Category, str], ...] = (
    (Category.UNI_L, ""),
    (Category.UNI_R, ""),
    (Category.UNCOORD_BI, ""),
    (Category.LOOSELY, "left"),
    (Category.LOOSELY, "right"),
    (Category.ASYM_L_DOM, "leader-still"),
    (Category.ASYM_L_DOM, "leader-moves"),
    (Category.ASYM_R_DOM, "leader-still"),
    (Category.ASYM_R_DOM, "leader-moves"),
    (Category.SYM, ""),
)


def state_name(state: tuple[Category, str]) -> str:
    """``"uni_l"``, ``"loosely/left"``, ``"asym_l_dom/leader-still"``: the keys of
    :attr:`EvidenceModel.motion`."""
    category, variant = state
    return f"{category.value}/{variant}" if variant else category.value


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


def _frozen(d: dict) -> Mapping:  # type: ignore[type-arg]
    return MappingProxyType(d)


#: P(motion class | state), columns :data:`MOTION_CLASSES`, keys :func:`state_name`:
#: estimated from demonstrations of seeds the benchmark does not use (the mean motion
#: probabilities over each state's frames, averaged with the left-right mirror image).
#: ``asym_l_dom``: the right hand leads (holds the reference) and the left follows, while
#: the leader rests (the follower moves alone) or moves too (both move).
_MOTION: dict[str, tuple[float, ...]] = {
    "uni_l": (0.099, 0.802, 0.01, 0.01, 0.079),
    "uni_r": (0.099, 0.01, 0.802, 0.01, 0.079),
    "uncoord_bi": (0.07, 0.045, 0.045, 0.01, 0.83),
    "loosely/left": (0.045, 0.149, 0.025, 0.01, 0.771),
    "loosely/right": (0.045, 0.025, 0.149, 0.01, 0.771),
    "asym_l_dom/leader-still": (0.144, 0.747, 0.02, 0.01, 0.079),
    "asym_l_dom/leader-moves": (0.075, 0.101, 0.02, 0.035, 0.769),
    "asym_r_dom/leader-still": (0.144, 0.02, 0.747, 0.01, 0.079),
    "asym_r_dom/leader-moves": (0.075, 0.02, 0.101, 0.035, 0.769),
    "sym": (0.071, 0.04, 0.04, 0.748, 0.101),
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
#: Prior weight per category (shared equally by its states).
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
    #: The drift test of coupling (:func:`motion_probabilities`): the relative pose drifts
    #: slower than ``drift_speed + drift_ratio * mean speed`` [m/s] (soft, ``couple_width``).
    drift_speed: float = 0.008
    drift_ratio: float = 0.1
    #: Which test of coupling counts: ``"drift"`` (the relative pose's drift over two
    #: windows, the default: about a third of the coupling speed's noise), ``"speed"`` (the
    #: coupling speed, as before) or ``"both"`` (coupled when both pass).
    coupling_test: str = "drift"
    #: Frame evidence (:func:`frame_log_factors`): means of :func:`explained` for an
    #: asymmetric follower, its leader and a hand on a task of its own, and their spread.
    explained_follower: float = 0.2
    explained_leader: float = -0.1
    explained_free: float = -0.25
    explained_sigma: float = 0.2
    #: Concentration of a ``loosely`` hand's approach to the other hand (> 0).
    approach_kappa: float = 4.0
    #: Where the hands end a segment [m] (:func:`gap_log_odds`): a ``loosely`` goal next to
    #: the other hand against two tasks of their own (``uncoord_bi``); log-normal spread.
    near_gap_m: float = 0.12
    apart_gap_m: float = 0.40
    gap_log_sigma: float = 0.4
    #: Largest weight [nats] the end gap may have.
    gap_clip: float = 6.0
    #: Largest log-likelihood factor one sample's frame evidence may contribute [nats].
    llr_clip: float = 3.0
    motion: Mapping[str, tuple[float, ...]] = field(default_factory=lambda: _frozen(_MOTION))
    hold: Mapping[Category, tuple[float, ...]] = field(default_factory=lambda: _frozen(_HOLD))
    prior: Mapping[Category, float] = field(default_factory=lambda: MappingProxyType(_PRIOR))

    def __post_init__(self) -> None:
        positive = {
            "move_speed": " [m/s]",
            "move_width": " [m/s]",
            "couple_speed": " [m/s]",
            "couple_width": " [m/s]",
            "drift_speed": " [m/s]",
            "explained_sigma": "",
            "approach_kappa": "",
            "llr_clip": " [nats]",
            "near_gap_m": " [m]",
            "apart_gap_m": " [m]",
            "gap_log_sigma": "",
            "gap_clip": " [nats]",
        }
        for name, unit in positive.items():
            value = getattr(self, name)
            if not (isinstance(value, int | float) and np.isfinite(value) and value > 0):
                raise ConfigurationError(
                    f"{name} must be a positive finite number{unit}, got {value!r}"
                )
        if self.coupling_test not in ("drift", "speed", "both"):
            raise ConfigurationError(
                f"coupling_test must be drift, speed or both, got {self.coupling_test!r}"
            )
        if not (isinstance(self.drift_ratio, int | float) and 0 <= self.drift_ratio < 1):
            raise ConfigurationError(f"drift_ratio must be in [0, 1), got {self.drift_ratio!r}")
        for name in ("explained_follower", "explained_leader", "explained_free"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and -1.0 < value < 1.0):
                raise ConfigurationError(f"{name} must be in (-1, 1), got {value!r}")
        rows = [("motion", state_name(st), self.motion.get(state_name(st))) for st in STATES]
        rows += [("hold", c.value, self.hold.get(c)) for c in CATEGORIES]
        for table, name, row in rows:
            width = len(MOTION_CLASSES) if table == "motion" else len(HOLD_PATTERNS)
            if row is None or len(row) != width or min(row) <= 0:
                raise ConfigurationError(
                    f"{table} row for {name} must hold {width} positive numbers"
                )

    def motion_row(self, state: tuple[Category, str] | Category) -> tuple[float, ...]:
        """P(motion class | ``state``) (a category with one state may be given as itself),
        in the order of :data:`MOTION_CLASSES`."""
        if isinstance(state, Category):
            state = (state, "")
        return tuple(self.motion[state_name(state)])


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
    if features.drift is not None and model.coupling_test != "speed":
        drift_limit = model.drift_speed + model.drift_ratio * 0.5 * (s_l + s_r)
        d = _sigmoid((drift_limit - features.drift) / model.couple_width)
        c = d if model.coupling_test == "drift" else c * d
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


def frame_log_factors(
    features: Features, model: EvidenceModel, motion: np.ndarray | None = None
) -> np.ndarray:
    """(N, 10) log-likelihood factors per sample (columns :data:`STATES`) from the frame
    evidence, relative to two hands on tasks of their own (``uncoord_bi``: factor 0).

    * Asymmetric (follower ``f``, leader ``l``), where both hands move independently:
      ``explained(f)`` and ``explained(l)`` are Gaussian around ``explained_follower`` and
      ``explained_leader`` instead of ``explained_free``: the follower is carried along by
      its leader's motion and adds its own, the leader moves on its own.
    * ``loosely`` with relative hand ``h``, where ``h`` moves: it heads for the other hand,
      its approach density ``kappa e^(kappa a) / (2 sinh kappa)`` on [-1, 1] against the
      uniform density of a hand on a task of its own.

    Each factor is weighted by the probability that its condition holds and clipped to
    ``+-llr_clip`` nats, so no single window decides a segment. ``motion``: the
    :func:`motion_probabilities` when the caller has them already.
    """
    if motion is None:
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
        for variant in ("leader-still", "leader-moves"):
            out[:, STATES.index((c, variant))] = independent * np.clip(llr, -clip, clip)
    kappa = model.approach_kappa
    norm = math.log(kappa / math.sinh(kappa))
    for h in (Hand.LEFT, Hand.RIGHT):
        llr = norm + kappa * features.approach[h]
        moving = motion[:, 1 if h is Hand.LEFT else 2] + both
        out[:, STATES.index((Category.LOOSELY, h.value))] = moving * np.clip(llr, -clip, clip)
    return out


def gap_log_odds(gap_m: np.ndarray | float, model: EvidenceModel) -> np.ndarray:
    """log p(gap | loosely) - log p(gap | uncoord_bi) for the hands' distance at the end of
    a segment [m], clipped to ``+-gap_clip``: log-normal around ``near_gap_m`` (a goal next
    to the other hand) against log-normal around ``apart_gap_m`` (two tasks of their own),
    both of spread ``gap_log_sigma``.

    >>> float(gap_log_odds(0.12, EvidenceModel())) > 0 > float(gap_log_odds(0.4, EvidenceModel()))
    True
    """
    x = np.log(np.maximum(np.asarray(gap_m, dtype=float), 1e-3))
    near, apart = math.log(model.near_gap_m), math.log(model.apart_gap_m)
    odds = ((x - apart) ** 2 - (x - near) ** 2) / (2.0 * model.gap_log_sigma**2)
    return np.clip(odds, -model.gap_clip, model.gap_clip)


def end_gap(features: Features) -> np.ndarray:
    """(N,) the distance between the hands [m] (smoothed), for a segment that ends there."""
    return np.linalg.norm(features.relative_position, axis=1)


def exit_rewards(features: Features, model: EvidenceModel) -> np.ndarray:
    """(N, 10) log-likelihood terms [nats] a segment of each state (:data:`STATES`) earns
    when it ends at a sample: a ``loosely`` segment that ends with the hands apart, and an
    ``uncoord_bi`` segment that ends with them next to each other, lose
    :func:`gap_log_odds`; every other state earns 0. Never positive, so no segment is cut
    just to earn it."""
    odds = gap_log_odds(end_gap(features), model)
    out = np.zeros((len(features.t), len(STATES)))
    for j, (c, _) in enumerate(STATES):
        if c is Category.LOOSELY:
            out[:, j] = np.minimum(odds, 0.0)
        elif c is Category.UNCOORD_BI:
            out[:, j] = np.minimum(-odds, 0.0)
    return out


def state_likelihoods(features: Features, model: EvidenceModel) -> np.ndarray:
    """(N, 10) unnormalised likelihoods per sample, columns :data:`STATES`."""
    motion = motion_probabilities(features, model)
    table = np.array([model.motion[state_name(st)] for st in STATES])  # (10, 5)
    like = (motion @ table.T) * np.exp(frame_log_factors(features, model, motion))
    patterns = hold_patterns(features)
    if patterns is not None:
        hold = np.array([model.hold[c] for c, _ in STATES])  # (10, 5)
        index = np.array([HOLD_PATTERNS.index(p) for p in patterns])
        like *= hold[:, index].T
    return like


def state_posteriors(features: Features, model: EvidenceModel) -> np.ndarray:
    """(N, 10) per-sample posteriors over :data:`STATES` (rows sum to 1); a category's
    prior is shared equally by its states."""
    share = {c: sum(1 for s, _ in STATES if s is c) for c in CATEGORIES}
    prior = np.array([model.prior[c] / share[c] for c, _ in STATES])
    post = state_likelihoods(features, model) * prior
    return post / post.sum(axis=1, keepdims=True)


def collapse(state_values: np.ndarray) -> np.ndarray:
    """(N, 7) per-category sums of (N, 10) per-state values (columns :data:`CATEGORIES`)."""
    out = np.zeros((len(state_values), len(CATEGORIES)))
    for j, (c, _) in enumerate(STATES):
        out[:, CATEGORIES.index(c)] += state_values[:, j]
    return out


def category_posteriors(features: Features, model: EvidenceModel) -> np.ndarray:
    """(N, 7) per-sample posteriors (rows sum to 1), columns :data:`CATEGORIES`."""
    return collapse(state_posteriors(features, model))
