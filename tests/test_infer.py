"""Inference of categories and spatial types from demonstrations (spatial_graph.infer)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from spatial_graph.demonstration import Demonstration
from spatial_graph.errors import ErrorCode, TaskError
from spatial_graph.infer import CATEGORIES, EvidenceModel, compute_features, infer
from spatial_graph.infer.features import local_linear
from spatial_graph.validate import spatial_problems
from spatial_graph.vocabulary import Category, Grounding, Hand, SpatialType
from tests._demos import demonstration, phase

S = SpatialType


def categories(result) -> list[str]:  # type: ignore[no-untyped-def]
    return [s.category.value for s in result.segments]


# --- each category on a short clean demonstration -----------------------------------------


def test_uni_l_left_moves_alone() -> None:
    demo, _ = demonstration([phase(2.0, left=[0.08, 0.0, -0.05])])
    (seg,) = infer(demo).segments
    assert seg.category is Category.UNI_L
    assert (seg.left, seg.right) == ((S.GLOBAL, S.GLOBAL), (S.UNSPECIFIED, S.UNSPECIFIED))


def test_uni_r_right_moves_alone() -> None:
    demo, _ = demonstration([phase(2.0, right=[0.05, -0.05, 0.05])], objects=False)
    (seg,) = infer(demo).segments
    assert seg.category is Category.UNI_R
    assert not seg.ambiguous or seg.alternatives[0][0] is not Category.SYM


def test_uncoord_bi_both_move_their_own_ways() -> None:
    demo, _ = demonstration([phase(2.5, left=[0.08, 0.0, -0.04], right=[0.0, -0.06, 0.06])])
    (seg,) = infer(demo).segments
    assert seg.category is Category.UNCOORD_BI
    assert seg.evidence["motion"]["independent"] > 0.5  # type: ignore[index]


def test_sym_one_object_in_both_hands_moved_as_one() -> None:
    demo, _ = demonstration(
        [phase(3.0, left=[0.05, 0.0, 0.08], right=[0.05, 0.0, 0.08], hold=("box", "box"))]
    )
    (seg,) = infer(demo).segments
    assert seg.category is Category.SYM
    assert seg.grounding is Grounding.LEADER_SWITCH
    assert seg.hold == {Hand.LEFT: "box", Hand.RIGHT: "box"}
    assert seg.confidence > 0.8
    assert seg.evidence["relative_pose_variation"]["position_mm"] < 5  # type: ignore[index]


@pytest.mark.parametrize(
    ("category", "leader"), [(Category.ASYM_R_DOM, Hand.LEFT), (Category.ASYM_L_DOM, Hand.RIGHT)]
)
def test_asymmetric_leader_holds_the_reference_follower_acts(
    category: Category, leader: Hand
) -> None:
    move = [0.0, 0.05, 0.06] if leader is Hand.RIGHT else [0.0, -0.05, 0.06]
    hold = ("bowl", None) if leader is Hand.LEFT else (None, "bowl")
    kwargs = {leader.other.value: move}
    demo, _ = demonstration([phase(2.5, hold=hold, **kwargs)])
    (seg,) = infer(demo).segments
    assert seg.category is category
    follower = seg.right if leader is Hand.LEFT else seg.left
    assert follower == (S.RELATIVE, S.RELATIVE)


def test_loosely_the_hand_that_ends_next_to_the_other_has_the_relative_goal() -> None:
    # the right hand heads for the left hand and ends 10 cm from it (pour next to the cup)
    # while the left moves a little on its own
    demo, _ = demonstration([phase(2.5, left=[0.03, -0.02, 0.0], right=[0.03, 0.30, 0.0])])
    (seg,) = infer(demo).segments
    assert seg.category is Category.LOOSELY
    assert seg.right == (S.GLOBAL, S.RELATIVE) and seg.left == (S.GLOBAL, S.GLOBAL)
    assert seg.sync is not None and seg.sync.value == "both"  # both hands start and stop together
    assert spatial_problems(infer(demo).task()) == ()
    # mirrored: the left hand has the relative goal
    demo, _ = demonstration([phase(2.5, left=[0.03, -0.30, 0.0], right=[0.03, 0.02, 0.0])])
    (seg,) = infer(demo).segments
    assert seg.category is Category.LOOSELY and seg.left == (S.GLOBAL, S.RELATIVE)


def test_hands_that_end_apart_are_not_loosely_even_if_one_heads_inwards() -> None:
    demo, _ = demonstration([phase(2.5, left=[0.03, -0.02, 0.0], right=[0.03, 0.08, 0.0])])
    (seg,) = infer(demo).segments
    assert seg.category is Category.UNCOORD_BI
    # a researcher who expects loosely segments raises its prior
    prior = {c: (50.0 if c is Category.LOOSELY else 1.0) for c in CATEGORIES}
    (seg,) = infer(demo, model=EvidenceModel(prior=prior)).segments
    assert seg.category is Category.LOOSELY


def test_a_follower_carried_by_its_moving_leader_is_asymmetric() -> None:
    # the left (leader, holding the bowl) turns and moves; the right follows it rigidly and
    # adds a small motion of its own: explained in the leader's frame, not the world's
    demo, _ = demonstration(
        [
            phase(
                3.0,
                left=[0.06, 0.0, 0.04],
                right=[0.06 + 0.03, 0.0, 0.04],
                hold=("bowl", None),
            )
        ]
    )
    (seg,) = infer(demo).segments
    assert seg.category is Category.ASYM_R_DOM
    assert seg.evidence["right_in_left_frame_speed_mps"] < seg.evidence["right_speed_mps"]  # type: ignore[operator]


# --- segmentation ----------------------------------------------------------------------


def test_three_phases_give_three_segments_with_boundaries_in_place() -> None:
    demo, ends = demonstration(
        [
            phase(2.0, left=[0.06, -0.04, -0.04]),
            phase(3.0, left=[0.04, 0.0, 0.08], right=[0.04, 0.0, 0.08], hold=("box", "box")),
            phase(2.0, right=[0.0, -0.06, 0.0]),
        ]
    )
    result = infer(demo)
    assert categories(result) == ["uni_l", "sym", "uni_r"]
    for inferred, true in zip([s.end_s for s in result.segments], ends, strict=True):
        assert abs(inferred - true) <= 0.15
    task = result.task("three")
    assert spatial_problems(task) == ()
    assert [s.category for s in task.segments] == [s.category for s in result.segments]


def test_min_segment_merges_short_segments() -> None:
    demo, _ = demonstration(
        [
            phase(2.0, left=[0.06, 0.0, -0.04]),
            phase(1.0, right=[0.0, -0.05, 0.0]),
            phase(2.0, left=[-0.06, 0.0, 0.04]),
        ]
    )
    assert categories(infer(demo, min_segment_s=0.3)) == ["uni_l", "uni_r", "uni_l"]
    assert len(infer(demo, min_segment_s=1.5).segments) == 1


# --- the ambiguity report --------------------------------------------------------------


def test_parallel_motion_without_objects_is_ambiguous_and_prefer_decides() -> None:
    demo, _ = demonstration(
        [phase(3.0, left=[0.05, 0.0, 0.08], right=[0.05, 0.0, 0.08])], objects=False
    )
    (free,) = infer(demo).segments
    assert free.ambiguous
    assert free.category is Category.UNCOORD_BI
    alternatives = dict(free.alternatives)
    assert alternatives[Category.SYM] > free.confidence  # sym explains the kinematics better
    assert "no objects" in str(free.evidence["ambiguity"])
    (coupled,) = infer(demo, prefer="coupled").segments
    assert coupled.ambiguous and coupled.category is Category.SYM
    assert Category.UNCOORD_BI in dict(coupled.alternatives)


def test_shared_object_settles_the_ambiguity() -> None:
    demo, _ = demonstration(
        [phase(3.0, left=[0.05, 0.0, 0.08], right=[0.05, 0.0, 0.08], hold=("pin", "pin"))]
    )
    (seg,) = infer(demo).segments
    assert seg.category is Category.SYM and not seg.ambiguous


def test_json_entry_has_the_documented_keys() -> None:
    demo, _ = demonstration([phase(2.0, left=[0.08, 0.0, -0.05])])
    entry = infer(demo).to_json()["segments"][0]  # type: ignore[index]
    assert {"start_s", "end_s", "category", "left", "right", "hold", "confidence"} <= set(entry)
    assert {"alternatives", "evidence"} <= set(entry)
    assert set(entry["left"]) == {"trajectory", "goal"}
    assert {"left_speed_mps", "right_speed_mps", "coupling_speed_mps"} <= set(entry["evidence"])


# --- bad input -------------------------------------------------------------------------


def _still_and_moving(n: int = 100) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    demo, _ = demonstration([phase(n / 50.0, left=[0.08, 0.0, 0.0])], noise_m=3e-4)
    return demo.t, demo.left, demo.right


def test_too_short_is_an_error() -> None:
    t, left, right = _still_and_moving()
    with pytest.raises(TaskError, match="too short") as exc:
        infer(Demonstration(t[:8], left[:8], right[:8]))
    assert exc.value.code is ErrorCode.NUMERIC


def test_a_hand_with_one_pose_in_every_row_is_an_error() -> None:
    t, left, right = _still_and_moving()
    frozen = np.tile(right[0], (len(t), 1))
    with pytest.raises(TaskError, match="identical in all 101 rows") as exc:
        infer(Demonstration(t, left, frozen))
    assert exc.value.hand is Hand.RIGHT


def test_no_motion_at_all_is_no_action() -> None:
    demo, _ = demonstration([phase(2.0)], noise_m=3e-4)
    with pytest.raises(TaskError, match="neither hand moves") as exc:
        infer(demo)
    assert exc.value.code is ErrorCode.NO_ACTION


def test_non_finite_and_backwards_times_name_the_row() -> None:
    t, left, right = _still_and_moving()
    bad = left.copy()
    bad[40, 2] = np.nan
    with pytest.raises(TaskError, match="row 41"):
        Demonstration(t, bad, right)
    back = t.copy()
    back[30] = back[29]
    with pytest.raises(TaskError, match="row 31"):
        Demonstration(back, left, right)


@pytest.mark.parametrize("value", [-1.0, float("nan")])
def test_bad_min_segment_is_a_numeric_error(value: float) -> None:
    t, left, right = _still_and_moving()
    with pytest.raises(TaskError) as exc:
        infer(Demonstration(t, left, right), min_segment_s=value)
    assert exc.value.code is ErrorCode.NUMERIC


def test_objects_must_match_the_samples() -> None:
    t, left, right = _still_and_moving()
    with pytest.raises(TaskError, match="one object"):
        Demonstration(t, left, right, {Hand.LEFT: ("box",)})


# --- features --------------------------------------------------------------------------


def test_local_linear_is_exact_on_lines_even_when_sampling_is_uneven() -> None:
    t = np.cumsum(np.random.default_rng(1).uniform(0.01, 0.03, 200))
    x = np.column_stack([3.0 * t - 1.0, -0.5 * t])
    value, slope = local_linear(t, x, 0.4)
    assert np.allclose(value, x) and np.allclose(slope, [[3.0, -0.5]])


def test_coupling_speed_is_zero_for_a_rigidly_turning_pair() -> None:
    t = np.linspace(0.0, 3.0, 151)
    angle = 0.4 * t / 3.0  # the pair turns about the vertical through its middle
    centre = np.array([0.42, 0.0, 0.1])
    rows = {}
    for h, y in ((Hand.LEFT, 0.2), (Hand.RIGHT, -0.2)):
        p = centre + np.column_stack([-y * np.sin(angle), y * np.cos(angle), np.zeros_like(t)])
        rows[h] = np.column_stack([p, np.zeros_like(t), np.zeros_like(t), angle])
    f = compute_features(Demonstration(t, rows[Hand.LEFT], rows[Hand.RIGHT]))
    inner = slice(20, -20)
    assert np.all(f.speed[Hand.LEFT][inner] > 0.02)
    assert np.all(f.coupling_speed[inner] < 1e-4)  # second order: the path curves
    assert np.all(f.speed_in_other[Hand.RIGHT][inner] < 1e-3)  # 1 mm/s against 27 mm/s


# --- invariants ------------------------------------------------------------------------

displacement = st.lists(st.floats(-0.08, 0.08), min_size=3, max_size=3)
maybe = st.one_of(st.none(), displacement)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(st.tuples(st.floats(1.3, 2.5), maybe, maybe, st.booleans()), min_size=1, max_size=4),
    st.sampled_from(["free", "coupled"]),
)
def test_segments_tile_the_demonstration_and_the_task_is_valid(phases, prefer) -> None:  # type: ignore[no-untyped-def]
    spec = [
        phase(d, left=a, right=b, hold=("o", "o") if shared else (None, None))
        for d, a, b, shared in phases
    ]
    demo, _ = demonstration(spec, noise_m=1e-3)
    try:
        result = infer(demo, prefer=prefer)
    except TaskError as exc:  # a demonstration in which nothing moves
        assert exc.code is ErrorCode.NO_ACTION
        return
    segs = result.segments
    assert segs[0].start_s == demo.start_time and segs[-1].end_s == demo.end_time
    assert all(a.end_s == b.start_s for a, b in zip(segs, segs[1:], strict=False))
    assert all(s.duration >= 0.5 - 1e-9 for s in segs) or len(segs) == 1
    for s in segs:
        assert 0.0 <= s.confidence <= 1.0
        confidences = [p for _, p in s.alternatives]
        assert confidences == sorted(confidences, reverse=True)
        assert s.category not in dict(s.alternatives)
    assert spatial_problems(result.task()) == ()


@settings(max_examples=30, deadline=None)
@given(
    st.lists(st.lists(st.floats(0.01, 1.0), min_size=3, max_size=3), min_size=2, max_size=40),
    st.floats(0.0, 5.0),
    st.floats(0.0, 5.0),
)
def test_a_higher_switch_penalty_never_adds_segments(rows, low, extra) -> None:  # type: ignore[no-untyped-def]
    from spatial_graph.infer.segmentation import runs, viterbi

    logp = np.log(np.array(rows) / np.sum(rows, axis=1, keepdims=True))
    weights = np.ones(len(rows))
    few = viterbi(logp, weights, low + extra)
    many = viterbi(logp, weights, low)

    def score(states: np.ndarray, penalty: float) -> float:
        return float(logp[np.arange(len(states)), states].sum()) - penalty * (len(runs(states)) - 1)

    assert len(runs(few)) <= len(runs(many))
    # each labelling is optimal for its own penalty
    assert score(many, low) >= score(few, low) - 1e-9
    assert score(few, low + extra) >= score(many, low + extra) - 1e-9


# --- the method's pieces ---------------------------------------------------------------


def test_approach_is_one_towards_the_other_hand_and_minus_one_away() -> None:
    demo, _ = demonstration([phase(2.0, right=[0.0, 0.2, 0.0])])  # right heads for the left
    f = compute_features(demo)
    moving = f.speed[Hand.RIGHT] > 0.05
    assert np.all(f.approach[Hand.RIGHT][moving] > 0.99)
    demo, _ = demonstration([phase(2.0, left=[0.0, 0.2, 0.0])])  # left moves away
    f = compute_features(demo)
    moving = f.speed[Hand.LEFT] > 0.05
    assert np.all(f.approach[Hand.LEFT][moving] < -0.99)


def test_category_posteriors_are_the_states_summed_and_normalised() -> None:
    from spatial_graph.infer.evidence import STATES, collapse, state_posteriors

    demo, _ = demonstration(
        [phase(2.0, left=[0.06, 0.0, 0.0]), phase(2.0, left=[0.0, -0.1, 0.0], right=[0.0, 0.2, 0])]
    )
    result = infer(demo)
    states = state_posteriors(result.features, EvidenceModel())
    assert states.shape == (len(demo.t), len(STATES))
    assert np.allclose(states.sum(axis=1), 1.0)
    assert np.allclose(collapse(states), result.posteriors)
    assert result.posteriors.shape[1] == len(CATEGORIES)


@settings(max_examples=50, deadline=None)
@given(st.floats(0.01, 2.0), st.floats(0.01, 2.0))
def test_the_end_gap_favours_loosely_less_the_further_apart_the_hands_end(a, b) -> None:  # type: ignore[no-untyped-def]
    from spatial_graph.infer.evidence import gap_log_odds

    model = EvidenceModel()
    near, far = sorted((a, b))
    assert float(gap_log_odds(near, model)) >= float(gap_log_odds(far, model))
    assert abs(float(gap_log_odds(near, model))) <= model.gap_clip


def test_exit_rewards_never_reward_a_cut() -> None:
    from spatial_graph.infer.evidence import exit_rewards

    demo, _ = demonstration([phase(2.5, left=[0.03, -0.02, 0.0], right=[0.03, 0.30, 0.0])])
    rewards = exit_rewards(compute_features(demo), EvidenceModel())
    assert np.all(rewards <= 0.0)
    assert np.any(rewards < -1.0)  # the hands start 44 cm apart: loosely may not end there


@settings(max_examples=60, deadline=None)
@given(
    st.integers(2, 6),
    st.integers(2, 3),
    st.floats(0.0, 3.0),
    st.randoms(use_true_random=False),
)
def test_viterbi_with_segment_rewards_is_optimal(n, k, penalty, rnd) -> None:  # type: ignore[no-untyped-def]
    import itertools

    from spatial_graph.infer.segmentation import runs, viterbi

    logp = np.log(np.array([[rnd.uniform(0.05, 1.0) for _ in range(k)] for _ in range(n)]))
    weights = np.array([rnd.uniform(0.5, 1.5) for _ in range(n)])
    exit_ = -np.array([[rnd.uniform(0.0, 2.0) for _ in range(k)] for _ in range(n)])

    def score(states: tuple[int, ...]) -> float:
        s = float(sum(weights[i] * logp[i, c] for i, c in enumerate(states)))
        for a, b, c in runs(np.array(states)):
            s += exit_[b - 1, c] - (penalty if a > 0 else 0.0)
        return s

    best = max(score(p) for p in itertools.product(range(k), repeat=n))
    found = viterbi(logp, weights, penalty, exit_)
    assert score(tuple(int(x) for x in found)) == pytest.approx(best, abs=1e-9)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"explained_sigma": 0.0},
        {"approach_kappa": -1.0},
        {"explained_free": 1.5},
        {"near_gap_m": 0},
    ],
)
def test_bad_evidence_settings_are_refused(kwargs: dict[str, float]) -> None:
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        EvidenceModel(**kwargs)


def test_a_missing_table_row_is_refused() -> None:
    from spatial_graph.infer.evidence import _MOTION

    motion = {k: v for k, v in _MOTION.items() if k != "loosely/left"}
    with pytest.raises(ValueError, match="loosely/left"):
        EvidenceModel(motion=motion)
