"""Tracking errors: the ``e_h`` the scheduler's guards read, and the evaluation metrics.

* ``e_h`` [m] (what the scheduler's guards read): translational error of hand ``h``'s
  measured pose against its computed target ``xi_h`` of the last control step,
  ``|p(xi_h) - p(xi_h,c)|``.
* ``e_a,h`` [m] (the paper's evaluation metric): absolute error against the desired
  (demonstrated) pose, ``|p(xi_h,d) - p(xi_h,c)|``.
* ``e_rel`` [m]: relative error, ``|p(inv(xi_L,c) xi_R,c) - p(xi_rel)|`` (right in left).

Examples
--------
>>> import numpy as np
>>> from controller.se3 import make_pose
>>> xi_L_c = make_pose(np.eye(3), np.array([0.0, 0.2, 0.0]))
>>> xi_R_c = make_pose(np.eye(3), np.array([0.0, -0.2, 0.0]))
>>> xi_rel = make_pose(np.eye(3), np.array([0.0, -0.41, 0.0]))
>>> round(relative_error(xi_L_c, xi_R_c, xi_rel), 9)
0.01
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from controller.motion import MotionTargets
from controller.se3 import translation_error
from spatial_graph.vocabulary import Hand

__all__ = [
    "EvaluationErrors",
    "scheduler_errors",
    "absolute_error",
    "relative_error",
    "evaluation_errors",
]


def scheduler_errors(
    previous: MotionTargets | None, xi_left_measured: np.ndarray, xi_right_measured: np.ndarray
) -> dict[Hand, float]:
    """``{hand: e_h}`` [m] for the scheduler: each measured TCP pose (4x4, world) against
    the hand's computed target of the last control step. Before the first step (``previous``
    is ``None``) both errors are 0.

    >>> scheduler_errors(None, np.eye(4), np.eye(4))
    {<Hand.LEFT: 'left'>: 0.0, <Hand.RIGHT: 'right'>: 0.0}
    """
    if previous is None:
        return {Hand.LEFT: 0.0, Hand.RIGHT: 0.0}
    return {
        Hand.LEFT: translation_error(previous.left, xi_left_measured),
        Hand.RIGHT: translation_error(previous.right, xi_right_measured),
    }


def absolute_error(xi_desired: np.ndarray, xi_measured: np.ndarray) -> float:
    """``e_a,h = |p(xi_h,d) - p(xi_h,c)|`` [m] (both poses 4x4, world).

    >>> from controller.se3 import make_pose
    >>> absolute_error(np.eye(4), make_pose(np.eye(3), np.array([0.003, 0.0, 0.004])))
    0.005
    """
    return translation_error(xi_desired, xi_measured)


def relative_error(
    xi_left_measured: np.ndarray, xi_right_measured: np.ndarray, xi_rel: np.ndarray
) -> float:
    """``e_rel = |p(inv(xi_L,c) xi_R,c) - p(xi_rel)|`` [m]: the measured right hand in the
    measured left hand's frame against the desired relative pose (right in left).

    Only the position of ``inv(xi_L,c) xi_R,c`` is needed: ``R_L,c^T (p_R,c - p_L,c)``.
    """
    d = xi_right_measured[:3, 3] - xi_left_measured[:3, 3]
    p = xi_left_measured[:3, :3].T @ d - xi_rel[:3, 3]
    return math.sqrt(float(p @ p))


@dataclass(frozen=True)
class EvaluationErrors:
    """Evaluation errors [m] of one step: ``e_a_L``, ``e_a_R`` (absolute),
    ``e_rel`` (relative), ``e_L``, ``e_R`` (against the computed targets)."""

    e_a_L: float
    e_a_R: float
    e_rel: float
    e_L: float
    e_R: float


def evaluation_errors(
    targets: MotionTargets, xi_left_measured: np.ndarray, xi_right_measured: np.ndarray
) -> EvaluationErrors:
    """All errors of one step from the motion generator's output and the measured poses.

    >>> from controller.se3 import make_pose
    >>> xi_L = make_pose(np.eye(3), np.array([0.0, 0.2, 0.0]))
    >>> xi_R = make_pose(np.eye(3), np.array([0.0, -0.2, 0.0]))
    >>> out = MotionTargets(xi_L, xi_R, xi_L, xi_R, np.linalg.inv(xi_L) @ xi_R, False, False)
    >>> evaluation_errors(out, xi_L, xi_R)
    EvaluationErrors(e_a_L=0.0, e_a_R=0.0, e_rel=0.0, e_L=0.0, e_R=0.0)
    """
    return EvaluationErrors(
        absolute_error(targets.left_desired, xi_left_measured),
        absolute_error(targets.right_desired, xi_right_measured),
        relative_error(xi_left_measured, xi_right_measured, targets.xi_rel),
        translation_error(targets.left, xi_left_measured),
        translation_error(targets.right, xi_right_measured),
    )
