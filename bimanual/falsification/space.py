"""The pushes a falsification searches, as points of the unit box ``[0, 1]^d``.

A point ``x`` of the box is one push on a wrist (:class:`sim.perturbation.Perturbation`),
read coordinate by coordinate:

* the hand, only when both hands may be pushed: ``x < 0.5`` the left wrist, else the right;
* the duration ``d = w_min + x * (w_max - w_min)``, with the window bounds clipped to the
  task's nominal duration ``T`` (``w_max <= T``, ``w_min <= w_max``);
* the start ``t0 = x * (T - d)``, so the push ``[t0, t0 + d)`` lies inside ``[0, T]``;
* the force, three coordinates: ``v = 2x - 1`` in the cube ``[-1, 1]^3``, the direction
  ``v / |v|`` and the magnitude ``force_max * max|v_i|`` (no force at the centre). Each
  cube shell of half-width ``r`` maps onto the sphere of radius ``r * force_max``, so the
  cube maps onto the whole ball ``|f| <= force_max``, its faces onto the sphere.

Examples
--------
>>> space = PushSpace(duration=4.0, force_max=100.0)
>>> space.dim
6
>>> p = space.push([0.9, 0.5, 0.25, 1.0, 0.5, 0.5])
>>> p.hand.value, p.t0, round(p.t1, 9), p.force
('right', 0.725, 1.825, (100.0, 0.0, 0.0))
>>> PushSpace(duration=4.0, force_max=50.0, hands=("left",)).push([0, 0, 0.5, 0.5, 0]).force
(0.0, 0.0, -50.0)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from sim.perturbation import Perturbation
from spatial_graph.errors import ConfigurationError
from spatial_graph.vocabulary import Hand

__all__ = ["DEFAULT_WINDOW", "PushSpace"]

#: The default bounds [s] of a push's duration.
DEFAULT_WINDOW: tuple[float, float] = (0.2, 2.0)


@dataclass(frozen=True)
class PushSpace:
    """Pushes of at most ``force_max`` [N] on the wrists named by ``hands`` (``left``,
    ``right`` or both), lasting ``window`` [s] (min, max) and inside ``[0, duration]``
    [s], the task's nominal duration (module docs)."""

    duration: float
    force_max: float
    hands: tuple[str, ...] = ("left", "right")
    window: tuple[float, float] = DEFAULT_WINDOW

    def __post_init__(self) -> None:
        hands = tuple(
            dict.fromkeys(Hand(h).value if isinstance(h, Hand) else h for h in self.hands)
        )
        if not hands or any(h not in ("left", "right") for h in hands):
            raise ConfigurationError(
                f"hands must be 'left', 'right' or both, got {list(self.hands)!r}"
            )
        object.__setattr__(self, "hands", tuple(h for h in ("left", "right") if h in hands))
        duration, force_max = float(self.duration), float(self.force_max)
        if not (math.isfinite(duration) and duration > 0):
            raise ConfigurationError(f"the task's duration must be > 0 s, got {self.duration!r}")
        if not (math.isfinite(force_max) and force_max > 0):
            raise ConfigurationError(f"the maximum force must be > 0 N, got {self.force_max!r}")
        try:
            lo, hi = (float(w) for w in self.window)
        except (TypeError, ValueError):
            raise ConfigurationError(f"window is (min, max) seconds, got {self.window!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi):
            raise ConfigurationError(
                f"the push window needs 0 < min <= max (finite seconds), got [{lo}, {hi}]"
            )
        object.__setattr__(self, "duration", duration)
        object.__setattr__(self, "force_max", force_max)
        object.__setattr__(self, "window", (lo, hi))

    @property
    def both_hands(self) -> bool:
        """Whether the first coordinate picks the hand."""
        return len(self.hands) == 2

    @property
    def dim(self) -> int:
        """The dimension of the box: hand (with both hands), duration, start, force."""
        return 5 + self.both_hands

    @property
    def durations(self) -> tuple[float, float]:
        """The bounds [s] of a push's duration, clipped to the task's duration."""
        hi = min(self.window[1], self.duration)
        return min(self.window[0], hi), hi

    def push(self, x: Sequence[float]) -> Perturbation:
        """The push at the point ``x`` of the box (each coordinate clipped to [0, 1])."""
        u = [min(1.0, max(0.0, float(v))) for v in x]
        if len(u) != self.dim:
            raise ConfigurationError(
                f"a point of this box has {self.dim} coordinates, got {len(u)}"
            )
        if self.both_hands:
            hand, u = ("left" if u[0] < 0.5 else "right"), u[1:]
        else:
            hand = self.hands[0]
        lo, hi = self.durations
        d = lo + u[0] * (hi - lo)
        t0 = u[1] * (self.duration - d)
        return Perturbation(hand, t0, t0 + d, self.force(u[2:]))

    def force(self, x: Sequence[float]) -> tuple[float, float, float]:
        """The force [N] at the point ``x`` of the unit cube (module docs)."""
        v = [2.0 * float(c) - 1.0 for c in x]
        norm = math.sqrt(sum(c * c for c in v))
        if norm == 0.0:
            return (0.0, 0.0, 0.0)
        scale = self.force_max * max(abs(c) for c in v) / norm
        f = [c * scale for c in v]
        return (f[0], f[1], f[2])
