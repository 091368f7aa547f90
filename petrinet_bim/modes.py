"""What the scheduler tells the controller each control step, per hand.

These small value types are the interface between the token game (``petrinet_bim``) and the
motion generator (``controller``): the controller never looks at places or transitions.

Examples
--------
>>> left = HandStatus(segment=2, mode=Mode.PAUSED, advances=False)
>>> right = HandStatus(segment=2, mode=Mode.PAUSED, advances=False)
>>> step = StepResult(left, right, leader=Hand.LEFT, fired=("s2.pause_L",), done=False)
>>> step.hand(Hand.RIGHT).mode.value
'paused'
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from spatial_graph.vocabulary import Hand

__all__ = ["Mode", "HandStatus", "StepResult"]


class Mode(str, Enum):
    """Where a hand's token is within its current segment (places h1..h4 of Fig. 5)."""

    READY = "ready"
    ACTIVE = "active"
    PAUSED = "paused"
    COMPLETED = "completed"


@dataclass(frozen=True)
class HandStatus:
    """One hand after a scheduler step.

    ``segment`` is the 0-based index of the segment the hand is in (for a completed hand of
    the last segment: the last index); ``advances`` says whether its trajectory phase may
    progress during this control step.
    """

    segment: int
    mode: Mode
    advances: bool


@dataclass(frozen=True)
class StepResult:
    """Both hands after one scheduler step, the leader of a leader-switch ``sym`` segment
    (``None`` elsewhere), the transitions fired in this step, and whether the final marking
    is reached."""

    left: HandStatus
    right: HandStatus
    leader: Hand | None
    fired: tuple[str, ...]
    done: bool

    def hand(self, hand: Hand) -> HandStatus:
        """The status of ``hand``."""
        return self.left if hand is Hand.LEFT else self.right
