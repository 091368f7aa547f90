"""Writing inferred tasks: objects and hold exactly when the task format has them, and
demonstrations that name what the hands hold."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from spatial_graph import schema
from spatial_graph.demonstration import read_demonstration
from spatial_graph.errors import ErrorCode, TaskError
from spatial_graph.infer import infer
from spatial_graph.infer import task_file as tf
from spatial_graph.loader import parse_task
from spatial_graph.vocabulary import Hand

LIFT_BOX = Path(__file__).resolve().parents[1] / "notebooks" / "data" / "lift-box.csv"


@pytest.fixture(scope="module")
def lift_box():  # type: ignore[no-untyped-def]
    return infer(read_demonstration(LIFT_BOX))


def test_format_support_is_read_from_the_schema() -> None:
    expected = (
        "objects" in schema.TaskFile.model_fields and "hold" in schema.SegmentSpec.model_fields
    )
    assert tf.format_accepts_objects() is expected


def test_document_follows_the_installed_format(lift_box) -> None:  # type: ignore[no-untyped-def]
    doc, notes = tf.inferred_document(lift_box, name="lift")
    holds = [s.get("hold") for s in doc["segments"]]  # type: ignore[union-attr]
    if tf.format_accepts_objects():
        assert holds == [None, {"left": "box", "right": "box"}, None]
        assert [o["name"] for o in doc["objects"]] == ["box"]  # type: ignore[index]
    else:
        assert holds == [None, None, None] and "objects" not in doc
        assert notes and "no objects" in notes[0]
    parse_task(doc)


def test_a_format_that_refuses_the_objects_gets_the_task_without_them(
    lift_box,  # type: ignore[no-untyped-def]
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(tf, "format_accepts_objects", lambda: True)

    def refuse(doc: object) -> object:
        if any("hold" in s for s in doc["segments"]):  # type: ignore[index]
            raise TaskError(ErrorCode.SCHEMA, "unknown key hold")
        return parse_task(doc)

    monkeypatch.setattr(tf, "parse_task", refuse)
    doc, notes = tf.inferred_document(lift_box)
    assert all("hold" not in s for s in doc["segments"])  # type: ignore[union-attr]
    assert "refused" in notes[0] and "unknown key hold" in notes[0]


def test_a_format_with_objects_gets_objects_and_hold(
    lift_box,  # type: ignore[no-untyped-def]
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(tf, "format_accepts_objects", lambda: True)
    monkeypatch.setattr(tf, "parse_task", lambda doc: doc)  # a format that takes the keys
    doc, notes = tf.inferred_document(lift_box)
    assert list(doc)[:4] == ["version", "name", "start", "objects"]
    (box,) = doc["objects"]  # type: ignore[misc]
    assert box["name"] == "box" and box["shape"] == "box"
    assert box["size"][1] == pytest.approx(0.18, abs=0.005)  # half the 0.36 m between the hands
    assert doc["segments"][1]["hold"] == {"left": "box", "right": "box"}  # type: ignore[index]
    assert "check them" in notes[0]


def test_document_text_yaml_has_header_comments_and_json_parses() -> None:
    doc = {"version": 1, "name": "x"}
    text = tf.document_text(doc, ".yaml", ("a note",))
    assert text.startswith("# a note\n") and yaml.safe_load(text) == doc
    assert tf.document_text(doc, ".json") == '{\n  "version": 1,\n  "name": "x"\n}\n'


def test_object_columns_are_read_per_sample(tmp_path: Path) -> None:
    demo = read_demonstration(LIFT_BOX)
    assert demo.objects is not None
    t = list(demo.t)
    assert demo.objects[Hand.LEFT][t.index(2.96)] is None
    assert demo.objects[Hand.LEFT][t.index(3.0)] == "box"
    assert demo.objects[Hand.RIGHT][t.index(7.0)] is None
    lines = LIFT_BOX.read_text().splitlines()
    one = tmp_path / "one.csv"
    one.write_text("\n".join(line.rsplit(",", 1)[0] for line in lines) + "\n")
    demo = read_demonstration(one)
    assert demo.objects is not None and set(demo.objects[Hand.RIGHT]) == {None}
    poses = tmp_path / "poses.csv"
    poses.write_text("\n".join(",".join(line.split(",")[:13]) for line in lines) + "\n")
    assert read_demonstration(poses).objects is None
    other = tmp_path / "other.csv"
    other.write_text(lines[0] + ",speed\n" + "\n".join(x + ",1" for x in lines[1:]) + "\n")
    with pytest.raises(TaskError, match="unknown speed"):
        read_demonstration(other)


def test_the_documented_tables_are_the_model_defaults() -> None:
    from spatial_graph.infer import CATEGORIES, EvidenceModel
    from spatial_graph.infer.evidence import STATES, state_name

    doc = (Path(__file__).resolve().parents[1] / "docs" / "inference.md").read_text()
    cells = [line.split("|")[1:-1] for line in doc.splitlines() if line.startswith("| `")]
    names = {state_name(st) for st in STATES} | {c.value for c in CATEGORIES}
    rows = {
        (c[0].strip().strip("`"), len(c)): [float(v) for v in c[1:]]
        for c in cells
        if c[0].strip().strip("`") in names and len(c) in (6, 7)
    }
    model = EvidenceModel()
    for state in STATES:
        name = state_name(state)
        assert rows[(name, 6)] == list(model.motion[name]), name
    for c in CATEGORIES:
        assert rows[(c.value, 7)] == [*model.hold[c], model.prior[c]], c.value
