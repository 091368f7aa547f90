"""Tests of the scheduler errors e_h and the evaluation metrics e_a, e_rel."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from controller.motion import MotionGenerator
from controller.se3 import inverse, make_pose, so3_exp
from controller.tracking import (
    absolute_error,
    evaluation_errors,
    relative_error,
    scheduler_errors,
)
from petrinet_bim.modes import HandStatus, Mode, StepResult
from spatial_graph.model import HandSpec, Pose, Segment, Task, Waypoint
from spatial_graph.vocabulary import DEFAULT_TYPES, Category, Grounding, Hand
from spatial_graph.vocabulary import SpatialType as S

coords = st.floats(-1.0, 1.0)
angles = st.floats(-3.1, 3.1)
pose_st = st.builds(
    Pose.from_rpy, st.tuples(coords, coords, coords), st.tuples(angles, angles, angles)
)
matrix_st = pose_st.map(Pose.matrix)
vec3 = st.tuples(coords, coords, coords).map(np.array)


def _generator(
    category: Category, grounding: Grounding | None, wl: Pose, wr: Pose
) -> MotionGenerator:
    specs = []
    for hand, wp in ((Hand.LEFT, wl), (Hand.RIGHT, wr)):
        traj, goal = DEFAULT_TYPES[category][hand]
        acts = not (traj is S.UNSPECIFIED and goal is S.UNSPECIFIED)
        specs.append(HandSpec(traj, goal, (Waypoint(2.0, wp),) if acts else ()))
    seg = Segment("s", category, 2.0, specs[0], specs[1], grounding=grounding)
    return MotionGenerator(Task("t", Pose((0.3, 0.2, 0.0)), Pose((0.3, -0.2, 0.0)), (seg,)))


_ACTIVE = StepResult(
    HandStatus(0, Mode.ACTIVE, True), HandStatus(0, Mode.ACTIVE, True), None, (), False
)
_CASES = [(c, None) for c in DEFAULT_TYPES if c is not Category.SYM] + [
    (Category.SYM, Grounding.LEADER_SWITCH),
    (Category.SYM, Grounding.SHARED),
]


@given(st.sampled_from(_CASES), pose_st, pose_st, st.floats(0.0, 1.0))
def test_zero_error_when_measured_equals_desired(
    case: tuple[Category, Grounding | None], wl: Pose, wr: Pose, phi: float
) -> None:
    gen = _generator(case[0], case[1], wl, wr)
    xi_L_d, xi_R_d = gen.plan.desired(0, Hand.LEFT, phi), gen.plan.desired(0, Hand.RIGHT, phi)
    out = gen.targets(_ACTIVE, phi, phi, xi_L_d, xi_R_d)
    errors = scheduler_errors(out, xi_L_d, xi_R_d)
    assert errors[Hand.LEFT] < 1e-9 and errors[Hand.RIGHT] < 1e-9
    ev = evaluation_errors(out, xi_L_d, xi_R_d)
    assert max(ev.e_a_L, ev.e_a_R, ev.e_rel, ev.e_L, ev.e_R) < 1e-9


@given(matrix_st, matrix_st, vec3, vec3)
def test_scheduler_errors_are_translational_against_last_targets(
    xi_L: np.ndarray, xi_R: np.ndarray, dl: np.ndarray, dr: np.ndarray
) -> None:
    gen = _generator(Category.UNCOORD_BI, None, Pose((0.4, 0.2, 0.0)), Pose((0.4, -0.2, 0.0)))
    out = gen.targets(_ACTIVE, 0.5, 0.5, xi_L, xi_R)
    xi_L_c, xi_R_c = out.left.copy(), out.right.copy()
    xi_L_c[:3, 3] += dl
    xi_R_c[:3, 3] += dr
    xi_L_c[:3, :3] = so3_exp(np.array([0.3, 0.0, 0.0])) @ xi_L_c[:3, :3]  # rotation is ignored
    errors = scheduler_errors(out, xi_L_c, xi_R_c)
    assert abs(errors[Hand.LEFT] - np.linalg.norm(dl)) < 1e-12
    assert abs(errors[Hand.RIGHT] - np.linalg.norm(dr)) < 1e-12
    assert scheduler_errors(None, xi_L_c, xi_R_c) == {Hand.LEFT: 0.0, Hand.RIGHT: 0.0}


@given(matrix_st, matrix_st, vec3)
def test_absolute_error_is_position_distance(
    xi_d: np.ndarray, xi_c: np.ndarray, d: np.ndarray
) -> None:
    moved = xi_d.copy()
    moved[:3, 3] += d
    assert abs(absolute_error(xi_d, moved) - np.linalg.norm(d)) < 1e-12
    assert absolute_error(xi_d, xi_c) == absolute_error(xi_c, xi_d)


@given(matrix_st, matrix_st, matrix_st)
def test_relative_error_matches_definition(
    xi_L_c: np.ndarray, xi_R_c: np.ndarray, xi_rel: np.ndarray
) -> None:
    expected = np.linalg.norm((inverse(xi_L_c) @ xi_R_c)[:3, 3] - xi_rel[:3, 3])
    assert abs(relative_error(xi_L_c, xi_R_c, xi_rel) - expected) < 1e-9
    assert relative_error(xi_L_c, xi_R_c, inverse(xi_L_c) @ xi_R_c) < 1e-9


@given(matrix_st, matrix_st, vec3)
def test_relative_error_invariant_to_moving_both_hands(
    xi_L_c: np.ndarray, xi_R_c: np.ndarray, p: np.ndarray
) -> None:
    g = make_pose(so3_exp(np.array([0.1, 0.7, -0.4])), p)
    xi_rel = Pose((0.0, -0.4, 0.0)).matrix()
    a = relative_error(xi_L_c, xi_R_c, xi_rel)
    b = relative_error(g @ xi_L_c, g @ xi_R_c, xi_rel)
    assert abs(a - b) < 1e-9


def test_follower_error_under_a_push_on_the_leader() -> None:
    # asym_r_dom: the left (leader) is pushed 2 cm; the right follows it exactly, so the
    # relative error stays 0 while the left's absolute error is 2 cm.
    gen = _generator(Category.ASYM_R_DOM, None, Pose((0.4, 0.2, 0.0)), Pose((0.4, -0.2, 0.0)))
    xi_L_d, xi_R_d = gen.plan.desired(0, Hand.LEFT, 0.5), gen.plan.desired(0, Hand.RIGHT, 0.5)
    xi_L_c = xi_L_d.copy()
    xi_L_c[2, 3] -= 0.02
    out = gen.targets(_ACTIVE, 0.5, 0.5, xi_L_c, xi_R_d)
    ev = evaluation_errors(out, xi_L_c, out.right)
    assert abs(ev.e_a_L - 0.02) < 1e-12 and abs(ev.e_L - 0.02) < 1e-12
    assert ev.e_rel < 1e-12 and ev.e_R == 0.0
    assert abs(ev.e_a_R - 0.02) < 1e-12
