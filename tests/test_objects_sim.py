"""Tests of held objects in the simulation (sim.scene, sim.objects, controller.payload):
grasp welds made and released, the load measured, a slip past ``max_force``, a drop onto the
table, the summary and trace columns, and object-free runs unchanged."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bimanual.experiments.objects import strategy_task
from bimanual.outputs import write_outputs
from controller.payload import Payload
from petrinet_bim.validation import validate_task, validate_task_ignoring_objects
from sim.objects import TRACE_FIELDS, grasp_runs
from sim.perturbation import Perturbation
from sim.robot import load_robot
from sim.runner import SimResult, TaskLoop, simulate
from spatial_graph.bundled import load_bundled
from spatial_graph.errors import ErrorCode, TaskInvalid
from spatial_graph.loader import load_task
from spatial_graph.vocabulary import Hand

pytestmark = pytest.mark.slow  # simulated runs with held objects

TABLE_TOP_Z = -0.03  # the test table: centre z -0.05, half-height 0.02
PIN_RADIUS = 0.025
PIN_MASS = 0.8

_TASK = """
version: 1
name: hold-test
start:
  left:  {{position: [0.42, 0.20, 0.05], rpy: [0, 0, 0]}}
  right: {{position: [0.42, -0.20, 0.05], rpy: [0, 0, 0]}}
scene:
  table: {{position: [0.55, 0.0, -0.05], size: [0.25, 0.5, 0.02]}}
objects:
  - {{name: pin, shape: cylinder, size: [0.025, 0.30], mass: {mass}, max_force: {max_force}}}
segments:
  - name: hold
    category: {category}
    duration: 1.0
    hold: {{left: pin, right: pin}}
    left:
      waypoints:
        - {{t: 1.0, position: [0.42, 0.20, 0.08], rpy: [0, 0, 0]}}
    right:
      waypoints:
        - {{t: 1.0, position: [0.42, -0.20, 0.08], rpy: [0, 0, 0]}}
  - name: let go
    category: uncoord_bi
    duration: 1.0
    left:
      waypoints:
        - {{t: 1.0, position: [0.42, 0.22, 0.12], rpy: [0, 0, 0]}}
    right:
      waypoints:
        - {{t: 1.0, position: [0.42, -0.22, 0.12], rpy: [0, 0, 0]}}
"""


def _task(tmp: Path, max_force: float, mass: float = PIN_MASS, category: str = "sym"):  # type: ignore[no-untyped-def]
    """The pin task; ``category`` of its hold other than ``sym`` (hands that do not protect
    what they hold, as baseline A) is validated with the object rules set aside."""
    path = tmp / f"hold-{max_force:g}-{mass:g}-{category}.yaml"
    path.write_text(_TASK.format(max_force=max_force, mass=mass, category=category))
    task = load_task(path)
    return validate_task(task) if category == "sym" else validate_task_ignoring_objects(task)


@pytest.fixture(scope="module")
def held(tmp_path_factory: pytest.TempPathFactory) -> SimResult:
    """The pin held by both hands for 1 s, then let go above the table."""
    return simulate(_task(tmp_path_factory.mktemp("held"), 40.0), seed=0)


@pytest.fixture(scope="module")
def slipped(tmp_path_factory: pytest.TempPathFactory) -> SimResult:
    """A 2 kg pin whose grasps withstand 15 N (less than its weight in one hand), held by
    two independent hands (``uncoord_bi``, as baseline A: in ``sym`` the force law keeps
    it), and a 100 N push down on the left wrist."""
    push = (Perturbation(Hand.LEFT, 0.3, 0.8, (0.0, 0.0, -100.0)),)
    task = _task(tmp_path_factory.mktemp("slip"), 15.0, mass=2.0, category="uncoord_bi")
    return simulate(task, push, seed=0)


def _events(result: SimResult, kind: str) -> list[tuple[float, str | None]]:
    return [(e.t, e.hand) for e in result.object_events if e.kind == kind]


def test_welds_are_made_at_the_start_and_released_after_the_holding_segment(
    held: SimResult,
) -> None:
    grasped = _events(held, "object-grasped")
    released = _events(held, "object-released")
    assert sorted(h for _, h in grasped) == ["left", "right"]
    assert all(t < 0.01 for t, _ in grasped)
    assert sorted(h for _, h in released) == ["left", "right"]
    # released when the hands start the next segment (the first ends at 1 s)
    assert all(1.0 <= t < 1.3 for t, _ in released)
    pin = held.objects[0]
    t_release = released[0][0]
    holding = held.t < t_release
    assert np.all(pin.two_handed[holding]) and not np.any(pin.two_handed[~holding])
    # held: the pin stays between the two TCPs and the grasps carry its weight
    mid = held.measured[holding].mean(axis=1)
    centre = np.stack([pin.column(a) for a in "xyz"], axis=1)[holding]
    assert np.abs(centre - mid).max() < 3e-3
    net_z = pin.column("f_net_z")[holding][100:]
    assert net_z.mean() == pytest.approx(PIN_MASS * 9.81, rel=0.05)


def test_a_released_object_falls_onto_the_table(held: SimResult) -> None:
    pin = held.objects[0]
    assert pin.column("z")[-1] == pytest.approx(TABLE_TOP_Z + PIN_RADIUS, abs=3e-3)
    assert not pin.slipped and not pin.dropped  # a planned release is not a drop
    assert held.outcome == "completed"


def test_the_payload_term_keeps_holding_out_of_the_tracking_error(held: SimResult) -> None:
    # 0.4 kg per hand on the impedance spring would sag millimetres without compensation
    assert 1e3 * held.e_abs.mean() < 1.5


def test_summary_and_trace_carry_the_object(held: SimResult, tmp_path: Path) -> None:
    s = held.summary()
    pin = s["objects"]["pin"]  # type: ignore[index]
    assert set(pin) == {
        "internal_force_max_N",
        "internal_force_mean_N",
        "slipped",
        "dropped",
        "ended",
        "distance_m",
        "rests_on",
        "planned",
    }
    assert pin["ended"] == "placed" and pin["rests_on"] == "table"  # let go above the table
    assert 0.0 <= pin["internal_force_mean_N"] <= pin["internal_force_max_N"] < 40.0
    header = held.csv_header()
    assert header[-len(TRACE_FIELDS) :] == [f"pin_{f}" for f in TRACE_FIELDS]
    assert held.csv_rows().shape == (len(held.t), len(header))
    names = {p.name for p in write_outputs(held, tmp_path)}
    assert {"internal-force.png", "object-events.csv", "object-events.json"} <= names
    assert "object-grasped" in (tmp_path / "object-events.csv").read_text()


def test_internal_force_past_max_force_slips_then_the_pin_drops_and_the_run_ends_dropped(
    slipped: SimResult,
) -> None:
    slips = [e for e in slipped.object_events if e.kind == "object-slipped"]
    assert slips and slips[0].value > 15.0
    assert slipped.objects[0].column("f_int")[:300].max() < 15.0  # held before the push
    assert 0.3 <= slips[0].t < 0.8  # during the push
    assert [e.kind for e in slipped.object_events].count("object-dropped") == 1
    pin = slipped.objects[0]
    assert pin.slipped and pin.dropped
    # the run stops at the drop: the pin has fallen more than 5 cm, onto the table or not
    z = pin.column("z")
    assert z[-1] >= TABLE_TOP_Z + PIN_RADIUS - 3e-3
    assert z[slipped.t >= slips[-1].t][0] - z[-1] > 0.05
    s = slipped.summary()["objects"]["pin"]  # type: ignore[index]
    assert s["slipped"] is True and s["dropped"] is True and s["ended"] == "dropped"
    assert slipped.outcome == "dropped" and not slipped.completed
    drop = slipped.summary()["drop"]
    assert drop["object"] == "pin" and drop["t"] == pytest.approx(slipped.t[-1], abs=2e-3)  # type: ignore[index]
    assert drop["internal_force_N"] == pytest.approx(slips[0].value, abs=1e-3)  # type: ignore[index]
    assert drop["hand"] == slips[-1].hand  # type: ignore[index]
    assert slipped.cause is not None and slipped.cause.startswith("dropped: the pin fell")


def test_an_object_free_task_runs_on_the_robot_alone() -> None:
    vt = validate_task(load_bundled("uni-r"))
    loop = TaskLoop(vt, seed=3)
    assert loop.robot is load_robot() and loop.objects is None
    assert loop.controller.payload is None
    push = (Perturbation(Hand.RIGHT, 1.0, 1.5, (0.0, 30.0, -60.0)),)
    r = simulate(vt, push, seed=3)
    s = r.summary()
    assert s["objects"] == {} and s["object_events"] == []
    # the numbers of this object-free run (same seed, same push) on the robot model alone
    rows = r.csv_rows()
    assert rows.shape == (4201, 36)
    assert s["hands"]["left"]["mean_error_mm"] == pytest.approx(1.9836454194067203, rel=1e-6)  # type: ignore[index]
    assert s["hands"]["right"]["max_error_mm"] == pytest.approx(26.206024889024107, rel=1e-6)  # type: ignore[index]
    assert s["relative"]["mean_error_mm"] == pytest.approx(7.872258201171668, rel=1e-6)  # type: ignore[index]
    # the columns the trace had before the push columns keep their numbers
    assert float(rows[:, :34].sum()) == pytest.approx(52439.59739557793, rel=1e-9)
    # push_L_N, push_R_N: 0 N on the left; |(0, 30, -60)| N on the right for 1.0 <= t < 1.5
    pushed = (r.t >= 1.0) & (r.t < 1.5)
    assert not rows[:, 34].any() and pushed.any()
    np.testing.assert_allclose(rows[:, 35], np.where(pushed, np.hypot(30.0, 60.0), 0.0))


def test_grasp_runs_of_roll_dough() -> None:
    runs = {
        (r.name, r.hand_index, r.first, r.last)
        for r in grasp_runs(load_bundled("roll-dough-objects"))
    }
    assert runs == {("bowl", 0, 0, 0), ("rolling-pin", 0, 2, 2), ("rolling-pin", 1, 2, 2)}


def test_baseline_a_keeps_the_holds_and_validation_rejects_it() -> None:
    a = strategy_task(load_bundled("roll-dough-objects"), "A")
    assert a.segments[2].hold.both == "rolling-pin"
    with pytest.raises(TaskInvalid) as info:
        validate_task(a)
    assert any(p.code is ErrorCode.OBJECT for p in info.value.problems)


@settings(max_examples=50, deadline=None)
@given(
    mass=st.floats(0.05, 5.0),
    offset=st.lists(st.floats(-0.3, 0.3), min_size=3, max_size=3),
    both=st.booleans(),
)
def test_payload_supports_exactly_the_weight(mass: float, offset: list[float], both: bool) -> None:
    """With identity Jacobian blocks the torques are the hands' wrenches: their forces sum
    to the weight, and each moment is its force's moment about the centre of mass."""
    p = Payload(14)
    jac = np.zeros((2, 6, 14))
    jac[0, :, :6] = np.eye(6)
    jac[1, :, 7:13] = np.eye(6)
    rot = np.tile(np.eye(3), (2, 1, 1))
    p.attach(0, "o", mass, np.array(offset))
    if both:
        p.attach(1, "o", mass, -np.array(offset))
    tau = p.torques(jac, np.zeros((2, 3)), rot)
    forces = tau[0:3] + tau[7:10]
    assert forces == pytest.approx([0.0, 0.0, mass * 9.81])
    assert tau[3:6] == pytest.approx(np.cross(offset, tau[0:3]), abs=1e-9)
    p.detach(0)
    p.detach(1)
    assert not p.active and not np.any(p.torques(jac, np.zeros((2, 3)), rot))
