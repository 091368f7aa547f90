"""One minimal file per problem code of DESIGN section 7 (all but ``temporal``).

Each case is a one-segment task whose only fault is the one named; the test asserts the
exact list of (code, segment, hand) reported, so a rule that fires too often fails as
surely as one that never fires.
"""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from spatial_graph.errors import ErrorCode
from spatial_graph.loader import analyse, parse_text
from spatial_graph.model import HandSpec, Pose, Segment, Task, Waypoint
from spatial_graph.validate import SEGMENT_RULES, TASK_RULES, spatial_problems
from spatial_graph.vocabulary import Category, Grounding, Hand, SpatialType, Sync

HEADER = """\
version: 1
name: minimal
start:
  left:  {position: [0.40, 0.22, 0.10], rpy: [0, 0, 0]}
  right: {position: [0.40, -0.22, 0.10], rpy: [0, 0, 0]}
segments:
"""
WL = "{t: 2.0, position: [0.45, 0.22, 0.10], rpy: [0, 0, 0]}"
WR = "{t: 2.0, position: [0.45, -0.22, 0.10], rpy: [0, 0, 0]}"


def found(segment_yaml: str, header: str = HEADER) -> list[tuple[str, int | None, str | None]]:
    """(code, segment, hand) of every problem of a task file made of ``segment_yaml``."""
    result = analyse(parse_text(header + segment_yaml))
    return [(p.code.value, p.segment, p.hand.value if p.hand else None) for p in result.problems]


CASES = {
    "valid uni_l": (f"  - {{category: uni_l, duration: 2.0, left: {{waypoints: [{WL}]}}}}", []),
    "contradiction global/unspecified": (
        "  - category: uni_l\n    duration: 2.0\n"
        f"    left: {{trajectory: global, goal: unspecified, waypoints: [{WL}]}}\n",
        [("contradiction", 1, "left")],
    ),
    "contradiction relative/global": (
        "  - category: uncoord_bi\n    duration: 2.0\n"
        f"    left: {{waypoints: [{WL}]}}\n"
        f"    right: {{trajectory: relative, goal: global, waypoints: [{WR}]}}\n",
        [("contradiction", 1, "right")],
    ),
    "underspecified C/C": (
        "  - category: loosely\n    sync: none\n    duration: 2.0\n"
        f"    left: {{trajectory: global, goal: relative, waypoints: [{WL}]}}\n"
        f"    right: {{trajectory: unspecified, goal: relative, waypoints: [{WR}]}}\n",
        [("underspecified", 1, None)],
    ),
    "underspecified D/D outside sym": (
        "  - category: asym_r_dom\n    duration: 2.0\n"
        f"    left: {{trajectory: relative, goal: relative, waypoints: [{WL}]}}\n"
        f"    right: {{waypoints: [{WR}]}}\n",
        [("underspecified", 1, None)],
    ),
    "category-mismatch": (
        "  - category: uni_r\n    duration: 2.0\n"
        f"    left: {{trajectory: global, goal: global, waypoints: [{WL}]}}\n"
        "    right: {trajectory: unspecified, goal: unspecified}\n",
        [("category-mismatch", 1, None)],
    ),
    "no-action": (
        "  - category: uni_l\n    duration: 2.0\n"
        "    left: {trajectory: unspecified, goal: unspecified}\n",
        [("no-action", 1, None)],
    ),
    "grounding on uncoord_bi": (
        "  - category: uncoord_bi\n    grounding: shared\n    duration: 2.0\n"
        f"    left: {{waypoints: [{WL}]}}\n    right: {{waypoints: [{WR}]}}\n",
        [("grounding", 1, None)],
    ),
    "unknown grounding": (
        "  - category: sym\n    grounding: wobbly\n    duration: 2.0\n"
        f"    left: {{waypoints: [{WL}]}}\n    right: {{waypoints: [{WR}]}}\n",
        [("grounding", 1, None)],
    ),
    "loosely without sync": (
        "  - category: loosely\n    duration: 2.0\n"
        f"    left: {{trajectory: global, goal: global, waypoints: [{WL}]}}\n"
        f"    right: {{trajectory: global, goal: relative, waypoints: [{WR}]}}\n",
        [("sync", 1, None)],
    ),
    "unknown sync": (
        "  - category: loosely\n    sync: sometimes\n    duration: 2.0\n"
        f"    left: {{trajectory: global, goal: global, waypoints: [{WL}]}}\n"
        f"    right: {{trajectory: global, goal: relative, waypoints: [{WR}]}}\n",
        [("sync", 1, None)],
    ),
    "sync on uni_l": (
        f"  - {{category: uni_l, sync: start, duration: 2.0, left: {{waypoints: [{WL}]}}}}",
        [("sync", 1, None)],
    ),
    "threshold resume >= pause": (
        "  - category: uni_l\n    duration: 2.0\n    thresholds: {pause: 0.01, resume: 0.02}\n"
        f"    left: {{waypoints: [{WL}]}}\n",
        [("threshold", 1, None)],
    ),
    "threshold not positive": (
        "  - category: uni_l\n    duration: 2.0\n    thresholds: {margin: 0.0}\n"
        f"    left: {{waypoints: [{WL}]}}\n",
        [("threshold", 1, None)],
    ),
    "threshold not finite": (
        "  - category: uni_l\n    duration: 2.0\n    thresholds: {pause: .nan}\n"
        f"    left: {{waypoints: [{WL}]}}\n",
        [("threshold", 1, None)],
    ),
    "waypoints missing on acting hand": (
        "  - {category: uni_l, duration: 2.0}\n",
        [("waypoints", 1, "left")],
    ),
    "waypoints on unspecified hand": (
        "  - category: uni_l\n    duration: 2.0\n"
        f"    left: {{waypoints: [{WL}]}}\n    right: {{waypoints: [{WR}]}}\n",
        [("waypoints", 1, "right")],
    ),
    "numeric duration zero": (
        "  - category: uni_l\n    duration: 0\n"
        "    left: {waypoints: [{t: 0.0, position: [0.45, 0.22, 0.1], rpy: [0, 0, 0]}]}\n",
        [("numeric", 1, None)],
    ),
    "numeric last waypoint before the end": (
        f"  - category: uni_l\n    duration: 3.0\n    left: {{waypoints: [{WL}]}}\n",
        [("numeric", 1, "left")],
    ),
    "numeric time beyond the duration": (
        f"  - category: uni_l\n    duration: 1.0\n    left: {{waypoints: [{WL}]}}\n",
        [("numeric", 1, "left")],
    ),
    "numeric times not increasing": (
        "  - category: uni_l\n    duration: 2.0\n    left:\n      waypoints:\n"
        "        - {t: 1.5, position: [0.45, 0.22, 0.1], rpy: [0, 0, 0]}\n"
        "        - {t: 1.0, position: [0.45, 0.22, 0.1], rpy: [0, 0, 0]}\n"
        f"        - {WL}\n",
        [("numeric", 1, "left")],
    ),
    "numeric NaN position": (
        "  - category: uni_l\n    duration: 2.0\n"
        "    left: {waypoints: [{t: 2.0, position: [0.45, .nan, 0.1], rpy: [0, 0, 0]}]}\n",
        [("numeric", 1, "left")],
    ),
    "numeric infinite time": (
        "  - category: uni_l\n    duration: 2.0\n"
        "    left: {waypoints: [{t: .inf, position: [0.45, 0.2, 0.1], rpy: [0, 0, 0]}]}\n",
        [("numeric", 1, "left")],
    ),
    "numeric non-unit quat": (
        "  - category: uni_l\n    duration: 2.0\n"
        "    left: {waypoints: [{t: 2.0, position: [0.45, 0.2, 0.1], quat: [1, 1, 0, 0]}]}\n",
        [("numeric", 1, "left")],
    ),
    "numeric improper rotation": (
        "  - category: uni_l\n    duration: 2.0\n    left: {waypoints: [{t: 2.0, "
        "position: [0.45, 0.2, 0.1], rotation: [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}]}\n",
        [("numeric", 1, "left")],
    ),
    "schema unknown key": (
        f"  - {{category: uni_l, colour: red, duration: 2.0, left: {{waypoints: [{WL}]}}}}",
        [("schema", 1, None)],
    ),
    "schema unknown key in a hand": (
        f"  - {{category: uni_l, duration: 2.0, left: {{speed: 1, waypoints: [{WL}]}}}}",
        [("schema", 1, "left")],
    ),
    "schema unknown category": (
        f"  - {{category: juggle, duration: 2.0, left: {{waypoints: [{WL}]}}}}",
        [("schema", 1, None)],
    ),
    "schema duration as text": (
        f"  - {{category: uni_l, duration: '2.0', left: {{waypoints: [{WL}]}}}}",
        [("schema", 1, None)],
    ),
    "schema two orientations": (
        "  - category: uni_l\n    duration: 2.0\n    left: {waypoints: [{t: 2.0, "
        "position: [0.45, 0.2, 0.1], rpy: [0, 0, 0], quat: [1, 0, 0, 0]}]}\n",
        [("schema", 1, "left")],
    ),
    "units position in millimetres": (
        "  - category: uni_l\n    duration: 2.0\n"
        "    left: {waypoints: [{t: 2.0, position: [450, 220, 100], rpy: [0, 0, 0]}]}\n",
        [("units", 1, "left")],
    ),
    "units rpy in degrees": (
        "  - category: uni_l\n    duration: 2.0\n"
        "    left: {waypoints: [{t: 2.0, position: [0.45, 0.2, 0.1], rpy: [45, 0, 90]}]}\n",
        [("units", 1, "left")],
    ),
    "units quaternion in x, y, z, w order": (
        "  - category: uni_l\n    duration: 2.0\n"
        "    left: {waypoints: [{t: 2.0, position: [0.45, 0.2, 0.1], quat: [0, 0, 0, 1]}]}\n",
        [("units", 1, "left")],
    ),
    "units threshold in millimetres": (
        f"  - {{category: uni_l, duration: 2.0, thresholds: {{pause: 30, resume: 10}}, "
        f"left: {{waypoints: [{WL}]}}}}",
        [("units", 1, None), ("units", 1, None)],
    ),
    "object unknown name": (
        f"  - {{category: uni_l, duration: 2.0, hold: {{left: pin}}, left: {{waypoints: [{WL}]}}}}",
        [("object", 1, "left")],
    ),
    "schema loosely without types": (
        "  - category: loosely\n    sync: both\n    duration: 2.0\n"
        f"    left: {{waypoints: [{WL}]}}\n"
        f"    right: {{trajectory: global, goal: relative, waypoints: [{WR}]}}\n",
        [("schema", 1, "left")],
    ),
}


@pytest.mark.parametrize("name", list(CASES))
def test_minimal_file_reports_exactly_its_problem(name: str) -> None:
    segment_yaml, expected = CASES[name]
    assert found(segment_yaml) == expected


#: Codes found elsewhere than in these rules: the net check (``temporal``), the robot's
#: feasibility check, and errors that are not problems of a task file.
#: The codes of task-file problems are listed first in ErrorCode, up to ``collision``; the
#: codes after it belong to errors that are not problems of a task file.
_CODES = list(ErrorCode)
TASK_FILE_CODES = _CODES[: _CODES.index(ErrorCode.COLLISION) + 1]
NOT_HERE = {"temporal", "unreachable", "too-fast", "collision"} | {
    c.value for c in _CODES if c not in TASK_FILE_CODES
}


#: An object squeezed as hard as its grasp withstands (``force`` without a robot; with one,
#: the feasibility check adds the torque limits, tests/test_feasibility_scene.py).
SQUEEZED_HEADER = HEADER.replace(
    "segments:\n",
    "objects:\n  - {name: pin, shape: cylinder, size: [0.025, 0.2], mass: 0.8, max_force: 40, "
    "squeeze_N: 40}\nsegments:\n",
)
SQUEEZED = (
    f"  - {{category: uni_l, duration: 2.0, hold: {{left: pin}}, left: {{waypoints: [{WL}]}}}}"
)


def test_a_squeeze_at_max_force_is_a_force_problem() -> None:
    assert found(SQUEEZED, SQUEEZED_HEADER) == [("force", None, None)]


def test_every_task_file_code_has_a_minimal_case() -> None:
    covered = {code for _, expected in CASES.values() for code, _, _ in expected}
    covered |= {code for code, _, _ in found(SQUEEZED, SQUEEZED_HEADER)}
    assert covered == {c.value for c in ErrorCode} - NOT_HERE


def test_every_task_file_code_has_a_rule() -> None:
    codes = {r.code for r in SEGMENT_RULES} | {r.code for r in TASK_RULES}
    assert codes == {c for c in ErrorCode if c.value not in NOT_HERE}


def test_bad_version_is_schema() -> None:
    segment = f"  - {{category: uni_l, duration: 2.0, left: {{waypoints: [{WL}]}}}}"
    assert found(segment, HEADER.replace("version: 1", "version: 2")) == [("schema", None, None)]


def test_bad_default_thresholds_reported_once() -> None:
    header = HEADER.replace("segments:", "defaults:\n  thresholds: {resume: 0.05}\nsegments:")
    segment = f"  - {{category: uni_l, duration: 2.0, left: {{waypoints: [{WL}]}}}}\n"
    assert found(segment * 3, header) == [("threshold", None, None)]


def test_all_problems_of_all_segments_are_reported() -> None:
    good = f"  - {{category: uni_l, duration: 2.0, left: {{waypoints: [{WL}]}}}}\n"
    text = (
        good
        + "  - {category: uni_l, duration: 2.0, bogus: 1}\n"
        + "  - {category: uni_l, duration: 2.0}\n"
        + good
        + "  - {category: uni_l, duration: -1.0, sync: end}\n"
    )
    assert found(text) == [
        ("schema", 2, None),
        ("waypoints", 2, "left"),
        ("waypoints", 3, "left"),
        ("numeric", 5, None),
        ("sync", 5, None),
        ("waypoints", 5, "left"),
    ]


def test_message_names_segment_and_hand() -> None:
    text = "  - name: reach\n    category: uni_l\n    duration: 2.0\n"
    problem = analyse(parse_text(HEADER + text)).problems[0]
    line = problem.describe("task.yaml")
    assert line.startswith("task.yaml: segment 1 'reach': hand left: [waypoints] ")


# --- the rules on programmatic tasks (values the loader would never build) ----------------

P = Pose((0.4, 0.22, 0.1))
G, R, U = SpatialType.GLOBAL, SpatialType.RELATIVE, SpatialType.UNSPECIFIED


def _sym(grounding: Grounding | None) -> Task:
    spec = HandSpec(R, R, (Waypoint(1.0, P),))
    seg = Segment("hold", Category.SYM, 1.0, spec, spec, grounding=grounding)
    return Task("t", P, P.mirrored(), (seg,))


def codes(task: Task) -> list[tuple[str, int | None]]:
    return [(p.code.value, p.segment) for p in spatial_problems(task)]


def test_sym_needs_a_grounding() -> None:
    assert codes(_sym(Grounding.SHARED)) == []
    assert codes(_sym(None)) == [("grounding", 1)]


def test_loosely_needs_a_sync() -> None:
    left = HandSpec(G, G, (Waypoint(1.0, P),))
    right = HandSpec(G, R, (Waypoint(1.0, P),))
    seg = Segment("l", Category.LOOSELY, 1.0, left, right, sync=Sync.END)
    assert codes(Task("t", P, P, (seg,))) == []
    assert codes(Task("t", P, P, (replace(seg, sync=None),))) == [("sync", 1)]


def test_task_wide_rules() -> None:
    task = _sym(Grounding.SHARED)
    assert codes(replace(task, segments=())) == [("schema", None)]
    assert codes(replace(task, version=3)) == [("schema", None)]
    nan = Pose((math.nan, 0.0, 0.0))
    problems = spatial_problems(replace(task, start_right=nan))
    assert [(p.code, p.hand) for p in problems] == [(ErrorCode.NUMERIC, Hand.RIGHT)]


def test_unit_quaternion_required_of_model_poses() -> None:
    bad = Pose((0.4, 0.2, 0.1), (2.0, 0.0, 0.0, 0.0))
    spec = HandSpec(G, G, (Waypoint(1.0, bad),))
    seg = Segment("s", Category.UNI_L, 1.0, spec, HandSpec(U, U))
    assert codes(Task("t", P, P, (seg,))) == [("numeric", 1)]
