"""Structured guards of the category nets, built by the toolkit (never parsed from strings).

A guard is a conjunction of atoms over the environment of one control step: each hand's
translational error ``e_h`` [m] against its target of the last step and its phase
``phi_h`` in [0, 1]. Nothing a user writes reaches ``eval``: thresholds are numbers taken
from the validated task.

Examples
--------
>>> g = error_above(Hand.LEFT, 0.03)
>>> g.holds({Hand.LEFT: 0.05, Hand.RIGHT: 0.0}, {Hand.LEFT: 0.2, Hand.RIGHT: 0.2})
True
>>> str(g)
'e_L > 0.03'
>>> str(TRUE)
'true'
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from enum import Enum

from spatial_graph.vocabulary import Hand

__all__ = [
    "Quantity",
    "Comparison",
    "Atom",
    "Guard",
    "TRUE",
    "error_above",
    "error_below",
    "phase_complete",
    "error_exceeds",
    "conjunction",
]


class Quantity(str, Enum):
    """What an atom reads from the environment."""

    ERROR = "e"
    PHASE = "phi"


class Comparison(str, Enum):
    """Comparison of an atom; ``>=`` is used for ``phi_h = 1`` (phases are clipped at 1)."""

    GT = ">"
    LT = "<"
    GE = ">="


@dataclass(frozen=True)
class Atom:
    """``quantity_hand  op  (other_quantity_of(other) if other else 0) + offset``.

    With ``other`` set the right-hand side is ``e_other + offset`` (used by the leader
    switch: ``e_R > e_L + margin``); otherwise it is the constant ``offset``.
    """

    quantity: Quantity
    hand: Hand
    op: Comparison
    offset: float
    other: Hand | None = None

    def holds(self, errors: Mapping[Hand, float], phases: Mapping[Hand, float]) -> bool:
        """Whether the atom holds for per-hand errors [m] and phases."""
        source = errors if self.quantity is Quantity.ERROR else phases
        lhs = source[self.hand]
        rhs = self.offset + (source[self.other] if self.other is not None else 0.0)
        if self.op is Comparison.GT:
            return lhs > rhs
        if self.op is Comparison.LT:
            return lhs < rhs
        return lhs >= rhs

    def __str__(self) -> str:
        lhs = f"{self.quantity.value}_{self.hand.letter}"
        if self.other is not None:
            rhs = f"{self.quantity.value}_{self.other.letter} + {self.offset:g}"
        elif self.quantity is Quantity.PHASE and self.op is Comparison.GE:
            return f"{lhs} = {self.offset:g}"
        else:
            rhs = f"{self.offset:g}"
        return f"{lhs} {self.op.value} {rhs}"


@dataclass(frozen=True)
class Guard:
    """A conjunction of atoms; the empty conjunction is ``true``."""

    atoms: tuple[Atom, ...] = ()

    def holds(self, errors: Mapping[Hand, float], phases: Mapping[Hand, float]) -> bool:
        """Whether every atom holds."""
        return all(a.holds(errors, phases) for a in self.atoms)

    @property
    def is_true(self) -> bool:
        """True for the guard without atoms."""
        return not self.atoms

    def __str__(self) -> str:
        return " and ".join(str(a) for a in self.atoms) if self.atoms else "true"


TRUE = Guard()


def error_above(hand: Hand, pause: float) -> Guard:
    """``e_h > pause``: the hand is perturbed."""
    return Guard((Atom(Quantity.ERROR, hand, Comparison.GT, float(pause)),))


def error_below(hand: Hand, resume: float) -> Guard:
    """``e_h < resume``: the perturbation has ended."""
    return Guard((Atom(Quantity.ERROR, hand, Comparison.LT, float(resume)),))


def phase_complete(hand: Hand) -> Guard:
    """``phi_h = 1``: the hand's trajectory phase has reached its end."""
    return Guard((Atom(Quantity.PHASE, hand, Comparison.GE, 1.0),))


def error_exceeds(hand: Hand, other: Hand, margin: float) -> Guard:
    """``e_hand > e_other + margin``: the leader-switch condition of paper Sec. IV."""
    return Guard((Atom(Quantity.ERROR, hand, Comparison.GT, float(margin), other),))


def conjunction(*guards: Guard) -> Guard:
    """All atoms of ``guards`` together."""
    return Guard(tuple(a for g in guards for a in g.atoms))
