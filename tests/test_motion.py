"""Tests of category-based motion generation: Eqs. (1), (2), leader switch, shared grounding,
compliant and holding hands, phase integration."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from controller.motion import (
    MotionError,
    MotionGenerator,
    MotionParams,
    MotionTargets,
    Phases,
    Role,
    advance_phase,
)
from controller.se3 import inverse
from petrinet_bim.modes import HandStatus, Mode, StepResult
from spatial_graph.errors import ErrorCode, TaskError
from spatial_graph.model import HandSpec, Pose, Segment, Task, Waypoint
from spatial_graph.vocabulary import DEFAULT_TYPES, Category, Grounding, Hand, Sync
from spatial_graph.vocabulary import SpatialType as S

coords = st.floats(-1.0, 1.0)
angles = st.floats(-3.1, 3.1)
pose_st = st.builds(
    Pose.from_rpy, st.tuples(coords, coords, coords), st.tuples(angles, angles, angles)
)
matrix_st = pose_st.map(Pose.matrix)
phase_st = st.floats(0.0, 1.0)
_FLIP = np.diag([1.0, -1.0, 1.0, 1.0])


def _wps(poses: tuple[Pose, ...], duration: float) -> tuple[Waypoint, ...]:
    n = len(poses)
    return tuple(Waypoint(duration * (i + 1) / n, p) for i, p in enumerate(poses))


def _segment(
    category: Category,
    left: tuple[Pose, ...],
    right: tuple[Pose, ...],
    duration: float = 2.0,
    types: dict[Hand, tuple[S, S]] | None = None,
    **kwargs: object,
) -> Segment:
    types = types if types is not None else DEFAULT_TYPES[category]
    specs = []
    for hand, poses in ((Hand.LEFT, left), (Hand.RIGHT, right)):
        traj, goal = types[hand]
        acts = not (traj is S.UNSPECIFIED and goal is S.UNSPECIFIED)
        specs.append(HandSpec(traj, goal, _wps(poses, duration) if acts else ()))
    return Segment("seg", category, duration, specs[0], specs[1], **kwargs)  # type: ignore[arg-type]


def _task(start_l: Pose, start_r: Pose, *segments: Segment) -> Task:
    return Task("t", start_l, start_r, segments)


def _step(
    kl: int = 0,
    ml: Mode = Mode.ACTIVE,
    kr: int = 0,
    mr: Mode = Mode.ACTIVE,
    leader: Hand | None = None,
) -> StepResult:
    return StepResult(
        HandStatus(kl, ml, ml is Mode.ACTIVE),
        HandStatus(kr, mr, mr is Mode.ACTIVE),
        leader,
        (),
        False,
    )


two_poses = st.tuples(pose_st, pose_st)


@given(pose_st, pose_st, two_poses, two_poses, phase_st, matrix_st, matrix_st)
def test_asym_r_dom_follower_is_eq_2(
    sl: Pose,
    sr: Pose,
    wl: tuple[Pose, Pose],
    wr: tuple[Pose, Pose],
    phi: float,
    xi_L_c: np.ndarray,
    xi_R_c: np.ndarray,
) -> None:
    gen = MotionGenerator(_task(sl, sr, _segment(Category.ASYM_R_DOM, wl, wr)))
    out = gen.targets(_step(), phi, phi, xi_L_c, xi_R_c)
    xi_L_d = gen.plan.desired(0, Hand.LEFT, phi)
    xi_R_d = gen.plan.desired(0, Hand.RIGHT, phi)
    xi_rel = inverse(xi_L_d) @ xi_R_d
    np.testing.assert_allclose(out.left, xi_L_d, atol=1e-12)
    np.testing.assert_allclose(out.right, xi_L_c @ xi_rel, atol=1e-9)
    np.testing.assert_allclose(out.xi_rel, xi_rel, atol=1e-9)
    np.testing.assert_allclose(out.left_desired, xi_L_d)
    np.testing.assert_allclose(out.right_desired, xi_R_d)
    assert out.leader is Hand.LEFT
    assert not out.compliant_left and not out.compliant_right


@given(pose_st, pose_st, two_poses, two_poses, phase_st, phase_st, matrix_st, matrix_st)
def test_asym_l_dom_follower_is_eq_2(
    sl: Pose,
    sr: Pose,
    wl: tuple[Pose, Pose],
    wr: tuple[Pose, Pose],
    phi_l: float,
    phi_r: float,
    xi_L_c: np.ndarray,
    xi_R_c: np.ndarray,
) -> None:
    gen = MotionGenerator(_task(sl, sr, _segment(Category.ASYM_L_DOM, wl, wr)))
    out = gen.targets(_step(), phi_l, phi_r, xi_L_c, xi_R_c)
    # xi_rel at the follower's (left's) phase.
    xi_rel = inverse(gen.plan.desired(0, Hand.LEFT, phi_l)) @ gen.plan.desired(0, Hand.RIGHT, phi_l)
    np.testing.assert_allclose(out.right, gen.plan.desired(0, Hand.RIGHT, phi_r), atol=1e-12)
    np.testing.assert_allclose(out.left, xi_R_c @ inverse(xi_rel), atol=1e-9)
    np.testing.assert_allclose(out.left_desired, gen.plan.desired(0, Hand.LEFT, phi_l))
    assert out.leader is Hand.RIGHT


@given(pose_st, pose_st, two_poses, two_poses, phase_st, phase_st, matrix_st, matrix_st)
def test_asym_l_dom_is_the_mirror_of_asym_r_dom(
    sl: Pose,
    sr: Pose,
    wl: tuple[Pose, Pose],
    wr: tuple[Pose, Pose],
    phi_l: float,
    phi_r: float,
    xi_L_c: np.ndarray,
    xi_R_c: np.ndarray,
) -> None:
    task = _task(sl, sr, _segment(Category.ASYM_R_DOM, wl, wr))
    mirrored = task.mirrored()
    assert mirrored.segments[0].category is Category.ASYM_L_DOM
    out = MotionGenerator(task).targets(_step(), phi_l, phi_r, xi_L_c, xi_R_c)
    out_m = MotionGenerator(mirrored).targets(
        _step(), phi_r, phi_l, _FLIP @ xi_R_c @ _FLIP, _FLIP @ xi_L_c @ _FLIP
    )
    np.testing.assert_allclose(out_m.left, _FLIP @ out.right @ _FLIP, atol=1e-8)
    np.testing.assert_allclose(out_m.right, _FLIP @ out.left @ _FLIP, atol=1e-8)
    assert out_m.leader is Hand.RIGHT and out.leader is Hand.LEFT


@given(pose_st, pose_st, two_poses, two_poses, phase_st, phase_st, matrix_st, matrix_st)
def test_uncoord_bi_is_eq_1(
    sl: Pose,
    sr: Pose,
    wl: tuple[Pose, Pose],
    wr: tuple[Pose, Pose],
    phi_l: float,
    phi_r: float,
    xi_L_c: np.ndarray,
    xi_R_c: np.ndarray,
) -> None:
    gen = MotionGenerator(_task(sl, sr, _segment(Category.UNCOORD_BI, wl, wr)))
    out = gen.targets(_step(), phi_l, phi_r, xi_L_c, xi_R_c)
    np.testing.assert_array_equal(out.left, gen.plan.desired(0, Hand.LEFT, phi_l))
    np.testing.assert_array_equal(out.right, gen.plan.desired(0, Hand.RIGHT, phi_r))
    np.testing.assert_allclose(out.left @ out.xi_rel, out.right, atol=1e-9)
    assert out.leader is None


@given(
    pose_st,
    pose_st,
    two_poses,
    two_poses,
    phase_st,
    matrix_st,
    matrix_st,
    st.sampled_from([Hand.LEFT, Hand.RIGHT, None]),
)
def test_leader_switch_takes_the_given_leader(
    sl: Pose,
    sr: Pose,
    wl: tuple[Pose, Pose],
    wr: tuple[Pose, Pose],
    phi: float,
    xi_L_c: np.ndarray,
    xi_R_c: np.ndarray,
    leader: Hand | None,
) -> None:
    seg = _segment(Category.SYM, wl, wr, grounding=Grounding.LEADER_SWITCH)
    gen = MotionGenerator(_task(sl, sr, seg))
    out = gen.targets(_step(leader=leader), phi, phi, xi_L_c, xi_R_c)
    xi_L_d, xi_R_d = gen.plan.desired(0, Hand.LEFT, phi), gen.plan.desired(0, Hand.RIGHT, phi)
    xi_rel = inverse(xi_L_d) @ xi_R_d
    if leader is Hand.RIGHT:
        np.testing.assert_allclose(out.right, xi_R_d, atol=1e-12)
        np.testing.assert_allclose(out.left, xi_R_c @ inverse(xi_rel), atol=1e-9)
    else:  # the left leads when the scheduler names none
        np.testing.assert_allclose(out.left, xi_L_d, atol=1e-12)
        np.testing.assert_allclose(out.right, xi_L_c @ xi_rel, atol=1e-9)
    assert out.leader is (leader or Hand.LEFT)


def test_sym_without_grounding_is_leader_switch() -> None:
    seg = _segment(Category.SYM, (Pose((0.3, 0.2, 0.0)),), (Pose((0.3, -0.2, 0.0)),))
    gen = MotionGenerator(_task(Pose((0.3, 0.2, 0.1)), Pose((0.3, -0.2, 0.1)), seg))
    assert gen.role(0, Hand.LEFT) is Role.LEADER_SWITCH


@given(
    pose_st,
    pose_st,
    two_poses,
    two_poses,
    phase_st,
    st.floats(0.0, 0.99),
    st.tuples(coords, coords, coords),
    st.tuples(coords, coords, coords),
)
def test_shared_grounding_shifts_both_by_the_corrected_midpoint(
    sl: Pose,
    sr: Pose,
    wl: tuple[Pose, Pose],
    wr: tuple[Pose, Pose],
    phi: float,
    alpha: float,
    dl: tuple[float, float, float],
    dr: tuple[float, float, float],
) -> None:
    seg = _segment(Category.SYM, wl, wr, grounding=Grounding.SHARED)
    gen = MotionGenerator(_task(sl, sr, seg), MotionParams(shared_correction=alpha))
    xi_L_d, xi_R_d = gen.plan.desired(0, Hand.LEFT, phi), gen.plan.desired(0, Hand.RIGHT, phi)
    xi_L_c, xi_R_c = xi_L_d.copy(), xi_R_d.copy()
    xi_L_c[:3, 3] += dl
    xi_R_c[:3, 3] += dr
    out = gen.targets(_step(), phi, phi, xi_L_c, xi_R_c)
    shift = alpha * 0.5 * (np.array(dl) + np.array(dr))
    np.testing.assert_allclose(out.left[:3, 3], xi_L_d[:3, 3] + shift, atol=1e-12)
    np.testing.assert_allclose(out.right[:3, 3], xi_R_d[:3, 3] + shift, atol=1e-12)
    np.testing.assert_array_equal(out.left[:3, :3], xi_L_d[:3, :3])
    # The targets keep the demonstrated relative pose exactly.
    np.testing.assert_allclose(inverse(out.left) @ out.right, out.xi_rel, atol=1e-9)
    assert out.leader is None


@given(st.sampled_from(list(Category)), st.sampled_from(list(Mode)), st.sampled_from(list(Mode)))
def test_compliant_only_where_unspecified(category: Category, ml: Mode, mr: Mode) -> None:
    types = DEFAULT_TYPES.get(
        category, {Hand.LEFT: (S.GLOBAL, S.GLOBAL), Hand.RIGHT: (S.UNSPECIFIED, S.RELATIVE)}
    )
    kwargs: dict[str, object] = {}
    if category is Category.LOOSELY:
        kwargs["sync"] = Sync.START
    if category is Category.SYM:
        kwargs["grounding"] = Grounding.LEADER_SWITCH
    seg = _segment(
        category, (Pose((0.4, 0.2, 0.0)),), (Pose((0.4, -0.2, 0.0)),), types=types, **kwargs
    )
    gen = MotionGenerator(_task(Pose((0.3, 0.2, 0.0)), Pose((0.3, -0.2, 0.0)), seg))
    xi_L_c, xi_R_c = Pose((0.1, 0.5, 0.2)).matrix(), Pose((0.1, -0.5, 0.2)).matrix()
    previous = gen.targets(_step(), 0.3, 0.3, xi_L_c, xi_R_c)
    out = gen.targets(_step(0, ml, 0, mr), 0.5, 0.5, xi_L_c, xi_R_c, previous)
    for hand, xi_c in ((Hand.LEFT, xi_L_c), (Hand.RIGHT, xi_R_c)):
        unspecified = types[hand] == (S.UNSPECIFIED, S.UNSPECIFIED)
        assert out.compliant(hand) is unspecified
        if unspecified:  # target = measured pose: zero stiffness would be zero wrench anyway
            np.testing.assert_array_equal(out.target(hand), xi_c)


def test_uni_l_right_hand_is_compliant_and_desired_holds() -> None:
    seg = _segment(Category.UNI_L, (Pose((0.4, 0.4, 0.0)),), ())
    gen = MotionGenerator(_task(Pose((0.3, 0.2, 0.0)), Pose((0.3, -0.2, 0.0)), seg))
    xi_R_c = Pose((0.2, -0.5, 0.3)).matrix()
    out = gen.targets(_step(0, Mode.ACTIVE, 0, Mode.COMPLETED), 0.5, 1.0, np.eye(4), xi_R_c)
    assert out.compliant_right and not out.compliant_left
    np.testing.assert_array_equal(out.right, xi_R_c)
    np.testing.assert_array_equal(out.right_desired, Pose((0.3, -0.2, 0.0)).matrix())


def _two_segment_generator() -> MotionGenerator:
    s1 = _segment(Category.UNCOORD_BI, (Pose((0.4, 0.2, 0.0)),), (Pose((0.4, -0.2, 0.0)),))
    s2 = _segment(Category.ASYM_R_DOM, (Pose((0.4, 0.2, -0.2)),), (Pose((0.4, -0.2, -0.2)),))
    return MotionGenerator(_task(Pose((0.3, 0.2, 0.0)), Pose((0.3, -0.2, 0.0)), s1, s2))


@pytest.mark.parametrize("mode", [Mode.READY, Mode.COMPLETED])
def test_waiting_hand_holds_its_previous_target(mode: Mode) -> None:
    gen = _two_segment_generator()
    xi_c = Pose((0.0, 0.0, 0.5)).matrix()
    previous = gen.targets(_step(), 0.7, 0.7, xi_c, xi_c)
    # segment 1 is asym_r_dom: the left leads, so the waiting left hand holds its target
    out = gen.targets(
        _step(1, mode, 1, Mode.READY), 0.0 if mode is Mode.READY else 1.0, 0.0, xi_c, xi_c, previous
    )
    assert out.left is previous.left and out.right is previous.right
    # Without a previous step the waiting hand holds its desired pose.
    first = gen.targets(_step(1, mode, 1, Mode.READY), 0.0, 0.0, xi_c, xi_c)
    np.testing.assert_array_equal(first.left, gen.plan.desired(1, Hand.LEFT, 0.0))
    np.testing.assert_array_equal(first.right, gen.plan.desired(1, Hand.RIGHT, 0.0))


def test_completed_follower_keeps_following_the_leader() -> None:
    gen = _two_segment_generator()
    xi_c = Pose((0.0, 0.0, 0.5)).matrix()
    previous = gen.targets(_step(), 0.7, 0.7, xi_c, xi_c)
    xi_L_c = Pose((0.45, 0.2, -0.1)).matrix()  # the (paused) leader was pushed
    out = gen.targets(_step(1, Mode.PAUSED, 1, Mode.COMPLETED), 0.6, 1.0, xi_L_c, xi_c, previous)
    xi_rel = inverse(gen.plan.desired(1, Hand.LEFT, 1.0)) @ gen.plan.desired(1, Hand.RIGHT, 1.0)
    np.testing.assert_allclose(out.right, xi_L_c @ xi_rel, atol=1e-12)


def test_paused_hand_tracks_desired_at_frozen_phase_and_follower_follows() -> None:
    gen = _two_segment_generator()
    xi_L_c = Pose((0.45, 0.2, -0.05)).matrix()
    xi_R_c = Pose((0.4, -0.2, -0.1)).matrix()
    previous = gen.targets(_step(1, Mode.ACTIVE, 1, Mode.ACTIVE), 0.4, 0.4, xi_L_c, xi_R_c)
    out = gen.targets(_step(1, Mode.PAUSED, 1, Mode.ACTIVE), 0.4, 0.45, xi_L_c, xi_R_c, previous)
    np.testing.assert_array_equal(out.left, gen.plan.desired(1, Hand.LEFT, 0.4))
    xi_rel = gen.plan.relative(1).at(0.45)
    np.testing.assert_allclose(out.right, xi_L_c @ xi_rel, atol=1e-12)


def test_hands_in_different_segments() -> None:
    gen = _two_segment_generator()
    xi_L_c = Pose((0.4, 0.2, -0.1)).matrix()
    xi_R_c = Pose((0.35, -0.2, 0.0)).matrix()
    # The left is ready in segment 2 (holding), the right still tracks segment 1 globally.
    out = gen.targets(_step(1, Mode.READY, 0, Mode.ACTIVE), 0.0, 0.9, xi_L_c, xi_R_c)
    np.testing.assert_array_equal(out.left, gen.plan.desired(1, Hand.LEFT, 0.0))
    np.testing.assert_array_equal(out.right, gen.plan.desired(0, Hand.RIGHT, 0.9))
    np.testing.assert_allclose(out.left @ out.xi_rel, out.right, atol=1e-12)


def test_loosely_relative_hand_follows_the_other() -> None:
    types = {Hand.LEFT: (S.GLOBAL, S.GLOBAL), Hand.RIGHT: (S.GLOBAL, S.RELATIVE)}
    seg = _segment(
        Category.LOOSELY,
        (Pose((0.4, 0.2, 0.0)),),
        (Pose((0.4, -0.2, 0.0)),),
        types=types,
        sync=Sync.NONE,
    )
    gen = MotionGenerator(_task(Pose((0.3, 0.2, 0.0)), Pose((0.3, -0.2, 0.0)), seg))
    assert gen.role(0, Hand.LEFT) is Role.GLOBAL and gen.role(0, Hand.RIGHT) is Role.FOLLOWER
    xi_L_c = Pose((0.38, 0.25, 0.0)).matrix()
    out = gen.targets(_step(), 0.5, 0.5, xi_L_c, np.eye(4))
    np.testing.assert_allclose(out.right, xi_L_c @ gen.plan.relative(0).at(0.5), atol=1e-12)
    np.testing.assert_array_equal(out.left, gen.plan.desired(0, Hand.LEFT, 0.5))


def test_loosely_with_both_hands_relative_is_refused() -> None:
    types = {Hand.LEFT: (S.RELATIVE, S.RELATIVE), Hand.RIGHT: (S.GLOBAL, S.RELATIVE)}
    seg = _segment(
        Category.LOOSELY,
        (Pose((0.4, 0.2, 0.0)),),
        (Pose((0.4, -0.2, 0.0)),),
        types=types,
        sync=Sync.NONE,
    )
    with pytest.raises(MotionError) as info:
        MotionGenerator(_task(Pose((0.3, 0.2, 0.0)), Pose((0.3, -0.2, 0.0)), seg))
    assert isinstance(info.value, TaskError)
    assert info.value.code is ErrorCode.UNDERSPECIFIED and info.value.segment == 1


def test_outputs_are_read_only_and_segment_index_checked() -> None:
    gen = _two_segment_generator()
    out = gen.targets(_step(), 0.5, 0.5, np.eye(4), np.eye(4))
    assert isinstance(out, MotionTargets)
    for a in (out.left, out.right, out.left_desired, out.right_desired, out.xi_rel):
        with pytest.raises(ValueError):
            a[0, 0] = 1.0
    with pytest.raises(IndexError):
        gen.targets(_step(2, Mode.ACTIVE, 0, Mode.ACTIVE), 0.5, 0.5, np.eye(4), np.eye(4))
    with pytest.raises(IndexError):
        gen.targets(_step(-1, Mode.ACTIVE, 0, Mode.ACTIVE), 0.5, 0.5, np.eye(4), np.eye(4))


@given(phase_st, st.floats(1e-4, 0.1), st.floats(0.1, 10.0), st.booleans())
def test_advance_phase(phi: float, dt: float, duration: float, advances: bool) -> None:
    out = advance_phase(phi, dt, duration, advances)
    if advances:
        assert out == min(phi + dt / duration, 1.0)
    else:
        assert out == phi
    assert 0.0 <= out <= 1.0


def test_phases_reset_on_a_new_segment() -> None:
    gen = _two_segment_generator()
    phases = Phases(0, 1.0, 0, 0.5)
    nxt = gen.advance(phases, _step(1, Mode.ACTIVE, 0, Mode.PAUSED), 0.02)
    assert nxt == Phases(1, 0.01, 0, 0.5)
    assert nxt.mapping() == {Hand.LEFT: 0.01, Hand.RIGHT: 0.5}
    with pytest.raises(IndexError):
        gen.advance(phases, _step(5, Mode.ACTIVE, 0, Mode.ACTIVE), 0.02)


@pytest.mark.parametrize("alpha", [-0.1, 1.0, float("nan"), "0.5"])
def test_motion_params_validated(alpha: object) -> None:
    with pytest.raises(ValueError, match="shared_correction"):
        MotionParams(shared_correction=alpha)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "name",
    ["asym-l-dom", "asym-r-dom", "loosely-both", "sym-leader-switch", "sym-shared", "uni-l"],
)
def test_targets_into_equals_targets(name: str) -> None:
    """The in-place form gives the values of :meth:`MotionGenerator.targets` (same previous
    targets held) over random sequences of modes, leaders, phases and measured poses."""
    from controller.motion import MotionBuffers
    from spatial_graph.bundled import load_bundled

    gen = MotionGenerator(load_bundled(name))
    rng = np.random.default_rng(1)
    buffers = MotionBuffers()
    previous = None
    n_seg = len(gen.plan)
    modes = list(Mode)
    for i in range(300):
        kl, kr = int(rng.integers(n_seg)), int(rng.integers(n_seg))
        if i % 3:  # mostly both hands in one segment, often at one phase
            kr = kl
        phi_l = float(rng.choice([0.0, 1.0, rng.random()]))
        phi_r = phi_l if i % 2 else float(rng.random())
        ml, mr = modes[int(rng.integers(len(modes)))], modes[int(rng.integers(len(modes)))]
        leader = [None, Hand.LEFT, Hand.RIGHT][int(rng.integers(3))]
        step = StepResult(HandStatus(kl, ml, True), HandStatus(kr, mr, True), leader, (), False)
        xi_l = Pose.from_rpy(tuple(rng.uniform(-1, 1, 3)), tuple(rng.uniform(-3, 3, 3))).matrix()
        xi_r = Pose.from_rpy(tuple(rng.uniform(-1, 1, 3)), tuple(rng.uniform(-3, 3, 3))).matrix()
        ref = gen.targets(step, phi_l, phi_r, xi_l, xi_r, previous)
        buffers.measured[0] = xi_l
        buffers.measured[1] = xi_r
        got = gen.targets_into(step, phi_l, phi_r, buffers)
        assert got == (ref.compliant_left, ref.compliant_right, ref.leader)
        for a, b in (
            (buffers.targets[0], ref.left),
            (buffers.targets[1], ref.right),
            (buffers.desired[0], ref.left_desired),
            (buffers.desired[1], ref.right_desired),
            (buffers.xi_rel, ref.xi_rel),
        ):
            np.testing.assert_array_equal(a, b)
        if previous is not None:
            np.testing.assert_array_equal(buffers.previous[0], previous.left)
            np.testing.assert_array_equal(buffers.previous[1], previous.right)
        previous = ref


def test_advance_phases_equals_advance() -> None:
    from spatial_graph.bundled import load_bundled

    gen = MotionGenerator(load_bundled("roll-dough"))
    rng = np.random.default_rng(2)
    for _ in range(200):
        old = Phases(int(rng.integers(4)), float(rng.random()), int(rng.integers(4)), 0.9999)
        sl = HandStatus(int(rng.integers(4)), Mode.ACTIVE, bool(rng.integers(2)))
        sr = HandStatus(int(rng.integers(4)), Mode.ACTIVE, bool(rng.integers(2)))
        step = StepResult(sl, sr, None, (), False)
        new = gen.advance(old, step, 0.001)
        got = gen.advance_phases(
            step, old.left_segment, old.left, old.right_segment, old.right, 0.001
        )
        assert got == (new.left, new.right)


@given(pose_st, pose_st, two_poses, two_poses, phase_st, matrix_st, matrix_st, matrix_st)
def test_a_held_pair_tracks_the_grasps_relative_pose(
    sl: Pose,
    sr: Pose,
    wl: tuple[Pose, Pose],
    wr: tuple[Pose, Pose],
    phi: float,
    xi_L_c: np.ndarray,
    xi_R_c: np.ndarray,
    relative: np.ndarray,
) -> None:
    """``relative`` (the grasp as made) replaces the demonstrated ``xi_rel``; the follower
    follows the leader's target (the object keeps the relative pose); the leader is
    unchanged, in both asymmetric categories and for either sym leader."""
    for category, leader in (
        (Category.ASYM_R_DOM, None),
        (Category.ASYM_L_DOM, None),
        (Category.SYM, Hand.LEFT),
        (Category.SYM, Hand.RIGHT),
    ):
        gen = MotionGenerator(_task(sl, sr, _segment(category, wl, wr)))
        plain = gen.targets(_step(leader=leader), phi, phi, xi_L_c, xi_R_c)
        out = gen.targets(_step(leader=leader), phi, phi, xi_L_c, xi_R_c, relative=relative)
        np.testing.assert_allclose(out.xi_rel, relative, atol=1e-12)
        if plain.leader is Hand.LEFT:
            np.testing.assert_array_equal(out.left, plain.left)
            np.testing.assert_allclose(out.right, out.left @ relative, atol=1e-9)
        else:
            np.testing.assert_array_equal(out.right, plain.right)
            np.testing.assert_allclose(out.left, out.right @ inverse(relative), atol=1e-9)


@given(pose_st, pose_st, two_poses, two_poses, phase_st, matrix_st)
def test_a_held_shared_pair_keeps_its_midpoint_with_the_grasps_relative_pose(
    sl: Pose,
    sr: Pose,
    wl: tuple[Pose, Pose],
    wr: tuple[Pose, Pose],
    phi: float,
    relative: np.ndarray,
) -> None:
    seg = _segment(Category.SYM, wl, wr, grounding=Grounding.SHARED)
    gen = MotionGenerator(_task(sl, sr, seg))
    xi_L_d, xi_R_d = gen.plan.desired(0, Hand.LEFT, phi), gen.plan.desired(0, Hand.RIGHT, phi)
    plain = gen.targets(_step(), phi, phi, xi_L_d, xi_R_d)
    out = gen.targets(_step(), phi, phi, xi_L_d, xi_R_d, relative=relative)
    np.testing.assert_allclose(inverse(out.left) @ out.right, relative, atol=1e-9)
    np.testing.assert_allclose(
        out.left[:3, 3] + out.right[:3, 3], plain.left[:3, 3] + plain.right[:3, 3], atol=1e-9
    )


def test_global_hands_ignore_the_grasps_relative_pose() -> None:
    a, b = Pose((0.4, 0.2, 0.1)), Pose((0.4, -0.2, 0.1))
    gen = MotionGenerator(_task(a, b, _segment(Category.UNCOORD_BI, (a,), (b,))))
    relative = Pose((0.0, -0.5, 0.0)).matrix()
    m = (a.matrix(), b.matrix())
    plain = gen.targets(_step(), 0.5, 0.5, *m)
    out = gen.targets(_step(), 0.5, 0.5, *m, relative=relative)
    np.testing.assert_array_equal(out.left, plain.left)
    np.testing.assert_array_equal(out.right, plain.right)
    np.testing.assert_array_equal(out.xi_rel, plain.xi_rel)
