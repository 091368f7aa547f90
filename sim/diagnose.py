"""Why a run stalled: the likely cause, from the state where the stall was detected.

Checked in this order, and the first that applies is reported:

1. **a contact**: MuJoCo contacts between the blamed hand's arm and another body (the other
   arm, the torso, a leg);
2. **a joint at its limit**: an arm joint of that hand within 0.02 rad of its range end;
3. **target out of reach**: inverse kinematics of the hand's target from the current
   configuration, within joint limits, leaves more than 1 mm of error;
4. **the other hand**: the blamed hand waits for the other one (a joint transition).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from controller.robot_model import HANDS, inverse_kinematics

if TYPE_CHECKING:
    from sim.runner import TaskLoop

__all__ = ["JOINT_LIMIT_MARGIN_RAD", "stall_cause"]

JOINT_LIMIT_MARGIN_RAD = 0.02
"""A joint this close to its range end [rad] counts as at its limit."""


def stall_cause(loop: TaskLoop, hand_index: int | None) -> str:
    """One sentence on the likely cause of a stall of ``hand_index`` (0 left, 1 right)."""
    if hand_index is None:
        return "no hand can be blamed; the scheduler waits for a transition that never fires"
    hand = HANDS[hand_index]
    plant = loop.plant
    contacts = plant.contacts_of(hand_index)
    if contacts:
        return f"a contact: the {hand.value} arm touches {', '.join(contacts)}"
    arm = loop.robot.arm
    q = np.asarray(loop.controller.sensed.q, dtype=float)
    cols = arm.arm_slice(hand)
    lo, hi = arm.q_lower[cols], arm.q_upper[cols]
    names = arm.joint_names[cols]
    for name, v, a, b in zip(names, q[cols], lo, hi, strict=True):
        if v - a < JOINT_LIMIT_MARGIN_RAD or b - v < JOINT_LIMIT_MARGIN_RAD:
            return f"a joint at its limit: {name} at {v:.3f} rad, range [{a:.3f}, {b:.3f}]"
    targets = loop.controller.buffers.targets
    goal = {h: np.array(targets[k]) for k, h in enumerate(HANDS)}
    try:
        inverse_kinematics(arm, goal, q, iterations=300, tolerance=1e-6)
    except Exception:  # noqa: BLE001 - any failure of the IK means: not reachable
        p = targets[hand_index, :3, 3]
        return (
            f"target out of reach: the {hand.value} target ({p[0]:.2f}, {p[1]:.2f}, "
            f"{p[2]:.2f}) cannot be reached within the joint limits"
        )
    return f"the other hand: the {hand.value} hand waits for the {hand.other.value} hand"
