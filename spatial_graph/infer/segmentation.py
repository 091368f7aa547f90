"""Cutting the per-sample posteriors into segments that do not flicker.

A Viterbi pass over the categories finds the labelling that maximises the summed
log-posterior minus ``switch_penalty`` per change of category (a hidden Markov model whose
self-transition is free and every switch costs the same). Samples inside one feature window
see nearly the same data, so each sample's log-posterior is weighted by ``dt / window_s``:
the penalty is then in units of "windows of evidence", independent of the sampling rate.

Every change of what a hand holds (an object column) is a boundary: the recording is cut
into hold blocks first, and each block is labelled on its own. Within a block, segments
shorter than ``min_segment_s`` are merged into the neighbour whose category explains them
better, and each boundary is moved to the slowest sample (both hands' speeds summed)
within ``snap_reach`` windows, since hands come (nearly) to rest between two phases of a
task.

Examples
--------
>>> import numpy as np
>>> logp = np.log(np.array([[0.9, 0.1]] * 5 + [[0.2, 0.8]] * 5))
>>> viterbi(logp, np.ones(10), switch_penalty=1.0).tolist()
[0, 0, 0, 0, 0, 1, 1, 1, 1, 1]
>>> viterbi(logp, np.ones(10), switch_penalty=20.0).tolist()
[0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spatial_graph.errors import ConfigurationError
from spatial_graph.infer.features import Features
from spatial_graph.vocabulary import Hand

__all__ = [
    "SegmentationParams",
    "viterbi",
    "runs",
    "merge_short",
    "snap_boundaries",
    "hold_blocks",
    "segment",
]


@dataclass(frozen=True)
class SegmentationParams:
    """``switch_penalty`` [nats of window-weighted evidence] per change of state (a change
    of what a hand holds is always a boundary, free); ``min_segment_s`` [s] the shortest
    segment kept (within one hold block: a short block stays a segment); ``snap`` whether
    boundaries move to the slowest sample within ``snap_reach`` feature windows."""

    switch_penalty: float = 3.0
    min_segment_s: float = 0.5
    snap: bool = True
    snap_reach: float = 0.75

    def __post_init__(self) -> None:
        for name in ("switch_penalty", "min_segment_s", "snap_reach"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ConfigurationError(f"{name} must be a finite number >= 0, got {value!r}")


def viterbi(
    log_post: np.ndarray,
    weights: np.ndarray,
    switch_penalty: float | np.ndarray,
    exit_reward: np.ndarray | None = None,
) -> np.ndarray:
    """The state per sample (N,) maximising ``sum_t weights[t] * log_post[t, s_t]`` minus
    ``switch_penalty`` per change of state (a number, or (N,) the cost of changing state
    at each sample), plus ``exit_reward[i, s]`` (N, K) for each run of state ``s`` whose
    last sample is ``i``; ``log_post`` is (N, K)."""
    n, k = log_post.shape
    penalty = np.broadcast_to(np.asarray(switch_penalty, dtype=float), (n,))
    reward = np.zeros((n, k)) if exit_reward is None else exit_reward
    score = weights[0] * log_post[0].copy()
    back = np.zeros((n, k), dtype=np.int64)
    for i in range(1, n):
        leaving = score + reward[i - 1]
        best = int(np.argmax(leaving))
        switched = leaving[best] - penalty[i]
        stay = score >= switched
        back[i] = np.where(stay, np.arange(k), best)
        score = np.where(stay, score, switched) + weights[i] * log_post[i]
    states = np.empty(n, dtype=np.int64)
    states[-1] = int(np.argmax(score + reward[-1]))
    for i in range(n - 1, 0, -1):
        states[i - 1] = back[i, states[i]]
    return states


def runs(states: np.ndarray) -> list[tuple[int, int, int]]:
    """Maximal runs ``(start, stop, state)`` (sample indices, stop exclusive).

    >>> runs(np.array([0, 0, 2, 2, 2, 1]))
    [(0, 2, 0), (2, 5, 2), (5, 6, 1)]
    """
    change = np.flatnonzero(np.diff(states)) + 1
    starts = [0, *change.tolist()]
    stops = [*change.tolist(), len(states)]
    return [(a, b, int(states[a])) for a, b in zip(starts, stops, strict=True)]


def merge_short(
    pieces: list[tuple[int, int, int]],
    t: np.ndarray,
    score: np.ndarray,
    min_segment_s: float,
) -> list[tuple[int, int, int]]:
    """Merge runs shorter than ``min_segment_s`` [s] into a neighbour, shortest first.

    ``score`` (N, K) is the weighted log-posterior; a short run joins the neighbour whose
    state scores higher over the run's samples. Adjacent runs of one state are fused.
    """

    def length(p: tuple[int, int, int]) -> float:
        a, b, _ = p
        end = t[b] if b < len(t) else t[-1]
        return float(end - t[a])

    pieces = list(pieces)
    while len(pieces) > 1:
        lengths = [length(p) for p in pieces]
        i = int(np.argmin(lengths))
        if lengths[i] >= min_segment_s:
            break
        a, b, _ = pieces[i]
        options = [j for j in (i - 1, i + 1) if 0 <= j < len(pieces)]
        j = max(options, key=lambda j: float(score[a:b, pieces[j][2]].sum()))
        state = pieces[j][2]
        pieces[i] = (a, b, state)
        fused: list[tuple[int, int, int]] = []
        for p in pieces:
            if fused and fused[-1][2] == p[2]:
                fused[-1] = (fused[-1][0], p[1], p[2])
            else:
                fused.append(p)
        pieces = fused
    return pieces


def _hold_changes(features: Features) -> np.ndarray:
    """Sample indices i where what a hand holds differs from sample i - 1."""
    if features.objects is None:
        return np.zeros(0, dtype=np.int64)
    changed = np.zeros(len(features.t), dtype=bool)
    for hand in (Hand.LEFT, Hand.RIGHT):
        names = features.objects[hand]
        changed[1:] |= np.array([names[i] != names[i - 1] for i in range(1, len(names))])
    return np.flatnonzero(changed)


def snap_boundaries(
    pieces: list[tuple[int, int, int]], features: Features, reach: float = 0.75
) -> list[int]:
    """Boundary sample indices (the first sample of every segment but the first), each
    moved to a hold change within ``reach`` windows, else the slowest sample there; kept
    strictly increasing."""
    t = features.t
    total = features.speed[Hand.LEFT] + features.speed[Hand.RIGHT]
    holds = _hold_changes(features)
    half = reach * features.window_s
    out: list[int] = []
    for k in range(1, len(pieces)):
        i = pieces[k][0]
        lo = int(np.searchsorted(t, t[i] - half, side="left"))
        hi = int(np.searchsorted(t, t[i] + half, side="right"))
        lo = max(lo, pieces[k - 1][0] + 1, (out[-1] + 1) if out else 1)
        hi = min(hi, pieces[k][1], len(t) - 1)
        if hi <= lo:
            out.append(max(i, (out[-1] + 1) if out else 1))
            continue
        near = holds[(holds >= lo) & (holds < hi)]
        if len(near):
            j = int(near[np.argmin(np.abs(near - i))])
        else:
            j = lo + int(np.argmin(total[lo:hi]))
        out.append(j)
    return out


def hold_blocks(features: Features) -> list[tuple[int, int]]:
    """Sample spans ``(start, stop)`` (stop exclusive) in which neither hand's object
    changes: every change of an object column is a segment boundary. One span without
    object columns. A change at the very last sample is left out (a segment needs a
    duration), so the last span is never a single sample."""
    n = len(features.t)
    cuts = [int(i) for i in _hold_changes(features) if 0 < i < n - 1]
    starts = [0, *cuts]
    stops = [*cuts, n]
    return list(zip(starts, stops, strict=True))


def _segment_block(
    features: Features,
    log_post: np.ndarray,
    params: SegmentationParams,
    exit_reward: np.ndarray | None,
    lo: int,
    hi: int,
) -> list[tuple[int, int, int]]:
    """Segments of samples ``lo:hi`` (one hold block), indices of the whole recording."""
    weights = features.dt[lo:hi] / features.window_s
    reward = None if exit_reward is None else exit_reward[lo:hi]
    states = viterbi(log_post[lo:hi], weights, params.switch_penalty, reward)
    score = weights[:, None] * log_post[lo:hi]
    t = features.t[lo : hi + 1] if hi < len(features.t) else features.t[lo:hi]
    pieces = merge_short(runs(states), t, score, params.min_segment_s)
    pieces = [(a + lo, b + lo, s) for a, b, s in pieces]
    if not params.snap or len(pieces) == 1:
        return pieces
    cuts = snap_boundaries(pieces, features, params.snap_reach)
    starts = [lo, *cuts]
    stops = [*cuts, hi]
    return [(a, b, p[2]) for a, b, p in zip(starts, stops, pieces, strict=True)]


def segment(
    features: Features,
    log_post: np.ndarray,
    params: SegmentationParams,
    exit_reward: np.ndarray | None = None,
) -> list[tuple[int, int, int]]:
    """Segments ``(start, stop, state)`` (sample indices, stop exclusive) of the posteriors;
    ``exit_reward`` as in :func:`viterbi`. Every change of what a hand holds is a boundary
    (:func:`hold_blocks`): each block is segmented on its own, so a grasp or a release is
    never moved or merged away."""
    out: list[tuple[int, int, int]] = []
    for lo, hi in hold_blocks(features):
        out.extend(_segment_block(features, log_post, params, exit_reward, lo, hi))
    return out
