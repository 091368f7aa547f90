"""Tests of petrinet_bim.validation: the ValidatedTask proof and the temporal check."""

from __future__ import annotations

import dataclasses

import pytest

from petrinet_bim.validation import ValidatedTask, temporal_problems, validate_task
from spatial_graph.bundled import bundled_task_names, load_bundled
from spatial_graph.errors import ErrorCode, TaskInvalid
from spatial_graph.vocabulary import SpatialType


@pytest.mark.parametrize("name", bundled_task_names())
def test_bundled_tasks_are_temporally_sound(name: str) -> None:
    task = load_bundled(name)
    assert temporal_problems(task) == ()
    vt = validate_task(task)
    assert vt.task is task and vt.net.final is not None


def test_a_validated_task_cannot_be_forged() -> None:
    task = load_bundled("uni-l")
    net = validate_task(task).net
    with pytest.raises(TypeError, match="validate_task"):
        ValidatedTask(task, net)


def test_spatial_problems_are_raised_with_their_location() -> None:
    task = load_bundled("roll-dough")
    seg = task.segments[2]
    broken_left = dataclasses.replace(seg.left, goal=SpatialType.UNSPECIFIED)
    broken = dataclasses.replace(
        task,
        segments=(*task.segments[:2], dataclasses.replace(seg, left=broken_left), task.segments[3]),
    )
    with pytest.raises(TaskInvalid) as info:
        validate_task(broken)
    codes = {(p.code, p.segment) for p in info.value.problems}
    assert (ErrorCode.CONTRADICTION, 3) in codes
