"""Tests of the typed problems and errors."""

from __future__ import annotations

import pytest

from spatial_graph.errors import ErrorCode, Problem, TaskError, TaskInvalid
from spatial_graph.vocabulary import Hand


def test_problem_json_and_line() -> None:
    p = Problem(ErrorCode.WAYPOINTS, "no waypoints", 2, "roll", Hand.LEFT)
    assert p.to_json() == {
        "segment": 2,
        "hand": "left",
        "code": "waypoints",
        "message": "no waypoints",
        "time": None,
    }
    line = p.describe("task.yaml")
    assert line == "task.yaml: segment 2 'roll': hand left: [waypoints] no waypoints"


def test_task_invalid_carries_all_problems() -> None:
    problems = [Problem(ErrorCode.SCHEMA, "a"), Problem(ErrorCode.NUMERIC, "b", 1)]
    err = TaskInvalid(problems)
    assert isinstance(err, TaskError)
    assert err.code is ErrorCode.SCHEMA and len(err.problems) == 2
    assert "[numeric] b" in str(err)
    with pytest.raises(ValueError):
        TaskInvalid([])


def test_codes_are_the_documented_codes() -> None:
    assert {c.value for c in ErrorCode} >= {
        "schema",
        "numeric",
        "contradiction",
        "underspecified",
        "category-mismatch",
        "no-action",
        "grounding",
        "sync",
        "threshold",
        "waypoints",
        "temporal",
        "unreachable",
        "too-fast",
        "collision",
        "robot",
        "config",
        "diverged",
        "units",
        "object",
    }
