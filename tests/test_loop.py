"""The control loop (controller.loop.ControlLoop) on any plant: the protocol calls it makes
per period, completion, the time budget, stalls (with push windows and with or without the
plant's explanation), divergence from the plant's health check, and grasp events."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from controller.loop import (
    HEALTH_EVERY_STEPS,
    OUTCOMES,
    ControlLoop,
    Drop,
    GraspMiss,
    HoldEvent,
    grasp_runs,
)
from controller.pinocchio_plant import PinocchioPlant, pinocchio_loop
from controller.plant import SensedState
from controller.task_controller import TaskController
from petrinet_bim.validation import ValidatedTask, validate_task
from spatial_graph.bundled import load_bundled
from spatial_graph.errors import ConfigurationError
from spatial_graph.loader import load_task
from spatial_graph.vocabulary import Hand

DATA = Path(__file__).parent / "data" / "infeasible"

_HOLD_TASK = """
version: 1
name: hold-and-let-go
start:
  left:  {position: [0.42, 0.20, 0.05], rpy: [0, 0, 0]}
  right: {position: [0.42, -0.20, 0.05], rpy: [0, 0, 0]}
objects:
  - {name: pin, shape: cylinder, size: [0.025, 0.30], mass: 0.5, max_force: 40}
segments:
  - name: hold
    category: sym
    grounding: leader-switch
    duration: 0.5
    hold: {left: pin, right: pin}
    left:
      waypoints:
        - {t: 0.5, position: [0.42, 0.20, 0.08], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 0.5, position: [0.42, -0.20, 0.08], rpy: [0, 0, 0]}
  - name: let go
    category: uncoord_bi
    duration: 0.5
    left:
      waypoints:
        - {t: 0.5, position: [0.42, 0.22, 0.12], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 0.5, position: [0.42, -0.22, 0.12], rpy: [0, 0, 0]}
"""


class CountingPlant:
    """The Plant protocol alone (no stall explanation, no grasps), delegated to a
    :class:`PinocchioPlant`, counting the calls; its health fails from ``sick_at`` [s]."""

    def __init__(self, inner: PinocchioPlant, sick_at: float | None = None) -> None:
        self.inner = inner
        self.sick_at = sick_at
        self.calls = dict.fromkeys(("sense", "apply", "step", "tcp_poses", "health"), 0)

    @property
    def time(self) -> float:
        return self.inner.time

    def sense(self) -> SensedState:
        self.calls["sense"] += 1
        return self.inner.sense()

    def apply(self, tau: np.ndarray) -> None:
        self.calls["apply"] += 1
        self.inner.apply(tau)

    def step(self) -> None:
        self.calls["step"] += 1
        self.inner.step()

    def tcp_poses(self) -> np.ndarray:
        self.calls["tcp_poses"] += 1
        return self.inner.tcp_poses()

    def health(self) -> str | None:
        self.calls["health"] += 1
        if self.sick_at is not None and self.inner.time > self.sick_at:
            return "the test plant feels unwell"
        return None


class GrippingPlant(CountingPlant):
    """A :class:`CountingPlant` with grasp hooks that remember what they were told."""

    def __init__(self, inner: PinocchioPlant) -> None:
        super().__init__(inner)
        self.told: list[HoldEvent] = []

    def hold(self, event: HoldEvent) -> None:
        self.told.append(event)

    def release(self, event: HoldEvent) -> None:
        self.told.append(event)


class MissingPlant(GrippingPlant):
    """A :class:`GrippingPlant` whose right hand never arrives at the object."""

    def hold(self, event: HoldEvent) -> GraspMiss | None:  # type: ignore[override]
        super().hold(event)
        if event.hand_index == 1:
            return GraspMiss(0.084, (0.42, -0.2, 0.05), "grasp missed: the right hand is far")
        return None


class DroppingPlant(GrippingPlant):
    """A :class:`GrippingPlant` that reports a drop of the pin from ``drop_at`` [s]."""

    def __init__(self, inner: PinocchioPlant, drop_at: float) -> None:
        super().__init__(inner)
        self.drop_at = drop_at
        self.asked = 0

    def dropped(self) -> Drop | None:
        self.asked += 1
        if self.inner.time < self.drop_at:
            return None
        return Drop("pin", Hand.LEFT, self.drop_at, 12.5, "dropped: the pin fell")


def _parts(validated: ValidatedTask) -> tuple[TaskController, PinocchioPlant]:
    """The controller and plant :func:`pinocchio_loop` builds for ``validated``."""
    built = pinocchio_loop(validated)
    return built.controller, built.plant  # type: ignore[return-value]


def test_each_period_makes_the_same_few_plant_calls() -> None:
    ctrl, inner = _parts(validate_task(load_bundled("uni-r")))
    plant = CountingPlant(inner)
    loop = ControlLoop(ctrl, plant)
    steps = 95
    for _ in range(steps):
        assert loop.step()
    assert plant.calls == {
        "sense": steps,
        "apply": steps,
        "step": steps,
        "tcp_poses": 1,
        "health": -(-steps // HEALTH_EVERY_STEPS),
    }
    assert loop.n == steps and loop.outcome is None


def test_a_completed_run_settles_then_stops() -> None:
    ctrl, inner = _parts(validate_task(load_bundled("uni-r")))
    loop = ControlLoop(ctrl, CountingPlant(inner), settle_s=0.5)
    assert loop.run().outcome == "completed"
    assert loop.completion_time_s is not None
    assert loop.last_time == pytest.approx(loop.completion_time_s + 0.5, abs=0.002)
    assert not loop.step()  # nothing more happens


def test_a_failed_health_check_diverges_at_once() -> None:
    ctrl, inner = _parts(validate_task(load_bundled("uni-r")))
    loop = ControlLoop(ctrl, CountingPlant(inner, sick_at=0.5))
    assert loop.run().outcome == "diverged"
    assert loop.cause is not None and "unwell" in loop.cause
    assert loop.stall is None and loop.completion_time_s is None
    assert 0.5 <= loop.last_time < 0.5 + 0.002 * HEALTH_EVERY_STEPS


def test_the_time_budget_stops_an_unfinished_run() -> None:
    ctrl, inner = _parts(validate_task(load_bundled("uni-r")))
    loop = ControlLoop(ctrl, CountingPlant(inner), max_time_s=0.5)
    assert loop.run().outcome == "stalled"
    assert loop.stall is not None and loop.stall.hand is None
    assert loop.completion_time_s is None and loop.n == pytest.approx(500, abs=1)


def test_a_stall_blames_the_paused_hand_even_without_an_explanation() -> None:
    ctrl, inner = _parts(validate_task(load_task(DATA / "out-of-reach.yaml")))
    loop = ControlLoop(ctrl, CountingPlant(inner), stall_s=1.0)
    assert loop.run().outcome == "stalled"
    stall = loop.stall
    assert stall is not None and stall.hand is Hand.LEFT
    assert stall.error_mm > 10 and stall.cause
    assert loop.last_time == pytest.approx(stall.since_s + 1.0, abs=0.01)
    assert loop.cause is not None and stall.cause in loop.cause


def test_no_stall_is_declared_while_a_push_acts() -> None:
    ctrl, inner = _parts(validate_task(load_task(DATA / "out-of-reach.yaml")))
    loop = ControlLoop(
        ctrl, CountingPlant(inner), stall_s=1.0, max_time_s=4.0, push_windows=[(0.0, 10.0)]
    )
    assert loop.run().outcome == "stalled"
    assert loop.stall is not None and loop.stall.hand is None  # the budget, not a hand
    assert loop.n == pytest.approx(4000, abs=1)


def test_grasps_are_told_to_the_plant_and_reported(tmp_path: Path) -> None:
    path = tmp_path / "hold.yaml"
    path.write_text(_HOLD_TASK)
    validated = validate_task(load_task(path))
    ctrl, inner = _parts(validated)
    plant = GrippingPlant(inner)
    loop = ControlLoop(ctrl, plant)
    report = loop.run()
    assert report.outcome == "completed" and report.periods == loop.n
    assert plant.told == loop.hold_events == list(report.hold_events)
    with pytest.raises(dataclasses.FrozenInstanceError):
        report.outcome = "stalled"  # type: ignore[misc]
    kinds = [(e.kind, e.object, e.hand_index) for e in loop.hold_events]
    assert kinds == [
        ("hold", "pin", 0),
        ("hold", "pin", 1),
        ("release", "pin", 0),
        ("release", "pin", 1),
    ]
    runs = set(grasp_runs(validated.task))
    assert {e.run for e in loop.hold_events} == runs
    held, released = loop.hold_events[0].t, loop.hold_events[2].t
    assert held == 0.0 and released == pytest.approx(0.5, abs=0.05)


def test_a_plant_without_grasp_hooks_still_reports_the_grasps(tmp_path: Path) -> None:
    path = tmp_path / "hold.yaml"
    path.write_text(_HOLD_TASK)
    ctrl, inner = _parts(validate_task(load_task(path)))
    loop = ControlLoop(ctrl, CountingPlant(inner))
    assert loop.run().outcome == "completed"
    assert [e.kind for e in loop.hold_events] == ["hold", "hold", "release", "release"]


def test_bad_settings_are_configuration_errors() -> None:
    ctrl, inner = _parts(validate_task(load_bundled("uni-r")))
    for bad in ({"stall_s": 0.0}, {"settle_s": float("nan")}, {"max_time_s": -1.0}):
        with pytest.raises(ConfigurationError):
            ControlLoop(ctrl, inner, **bad)  # type: ignore[arg-type]
    with pytest.raises(ConfigurationError, match="plant"):
        ControlLoop(ctrl, object())  # type: ignore[arg-type]
    with pytest.raises(ConfigurationError, match="TaskController"):
        ControlLoop(object(), inner)  # type: ignore[arg-type]


def test_a_missed_grasp_stalls_at_once_blaming_that_hand(tmp_path: Path) -> None:
    path = tmp_path / "hold.yaml"
    path.write_text(_HOLD_TASK)
    ctrl, inner = _parts(validate_task(load_task(path)))
    loop = ControlLoop(ctrl, MissingPlant(inner))
    report = loop.run()
    assert report.outcome == "stalled" and report.completion_time_s is None
    assert report.periods == 1  # the grasps are made at t = 0: the run stops there
    assert report.stall is not None and report.stall.hand is Hand.RIGHT
    assert report.stall.error_mm == pytest.approx(84.0)
    assert report.stall.target == (0.42, -0.2, 0.05)
    assert report.stall.cause == "grasp missed: the right hand is far"
    assert report.cause == "grasp missed: the right hand is far at t = 0.00 s"


def test_a_drop_ends_the_run_dropped_never_completed(tmp_path: Path) -> None:
    path = tmp_path / "hold.yaml"
    path.write_text(_HOLD_TASK)
    ctrl, inner = _parts(validate_task(load_task(path)))
    plant = DroppingPlant(inner, drop_at=0.3)
    loop = ControlLoop(ctrl, plant)
    report = loop.run()
    assert "dropped" in OUTCOMES
    assert report.outcome == "dropped" and report.cause == "dropped: the pin fell"
    assert report.completion_time_s is None and report.stall is None
    assert report.drop is not None and report.drop.to_json() == {
        "object": "pin",
        "hand": "left",
        "t": 0.3,
        "internal_force_N": 12.5,
    }
    assert report.last_time_s == pytest.approx(0.3, abs=2e-3)
    assert plant.asked == report.periods  # asked after every period's step


def test_an_object_free_task_never_asks_for_drops() -> None:
    ctrl, inner = _parts(validate_task(load_bundled("uni-r")))
    plant = DroppingPlant(inner, drop_at=0.0)
    assert ControlLoop(ctrl, plant, max_time_s=0.05).run().outcome == "stalled"  # budget
    assert plant.asked == 0
