"""Objects in the scene (issue 23): resting poses ``at``, ``squeeze_N``, grasp offsets and
named fixed boxes in task files; the loader, the round trip and the checks without a robot."""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from spatial_graph.bundled import bundled_task_names, bundled_task_path, load_bundled
from spatial_graph.errors import ErrorCode
from spatial_graph.loader import analyse, dump_task, parse_task
from spatial_graph.model import (
    GraspOffsets,
    HeldObject,
    ObjectShape,
    Pose,
    Scene,
    SceneBox,
    Table,
)
from spatial_graph.objects import (
    GRASP_TOLERANCE_M,
    GRASP_TOLERANCE_RAD,
    box_penetration,
    grasp_offset,
    grasp_point,
    placement_problems,
    task_object_problems,
)
from spatial_graph.validate import spatial_problems
from spatial_graph.vocabulary import Hand

ZERO = [0.0, 0.0, 0.0]


def wp(t: float, x: float, y: float, z: float, rpy: list[float] = ZERO) -> dict:
    return {"t": t, "position": [x, y, z], "rpy": rpy}


def tray_doc() -> dict:
    """A tray lying flat on a table, gripped at its short edges by both hands and lifted."""
    return {
        "version": 1,
        "name": "tray",
        "start": {
            "left": {"position": [0.40, 0.25, 0.10], "rpy": ZERO},
            "right": {"position": [0.40, -0.25, 0.10], "rpy": ZERO},
        },
        "scene": {
            "table": {"position": [0.45, 0.0, -0.10], "size": [0.25, 0.4, 0.02]},
            "boxes": [{"name": "shelf", "position": [0.45, 0.0, 0.4], "size": [0.2, 0.3, 0.01]}],
        },
        "objects": [
            {
                "name": "tray",
                "shape": "box",
                "size": [0.15, 0.25, 0.01],
                "mass": 0.5,
                "max_force": 30.0,
                "squeeze_N": 4.0,
                "at": {"position": [0.45, 0.0, -0.07], "rpy": ZERO},
                "grasp": {
                    "left": {"position": [0.0, 0.25, 0.0], "rpy": ZERO},
                    "right": {"position": [0.0, -0.25, 0.0], "rpy": ZERO},
                },
            }
        ],
        "segments": [
            {
                "name": "reach",
                "category": "uncoord_bi",
                "duration": 2.0,
                "left": {"waypoints": [wp(2.0, 0.45, 0.25, -0.07)]},
                "right": {"waypoints": [wp(2.0, 0.45, -0.25, -0.07)]},
            },
            {
                "name": "lift",
                "category": "sym",
                "duration": 2.0,
                "hold": {"left": "tray", "right": "tray"},
                "left": {"waypoints": [wp(2.0, 0.45, 0.25, 0.05)]},
                "right": {"waypoints": [wp(2.0, 0.45, -0.25, 0.05)]},
            },
        ],
    }


def problems(
    doc: dict, code: ErrorCode | None = None
) -> list[tuple[str, int | None, str | None, str]]:
    return [
        (p.code.value, p.segment, p.hand.value if p.hand else None, p.message)
        for p in analyse(doc).problems
        if code is None or p.code is code
    ]


# --- loading ------------------------------------------------------------------------------


def test_tray_loads_resting_pose_squeeze_grasp_and_boxes() -> None:
    task = parse_task(tray_doc())
    tray = task.object("tray")
    assert tray is not None
    assert tray.at == Pose((0.45, 0.0, -0.07))
    assert tray.squeeze_N == 4.0 and tray.squeeze == 4.0
    assert tray.grasp == GraspOffsets(Pose((0.0, 0.25, 0.0)), Pose((0.0, -0.25, 0.0)))
    assert task.scene == Scene(
        Table((0.45, 0.0, -0.10), (0.25, 0.4, 0.02)),
        (SceneBox("shelf", (0.45, 0.0, 0.4), (0.2, 0.3, 0.01)),),
    )
    assert [b.name for b in task.scene.fixed_boxes()] == ["table", "shelf"]
    assert spatial_problems(task) == () and task_object_problems(task) == ()


def test_at_takes_a_quaternion_and_a_grasp_for_one_hand_only() -> None:
    doc = tray_doc()
    obj = doc["objects"][0]
    obj["at"] = {"position": [0.45, 0.0, -0.07], "quat": [1.0, 0.0, 0.0, 0.0]}
    del obj["grasp"]["right"], obj["squeeze_N"]
    doc["segments"][1]["hold"] = {"left": "tray"}
    doc["segments"][1]["category"] = "uni_l"
    del doc["segments"][1]["right"]
    tray = parse_task(doc).object("tray")
    assert tray is not None and tray.at == Pose((0.45, 0.0, -0.07))
    assert tray.grasp.right is None and tray.squeeze_N is None
    assert tray.squeeze == 2.0  # the default, a quarter of max_force is more


def test_a_scene_with_only_boxes() -> None:
    doc = tray_doc()
    del doc["scene"]["table"]
    task = parse_task(doc)
    assert task.scene is not None and task.scene.table is None
    assert [b.name for b in task.scene.fixed_boxes()] == ["shelf"]


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        (lambda d: d["objects"][0]["at"].update(rpy=[0.0, 0.0]), "objects[1].at.rpy"),
        (lambda d: d["scene"]["boxes"][0].update(size="big"), "scene.boxes[1].size"),
        (lambda d: d["objects"][0].update(squeeze_N="4"), "objects[1].squeeze_N"),
        (lambda d: d["objects"][0]["grasp"]["left"].pop("position"), "objects[1].grasp.left"),
        (lambda d: d["objects"][0]["at"].update(quat=[1, 0, 0, 0]), "objects[1].at: give exactly"),
        (lambda d: d["objects"][0].update(sqeeze_N=4.0), "did you mean 'squeeze_N'?"),
        (lambda d: d["objects"][0]["grasp"].update(lefft={}), "did you mean 'left'?"),
        (lambda d: d["scene"]["boxes"][0].update(sise=[1, 1, 1]), "did you mean 'size'?"),
        (lambda d: d["scene"].update(boxs=[]), "did you mean 'boxes'?"),
    ],
)
def test_schema_problems_name_the_location(edit, words: str) -> None:  # type: ignore[no-untyped-def]
    doc = tray_doc()
    edit(doc)
    found = problems(doc, ErrorCode.SCHEMA)
    assert found and any(words in message for *_, message in found), found
    assert analyse(doc).refused


def test_a_misspelt_position_is_read_as_meant() -> None:
    doc = tray_doc()
    doc["objects"][0]["at"]["postion"] = doc["objects"][0]["at"].pop("position")
    found = problems(doc)
    assert [f[0] for f in found] == ["schema"]
    assert "did you mean 'position'?" in found[0][3]


# --- writing back -------------------------------------------------------------------------


def test_round_trip_keeps_at_squeeze_grasp_and_boxes() -> None:
    task = parse_task(tray_doc())
    again = parse_task(json.loads(json.dumps(dump_task(task))))
    assert again == task


def test_object_free_documents_have_no_new_keys() -> None:
    """A dump carries the new keys (``at``, ``grasp``, ``squeeze_N``, ``boxes``) only where
    the file wrote them: the bundled tasks written before them dump as before."""
    base = {"name", "shape", "size", "mass", "max_force"}
    for name in bundled_task_names():
        source = yaml.safe_load(bundled_task_path(name).read_text(encoding="utf-8"))
        doc = dump_task(load_bundled(name))
        written = [set(o) for o in source.get("objects", ())]
        for obj, keys in zip(doc.get("objects", ()), written, strict=True):  # type: ignore[arg-type]
            assert set(obj) == base | (keys - base), name
        if "boxes" not in source.get("scene", {}):
            assert "boxes" not in doc.get("scene", {}), name  # type: ignore[operator]
    assert any("at" in o for o in dump_task(load_bundled("jar-lid"))["objects"])  # type: ignore[union-attr]


_finite = st.floats(-0.3, 0.3, allow_nan=False)
_angles = st.lists(st.floats(-3.0, 3.0, allow_nan=False), min_size=3, max_size=3)
_sizes = st.lists(st.floats(0.01, 0.3, allow_nan=False), min_size=3, max_size=3)


@st.composite
def _resting_documents(draw: st.DrawFn) -> dict:
    doc = tray_doc()
    obj = doc["objects"][0]
    obj["at"] = {
        "position": [0.45 + draw(_finite), draw(_finite), 0.1 + draw(_finite)],
        "rpy": draw(_angles),
    }
    for hand in ("left", "right"):
        if draw(st.booleans()):
            obj["grasp"][hand] = {
                "position": [draw(_finite) for _ in range(3)],
                "rpy": draw(_angles),
            }
        else:
            del obj["grasp"][hand]
    if not obj["grasp"]:
        del obj["grasp"]
    obj["squeeze_N"] = draw(st.none() | st.floats(0.0, 29.0))
    if obj["squeeze_N"] is None:
        del obj["squeeze_N"]
    boxes = [
        {"name": f"box{i}", "position": [0.5, 0.3 * i, 0.3], "size": draw(_sizes)}
        for i in range(draw(st.integers(0, 3)))
    ]
    doc["scene"] = {"boxes": boxes} if boxes else {}
    return doc


def _close(a: object, b: object) -> bool:
    """Equal, poses compared to 1e-9 (a quaternion is normalised again when read back)."""
    if isinstance(a, Pose) and isinstance(b, Pose):
        return np.allclose(a.matrix(), b.matrix(), atol=1e-9)
    if hasattr(a, "__dataclass_fields__") and type(a) is type(b):
        return all(_close(getattr(a, f), getattr(b, f)) for f in a.__dataclass_fields__)
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b, strict=True))
    return a == b


@settings(max_examples=60, deadline=None)
@given(_resting_documents())
def test_round_trip_property(doc: dict) -> None:
    """``parse_task(dump_task(t)) == t`` for tasks with resting objects and boxes, poses to
    1e-9 (a quaternion read back is normalised again, which may move its last bits; the
    resting poses may be anywhere: object problems do not refuse a task)."""
    task = analyse(doc).task
    assert task is not None
    again = analyse(json.loads(json.dumps(dump_task(task)))).task
    assert again is not None and _close(again, task)


# --- the checks: boxes --------------------------------------------------------------------


def test_box_names_unique_and_not_reserved() -> None:
    doc = tray_doc()
    box = doc["scene"]["boxes"][0]
    doc["scene"]["boxes"] = [box, dict(box), {**box, "name": "table"}, {**box, "name": "floor"}]
    found = problems(doc, ErrorCode.OBJECT)
    messages = [m for *_, m in found]
    assert len(messages) == 3
    assert messages[0].startswith("scene.boxes[2] 'shelf': the name is used by another box")
    assert "scene.boxes[3] 'table': the name 'table' is reserved" in messages[1]
    assert "scene.boxes[4] 'floor': the name 'floor' is reserved" in messages[2]


def test_box_sizes_finite_positive_and_in_metres() -> None:
    doc = tray_doc()
    doc["scene"]["boxes"][0]["size"] = [0.2, 0.0, 300.0]
    doc["scene"]["boxes"][0]["position"] = [450.0, 0.0, 400.0]
    codes = [(c, m) for c, _, _, m in problems(doc) if "scene.boxes" in m]
    assert [c for c, _ in codes] == ["units", "numeric", "units"]
    assert "looks like millimetres" in codes[0][1]
    assert "half-extent y must be a finite length > 0" in codes[1][1]
    assert "half-extent z 300 m is above 3 m" in codes[2][1]


# --- the checks: at, squeeze_N, grasp -------------------------------------------------------


def test_at_in_millimetres_and_degrees() -> None:
    doc = tray_doc()
    doc["objects"][0]["at"] = {"position": [450.0, 0.0, -70.0], "rpy": [0.0, 0.0, 90.0]}
    units = [m for _, _, _, m in problems(doc, ErrorCode.UNITS)]
    assert any(m.startswith("objects[1].at: rpy [0, 0, 90]") for m in units), units
    assert any("objects[1] 'tray': at: position [450, 0, -70]" in m for m in units), units


def test_at_not_finite_is_numeric() -> None:
    doc = tray_doc()
    doc["objects"][0]["at"]["position"][2] = math.nan
    numeric = [m for *_, m in problems(doc, ErrorCode.NUMERIC)]
    assert numeric == ["objects[1] 'tray': at holds a non-finite number"]


def test_squeeze_not_below_max_force_is_force() -> None:
    doc = tray_doc()
    doc["objects"][0].update(squeeze_N=50.0, max_force=40.0)
    assert problems(doc) == [
        (
            "force",
            None,
            None,
            "objects[1] 'tray': squeeze_N 50 N is not below max_force 40 N (the grasp "
            "would slip under its own squeeze)",
        )
    ]
    doc["objects"][0]["squeeze_N"] = 39.9
    assert problems(doc) == []


def test_negative_squeeze_is_numeric() -> None:
    doc = tray_doc()
    doc["objects"][0]["squeeze_N"] = -1.0
    assert [c for c, *_ in problems(doc)] == ["numeric"]


def test_grasp_only_for_a_hand_that_holds_the_object() -> None:
    doc = tray_doc()
    doc["segments"][1].update(category="uni_l", hold={"left": "tray"})
    del doc["segments"][1]["right"]
    found = problems(doc, ErrorCode.OBJECT)
    assert [(h, m) for _, _, h, m in found] == [
        (
            "right",
            "objects[1] 'tray': grasp.right is given, but the right hand never holds the object",
        )
    ]


def test_grasp_offset_far_from_the_object() -> None:
    doc = tray_doc()
    doc["objects"][0]["grasp"]["left"]["position"] = [0.0, 250.0, 0.0]
    found = problems(doc, ErrorCode.OBJECT)
    assert found[0][2] == "left"
    assert "grasp.left lies 250 m from the object's centre, more than 0.5 m" in found[0][3]


# --- the checks: where the first holder arrives --------------------------------------------


def test_a_hand_that_arrives_beside_its_grasp() -> None:
    doc = tray_doc()
    doc["segments"][0]["left"]["waypoints"][0]["position"] = [0.45, 0.28, -0.07]
    doc["segments"][1]["left"]["waypoints"][0]["position"] = [0.45, 0.28, 0.05]
    found = problems(doc)
    assert [(c, s, h) for c, s, h, _ in found] == [("object", 2, "left")]
    message = found[0][3]
    assert "holds 'tray' (objects[1] 'tray')" in message
    assert "30.0 mm from its grasp point [0.45, 0.25, -0.07] (at most 20.0 mm)" in message


def test_arriving_within_the_tolerance_is_a_grasp() -> None:
    doc = tray_doc()
    near = 0.25 + 0.9 * GRASP_TOLERANCE_M
    doc["segments"][0]["left"]["waypoints"][0]["position"] = [0.45, near, -0.07]
    doc["segments"][1]["left"]["waypoints"][0]["position"] = [0.45, near, 0.05]
    assert problems(doc) == []


def test_a_given_offset_checks_the_orientation_too() -> None:
    doc = tray_doc()
    turn = GRASP_TOLERANCE_RAD + 0.05
    doc["segments"][0]["right"]["waypoints"][0]["rpy"] = [0.0, 0.0, turn]
    doc["segments"][1]["right"]["waypoints"][0]["rpy"] = [0.0, 0.0, turn]
    found = problems(doc)
    assert [(c, s, h) for c, s, h, _ in found] == [("object", 2, "right")]
    assert f"turned {turn:.3f} rad from its grasp orientation (at most 0.35 rad)" in found[0][3]


def test_a_default_offset_checks_only_the_position() -> None:
    """A cylinder at rest, its axis along -y, taken by both hands at its ends (the default
    grasp) with the hands turned any way."""
    doc = tray_doc()
    doc["objects"][0] = {
        "name": "pin",
        "shape": "cylinder",
        "size": [0.025, 0.25],
        "mass": 0.8,
        "max_force": 40.0,
        "at": {"position": [0.45, 0.0, -0.055], "rpy": [math.pi / 2, 0.0, 0.0]},
    }
    doc["segments"][1]["hold"] = {"left": "pin", "right": "pin"}
    for hand in ("left", "right"):
        doc["segments"][0][hand]["waypoints"][0]["rpy"] = [0.0, 1.0, 0.0]
        doc["segments"][0][hand]["waypoints"][0]["position"][2] = -0.055
        doc["segments"][1][hand]["waypoints"][0]["rpy"] = [0.0, 1.0, 0.0]
    assert problems(doc) == []


def test_only_the_first_holding_segment_is_checked() -> None:
    """After the lift the tray is wherever the hands took it: holding it again later does
    not compare the hands with its resting pose."""
    doc = tray_doc()
    later = copy.deepcopy(doc["segments"][1])
    later["name"] = "hold on"
    later["left"]["waypoints"][0]["position"] = [0.45, 0.25, 0.10]
    later["right"]["waypoints"][0]["position"] = [0.45, -0.25, 0.10]
    doc["segments"].append(later)
    assert problems(doc) == []


# --- the checks: resting in a fixed box ----------------------------------------------------


def test_resting_object_sunk_into_the_table() -> None:
    doc = tray_doc()
    doc["objects"][0]["at"]["position"][2] = -0.08  # its centre on the table's top face
    for seg in doc["segments"]:
        for hand in ("left", "right"):
            seg[hand]["waypoints"][0]["position"][2] -= 0.01
    found = problems(doc)
    assert [(c, s, h) for c, s, h, _ in found] == [("object", None, None)]
    assert "sinks 10.0 mm into the fixed box 'table' (at most 5.0 mm" in found[0][3]


def test_a_few_millimetres_of_contact_are_allowed() -> None:
    doc = tray_doc()
    doc["objects"][0]["at"]["position"][2] = -0.074
    for hand in ("left", "right"):
        doc["segments"][0][hand]["waypoints"][0]["position"][2] = -0.074
    assert problems(doc) == []


def test_resting_object_inside_a_named_box() -> None:
    doc = tray_doc()
    doc["objects"][0]["at"]["position"] = [0.45, 0.0, 0.4]
    doc["segments"][0]["left"]["waypoints"][0]["position"] = [0.45, 0.25, 0.4]
    doc["segments"][0]["right"]["waypoints"][0]["position"] = [0.45, -0.25, 0.4]
    messages = [m for *_, m in problems(doc, ErrorCode.OBJECT)]
    assert len(messages) == 1 and "into the fixed box 'shelf'" in messages[0]


@pytest.mark.parametrize(
    ("shape", "size", "position", "rpy", "depth"),
    [
        ("box", (0.1, 0.1, 0.1), (0.0, 0.0, 0.15), (0, 0, 0), 0.0),  # on the top face
        ("box", (0.1, 0.1, 0.1), (0.0, 0.0, 0.13), (0, 0, 0), 0.02),
        (
            "box",
            (0.1, 0.1, 0.1),
            (0.0, 0.0, 0.05 + 0.1 * math.sqrt(2) - 0.01),
            (0.785398, 0, 0),
            0.01,
        ),
        ("sphere", (0.05,), (0.0, 0.0, 0.09), (0, 0, 0), 0.01),
        ("sphere", (0.05,), (0.35, 0.35, 0.09), (0, 0, 0), 0.0),  # beside a corner
        ("cylinder", (0.05, 0.2), (0.0, 0.0, 0.09), (math.pi / 2, 0, 0), 0.01),  # lying
        ("cylinder", (0.05, 0.2), (0.0, 0.0, 0.24), (0, 0, 0), 0.01),  # standing
    ],
)
def test_box_penetration(
    shape: str, size: tuple, position: tuple, rpy: tuple, depth: float
) -> None:  # type: ignore[type-arg]
    table = SceneBox("table", (0.0, 0.0, 0.0), (0.3, 0.3, 0.05))
    obj = HeldObject("o", ObjectShape(shape), size, 1.0, 10.0)
    assert box_penetration(obj, Pose.from_rpy(position, rpy), table) == pytest.approx(
        depth, abs=2e-4
    )


# --- the grasp convention ------------------------------------------------------------------


def test_grasp_point_is_the_resting_pose_times_the_offset() -> None:
    tray = parse_task(tray_doc()).object("tray")
    assert tray is not None and tray.at is not None
    turned = Pose.from_rpy((0.4, 0.1, 0.0), (0.0, 0.0, math.pi / 2))
    left = grasp_point(tray, Hand.LEFT, True, turned)
    assert np.allclose(left.position, (0.4 - 0.25, 0.1, 0.0))
    assert np.allclose(
        left.matrix(), turned.matrix() @ grasp_offset(tray, Hand.LEFT, True).matrix()
    )


def test_default_grasp_ends_of_the_local_z_axis() -> None:
    box = HeldObject("b", ObjectShape.BOX, (0.1, 0.2, 0.3), 1.0, 10.0)
    ball = HeldObject("s", ObjectShape.SPHERE, (0.07,), 1.0, 10.0)
    assert grasp_offset(box, Hand.LEFT, True) == Pose((0.0, 0.0, -0.3))
    assert grasp_offset(ball, Hand.RIGHT, True) == Pose((0.0, 0.0, 0.07))
    assert grasp_offset(ball, Hand.LEFT, False) == Pose((0.0, 0.0, 0.0))


def test_placement_skips_segments_that_could_not_be_built() -> None:
    task = parse_task(tray_doc())
    start = {Hand.LEFT: task.start_left, Hand.RIGHT: task.start_right}
    bad = dict(start)
    bad[Hand.LEFT] = Pose((0.0, 0.9, 0.0))  # far from the grasp, but segment 1 is unknown
    assert placement_problems(task.objects, task.scene, bad, [None, task.segments[1]]) == ()
