"""Numbers in the wrong unit (code ``units``): each mistake a newcomer makes is caught, the
message names the unit that was probably meant, and the file is refused before it moves."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from spatial_graph.bundled import bundled_task_path
from spatial_graph.errors import ErrorCode, TaskInvalid
from spatial_graph.hypothesis import tasks
from spatial_graph.loader import analyse, dump_task, parse_task
from spatial_graph.model import Pose, Waypoint
from spatial_graph.units import (
    MAX_THRESHOLD_M,
    angles_finding,
    position_finding,
    quat_order_finding,
    threshold_finding,
)
from spatial_graph.validate import spatial_problems


def uni_l() -> dict:
    return yaml.safe_load(bundled_task_path("uni-l").read_text(encoding="utf-8"))


def units(doc: dict) -> list[tuple[int | None, str | None, str]]:
    return [
        (p.segment, p.hand.value if p.hand else None, p.message)
        for p in analyse(doc).problems
        if p.code is ErrorCode.UNITS
    ]


def test_start_pose_in_millimetres() -> None:
    doc = uni_l()
    doc["start"]["left"]["position"] = [450, 150, 0]
    ((segment, hand, message),) = units(doc)
    assert (segment, hand) == (None, "left")
    assert "millimetres" in message and "[0.45, 0.15, 0] m" in message
    with pytest.raises(TaskInvalid) as info:  # refused: simulate never sees the file
        parse_task(doc)
    assert info.value.code is ErrorCode.UNITS


def test_waypoint_in_centimetres() -> None:
    doc = uni_l()
    doc["segments"][0]["left"]["waypoints"][-1]["position"] = [45, 20, 10]
    ((segment, hand, message),) = units(doc)
    assert (segment, hand) == (1, "left") and message.startswith("waypoint ")
    assert "centimetres" in message


def test_rpy_in_degrees() -> None:
    doc = uni_l()
    doc["segments"][0]["left"]["waypoints"][-1]["rpy"] = [45, 0, 90]
    ((segment, hand, message),) = units(doc)
    assert (segment, hand) == (1, "left")
    assert "degrees" in message and "radians" in message and "0.785" in message


def test_quaternion_in_xyzw_order() -> None:
    doc = uni_l()
    wp = doc["segments"][0]["left"]["waypoints"][-1]
    del wp["rpy"]
    wp["quat"] = [0, 0, 0, 1]
    ((_, _, message),) = units(doc)
    assert "(x, y, z, w)" in message and "[1, 0, 0, 0]" in message


def test_a_quarter_turn_quaternion_is_not_flagged() -> None:
    half = math.sqrt(0.5)
    assert quat_order_finding((half, 0.0, 0.0, half)) is None
    assert quat_order_finding((1.0, 0.0, 0.0, 0.0)) is None


def test_thresholds_in_millimetres_on_defaults_are_reported_once() -> None:
    doc = uni_l()
    doc["defaults"] = {"thresholds": {"pause": 30, "resume": 10}}
    doc["segments"] = doc["segments"] * 3
    found = units(doc)
    assert [(s, h) for s, h, _ in found] == [(None, None), (None, None)]
    assert "threshold pause 30 m" in found[0][2] and "(0.03 m)" in found[0][2]


def test_segment_threshold_in_millimetres() -> None:
    doc = uni_l()
    doc["segments"][0]["thresholds"] = {"margin": 20}
    ((segment, _, message),) = units(doc)
    assert segment == 1 and "margin" in message and "millimetres (0.02 m)" in message


def test_threshold_just_above_the_limit_names_no_unit() -> None:
    """0.15 is neither a plausible threshold in mm nor in cm: the message guesses nothing."""
    for value in (0.15, 5000.0):
        sentence = threshold_finding("pause", value)
        assert sentence is not None and "looks like" not in sentence
    assert threshold_finding("pause", MAX_THRESHOLD_M) is None
    assert "centimetres (0.005 m)" in (threshold_finding("pause", 0.5) or "")


def test_table_and_object_sizes_in_millimetres() -> None:
    doc = yaml.safe_load(bundled_task_path("roll-dough-objects").read_text(encoding="utf-8"))
    doc["scene"]["table"]["position"] = [550, 0, -50]
    found = units(doc)
    assert len(found) == 1 and "scene.table" in found[0][2] and "millimetres" in found[0][2]


def test_every_kind_is_found_in_one_file() -> None:
    doc = uni_l()
    doc["start"]["right"]["position"] = [400, -220, 100]
    doc["segments"][0]["left"]["waypoints"][-1]["rpy"] = [0, 0, 180]
    doc["segments"][0]["thresholds"] = {"pause": 30, "resume": 10}
    assert len(units(doc)) == 4


def test_plain_numbers_are_never_flagged() -> None:
    assert position_finding((0.45, -0.2, 0.1)) is None
    assert angles_finding((math.pi, -math.pi, 2 * math.pi)) is None
    assert threshold_finding("pause", 0.03) is None


@settings(max_examples=30, deadline=None)
@given(tasks(max_segments=3), st.sampled_from([100.0, 1000.0]))
def test_a_task_scaled_to_cm_or_mm_is_flagged_at_every_pose(task, factor: float) -> None:  # type: ignore[no-untyped-def]
    """Valid tasks have no units problem; the same task in cm or mm has one per pose."""
    assert [p for p in spatial_problems(task) if p.code is ErrorCode.UNITS] == []

    def scale(p: Pose) -> Pose:
        return Pose(tuple(factor * v for v in p.position), p.quat)  # type: ignore[arg-type]

    segments = tuple(
        replace(
            s,
            left=replace(
                s.left, waypoints=tuple(Waypoint(w.t, scale(w.pose)) for w in s.left.waypoints)
            ),
            right=replace(
                s.right, waypoints=tuple(Waypoint(w.t, scale(w.pose)) for w in s.right.waypoints)
            ),
        )
        for s in task.segments
    )
    scaled = replace(
        task,
        start_left=scale(task.start_left),
        start_right=scale(task.start_right),
        segments=segments,
    )
    poses = 2 + sum(len(s.left.waypoints) + len(s.right.waypoints) for s in task.segments)
    found = [p for p in analyse(dump_task(scaled)).problems if p.code is ErrorCode.UNITS]
    assert len(found) == poses
    unit = "centimetres" if factor == 100.0 else "millimetres"
    assert all(unit in p.message for p in found)
