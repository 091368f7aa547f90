"""The loader: bundled tasks, defaults, orientation forms, and untrusted input."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from spatial_graph.bundled import bundled_task_names, bundled_task_path, load_bundled
from spatial_graph.errors import ErrorCode, TaskError, TaskInvalid, TaskUnreadable
from spatial_graph.hypothesis import task_documents
from spatial_graph.loader import (
    MAX_DEPTH,
    MAX_FILE_BYTES,
    analyse_file,
    dump_task,
    load_task,
    parse_task,
    parse_text,
)
from spatial_graph.model import Thresholds
from spatial_graph.validate import spatial_problems
from spatial_graph.vocabulary import DEFAULT_TYPES, Category, Grounding, Hand

WL = {"t": 2.0, "position": [0.45, 0.22, 0.1], "rpy": [0, 0, 0]}
WR = {"t": 2.0, "position": [0.45, -0.22, 0.1], "rpy": [0, 0, 0]}


def doc(*segments: dict, **top: object) -> dict:
    base = {
        "version": 1,
        "name": "t",
        "start": {
            "left": {"position": [0.4, 0.22, 0.1], "rpy": [0, 0, 0]},
            "right": {"position": [0.4, -0.22, 0.1], "rpy": [0, 0, 0]},
        },
        "segments": list(segments),
    }
    base.update(top)
    return base


def schema_codes(exc: TaskInvalid) -> list[str]:
    return [p.code.value for p in exc.problems]


# --- bundled tasks ----------------------------------------------------------------------


def test_bundled_tasks_cover_every_category_and_mode() -> None:
    names = bundled_task_names()
    tasks = {n: load_bundled(n) for n in names}
    categories = {s.category for t in tasks.values() for s in t.segments}
    assert categories == set(Category)
    syncs = {s.sync for t in tasks.values() for s in t.segments if s.sync}
    groundings = {s.grounding for t in tasks.values() for s in t.segments if s.grounding}
    assert len(syncs) == 4 and groundings == set(Grounding)


@pytest.mark.parametrize("name", bundled_task_names())
def test_bundled_task_is_valid_and_in_the_talos_workspace(name: str) -> None:
    task = load_bundled(name)
    assert spatial_problems(task) == ()
    poses = [task.start_left, task.start_right] + [
        w.pose for s in task.segments for h in Hand for w in s.hand(h).waypoints
    ]
    # in front of the torso, either side, below the shoulders (base_link); hands that take
    # objects resting in the scene go where the objects are (jar-lid: both at the jar)
    inner = 0.0 if any(o.at is not None for o in task.objects) else 0.1
    for p in poses:
        x, y, z = p.position
        assert 0.3 <= x <= 0.55 and inner <= abs(y) <= 0.3 and -0.05 <= z <= 0.3
    for s in task.segments:
        assert 1.0 <= s.duration <= 12.0


@pytest.mark.parametrize("name", bundled_task_names())
def test_sym_bundled_segments_keep_the_relative_pose(name: str) -> None:
    """Both hands hold one object in ``sym``: the demonstrated relative pose is constant."""
    for s in load_bundled(name).segments:
        if s.category is not Category.SYM:
            continue
        right = {w.t: w.pose for w in s.right.waypoints}
        rel = [
            np.linalg.inv(w.pose.matrix()) @ right[w.t].matrix()
            for w in s.left.waypoints
            if w.t in right
        ]
        assert rel
        for m in rel[1:]:
            np.testing.assert_allclose(m, rel[0], atol=1e-9)


def test_roll_dough_is_the_papers_sequence() -> None:
    cats = [s.category.value for s in load_bundled("roll-dough").segments]
    assert cats == ["uni_l", "uncoord_bi", "sym", "uncoord_bi"]


def test_unknown_bundled_name_lists_the_valid_ones() -> None:
    with pytest.raises(KeyError, match="roll-dough"):
        bundled_task_path("nope")


# --- defaults -----------------------------------------------------------------------------


@pytest.mark.parametrize("category", [c for c in Category if c in DEFAULT_TYPES])
def test_table_ii_defaults_fill_missing_types(category: Category) -> None:
    segment: dict = {"category": category.value, "duration": 2.0}
    for hand, (traj, goal) in DEFAULT_TYPES[category].items():
        if (traj.value, goal.value) != ("unspecified", "unspecified"):
            segment[hand.value] = {"waypoints": [WL if hand is Hand.LEFT else WR]}
    seg = parse_task(doc(segment)).segments[0]
    for hand, types in DEFAULT_TYPES[category].items():
        assert (seg.hand(hand).trajectory, seg.hand(hand).goal) == types


def test_sym_defaults_to_leader_switch_and_name_to_category() -> None:
    seg = parse_task(
        doc(
            {
                "category": "sym",
                "duration": 2.0,
                "left": {"waypoints": [WL]},
                "right": {"waypoints": [WR]},
            }
        )
    ).segments[0]
    assert seg.grounding is Grounding.LEADER_SWITCH
    assert seg.name == "sym"


def test_uncoord_bim_alias() -> None:
    seg = {
        "category": "uncoord_bim",
        "duration": 2.0,
        "left": {"waypoints": [WL]},
        "right": {"waypoints": [WR]},
    }
    assert parse_task(doc(seg)).segments[0].category is Category.UNCOORD_BI


def test_thresholds_inherit_segment_over_defaults_over_builtin() -> None:
    seg = {"category": "uni_l", "duration": 2.0, "left": {"waypoints": [WL]}}
    over = dict(seg, thresholds={"resume": 0.004})
    task = parse_task(doc(seg, over, defaults={"thresholds": {"pause": 0.05}}))
    builtin = Thresholds()
    assert task.segments[0].thresholds == Thresholds(0.05, builtin.resume, builtin.margin)
    assert task.segments[1].thresholds == Thresholds(0.05, 0.004, builtin.margin)


def test_orientation_forms_agree() -> None:
    c, s = np.cos(0.3), np.sin(0.3)
    forms = [
        {"rpy": [0, 0, 0.3]},
        {"quat": [float(np.cos(0.15)), 0, 0, float(np.sin(0.15))]},
        {"quat": [-float(np.cos(0.15)), 0, 0, -float(np.sin(0.15))]},
        {"rotation": [[c, -s, 0], [s, c, 0], [0, 0, 1]]},
    ]
    quats = []
    for form in forms:
        wp = {"t": 2.0, "position": [0.45, 0.22, 0.1], **form}
        seg = {"category": "uni_l", "duration": 2.0, "left": {"waypoints": [wp]}}
        quats.append(parse_task(doc(seg)).segments[0].left.waypoints[0].pose.quat)
    for q in quats[1:]:
        np.testing.assert_allclose(q, quats[0], atol=1e-12)


def test_slightly_off_unit_quaternion_is_normalised() -> None:
    wp = {"t": 2.0, "position": [0.45, 0.22, 0.1], "quat": [0.7071, 0, 0, 0.7071]}
    seg = {"category": "uni_l", "duration": 2.0, "left": {"waypoints": [wp]}}
    q = parse_task(doc(seg)).segments[0].left.waypoints[0].pose.quat
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12


def test_spatially_inconsistent_task_still_loads() -> None:
    seg = {
        "category": "uni_r",
        "duration": 2.0,
        "left": {"waypoints": [WL]},
        "right": {"waypoints": [WR]},
    }
    task = parse_task(doc(seg))
    codes = {p.code for p in spatial_problems(task)}
    assert codes == {ErrorCode.WAYPOINTS}


def test_parse_task_raises_all_problems() -> None:
    """An unknown key in segment 1 does not hide its other problems, nor segment 2's."""
    bad = {"category": "uni_l", "duration": -2.0, "extra": 1}
    with pytest.raises(TaskInvalid) as info:
        parse_task(doc(bad, {"category": "uni_l", "duration": 0.0}))
    assert [(p.code.value, p.segment) for p in info.value.problems] == [
        ("schema", 1),
        ("numeric", 1),
        ("waypoints", 1),
        ("numeric", 2),
        ("waypoints", 2),
    ]


def test_dump_task_round_trip() -> None:
    task = load_bundled("roll-dough")
    again = parse_task(json.loads(json.dumps(dump_task(task))))
    assert [s.category for s in again.segments] == [s.category for s in task.segments]
    for a, b in zip(again.segments, task.segments, strict=True):
        assert (a.left.trajectory, a.right.goal, a.grounding) == (
            b.left.trajectory,
            b.right.goal,
            b.grounding,
        )
        np.testing.assert_allclose(
            [w.pose.matrix() for w in a.left.waypoints],
            [w.pose.matrix() for w in b.left.waypoints],
            atol=1e-12,
        )


# --- untrusted input ----------------------------------------------------------------------


def test_missing_path_and_directory_are_unreadable(tmp_path) -> None:
    with pytest.raises(TaskUnreadable, match="cannot read"):
        load_task(tmp_path / "missing.yaml")
    with pytest.raises(TaskUnreadable, match="directory"):
        load_task(tmp_path)


def test_too_large_file_is_refused(tmp_path) -> None:
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * (MAX_FILE_BYTES + 1))
    with pytest.raises(TaskUnreadable, match="larger than"):
        load_task(big)


def test_python_tag_runs_nothing(tmp_path) -> None:
    marker = tmp_path / "pwned"
    text = f"version: !!python/object/apply:os.system ['touch {marker}']\n"
    with pytest.raises(TaskInvalid) as info:
        parse_task(parse_text(text))
    assert schema_codes(info.value) == ["schema"]
    assert not marker.exists()


def test_alias_bomb_is_refused() -> None:
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, 12):
        refs = ", ".join([f"*a{i - 1}"] * 9)
        lines.append(f"a{i}: &a{i} [{refs}]")
    with pytest.raises(TaskInvalid, match="expands to more than"):
        parse_text("\n".join(lines))


def test_recursive_alias_is_refused() -> None:
    with pytest.raises(TaskInvalid, match="recursive"):
        parse_text("a: &a [1, *a]\n")


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_deep_nesting_is_refused(suffix: str) -> None:
    text = "[" * 50_000 + "]" * 50_000
    with pytest.raises(TaskInvalid) as info:
        parse_text(text, suffix)
    assert schema_codes(info.value) == ["schema"]


def test_moderate_nesting_is_accepted_by_the_parser() -> None:
    depth = MAX_DEPTH - 1
    assert parse_text("[" * depth + "]" * depth, ".json") is not None
    assert parse_text("[" * depth + "]" * depth) is not None


@pytest.mark.parametrize(
    "text",
    ["a: 1\na: 2\n", "--- 1\n--- 2\n", "key: [unclosed\n", "\tx: 1\n"],
)
def test_broken_yaml_is_schema(text: str) -> None:
    with pytest.raises(TaskInvalid) as info:
        parse_text(text)
    assert schema_codes(info.value) == ["schema"]


def test_duplicate_json_key_is_schema() -> None:
    with pytest.raises(TaskInvalid, match="duplicate"):
        parse_text('{"a": 1, "a": 2}', ".json")


def test_yaml_merge_keys_still_work() -> None:
    data = parse_text("base: &b {x: 1, y: 2}\nother:\n  <<: *b\n  y: 3\n")
    assert data["other"] == {"x": 1, "y": 3}


@pytest.mark.parametrize("content", [b"", b"\xff\xfe\x00", b"- 1\n- 2\n", b"just text\n"])
def test_non_task_files_are_schema_problems(tmp_path, content: bytes) -> None:
    path = tmp_path / "t.yaml"
    path.write_bytes(content)
    result = analyse_file(path)
    assert result.task is None
    assert [p.code for p in result.problems] == [ErrorCode.SCHEMA]


def test_json_nan_is_numeric(tmp_path) -> None:
    data = doc({"category": "uni_l", "duration": 2.0, "left": {"waypoints": [WL]}})
    text = json.dumps(data).replace("2.0", "NaN", 1)
    path = tmp_path / "t.json"
    path.write_text(text)
    with pytest.raises(TaskInvalid) as info:
        load_task(path)
    assert schema_codes(info.value) == ["numeric"]


def test_json_task_file_loads(tmp_path) -> None:
    path = tmp_path / "t.json"
    path.write_text(json.dumps(yaml.safe_load(bundled_task_path("roll-dough").read_text())))
    assert load_task(path) == load_bundled("roll-dough")


def test_errors_are_task_errors() -> None:
    assert issubclass(TaskInvalid, TaskError) and issubclass(TaskUnreadable, TaskError)


def test_pure_python_parser_has_the_same_guards(monkeypatch) -> None:
    import spatial_graph.loader as loader

    monkeypatch.setattr(loader, "_CParser", None)
    text = bundled_task_path("roll-dough").read_text()
    assert parse_task(parse_text(text)) == load_bundled("roll-dough")
    for bad, match in [
        ("[" * 50_000 + "]" * 50_000, "deeper than"),
        ("a: &a [1, *a]\n", "recursive"),
        ("a: 1\na: 2\n", "duplicate"),
        ("x: !!python/name:os.system ''\n", "constructor"),
    ]:
        with pytest.raises(TaskInvalid, match=match):
            parse_text(bad)


# --- a schema problem hides nothing else; did-you-mean ---------------------------------------


def _found(document: dict) -> list[tuple[str, int | None, str | None]]:
    from spatial_graph.loader import analyse

    return [
        (p.code.value, p.segment, p.hand.value if p.hand else None)
        for p in analyse(document).problems
    ]


def _messages(document: dict) -> list[str]:
    from spatial_graph.loader import analyse

    return [p.message for p in analyse(document).problems]


def _names(message: str) -> list[str]:
    """The quoted names in a message (a misspelt key, its suggestion), not its wording."""
    return re.findall(r"'([^']*)'", message)


def test_duration_as_text_hides_no_other_problem() -> None:
    late = {**WL, "t": 1.0}
    early = {**WL, "t": 0.5}
    seg = {
        "category": "uni_l",
        "duration": "3.0",
        "left": {"waypoints": [late, early]},  # times must increase
        "right": {"trajectory": "relative", "goal": "global"},  # contradictory
    }
    assert _found(doc(seg)) == [
        ("schema", 1, None),
        ("numeric", 1, "left"),
        ("contradiction", 1, "right"),
        ("waypoints", 1, "right"),
    ]
    first = _messages(doc(seg))[0]  # the field, the text that was given, and the fix
    assert first.startswith("duration: ") and "'3.0'" in first and "quotes" in first


def test_misspelt_key_gets_a_did_you_mean_and_is_read_as_meant() -> None:
    seg = {"catgory": "uni_l", "duration": 2.0}  # and the acting left hand has no waypoints
    assert _found(doc(seg)) == [("schema", 1, None), ("waypoints", 1, "left")]
    assert _names(_messages(doc(seg))[0]) == ["catgory", "category"]


@pytest.mark.parametrize(
    ("edit", "where", "names"),
    [
        (
            lambda d: d["segments"][0]["left"]["waypoints"][0].update(postion=[0.4, 0.2, 0.1]),
            "left.waypoints[1]",
            ["postion", "position"],
        ),
        (
            lambda d: d["segments"][0].update(thresholds={"pasue": 0.03}),
            "thresholds",
            ["pasue", "pause"],
        ),
        (lambda d: d["segments"][0].update(hodl={"left": "pin"}), "", ["hodl", "hold"]),
        (lambda d: d.update(defualts={}), "", ["defualts", "defaults"]),
        (lambda d: d["segments"][0].update(colour="red"), "", ["colour"]),  # nothing close
    ],
)
def test_did_you_mean(edit, where: str, names: list[str]) -> None:  # type: ignore[no-untyped-def]
    """The misspelt key, where it is and the key meant (if any is close): not the wording."""
    document = doc({"category": "uni_l", "duration": 2.0, "left": {"waypoints": [dict(WL)]}})
    edit(document)
    assert [m for m in _messages(document) if _names(m) == names and where in m]


def test_misspelt_segments_key_still_checks_the_segments() -> None:
    document = doc({"category": "uni_l", "duration": -1.0, "left": {"waypoints": [dict(WL)]}})
    document["segmnts"] = document.pop("segments")
    assert _found(document) == [("schema", None, None), ("numeric", 1, None)]
    assert _names(_messages(document)[0]) == ["segmnts", "segments"]


def test_bad_task_name_does_not_hide_start_or_segment_problems() -> None:
    document = doc({"category": "uni_l", "duration": 2.0}, name=5)
    document["start"]["left"]["position"] = [float("nan"), 0.2, 0.1]
    assert _found(document) == [
        ("schema", None, None),
        ("numeric", None, "left"),
        ("waypoints", 1, "left"),
    ]


def test_broken_waypoint_keeps_the_other_hand_and_the_types_checked() -> None:
    seg = {
        "category": "uncoord_bi",
        "duration": 2.0,
        "left": {"waypoints": [{**WL, "t": "2.0"}]},
        "right": {"waypoints": [{**WR, "t": 1.0}]},  # last waypoint not at the duration
    }
    assert _found(doc(seg)) == [("schema", 1, "left"), ("numeric", 1, "right")]
    seg["category"] = "sym"  # both global: a category mismatch, found despite the bad waypoint
    for hand in ("left", "right"):
        seg[hand].update(trajectory="global", goal="global")
    assert ("category-mismatch", 1, None) in _found(doc(seg))


def test_broken_thresholds_skip_only_the_threshold_rules() -> None:
    seg = {"category": "uni_l", "duration": -2.0, "thresholds": {"pause": "big"}}
    assert _found(doc(seg)) == [
        ("schema", 1, None),
        ("numeric", 1, None),
        ("waypoints", 1, "left"),
    ]


def test_unknown_category_still_stops_that_segment_only() -> None:
    bad = {"category": 7, "duration": "x"}
    good = {"category": "uni_l", "duration": 2.0}
    assert _found(doc(bad, good)) == [
        ("schema", 1, None),
        ("schema", 1, None),
        ("waypoints", 2, "left"),
    ]


def test_misspelt_key_in_a_start_pose_is_read_as_meant() -> None:
    document = doc({"category": "uni_l", "duration": 2.0, "left": {"waypoints": [dict(WL)]}})
    document["start"]["left"] = {"postion": [400, 220, 100], "rpy": [0, 0, 0]}
    assert _found(document) == [("schema", None, "left"), ("units", None, "left")]
    first = _messages(document)[0]
    assert "start.left" in first and _names(first) == ["postion", "position"]


@pytest.mark.slow  # hypothesis: many generated files
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(task_documents(max_segments=3), st.data())
def test_one_schema_mistake_in_a_valid_file_is_its_only_problem(document, data) -> None:  # type: ignore[no-untyped-def]
    """Setting a broken value aside never invents a problem elsewhere."""
    k = data.draw(st.integers(0, len(document["segments"]) - 1))
    seg = document["segments"][k]
    hands = [h for h in ("left", "right") if seg[h]["waypoints"]]
    mistakes = ["duration", "thresholds", "unknown", "misspelt"] + (["waypoint"] if hands else [])
    mistake = data.draw(st.sampled_from(mistakes))
    hand = None
    if mistake == "duration":
        seg["duration"] = str(seg["duration"])
    elif mistake == "thresholds":
        seg["thresholds"]["pause"] = "0.03"
    elif mistake == "unknown":
        seg["colour"] = "red"
    elif mistake == "misspelt":
        seg["categroy"] = seg.pop("category")
    else:
        hand = data.draw(st.sampled_from(hands))
        seg[hand]["waypoints"][-1]["t"] = str(seg[hand]["waypoints"][-1]["t"])
    assert _found(document) == [("schema", k + 1, hand)]


@pytest.mark.parametrize(
    ("key", "value", "expected"),
    [
        ("category", "uncord_bi", "(did you mean 'uncoord_bi'?)"),
        ("grounding", "leader_switch", "(did you mean 'leader-switch'?)"),
        ("sync", "boht", "(did you mean 'both'?)"),
    ],
)
def test_misspelt_choices_get_a_did_you_mean(key: str, value: str, expected: str) -> None:
    seg = {"category": "sym", "duration": 2.0, key: value}
    assert any(expected in m for m in _messages(doc(seg)))


def test_properties_are_read_in_order_and_written_back() -> None:
    import yaml

    from spatial_graph.loader import dump_task, parse_task

    doc = yaml.safe_load(bundled_task_path("roll-dough").read_text())
    doc["properties"] = [
        {"name": "left resumes", "formula": "A G (paused(left, 3) -> F active(left, 3))"},
        {"name": "ends", "formula": "AF completed(right, 4)"},
    ]
    task = parse_task(doc)
    assert [p.name for p in task.properties] == ["left resumes", "ends"]
    assert parse_task(dump_task(task)).properties == task.properties
    doc["properties"] = [{"name": "x"}]
    with pytest.raises(TaskInvalid) as exc:
        parse_task(doc)
    assert exc.value.problems[0].code is ErrorCode.SCHEMA


def test_a_fifo_or_a_device_is_refused_without_reading_it(tmp_path) -> None:
    import os

    from spatial_graph import loader

    fifo = tmp_path / "task.yaml"
    os.mkfifo(fifo)  # opening it for reading would block until a writer comes
    for path, kind in ((fifo, "a FIFO"), ("/dev/zero", "a character device")):
        with pytest.raises(TaskUnreadable, match=f"not a regular file \\({kind}\\)"):
            loader.read_document(path)
