"""Short versions of the experiments (1 seed, 4 s motion, 1.5 s push) and their pattern.

The full runs are for ``bimanual experiment``; here the Table V setup is shortened so the
module stays well under a minute on two cores, and the qualitative pattern of the paper's
Table V is asserted: under the push on the left wrist ``uncoord_bi`` keeps ``e_a,R`` small
while ``e_rel`` grows, ``asym_l_dom`` keeps ``e_a,R`` small, ``asym_r_dom`` and ``sym`` keep
``e_rel`` small.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bimanual.experiments import baselines, parallel, scenarios, table5
from petrinet_bim.modes import Mode
from petrinet_bim.validation import validate_task
from sim.runner import MODE_CODES
from spatial_graph.bundled import load_bundled
from spatial_graph.vocabulary import Category, Hand, SpatialType

pytestmark = pytest.mark.slow  # experiments: many simulated runs

SHORT = table5.Table5Config(duration_s=4.0, push_t0=1.5, push_t1=3.0, seeds=1)


def _numbers(result: table5.Table5Result) -> list[tuple]:
    return [
        tuple(v for k, v in dataclasses.asdict(r).items() if k != "result") for r in result.runs
    ]


@pytest.fixture(scope="module")
def short_table() -> table5.Table5Result:
    return table5.run_table5(SHORT, workers=2, desc=None)


# ---------------------------------------------------------------- the parallel runner


def _square(x: int) -> int:
    return x * x


def _fail(x: int) -> int:
    raise ValueError(f"bad {x}")


def test_run_jobs_sorted_by_key_whatever_the_workers() -> None:
    jobs = [parallel.Job((k % 3, -k), _square, (k,)) for k in range(7)]
    one = parallel.run_jobs(jobs, 1, desc=None)
    two = parallel.run_jobs(list(reversed(jobs)), 2, desc=None)
    assert one == two
    assert [k for k, _ in one] == sorted(j.key for j in jobs)
    assert dict(one)[(1, -4)] == 16


def test_run_jobs_errors() -> None:
    with pytest.raises(ValueError, match="unique"):
        parallel.run_jobs([parallel.Job(1, _square, (1,)), parallel.Job(1, _square, (2,))])
    with pytest.raises(ValueError, match="at least 1"):
        parallel.run_jobs([], 0)
    with pytest.raises(parallel.JobError, match="bad 3") as info:
        parallel.run_jobs([parallel.Job("a", _square, (2,)), parallel.Job("b", _fail, (3,))], 2)
    assert info.value.key == "b"


# ---------------------------------------------------------------- Table V


def test_reference_tasks_follow_table_ii() -> None:
    g, r = SpatialType.GLOBAL, SpatialType.RELATIVE
    expect = {
        "uncoord_bi": ((g, g), (g, g)),
        "asym_l_dom": ((r, r), (g, g)),
        "asym_r_dom": ((g, g), (r, r)),
        "sym": ((r, r), (r, r)),
    }
    for cat, (left, right) in expect.items():
        task = table5.reference_task(cat, SHORT)
        seg = task.segments[0]
        assert seg.category is Category.parse(cat)
        assert (seg.left.trajectory, seg.left.goal) == left
        assert (seg.right.trajectory, seg.right.goal) == right
        assert task.start_left.position == (SHORT.x, SHORT.y_offset, SHORT.z_start)
        assert seg.right.waypoints[-1].pose.position == (SHORT.x, -SHORT.y_offset, SHORT.z_end)
        validate_task(task)  # raises when invalid
    with pytest.raises(ValueError, match="valid"):
        table5.reference_task("uni_l")
    with pytest.raises(ValueError):
        table5.Table5Config(push_t0=5.0, push_t1=4.0)


def test_left_push_is_minus_z_on_the_left_wrist() -> None:
    push = table5.left_push()
    assert (push.hand, push.t0, push.t1, push.force) == (Hand.LEFT, 3.0, 7.0, (0.0, 0.0, -100.0))


def test_unperturbed_errors_are_small(short_table: table5.Table5Result) -> None:
    for cat in table5.CATEGORIES:
        row = short_table.row(cat, False)
        assert max(row.e_a_L, row.e_a_R, row.e_rel) < 5.0, row


def test_push_displaces_the_left_hand(short_table: table5.Table5Result) -> None:
    for cat in table5.CATEGORIES:
        assert short_table.row(cat, True).e_a_L > 3 * short_table.row(cat, False).e_a_L


def test_uncoord_bi_right_unaffected_relative_error_grows(
    short_table: table5.Table5Result,
) -> None:
    quiet, pushed = short_table.row("uncoord_bi", False), short_table.row("uncoord_bi", True)
    assert pushed.e_a_R < 5.0
    assert pushed.e_rel > max(5.0, 5 * quiet.e_rel)


def test_asym_l_dom_right_leader_stays_on_its_path(short_table: table5.Table5Result) -> None:
    pushed = short_table.row("asym_l_dom", True)
    assert pushed.e_a_R < 5.0
    assert pushed.e_a_R < 0.3 * pushed.e_a_L


def test_sym_right_follows_the_left(short_table: table5.Table5Result) -> None:
    pushed = short_table.row("sym", True)
    assert pushed.e_rel < 0.3 * pushed.e_a_L
    assert pushed.e_rel < 0.3 * short_table.row("uncoord_bi", True).e_rel
    assert pushed.e_a_R > 0.5 * pushed.e_a_L  # it moved with the left hand


def test_asym_r_dom_right_follows_the_left_while_both_act() -> None:
    run = table5.run_one("asym_r_dom", True, 0, SHORT, keep_trace=True)
    r = run.result
    assert r is not None
    done = MODE_CODES[Mode.COMPLETED]
    both_act = (r.mode[:, 0] != done) & (r.mode[:, 1] != done)
    pushed = (r.t >= SHORT.push_t0) & (r.t < SHORT.push_t1)
    assert 1e3 * r.e_rel[both_act & pushed].mean() < 0.3 * 1e3 * r.e_abs[pushed, 0].mean()


def test_asym_r_dom_keeps_e_rel_small_over_the_run(short_table: table5.Table5Result) -> None:
    # the follower runs ahead while its leader is paused, then waits following it until
    # the segment completes jointly, so the relative constraint holds for the whole run
    pushed = short_table.row("asym_r_dom", True)
    assert pushed.e_rel < 0.3 * pushed.e_a_L


def test_table5_identical_with_one_and_two_workers(short_table: table5.Table5Result) -> None:
    one = table5.run_table5(SHORT, categories=("sym", "uncoord_bi"), workers=1, desc=None)
    two = [n for n in _numbers(short_table) if n[0] in ("sym", "uncoord_bi")]
    assert _numbers(one) == two


def test_table5_outputs(short_table: table5.Table5Result, tmp_path) -> None:  # type: ignore[no-untyped-def]
    text = table5.format_table(short_table)
    assert "37.99" in text and "3.40*" in text  # the paper's values beside ours, marked
    data = table5.to_json(short_table)
    assert data["seeds"] == 1
    assert len(data["rows"]) == 8 and len(data["paper"]) == 8
    assert set(data["rows"][0]) == {
        "category",
        "perturbed",
        "e_a_L",
        "e_a_R",
        "e_rel",
        "specs_broken",
    }
    # the category specs of the reference task hold in every seed of every cell
    assert all(r["specs_broken"] == 0 for r in data["rows"])
    paths = table5.write_outputs(short_table, tmp_path)
    names = {p.name for p in paths}
    assert {"table5.md", "table5.csv", "table5.json", "fig10-sym.png"} <= names
    csv = (tmp_path / "table5.csv").read_text().splitlines()
    assert csv[0] == "source,category,perturbed,e_a_L,e_a_R,e_rel" and len(csv) == 17
    assert "**" in (tmp_path / "table5.md").read_text()


# ---------------------------------------------------------------- baselines


def test_baseline_tasks_keep_waypoints_and_validate() -> None:
    task = load_bundled("roll-dough")
    for strategy, cat in (("A", Category.UNCOORD_BI), ("B", Category.SYM)):
        b = baselines.baseline_task(task, strategy)
        assert [s.category for s in b.segments] == [cat] * len(task.segments)
        assert [s.duration for s in b.segments] == [s.duration for s in task.segments]
        for old, new in zip(task.segments, b.segments, strict=True):
            for hand in (Hand.LEFT, Hand.RIGHT):
                if old.hand(hand).waypoints:
                    assert new.hand(hand).waypoints == old.hand(hand).waypoints
        # the unspecified right hand of uni_l holds its start pose
        assert b.segments[0].right.waypoints[0].pose == task.start_right
        validate_task(b)
    assert baselines.baseline_task(task, "categories") is task
    with pytest.raises(ValueError, match="valid"):
        baselines.baseline_task(task, "C")


def test_seeded_pushes_deterministic_and_spread() -> None:
    a = baselines.seeded_pushes(3, 15.0)
    assert a == baselines.seeded_pushes(3, 15.0)
    assert a != baselines.seeded_pushes(4, 15.0)
    for k, p in enumerate(a):
        assert 5.0 * k <= p.t0 < 5.0 * (k + 1)
        assert math.isclose(float(np.linalg.norm(p.force)), 100.0)


def test_baselines_one_seed() -> None:
    cfg = baselines.BaselinesConfig(seeds=1)
    result = baselines.run_baselines(cfg, workers=2, desc=None)
    assert [r.strategy for r in result.runs] == list(baselines.STRATEGIES)
    for r in result.runs:
        assert r.completed and r.coupled_rows > 0
        assert math.isfinite(r.e_rel_max) and r.e_rel_mean <= r.e_rel_max
    rows = baselines.to_json(result)["rows"]
    assert set(rows[0]) == {
        "strategy",
        "seed",
        "seconds",
        "e_rel_max",
        "e_rel_mean",
        "specs_checked",
        "specs_violated",
    }
    # every strategy is held to the original task's 7 category specs
    assert {r["specs_checked"] for r in rows} == {7}
    check = baselines.claim_check(result)
    assert set(check) >= {"time_close_to_A", "e_rel_close_to_B"}


# ---------------------------------------------------------------- scenarios


def test_scenarios_behave_as_in_the_paper(tmp_path) -> None:  # type: ignore[no-untyped-def]
    runs = {r.scenario.name: r for r in scenarios.run_scenarios(workers=2, desc=None)}
    assert sorted(runs) == sorted(scenarios.SCENARIOS)
    for run in runs.values():
        assert run.numbers["completed"]
    # unimanual: the free left hand yields, the right holds its pose
    uni = runs["unimanual"].numbers
    assert uni["left_max_displacement_mm"] > 10.0 and uni["e_a_R_max_mm"] < 5.0
    # uncoordinated: the left hand keeps placing while the right is held
    ev = {e["transition"]: e["t"] for e in runs["uncoordinated"].numbers["events"]}
    assert "s0.pause_R" in ev and ev["s0.finish_L"] < ev["s0.finish_R"]
    assert runs["uncoordinated"].numbers["e_a_L_max_mm"] < 5.0
    # asymmetric: the right keeps stirring relative to the pushed bowl
    asym = runs["asymmetric"].numbers
    assert asym["e_rel_mean_during_push_mm"] < 0.3 * asym["e_a_L_mean_during_push_mm"]
    # symmetric: phases stop for both pushes, the lead goes to the right hand
    names = [e["transition"] for e in runs["symmetric"].numbers["events"]]
    assert "s0.pause_L" in names and "s0.pause_R" in names and "s0.switch_to_R" in names
    paths = scenarios.write_outputs(tuple(runs.values()), tmp_path)
    assert {"symmetric.png", "scenarios.md"} <= {p.name for p in paths}
    with pytest.raises(ValueError, match="valid"):
        scenarios.run_scenario("bimanual")
