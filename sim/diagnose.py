"""Why a run on MuJoCo stalled: the likely cause, from the state where the stall was detected.

:meth:`sim.plant.MujocoPlant.explain_stall` answers the control loop's question
(:class:`controller.plant.StallExplainingPlant`) with :func:`stall_cause`. Checked in this
order, and the first that applies is reported:

1. **a contact**: MuJoCo contacts between the blamed hand's arm and another body, named: a
   scene box by its name (``the table``, ``the shelf``), the floor, the other arm, the
   robot's own body (the torso, a leg); and an object the hand holds touching a box (``the
   left hand's tray touches the table``);
2. **a joint at its limit**: an arm joint of that hand within
   :data:`JOINT_LIMIT_MARGIN_RAD` of its range end;
3. **target out of reach**: inverse kinematics of the hand's target from the current
   configuration, within joint limits, leaves more than 1 mm of error (the other hand
   asked to stay where it is, so that its own reach is not blamed on this hand:
   :func:`own_targets`);
4. **the other hand**: the blamed hand waits for the other one (a joint transition).

Checks 2 to 4 need the kinematics alone: they are
:func:`controller.loop.arm_stall_cause`, which any plant with an arm model can use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from controller.loop import JOINT_LIMIT_MARGIN_RAD, arm_stall_cause
from controller.robot_model import HANDS, ArmModel

if TYPE_CHECKING:
    from sim.plant import MujocoPlant

__all__ = ["JOINT_LIMIT_MARGIN_RAD", "own_targets", "stall_cause"]


def stall_cause(plant: MujocoPlant, hand_index: int, targets: np.ndarray) -> str:
    """One sentence on the likely cause of a stall of ``hand_index`` (0 left, 1 right) on
    ``plant``, whose current (2, 4, 4) targets [m] are ``targets``."""
    hand = HANDS[hand_index]
    clauses = []
    contacts = plant.contacts_of(hand_index)
    if contacts:
        clauses.append(f"the {hand.value} arm touches {', '.join(contacts)}")
    for name, partner in plant.held_contacts_of(hand_index):
        clauses.append(f"the {hand.value} hand's {name} touches the {partner}")
    if clauses:
        return "a contact: " + "; ".join(clauses)
    q = np.asarray(plant.state.q, dtype=float)
    return arm_stall_cause(
        plant.robot.arm, q, hand_index, own_targets(plant.robot.arm, q, hand_index, targets)
    )


def own_targets(arm: ArmModel, q: np.ndarray, hand_index: int, targets: np.ndarray) -> np.ndarray:
    """``targets`` (2, 4, 4) with the other hand's replaced by its TCP pose at ``q``: the
    reach test of a stall then asks about the blamed hand alone. (The inverse kinematics
    solves both hands at once; with the other hand's own target an arm that cannot reach
    was reported as the blamed hand's "target out of reach", one arm's problem on the
    other hand.)"""
    out = np.array(targets, dtype=float, copy=True)
    out[1 - hand_index] = arm.tcp_poses(q)[1 - hand_index]
    return out
