"""The objects experiment against its goals, one seed on TALOS: ours keeps the rolling pin
under the three 100 N pushes, baseline A (validation bypassed) lets it slip."""

from __future__ import annotations

import pytest

from bimanual.experiments.objects import ObjectsConfig, run_one

pytestmark = pytest.mark.slow  # two simulated runs of roll-dough-objects


def test_ours_keeps_the_pin_and_a_lets_it_slip() -> None:
    cfg = ObjectsConfig(seeds=1)
    ours = run_one("categories", 0, cfg, "talos")
    assert ours.outcome == "completed" and ours.validation == "valid"
    assert not ours.slipped and not ours.dropped
    assert ours.internal_force_max_n < 40.0  # the pin's max_force
    assert ours.internal_force_mean_n < 3.0  # near its 2 N squeeze
    assert ours.specs_violated == ()
    a = run_one("A", 0, cfg, "talos")
    assert a.validation == "rejected" and a.slipped
    assert ours.seconds <= 1.03 * a.seconds


@pytest.mark.parametrize(("robot", "strength"), [("talos", 40.0), ("g1", 20.0), ("pr2", 16.0)])
def test_the_pin_gives_at_a_share_of_each_robots_push(robot: str, strength: float) -> None:
    from bimanual.experiments.objects import experiment_task
    from controller.profile import resolve_profile

    task = experiment_task(ObjectsConfig(), resolve_profile(robot))
    pin = task.object("rolling-pin")
    assert pin is not None and pin.max_force == pytest.approx(strength)
    assert task.object("bowl").max_force == 30.0  # other objects as the task file has them


def test_the_task_files_strength_is_kept_on_request() -> None:
    from bimanual.experiments.objects import experiment_task
    from controller.profile import resolve_profile

    task = experiment_task(ObjectsConfig(max_force_per_push=None), resolve_profile("pr2"))
    assert task.object("rolling-pin").max_force == 40.0


@pytest.mark.parametrize("ratio", [0.0, -1.0, float("nan"), float("inf")])
def test_a_strength_ratio_that_is_not_positive_is_refused(ratio: float) -> None:
    from spatial_graph.errors import ConfigurationError

    with pytest.raises(ConfigurationError, match="max_force_per_push"):
        ObjectsConfig(max_force_per_push=ratio)


def test_pushes_while_held_fall_in_the_pins_hold_with_the_baselines_directions() -> None:
    from bimanual.experiments.baselines import seeded_pushes
    from bimanual.experiments.objects import experiment_pushes, held_window
    from spatial_graph.bundled import load_bundled

    task = load_bundled("roll-dough-objects")
    start, end = held_window(task, "rolling-pin")
    assert (start, end) == (6.0, 12.0)  # the third segment, "roll dough"
    for seed in range(5):
        spread = experiment_pushes(ObjectsConfig(), task, seed, 100.0)
        assert spread == seeded_pushes(seed, task.duration, 3, 100.0, 1.0)
        held = experiment_pushes(ObjectsConfig(pushes_while_held=True), task, seed, 100.0)
        assert all(start <= p.t0 and p.t1 <= end for p in held)
        assert [(p.hand, p.force) for p in held] == [(p.hand, p.force) for p in spread]


def test_a_task_where_no_segment_holds_the_object_in_both_hands_has_no_held_window() -> None:
    from bimanual.experiments.objects import held_window
    from spatial_graph.bundled import load_bundled
    from spatial_graph.errors import ConfigurationError

    with pytest.raises(ConfigurationError, match="both hands hold 'bowl'"):
        held_window(load_bundled("roll-dough-objects"), "bowl")
