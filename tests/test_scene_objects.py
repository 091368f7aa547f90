"""Objects that live in the scene (sim.scene, sim.objects, sim.plant, sim.diagnose): fixed
boxes by name, a resting object under gravity, grasps made by arrival (else ``grasp
missed``), releases left to physics and where the objects ended, the ``dropped`` outcome,
stall causes naming the contact partner, and the grasp wrenches the controller senses.

The tasks are built in Python (a short YAML task, then ``at`` and the boxes set with the
model's dataclasses), each a few simulated seconds."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from bimanual.outputs import write_outputs
from petrinet_bim.validation import ValidatedTask, validate_task
from sim.objects import (
    DROP_HEIGHT_M,
    ENDED,
    PLACE_TOLERANCE_M,
    support_below,
    vertical_half_extent,
)
from sim.runner import SimConfig, SimResult, TaskLoop, simulate
from sim.scene import load_scene
from spatial_graph.loader import load_task
from spatial_graph.model import HeldObject, ObjectShape, Pose, Scene, SceneBox, Table
from spatial_graph.objects import GRASP_TOLERANCE_M, two_handed

pytestmark = pytest.mark.slow  # simulated runs with objects in the scene

#: the box stands on the table: its local z (the grip axis) along world -y, local y up
UPRIGHT = (math.pi / 2, 0.0, 0.0)
HALF = (0.03, 0.06, 0.2)  # half-extents [m]: x, up, along the grip
TABLE = Table((0.42, 0.0, -0.03), (0.15, 0.35, 0.02))  # top at z = -0.01
REST_Z = -0.01 + HALF[1]  # the box's centre resting on the table: 0.05

_TASK = """
version: 1
name: {name}
start:
  left:  {{position: [0.42, 0.20, 0.05], rpy: [0, 0, 0]}}
  right: {{position: [0.42, -0.20, 0.05], rpy: [0, 0, 0]}}
objects:
  - {{name: box, shape: box, size: [0.03, 0.06, 0.2], mass: 0.5, max_force: {max_force}}}
segments:{wait}
  - name: carry
    category: sym
    grounding: leader-switch
    duration: 1.0
    hold: {{left: box, right: box}}
    left:
      waypoints:
        - {{t: 0.5, position: [0.42, 0.20, 0.10], rpy: [0, 0, 0]}}
        - {{t: 1.0, position: [{x}, 0.20, {z}], rpy: [0, 0, 0]}}
    right:
      waypoints:
        - {{t: 0.5, position: [0.42, -0.20, 0.10], rpy: [0, 0, 0]}}
        - {{t: 1.0, position: [{x}, -0.20, {z}], rpy: [0, 0, 0]}}
  - name: let go
    category: uncoord_bi
    duration: 1.0
    left:
      waypoints:
        - {{t: 1.0, position: [{x}, 0.26, 0.14], rpy: [0, 0, 0]}}
    right:
      waypoints:
        - {{t: 1.0, position: [{x}, -0.26, 0.14], rpy: [0, 0, 0]}}
"""


_WAIT = """
  - name: wait
    category: uncoord_bi
    duration: 0.5
    left:
      waypoints:
        - {t: 0.5, position: [0.42, 0.20, 0.13], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 0.5, position: [0.42, -0.20, 0.13], rpy: [0, 0, 0]}"""


def _task(
    tmp: Path,
    name: str,
    *,
    x: float = 0.42,
    z: float = 0.055,
    at_x: float = 0.42,
    scene: Scene | None = None,
    max_force: float = 40.0,
    above: float = 0.0,
) -> ValidatedTask:
    """The box resting at (at_x, 0, REST_Z + above), carried by both hands to (x, z) and
    let go; with ``above`` the hands first wait 0.5 s where they start."""
    path = tmp / f"{name}.yaml"
    wait = _WAIT if above else ""
    path.write_text(_TASK.format(name=name, x=x, z=z, max_force=max_force, wait=wait))
    task = load_task(path)
    at = Pose.from_rpy((at_x, 0.0, REST_Z + above), UPRIGHT)
    box = dataclasses.replace(task.objects[0], at=at)
    scene = Scene(table=TABLE) if scene is None else scene
    return validate_task(dataclasses.replace(task, objects=(box,), scene=scene))


@pytest.fixture(scope="module")
def placed(tmp_path_factory: pytest.TempPathFactory) -> SimResult:
    """Picked from the table, lifted, put back 1 cm further, let go: placed."""
    return simulate(_task(tmp_path_factory.mktemp("placed"), "placed", x=0.43), seed=0)


def test_fixed_boxes_are_named_geoms_and_a_resting_object_has_weight(tmp_path: Path) -> None:
    shelf = SceneBox("shelf", (0.42, 0.0, -0.03), (0.1, 0.1, 0.02))
    vt = _task(tmp_path, "named", scene=Scene(table=TABLE, boxes=(shelf,)))
    scene = load_scene(vt.task)
    names = set(scene.geom_names.values())
    assert {"table", "shelf", "floor", "object:box"} <= names
    assert [b.name for b in scene.boxes] == ["table", "shelf"]
    model = scene.robot.model
    assert model.geom("table").size.tolist() == pytest.approx(list(TABLE.size))
    assert model.geom("shelf").size.tolist() == pytest.approx(list(shelf.size))
    body = scene.body_ids["box"]
    assert model.body_gravcomp[body] == 0.0  # at rest under gravity, not parked
    assert model.body_pos[body].tolist() == pytest.approx([0.42, 0.0, REST_Z])


def test_helpers_of_the_resting_height_and_the_support() -> None:
    upright = Pose.from_rpy((0, 0, 0), UPRIGHT).matrix()[:3, :3]
    box = HeldObject("box", ObjectShape.BOX, HALF, 0.5, 40.0)
    assert vertical_half_extent(box, upright) == pytest.approx(HALF[1])
    pin = HeldObject("pin", ObjectShape.CYLINDER, (0.025, 0.3), 0.5, 40.0)
    assert vertical_half_extent(pin, upright) == pytest.approx(0.025)  # lying
    assert vertical_half_extent(pin, np.eye(3)) == pytest.approx(0.3)  # standing
    table = Scene(table=TABLE).fixed_boxes()
    assert support_below(table, np.array([0.42, 0.1, 0.2]), 0.05).name == "table"
    assert support_below(table, np.array([0.70, 0.1, 0.2]), 0.05) is None  # beside it
    assert support_below(table, np.array([0.42, 0.1, -0.2]), 0.05) is None  # under it


def test_a_grasp_made_by_arrival_lifts_and_places_the_box(placed: SimResult) -> None:
    assert placed.outcome == "completed", placed.cause
    kinds = [(e.kind, e.hand) for e in placed.object_events]
    assert kinds[:2] == [("object-grasped", "left"), ("object-grasped", "right")]
    box = placed.objects[0]
    z = box.column("z")
    assert z.max() > REST_Z + 0.04  # lifted with the hands
    s = box.summary()
    assert s["ended"] == "placed" and s["rests_on"] == "table"
    assert s["distance_m"] <= PLACE_TOLERANCE_M
    assert s["planned"][0] == pytest.approx(0.43, abs=0.01)
    assert s["planned"][2] == pytest.approx(REST_Z, abs=1e-3)  # on the table top
    assert abs(z[-1] - REST_Z) < 0.005  # resting on the table at the end
    assert placed.summary()["drop"] is None and set(ENDED) >= {s["ended"]}


def test_the_sensed_grasp_wrench_is_the_trackers_per_grasp_force(tmp_path: Path) -> None:
    loop = TaskLoop(_task(tmp_path, "wrench"), seed=0)
    tracker = loop.objects
    assert tracker is not None
    for _ in range(300):
        loop.step()
    for _ in range(20):
        forces = np.zeros((2, 6))
        tracker.grasp_wrenches(forces)  # after the last physics step
        loop.step()  # senses them first
        sensed = loop.controller.sensed.grasp_wrench
        assert np.array_equal(sensed, forces)
        assert np.all(np.linalg.norm(forces[:, :3], axis=1) > 0)  # both hands carry it
    f_int = loop.result().objects[0].column("f_int")
    rows = tracker.traces(loop.n)[0]
    assert rows.two_handed[-1]
    assert f_int[-2] == pytest.approx(0.5 * np.linalg.norm(forces[0, :3] - forces[1, :3]))


def test_a_hand_that_does_not_arrive_stalls_with_grasp_missed(tmp_path: Path) -> None:
    # the box is put 8 cm above the table, where the hands will take it; it falls onto
    # the table while they wait: they arrive where it was, not where it is
    r = simulate(_task(tmp_path, "missed", above=0.08), seed=0)
    assert r.outcome == "stalled" and not r.completed
    assert r.stall is not None and r.stall.hand is not None
    assert r.stall.hand.value == "left" and 0.5 <= r.stall.since_s < 0.8
    assert r.stall.cause.startswith("grasp missed: the left hand is 0.0")
    assert r.stall.cause.endswith(
        f"m from the box's grasp point (tolerance {GRASP_TOLERANCE_M:g} m)"
    )
    assert 70.0 < r.stall.error_mm < 90.0
    assert r.object_events == ()  # no grasp made
    s = r.objects[0].summary()
    assert s["ended"] == "untouched" and s["rests_on"] == "table"
    assert s["distance_m"] == pytest.approx(0.08, abs=0.005)  # from its 'at': it fell


def test_a_box_let_go_beside_the_shelf_drops_and_the_run_ends_dropped(tmp_path: Path) -> None:
    shelf = SceneBox("shelf", (0.42, 0.0, -0.03), (0.08, 0.3, 0.02))
    vt = _task(tmp_path, "beside", x=0.58, z=0.08, scene=Scene(boxes=(shelf,)))
    r = simulate(vt, seed=0)
    assert r.outcome == "dropped" and not r.completed
    assert r.drop is not None and r.drop.object == "box"
    assert r.drop.t > 1.0  # after the release
    assert r.cause is not None and "the box fell" in r.cause and "hand let go" in r.cause
    drop = r.summary()["drop"]
    assert set(drop) == {"object", "hand", "t", "internal_force_N"}
    assert drop["internal_force_N"] == pytest.approx(
        r.objects[0].column("f_int")[r.objects[0].two_handed][-1], abs=1e-3
    )
    s = r.objects[0].summary()
    assert s["ended"] == "dropped" and s["dropped"]
    assert [e.kind for e in r.object_events][-1] == "object-dropped"
    assert r.object_events[-1].value > DROP_HEIGHT_M


def test_a_box_pressed_into_the_table_stalls_naming_the_table(tmp_path: Path) -> None:
    vt = _task(tmp_path, "pressed", z=0.0, max_force=1000.0)
    r = simulate(vt, seed=0, config=SimConfig(stall_s=0.5))
    assert r.outcome == "stalled", r.cause
    assert r.stall is not None
    # the table is named, whether the box or the arm that presses it touches it first (with
    # the force law the pair presses on together, and the left arm meets the table)
    assert "touches the table" in r.stall.cause and r.stall.cause.startswith("a contact:")


def test_two_handed_and_the_outputs_plot_the_objects(placed: SimResult, tmp_path: Path) -> None:
    assert two_handed(_task(tmp_path, "th").task.segments, "box")
    paths = write_outputs(placed, tmp_path / "out")
    assert tmp_path / "out" / "objects.png" in paths
    assert (tmp_path / "out" / "objects.png").stat().st_size > 10_000
