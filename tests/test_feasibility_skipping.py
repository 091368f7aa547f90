"""The feasibility check skips collision queries (conservative advancement, merged gripper
hulls): the skipping must never hide a problem. Against the check that queries every pair
(and every geometry against every box) at every sample, random plans give the same
problems: the same verdict, the same first violation, the same messages and times."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from controller.feasibility import _Clearance, check_feasibility, collision_model
from controller.robot_model import load_arm_model
from spatial_graph.model import HandSpec, Pose, Scene, SceneBox, Segment, Table, Task, Waypoint
from spatial_graph.vocabulary import Category, SpatialType

G, U = SpatialType.GLOBAL, SpatialType.UNSPECIFIED
START_L, START_R = (0.40, 0.22, 0.10), (0.40, -0.22, 0.10)


def _position(side: float) -> st.SearchStrategy[tuple[float, float, float]]:
    """Targets that bring the hands together or across (side +1 left, -1 right)."""
    return st.tuples(
        st.floats(0.25, 0.65),
        st.floats(-0.3, 0.35).map(lambda y: side * y),
        st.floats(-0.15, 0.3),
    )


@st.composite
def _pose(draw: st.DrawFn, side: float) -> Pose:
    rpy = draw(st.tuples(*(st.floats(-0.6, 0.6) for _ in range(3))))
    return Pose.from_rpy(draw(_position(side)), rpy)


@st.composite
def _segment(draw: st.DrawFn, k: int) -> Segment:
    duration = draw(st.sampled_from([0.4, 0.8, 1.5]))
    category = draw(st.sampled_from([Category.UNCOORD_BI, Category.UNI_L, Category.UNI_R]))

    def spec(side: float, acts: bool) -> HandSpec:
        if not acts:
            return HandSpec(U, U, ())
        n = draw(st.integers(1, 2))
        times = [duration * (i + 1) / n for i in range(n)]
        return HandSpec(G, G, tuple(Waypoint(t, draw(_pose(side))) for t in times))

    left = spec(1.0, category is not Category.UNI_R)
    right = spec(-1.0, category is not Category.UNI_L)
    return Segment(f"s{k}", category, duration, left, right)


@st.composite
def plans(draw: st.DrawFn, scene: bool = False) -> Task:
    """One or two segments of targets near, beside or across the other hand (and, with
    ``scene``, a table at a drawn height under the hands)."""
    segments = tuple(draw(_segment(k)) for k in range(draw(st.integers(1, 2))))
    extra = {}
    if scene:
        top = draw(st.floats(-0.12, 0.05))
        extra["scene"] = Scene(Table((0.55, 0.0, top - 0.02), (0.25, 0.5, 0.02)))
    return Task("random", Pose(START_L), Pose(START_R), segments, **extra)


def _problems(task: Task, robot: str, exhaustive: bool) -> list[tuple]:
    report = check_feasibility(task, robot, exhaustive=exhaustive)
    return [(p.code, p.segment, p.hand, p.time, p.message) for p in report.problems]


@pytest.mark.parametrize("robot", ["talos", "pr2"])
@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(task=plans())
def test_skipping_finds_what_querying_every_pair_finds(robot: str, task: Task) -> None:
    assert _problems(task, robot, False) == _problems(task, robot, True)


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(task=plans(scene=True))
def test_skipping_finds_every_table_contact(task: Task) -> None:
    assert _problems(task, "talos", False) == _problems(task, "talos", True)


def _first_colliding(coll, q_pin: np.ndarray) -> int | None:  # type: ignore[no-untyped-def]
    """The first colliding pair by index, every pair queried."""
    pin.computeDistances(coll.model, coll.data, coll.geometry, coll.geometry_data, q_pin)
    dists = np.array([r.min_distance for r in coll.geometry_data.distanceResults])
    touching = np.flatnonzero(dists <= 0.0)
    return int(touching[0]) if len(touching) else None


def _walk(robot: str, seed: int, steps: int = 150) -> int:
    """A random joint walk that swings the arms into each other and apart, asserting at
    every step that the skipping check names the exhaustive check's first colliding pair
    (or none); the number of colliding steps."""
    arm = load_arm_model(robot)
    coll = collision_model(robot)
    rng = np.random.default_rng(seed)
    lower, upper = arm.q_lower, arm.q_upper
    q = np.array(arm.nominal_q, dtype=float)
    goal = rng.uniform(lower, upper)
    clearance = _Clearance(coll)
    dq = None
    collided = 0
    for step in range(steps):
        if step % 30 == 0:
            goal = rng.uniform(lower, upper)
        q_pin = np.empty(arm.nq)
        q_pin[arm.pin_index if arm.pin_index is not None else slice(None)] = q
        expected = _first_colliding(coll, q_pin)
        assert clearance.check(q_pin, dq) == expected, step
        collided += expected is not None
        new = np.clip(q + np.clip(goal - q, -0.06, 0.06) * rng.uniform(0.3, 1.0), lower, upper)
        dq = np.abs(new - q)
        q = new
    assert clearance.queries < steps * len(coll.pair_links) / 3  # it does skip
    return collided


@pytest.mark.parametrize("robot", ["talos", "pr2", "g1"])
@settings(max_examples=6, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_every_sample_of_a_random_walk_gets_the_exhaustive_answer(robot: str, seed: int) -> None:
    _walk(robot, seed)


@pytest.mark.parametrize("robot", ["talos", "pr2", "g1"])
def test_the_random_walks_do_collide(robot: str) -> None:
    """The walks are no empty test: the arms do run into each other on the way."""
    assert sum(_walk(robot, seed) for seed in range(3)) > 10


@pytest.mark.parametrize("robot", ["talos", "pr2"])
def test_a_merged_hull_is_never_farther_than_its_parts(robot: str) -> None:
    """The distance of a group's merged hulls bounds each of its pairs' from below."""
    coll = collision_model(robot)
    groups = coll.groups
    assert groups is not None and groups.members
    arm = load_arm_model(robot)
    rng = np.random.default_rng(1)
    for _ in range(20):
        q = rng.uniform(arm.q_lower, arm.q_upper)
        q_pin = np.empty(arm.nq)
        q_pin[arm.pin_index if arm.pin_index is not None else slice(None)] = q
        pin.computeDistances(coll.model, coll.data, coll.geometry, coll.geometry_data, q_pin)
        parts = np.array([r.min_distance for r in coll.geometry_data.distanceResults])
        pin.computeDistances(coll.model, coll.data, groups.geometry, groups.geometry_data, q_pin)
        merged = np.array([r.min_distance for r in groups.geometry_data.distanceResults])
        for g, members in enumerate(groups.members):
            assert merged[g] <= parts[members].min() + 1e-6
    # every pair is in exactly one group or alone
    every = np.concatenate([*groups.members, groups.single])
    assert sorted(every.tolist()) == list(range(len(coll.pair_links)))
    assert (groups.levers >= 0).all()


def test_the_talos_grippers_are_one_hull_each() -> None:
    """The welded gripper parts of TALOS: 121 pairs of the two grippers in one group."""
    groups = collision_model("talos").groups
    assert groups is not None
    assert max(len(m) for m in groups.members) == 121
    assert len(groups.members) + len(groups.single) < len(collision_model("talos").pair_links) / 3


def test_a_box_at_the_start_of_a_plan_is_seen_by_both_checks() -> None:
    """A shelf through which the left hand rises: the same hits, skipping or not."""
    seg = Segment(
        "reach",
        Category.UNI_L,
        1.0,
        HandSpec(G, G, (Waypoint(1.0, Pose((0.42, 0.22, 0.2))),)),
        HandSpec(U, U, ()),
    )
    shelf = SceneBox("shelf", (0.45, 0.22, 0.15), (0.1, 0.1, 0.01))
    task = Task(
        "shelf",
        Pose(START_L),
        Pose(START_R),
        (seg,),
        scene=Scene(Table((0.55, 0.0, -0.2), (0.25, 0.5, 0.02)), (shelf,)),
    )
    fast = _problems(task, "talos", False)
    assert fast == _problems(task, "talos", True)
    assert [(p[0].value, p[1]) for p in fast] == [("collision", 1)]
    assert "enters the box 'shelf'" in fast[0][4] and "at worst" in fast[0][4]
