"""``bimanual infer`` as a user runs it: the lift-box recording, JSON, written files, bad input."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from bimanual import cli
from spatial_graph.infer.task_file import format_accepts_objects
from spatial_graph.loader import load_task

ROOT = Path(__file__).resolve().parents[1]
LIFT_BOX = ROOT / "notebooks" / "data" / "lift-box.csv"
#: What notebook 4 labels by hand: (end time [s], category).
BY_HAND = [(3.0, "uncoord_bi"), (7.0, "sym"), (10.0, "uncoord_bi")]


def infer_json(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, dict]:  # type: ignore[type-arg]
    code = cli.main(["infer", *args, "--json"])
    return code, json.loads(capsys.readouterr().out)


def without_object_columns(tmp_path: Path) -> Path:
    rows = list(csv.reader(LIFT_BOX.read_text().splitlines()))
    keep = [i for i, name in enumerate(rows[0]) if not name.endswith("_object")]
    out = tmp_path / "lift-box-poses.csv"
    out.write_text("\n".join(",".join(r[i] for i in keep) for r in rows) + "\n")
    return out


@pytest.mark.slow  # CLI subprocess, inference
def test_lift_box_recovers_the_categories_notebook_4_gives_by_hand(tmp_path: Path) -> None:
    out = tmp_path / "lift-box.yaml"
    run = subprocess.run(
        [sys.executable, "-m", "bimanual.cli", "infer", str(LIFT_BOX), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr
    assert "task: valid (spatial and temporal checks)" in run.stdout
    task = load_task(out)
    assert [s.category.value for s in task.segments] == [c for _, c in BY_HAND]
    ends = [sum(s.duration for s in task.segments[: k + 1]) for k in range(len(task.segments))]
    assert all(abs(e - t) <= 0.1 for e, (t, _) in zip(ends, BY_HAND, strict=True))
    check = subprocess.run(
        [sys.executable, "-m", "bimanual.cli", "validate", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert check.returncode == 0, check.stderr


def test_json_has_segments_verdict_and_hold(capsys: pytest.CaptureFixture[str]) -> None:
    code, result = infer_json(capsys, str(LIFT_BOX))
    assert code == 0
    assert result["valid"] is True and result["problems"] == []
    assert result["objects_given"] is True
    segments = result["segments"]
    assert [s["category"] for s in segments] == [c for _, c in BY_HAND]
    lift = segments[1]
    assert lift["hold"] == {"left": "box", "right": "box"}
    assert lift["grounding"] == "leader-switch"
    assert lift["left"] == {"trajectory": "relative", "goal": "relative"}
    assert 0.0 <= lift["confidence"] <= 1.0
    assert isinstance(lift["alternatives"], list)
    assert lift["evidence"]["coupling_speed_mps"] < 0.01
    assert segments[0]["hold"] == {"left": None, "right": None}


def test_without_objects_the_lift_is_ambiguous_until_prefer_coupled(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    poses = str(without_object_columns(tmp_path))
    code, free = infer_json(capsys, poses)
    assert code == 0 and free["objects_given"] is False
    lift = free["segments"][1]
    assert lift["ambiguous"] is True and lift["category"] == "uncoord_bi"
    assert "sym" in [a["category"] for a in lift["alternatives"]]
    code, coupled = infer_json(capsys, poses, "--prefer", "coupled")
    reach, lift, release = coupled["segments"]
    assert reach["category"] == "uncoord_bi" and lift["category"] == "sym"
    # releasing, both hands rise while they part: a shared component, so without objects
    # the asymmetric readings are close (no leader shown) and the free one is listed;
    # prefer coupled takes the constrained reading, prefer free the free one
    assert release["ambiguous"] and release["category"] in ("asym_l_dom", "asym_r_dom")
    assert "uncoord_bi" in [a["category"] for a in release["alternatives"]]
    assert free["segments"][2]["category"] == "uncoord_bi"


def test_table_output_names_the_ambiguity(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert cli.main(["infer", str(without_object_columns(tmp_path))]) == 0
    out = capsys.readouterr().out
    assert "ambiguous" in out and "--prefer free" in out
    # the lift: the kinematic reading first, why the readings tie, and what chose
    lift = next(line for line in out.splitlines() if "parallel motion" in line)
    assert lift.strip().startswith("ambiguous: sym 0.")
    assert "/ uncoord_bi 0." in lift and lift.endswith("chose uncoord_bi (--prefer free)")


def test_written_file_has_hold_exactly_when_the_format_has_it(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "lift.yaml"
    code, result = infer_json(capsys, str(LIFT_BOX), "--out", str(out))
    assert code == 0 and result["out"] == str(out)
    text = out.read_text()
    if format_accepts_objects():
        assert "hold:" in text and "objects:" in text
    else:
        assert "hold:" not in text
        assert any("no objects" in n for n in result["notes"])
    load_task(out)


def test_json_out_path_writes_json(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "lift.json"
    code, _ = infer_json(capsys, str(LIFT_BOX), "--out", str(out))
    assert code == 0
    assert json.loads(out.read_text())["version"] == 1


def _write_rows(tmp_path: Path, edit) -> Path:  # type: ignore[no-untyped-def]
    rows = list(csv.reader(LIFT_BOX.read_text().splitlines()))
    edit(rows)
    path = tmp_path / "bad.csv"
    path.write_text("\n".join(",".join(r) for r in rows) + "\n")
    return path


def _nan(rows: list[list[str]]) -> None:
    rows[41][3] = "nan"


def _backwards(rows: list[list[str]]) -> None:
    rows[31][0] = rows[30][0]


def _short(rows: list[list[str]]) -> None:
    del rows[8:]


def _frozen_right(rows: list[list[str]]) -> None:
    for r in rows[2:]:
        r[7:13] = rows[1][7:13]


def _word(rows: list[list[str]]) -> None:
    rows[5][2] = "oops"


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (_nan, "bad.csv, line 42 (t=1.6 s): left_z is not finite"),
        (_backwards, "line 32 (t=1.16 s): demonstration times must increase strictly"),
        (_short, "bad.csv: too short to infer from: 7 rows"),
        (_frozen_right, "bad.csv: the right hand's pose is identical in all 251 rows"),
        (_word, "bad.csv, line 6, column left_y: 'oops' is not a number"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(  # type: ignore[no-untyped-def]
    capsys: pytest.CaptureFixture[str], tmp_path: Path, edit, expected: str
) -> None:
    out = tmp_path / "task.yaml"
    code = cli.main(["infer", str(_write_rows(tmp_path, edit)), "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and expected in err[0], err
    assert not out.exists()


def test_missing_file_and_bad_flags(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert cli.main(["infer", str(tmp_path / "nope.csv")]) == 2
    assert "cannot read demonstration" in capsys.readouterr().err
    assert cli.main(["infer", str(LIFT_BOX), "--min-segment", "-1"]) == 2
    assert "min segment must be >= 0" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        cli.main(["infer", str(LIFT_BOX), "--prefer", "tight"])
    assert exc.value.code == 2


def test_an_invalid_task_is_reported_and_not_written(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from bimanual import inference as command
    from spatial_graph.errors import ErrorCode, Problem

    broken = (Problem(ErrorCode.TEMPORAL, "the composed net deadlocks", 2, "sym 1"),)
    monkeypatch.setattr(command, "check_document", lambda doc: broken)
    out = tmp_path / "task.yaml"
    assert cli.main(["infer", str(LIFT_BOX), "--out", str(out)]) == 1
    captured = capsys.readouterr()
    assert "segment 2 'sym 1': [temporal] the composed net deadlocks" in captured.err
    assert "not written" in captured.out and not out.exists()


@pytest.mark.parametrize("step", ["2.2250738585072014e-308", "5e-324", "1e-6"])
def test_a_tiny_step_is_a_file_too_large_not_a_traceback(step: str, tmp_path: Path, capsys) -> None:
    """A step near the smallest float asks for more waypoints than a float can count:
    the answer is the same clear problem as for any step that makes the file too large."""
    out = tmp_path / "task.yaml"
    code = cli.main(["infer", str(LIFT_BOX), "--step", step, "--out", str(out)])
    err = capsys.readouterr().err
    assert code != 0 and not out.exists()
    assert "over the 4 MiB a task file may have" in err and "waypoints at a step of" in err
    assert "Traceback" not in err
