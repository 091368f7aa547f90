"""The pydantic models of format version 1: strict types, unknown keys, versions."""

from __future__ import annotations

import pytest
import yaml
from pydantic import ValidationError

from spatial_graph.bundled import bundled_task_names, bundled_task_path
from spatial_graph.schema import (
    HandBlock,
    HoldSpec,
    ObjectSpec,
    PoseSpec,
    SceneSpec,
    SegmentSpec,
    TaskFile,
    WaypointSpec,
)


@pytest.mark.parametrize("name", bundled_task_names())
def test_bundled_files_match_the_full_model(name: str) -> None:
    data = yaml.safe_load(bundled_task_path(name).read_text())
    model = TaskFile.model_validate(data)
    assert model.version == 1 and len(model.segments) == len(data["segments"])


def _errors(model: type, data: object) -> list[tuple[str, tuple]]:
    with pytest.raises(ValidationError) as info:
        model.model_validate(data)
    return [(e["type"], tuple(e["loc"])) for e in info.value.errors()]


def test_unknown_keys_are_errors() -> None:
    assert _errors(HandBlock, {"goal": "global", "speed": 3}) == [("extra_forbidden", ("speed",))]


@pytest.mark.parametrize("value", ["0.5", True, None, [0.5]])
def test_numbers_are_strict(value: object) -> None:
    data = {"t": value, "position": [0.4, 0.2, 0.1], "rpy": [0, 0, 0]}
    kinds = _errors(WaypointSpec, data)
    assert len(kinds) == 1 and kinds[0][1] == ("t",)


def test_integers_are_numbers() -> None:
    assert WaypointSpec.model_validate({"t": 2, "position": [0, 0, 0], "rpy": [0, 0, 0]}).t == 2.0


@pytest.mark.parametrize("position", [[0.4, 0.2], [0.4, 0.2, 0.1, 0.0], (0.4, 0.2, 0.1)])
def test_positions_are_lists_of_three(position: object) -> None:
    assert _errors(PoseSpec, {"position": position, "rpy": [0, 0, 0]})[0][1][0] == "position"


def test_spatial_types_are_a_closed_choice() -> None:
    assert _errors(HandBlock, {"trajectory": "globally"}) == [("literal_error", ("trajectory",))]


def test_segment_needs_category_and_duration() -> None:
    assert sorted(_errors(SegmentSpec, {})) == [
        ("missing", ("category",)),
        ("missing", ("duration",)),
    ]


@pytest.mark.parametrize("version", [2, 0, True, "1", 1.0])
def test_only_version_1(version: object) -> None:
    data = yaml.safe_load(bundled_task_path("uni-l").read_text())
    data["version"] = version
    assert [loc for _, loc in _errors(TaskFile, data)] == [("version",)]


def test_a_task_needs_segments() -> None:
    data = yaml.safe_load(bundled_task_path("uni-l").read_text())
    data["segments"] = []
    assert _errors(TaskFile, data) == [("too_short", ("segments",))]


def test_hold_names_either_hand_and_nothing_else() -> None:
    assert (
        SegmentSpec.model_validate(
            {"category": "uni_l", "duration": 1.0, "hold": {"left": "bowl"}}
        ).hold.right
        is None
    )  # type: ignore[union-attr]
    assert _errors(HoldSpec, {"left": "bowl", "both": "pin"}) == [("extra_forbidden", ("both",))]
    assert _errors(HoldSpec, {"left": 3})[0][1] == ("left",)


def test_objects_are_strict() -> None:
    pin = {"name": "pin", "shape": "cylinder", "size": [0.025, 0.3], "mass": 0.8, "max_force": 40}
    assert ObjectSpec.model_validate(pin).size == [0.025, 0.3]
    assert _errors(ObjectSpec, {**pin, "shape": "cone"})[0] == ("literal_error", ("shape",))
    assert _errors(ObjectSpec, {**pin, "mass": "0.8"})[0][1] == ("mass",)
    assert _errors(ObjectSpec, {**pin, "size": []})[0][1] == ("size",)
    assert sorted(e[1] for e in _errors(ObjectSpec, {"name": "pin"})) == [
        ("mass",),
        ("max_force",),
        ("shape",),
        ("size",),
    ]


def test_scene_table_needs_position_and_size() -> None:
    assert SceneSpec.model_validate({}).table is None
    table = {"position": [0.5, 0, 0], "size": [0.2, 0.3, 0.02]}
    assert SceneSpec.model_validate({"table": table}).table.size == [0.2, 0.3, 0.02]  # type: ignore[union-attr]
    assert _errors(SceneSpec, {"table": {"position": [0.5, 0, 0]}}) == [
        ("missing", ("table", "size"))
    ]
    assert _errors(SceneSpec, {"chair": {}}) == [("extra_forbidden", ("chair",))]


def test_task_file_takes_scene_and_objects() -> None:
    data = yaml.safe_load(bundled_task_path("roll-dough-objects").read_text())
    model = TaskFile.model_validate(data)
    assert [o.name for o in model.objects or []] == ["rolling-pin", "bowl"]
    assert model.segments[2].hold == HoldSpec(left="rolling-pin", right="rolling-pin")
