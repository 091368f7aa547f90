"""Held objects and the scene in task files: loading, the ``object`` rules, and drawing."""

from __future__ import annotations

from dataclasses import replace

import pytest
import yaml
from hypothesis import given, settings

from spatial_graph.bundled import bundled_task_path, load_bundled
from spatial_graph.draw import draw_spatial_graph
from spatial_graph.errors import ErrorCode
from spatial_graph.graph import held_objects, spatial_graph
from spatial_graph.hypothesis import tasks
from spatial_graph.loader import analyse, dump_task, parse_task
from spatial_graph.model import Hold, ObjectShape, Pose
from spatial_graph.objects import (
    MAX_RELATIVE_SHIFT_M,
    relative_pose_change,
    task_object_problems,
)
from spatial_graph.validate import spatial_problems
from spatial_graph.vocabulary import Category, Hand

PIN = {"name": "pin", "shape": "cylinder", "size": [0.025, 0.3], "mass": 0.8, "max_force": 40}
BOWL = {"name": "bowl", "shape": "cylinder", "size": [0.07, 0.04], "mass": 0.3, "max_force": 30}


def roll() -> dict:
    """The bundled rolling-dough task with its objects, as a plain document."""
    return yaml.safe_load(bundled_task_path("roll-dough-objects").read_text(encoding="utf-8"))


def found(doc: dict) -> list[tuple[str, int | None, str | None]]:
    return [
        (p.code.value, p.segment, p.hand.value if p.hand else None) for p in analyse(doc).problems
    ]


def messages(doc: dict, code: ErrorCode = ErrorCode.OBJECT) -> list[str]:
    return [p.message for p in analyse(doc).problems if p.code is code]


# --- the model ----------------------------------------------------------------------------


def test_bundled_objects_load_as_frozen_values() -> None:
    task = load_bundled("roll-dough-objects")
    assert task.scene is not None and task.scene.table is not None
    assert task.scene.table.position == (0.55, 0.0, -0.05)
    pin = task.object("rolling-pin")
    assert pin is not None and pin.shape is ObjectShape.CYLINDER and pin.mass == 0.8
    assert [s.hold for s in task.segments] == [
        Hold(left="bowl"),
        Hold(),
        Hold("rolling-pin", "rolling-pin"),
        Hold(),
    ]
    with pytest.raises(AttributeError):
        pin.mass = 2.0  # type: ignore[misc]


def test_object_free_variants_stay_as_they_were() -> None:
    """The experiments run roll-dough and scenario-symmetric: no objects, no scene, no holds."""
    for name, with_objects in (
        ("roll-dough", "roll-dough-objects"),
        ("scenario-symmetric", "scenario-symmetric-objects"),
    ):
        bare, full = load_bundled(name), load_bundled(with_objects)
        assert bare.objects == () and bare.scene is None
        assert all(s.hold.empty for s in bare.segments)
        assert [replace(s, hold=Hold()) for s in full.segments] == list(bare.segments)
        assert (full.start_left, full.start_right) == (bare.start_left, bare.start_right)


def test_tube_lift_holds_the_tube_in_both_hands() -> None:
    task = load_bundled("scenario-symmetric-objects")
    assert task.segments[0].hold.both == "tube" and task.segments[0].category is Category.SYM


def test_a_file_without_objects_means_what_it_meant() -> None:
    doc = roll()
    del doc["objects"], doc["scene"]
    for s in doc["segments"]:
        s.pop("hold", None)
    task = parse_task(doc)
    assert task.objects == () and task.scene is None
    assert replace(task, name="roll-dough") == load_bundled("roll-dough")


def test_dump_round_trip_keeps_objects_scene_and_holds() -> None:
    task = load_bundled("roll-dough-objects")
    assert parse_task(dump_task(task)) == task
    assert "objects" not in dump_task(load_bundled("roll-dough"))


def test_mirrored_task_swaps_the_holds_and_mirrors_the_table() -> None:
    task = load_bundled("roll-dough-objects")
    mirrored = task.mirrored()
    assert mirrored.segments[0].hold == Hold(right="bowl")
    assert mirrored.scene is not None and mirrored.scene.table is not None
    assert mirrored.scene.table.position == (0.55, -0.0, -0.05)
    assert task_object_problems(mirrored) == ()


# --- the object rules -------------------------------------------------------------------


def test_bundled_tasks_with_objects_are_valid() -> None:
    for name in ("roll-dough-objects", "scenario-symmetric-objects"):
        assert spatial_problems(load_bundled(name)) == ()


def test_unknown_object_names_the_declared_ones() -> None:
    doc = roll()
    doc["segments"][0]["hold"] = {"left": "spoon"}
    assert found(doc) == [("object", 1, "left")]
    assert "'spoon'" in messages(doc)[0] and "rolling-pin, bowl" in messages(doc)[0]


def test_hold_without_any_declared_object() -> None:
    doc = roll()
    del doc["objects"]
    assert found(doc) == [
        ("object", 1, "left"),
        ("object", 3, "left"),
        ("object", 3, "right"),
    ]
    assert "none are declared" in messages(doc)[0]


@pytest.mark.parametrize("category", ["uncoord_bi", "loosely"])
def test_one_object_in_both_hands_of_an_independent_category(category: str) -> None:
    doc = roll()
    del doc["segments"][0]["hold"]
    seg = doc["segments"][1]  # reach rolling pin: uncoord_bi, both global
    seg["hold"] = {"left": "rolling-pin", "right": "rolling-pin"}
    seg["category"] = category
    if category == "loosely":  # left B, right C: a loosely cell of Table III
        seg["sync"] = "both"
        seg["left"].update(trajectory="global", goal="global")
        seg["right"].update(trajectory="global", goal="relative")
    assert found(doc) == [("object", 2, None)]
    assert any(f" {category} segment, where" in m and "'rolling-pin'" in m for m in messages(doc))


def test_uncoord_bi_roll_dough_is_rejected_with_object() -> None:
    """Baseline A of the objects experiment: every segment uncoord_bi."""
    doc = roll()
    for seg in doc["segments"]:
        seg["category"] = "uncoord_bi"
        seg.pop("grounding", None)
        for hand in ("left", "right"):
            seg.setdefault(hand, {}).update(trajectory="global", goal="global")
        seg["right"].setdefault(
            "waypoints", [{"t": 3.0, "position": [0.4, -0.22, 0.1], "rpy": [0, 0, 0]}]
        )
    assert ("object", 3, None) in found(doc)


def test_changing_relative_pose_is_an_object_problem_with_the_numbers() -> None:
    doc = roll()
    right = doc["segments"][2]["right"]["waypoints"]
    right[1] = {**right[1], "position": [0.38, -0.21, 0.05]}  # 10 mm further apart at t = 4
    assert found(doc) == [("object", 3, None)]
    (message,) = messages(doc)
    assert "'rolling-pin'" in message and "10.0 mm" in message and "t = 4 s" in message
    assert "5.0 mm" in message and "0.05 rad" in message


def test_a_turn_between_the_hands_is_an_object_problem() -> None:
    doc = roll()
    last = doc["segments"][2]["right"]["waypoints"][-1]
    last["rpy"] = [0.1, 0, 0]
    (message,) = messages(doc)
    assert "0.100 rad" in message and "t = 6 s" in message


def test_a_change_within_the_tolerance_is_accepted() -> None:
    doc = roll()
    right = doc["segments"][2]["right"]["waypoints"]
    right[1] = {**right[1], "position": [0.38, -0.204, 0.05]}  # 4 mm
    assert found(doc) == []


def test_one_hand_dragging_an_object_the_other_hand_holds() -> None:
    """uni_l with both hands on the pin: the unspecified right hand stays, so the pin stretches."""
    doc = roll()
    doc["segments"][0]["hold"] = {"left": "bowl", "right": "bowl"}
    assert found(doc) == [("object", 1, None)]


def test_switching_objects_without_a_release() -> None:
    doc = roll()
    doc["segments"][1]["hold"] = {"left": "rolling-pin"}  # bowl, then pin at once
    assert found(doc) == [("object", 2, "left")]
    (message,) = messages(doc)
    assert "'rolling-pin'" in message and "'bowl'" in message and "segment 1" in message


def test_holding_the_same_object_on_is_no_switch() -> None:
    doc = roll()
    doc["segments"][1]["hold"] = {"left": "bowl"}  # the left hand keeps the bowl ...
    doc["segments"][2]["hold"] = {"right": "rolling-pin"}  # ... and lets go of it in sym
    assert found(doc) == []


def test_taking_the_bowl_straight_after_the_pin_is_a_switch() -> None:
    """The bundled task releases the bowl (segment 2) before the pin; here nothing does."""
    doc = roll()
    doc["segments"][3]["hold"] = {"left": "bowl"}
    assert found(doc) == [("object", 4, "left")]


def test_declared_object_problems() -> None:
    doc = roll()
    doc["objects"] = [
        PIN,
        {**PIN},  # repeated name
        {**BOWL, "shape": "box"},  # a box needs three half-extents
        {**BOWL, "name": "b2", "mass": -1.0},
        {**BOWL, "name": "b3", "mass": 800.0},  # grams
        {**BOWL, "name": "b4", "size": [70.0, 40.0]},  # millimetres
    ]
    for s in doc["segments"]:
        s.pop("hold", None)
    assert found(doc) == [
        ("object", None, None),
        ("schema", None, None),
        ("numeric", None, None),
        ("units", None, None),
        ("units", None, None),
        ("units", None, None),
    ]
    text = " | ".join(p.message for p in analyse(doc).problems)
    assert "declared twice" in text and "box's size is [half-extent x" in text
    assert "grams (0.8 kg)" in text and "millimetres (0.07 m)" in text


def test_table_problems() -> None:
    doc = roll()
    doc["scene"] = {"table": {"position": [550, 0, -50], "size": [0.2, 0.0, 0.02]}}
    assert found(doc) == [("units", None, None), ("numeric", None, None)]
    doc["scene"] = {"table": {"position": [0.5, 0, 0], "size": [0.2, 0.3]}}
    assert found(doc) == [("schema", None, None)]


def test_broken_objects_block_does_not_invent_unknown_names() -> None:
    doc = roll()
    doc["objects"][0] = {**doc["objects"][0], "mass": "heavy"}
    assert found(doc) == [("schema", None, None)]
    doc["objects"] = "pin"
    assert found(doc) == [("schema", None, None)]


def test_hold_names_must_be_strings() -> None:
    doc = roll()
    doc["segments"][2]["hold"] = {"left": 3}
    assert found(doc) == [("schema", 3, "left")]


def test_relative_pose_change_interpolates_between_waypoints() -> None:
    task = load_bundled("roll-dough-objects")
    seg = task.segments[2]
    entry_l, entry_r = (
        task.segments[1].left.waypoints[-1].pose,
        task.segments[1].right.waypoints[-1].pose,
    )
    assert relative_pose_change(seg, entry_l, entry_r) == (0.0, 0.0, 0.0)
    # the right hand has its middle waypoint removed: at t = 4 it is halfway, 5 cm off
    right = replace(seg.right, waypoints=(seg.right.waypoints[0], seg.right.waypoints[2]))
    shift, turn, t = relative_pose_change(replace(seg, right=right), entry_l, entry_r)
    assert t == 4.0 and turn == pytest.approx(0.0, abs=1e-9)
    assert shift == pytest.approx(0.085, abs=1e-6) and shift > MAX_RELATIVE_SHIFT_M


@settings(max_examples=25, deadline=None)
@given(tasks(max_segments=3))
def test_a_task_whose_hands_hold_nothing_has_no_object_problem(task) -> None:  # type: ignore[no-untyped-def]
    assert task_object_problems(task) == ()
    held = replace(
        task,
        segments=tuple(replace(s, hold=Hold(left="x")) for s in task.segments),
    )
    # one hand holding one undeclared object: one problem per segment, on that hand
    assert [(p.segment, p.hand) for p in task_object_problems(held)] == [
        (k, Hand.LEFT) for k in range(1, len(task.segments) + 1)
    ]


# --- the drawing ---------------------------------------------------------------------------


def test_graph_records_held_objects() -> None:
    g = spatial_graph(load_bundled("roll-dough-objects"))
    assert held_objects(g) == {
        1: {"left": "bowl"},
        3: {"left": "rolling-pin", "right": "rolling-pin"},
    }
    assert held_objects(spatial_graph(load_bundled("roll-dough"))) == {}


def test_drawing_shows_held_objects(tmp_path) -> None:
    with_objects = draw_spatial_graph(load_bundled("roll-dough-objects"), tmp_path / "a.png")
    without = draw_spatial_graph(load_bundled("roll-dough"), tmp_path / "b.png")
    assert with_objects.read_bytes()[:4] == b"\x89PNG"
    assert with_objects.read_bytes() != without.read_bytes()


def test_pose_samples_include_entry_pose() -> None:
    """A hand entering a holding segment elsewhere than its partner expects counts."""
    task = load_bundled("roll-dough-objects")
    seg = task.segments[2]
    moved = Pose((0.42, -0.25, 0.05))
    change = relative_pose_change(seg, task.segments[1].left.waypoints[-1].pose, moved)
    assert change is not None and change[0] == pytest.approx(0.05, abs=1e-9)
    assert change[2] == 2.0  # the first waypoint already shows it
