"""The pydantic models of format version 1: strict types, unknown keys, versions."""

from __future__ import annotations

import pytest
import yaml
from pydantic import ValidationError

from spatial_graph.bundled import bundled_task_names, bundled_task_path
from spatial_graph.schema import HandBlock, PoseSpec, SegmentSpec, TaskFile, WaypointSpec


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
