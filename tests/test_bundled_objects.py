"""The bundled tasks with objects in the scene, as a user runs them (docs/objects.md,
"Examples"): ``tray-table-to-shelf`` and ``jar-lid`` complete on TALOS with their objects
placed; the tray written 10 cm above the table misses its grasp; the tray let go with the
shelf left out of the scene drops and ``simulate`` exits 1. And the collision rule that
lets the lid rest on the jar: objects with a resting pose collide with each other, others
as before."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import mujoco
import numpy as np
import pytest

from bimanual import simulate
from bimanual.cli import main
from sim.scene import load_scene, object_collision_bits
from spatial_graph.bundled import bundled_task_names, bundled_task_path, load_bundled
from spatial_graph.model import HeldObject

TRAY = bundled_task_path("tray-table-to-shelf")
JAR = bundled_task_path("jar-lid")


def _touch(a: tuple[int, int], b: tuple[int, int]) -> bool:
    """MuJoCo's filter: two geoms collide when either's contype meets the other's
    conaffinity."""
    return bool(a[0] & b[1]) or bool(b[0] & a[1])


def _variant(tmp_path: Path, name: str, *edits: tuple[str, str]) -> Path:
    """The bundled tray task with each ``(old, new)`` text edit made once."""
    text = TRAY.read_text(encoding="utf-8")
    for old, new in edits:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    path = tmp_path / f"{name}.yaml"
    path.write_text(text, encoding="utf-8")
    return path


# --- the collision rule -------------------------------------------------------------------


def test_resting_objects_touch_each_other_and_no_other_object_or_the_robot() -> None:
    jar, lid = load_bundled("jar-lid").objects
    pin = next(o for o in load_bundled("roll-dough-objects").objects if o.at is None)
    robot, world = (1, 1), (2, 5)  # MuJoCo's default; the boxes and the floor (sim.scene)
    assert _touch(object_collision_bits(jar), object_collision_bits(lid))
    assert not _touch(object_collision_bits(jar), object_collision_bits(pin))
    assert not _touch(object_collision_bits(pin), object_collision_bits(pin))
    for obj in (jar, lid, pin):
        assert _touch(object_collision_bits(obj), world)
        assert not _touch(object_collision_bits(obj), robot)
    assert object_collision_bits(pin) == (4, 0)  # as before the rule: same numbers


def test_the_rule_adds_contacts_only_between_two_resting_objects() -> None:
    """In every bundled task's compiled scene, a pair of object geoms can touch exactly when
    both objects rest in the scene; an object-free task or one with at most one resting
    object gets no new pair (its numbers stay what they were)."""
    for name in bundled_task_names():
        task = load_bundled(name)
        if not task.objects:
            continue
        scene = load_scene(task)
        model = scene.robot.model
        geoms = {v: k for k, v in scene.object_geoms.items()}
        objects: dict[str, HeldObject] = {o.name: o for o in task.objects}
        for a, b in itertools.combinations(objects, 2):
            bits = [
                (int(model.geom_contype[geoms[n]]), int(model.geom_conaffinity[geoms[n]]))
                for n in (a, b)
            ]
            resting = objects[a].at is not None and objects[b].at is not None
            assert _touch(*bits) == resting, (name, a, b)


def test_the_lid_rests_on_the_jar_until_a_hand_takes_it() -> None:
    scene = load_scene(load_bundled("jar-lid"))
    robot = scene.fresh_robot()
    data = robot.make_data()
    lid = scene.body_ids["lid"]
    for _ in range(500):  # 0.5 s of physics, the arms unactuated beside it
        mujoco.mj_step(robot.model, data)
    # on the jar's top (z = 0.20) plus its half-thickness, not fallen through to the table
    assert data.xpos[lid][2] == pytest.approx(0.212, abs=0.003)


# --- the bundled tasks on TALOS ------------------------------------------------------------


@pytest.mark.slow  # a 12 s run
def test_the_tray_is_taken_from_the_table_and_placed_on_the_shelf() -> None:
    run = simulate(TRAY)
    assert run.outcome == "completed" and run.warnings == 0
    grasped = [(e.kind, e.hand, round(e.t, 2)) for e in run.object_events[:2]]
    assert grasped == [("object-grasped", "left", 2.5), ("object-grasped", "right", 2.5)]
    tray = run.objects[0].summary()
    assert tray["ended"] == "placed" and tray["rests_on"] == "shelf"
    assert tray["distance_m"] < 0.005
    # the internal force is held at the squeeze (3 N), far below max_force (30 N)
    assert tray["internal_force_mean_N"] == pytest.approx(3.0, abs=0.3)
    assert tray["internal_force_max_N"] < 10.0


@pytest.mark.slow  # a 13 s run
def test_the_lid_is_turned_lifted_off_and_both_objects_are_placed() -> None:
    run = simulate(JAR)
    assert run.outcome == "completed" and run.warnings == 0
    made = {(e.object, e.hand) for e in run.object_events if e.kind == "object-grasped"}
    assert made == {("jar", "left"), ("lid", "right")}
    ends = {o.obj.name: o.summary() for o in run.objects}
    assert ends["jar"]["ended"] == "placed" and ends["jar"]["rests_on"] == "table"
    assert ends["lid"]["ended"] == "placed" and ends["lid"]["rests_on"] == "stand"
    assert max(ends["jar"]["distance_m"], ends["lid"]["distance_m"]) < 0.01


# --- what a user meets when the scene is wrong ---------------------------------------------


def test_a_tray_written_10_cm_above_the_table_misses_its_grasp(tmp_path: Path) -> None:
    """Valid and feasible as written, but the tray falls onto the table before the hands
    come: they arrive where the file put it, 0.1 m above where it is."""
    path = _variant(
        tmp_path,
        "above",
        ("position: [0.36, 0.0, -0.04]", "position: [0.36, 0.0, 0.06]"),
        ("position: [0.36, 0.20, -0.04]", "position: [0.36, 0.20, 0.06]"),
        ("position: [0.36, -0.20, -0.04]", "position: [0.36, -0.20, 0.06]"),
    )
    run = simulate(path)
    assert run.outcome == "stalled" and not run.completed
    assert run.stall is not None and run.stall.hand is not None
    assert run.stall.cause.startswith("grasp missed: the left hand is 0.10")
    assert run.stall.cause.endswith("m from the tray's grasp point (tolerance 0.02 m)")
    assert run.object_events == ()
    tray = run.objects[0].summary()
    assert tray["ended"] == "untouched" and tray["rests_on"] == "table"


def test_a_tray_moved_10_cm_is_refused_by_the_validator(tmp_path: Path, capsys) -> None:
    path = _variant(
        tmp_path, "moved", ("position: [0.36, 0.0, -0.04]", "position: [0.46, 0.0, -0.04]")
    )
    assert main(["validate", str(path)]) == 1
    err = capsys.readouterr().err
    assert "[object] holds 'tray'" in err and "100.0 mm from its grasp point" in err


@pytest.mark.slow  # a 10 s run of the simulation
def test_a_tray_let_go_in_the_air_drops_and_simulate_exits_1(tmp_path: Path, capsys) -> None:
    """The shelf left out of the scene: the hands let go of the tray 16 cm above the
    table's top, at its edge; it falls off to the floor."""
    path = _variant(
        tmp_path,
        "no-shelf",
        ("  boxes:\n", ""),
        ("    - {name: shelf, position: [0.58, 0.0, 0.09], size: [0.10, 0.09, 0.02]}", ""),
    )
    assert main(["simulate", str(path), "--json"]) == 1
    summary = json.loads(capsys.readouterr().out)
    assert summary["outcome"] == "dropped" and summary["completed"] is False
    assert summary["drop"]["object"] == "tray"
    assert summary["cause"].startswith("dropped: the tray fell")
    tray = summary["objects"]["tray"]
    assert tray["ended"] == "dropped" and np.isfinite(tray["distance_m"])
