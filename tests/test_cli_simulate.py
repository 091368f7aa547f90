"""``bimanual simulate`` and ``bimanual demo`` as a new user runs them (subprocesses)."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from spatial_graph.bundled import bundled_task_path

pytestmark = pytest.mark.slow  # whole simulations in subprocesses


def _run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bimanual.cli", *args],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=cwd,
        env={"MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin", "PYTHONPATH": str(Path.cwd())},
    )


def test_simulate_json_and_outputs(tmp_path: Path) -> None:
    out = tmp_path / "run"
    proc = _run(
        "simulate",
        str(bundled_task_path("uncoord-bi")),
        "--perturb",
        "left,1,2,0,0,-100",
        "--seed",
        "1",
        "--out",
        str(out),
        "--json",
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    assert summary["completed"] is True and summary["seed"] == 1
    assert summary["hands"]["left"]["max_error_mm"] > 20  # the push displaces the left hand
    kinds = {e["transition"].split(".", 1)[1] for e in summary["events"]}
    assert {"pause_L", "resume_L"} <= kinds
    for name in (
        "summary.json",
        "trace.csv",
        "events.csv",
        "events.json",
        "positions.png",
        "computed.png",
        "errors.png",
    ):
        assert (out / name).stat().st_size > 0
    with open(out / "trace.csv") as fh:
        header = next(csv.reader(fh))
    assert header[:4] == ["t", "desired_L_x", "desired_L_y", "desired_L_z"]
    assert not list(out.glob(".*.tmp"))  # no leftovers of the atomic writes


def test_simulate_bad_input_exits_cleanly(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("version: 1\nname: x\nsegments: []\n")
    proc = _run("simulate", str(bad))
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert "[schema]" in proc.stderr
    proc = _run("simulate", str(bundled_task_path("uni-l")), "--perturb", "left,1,nope")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and "--perturb" in proc.stderr
    proc = _run("simulate", str(tmp_path / "missing.yaml"))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr


def test_unknown_command_is_a_usage_error() -> None:
    proc = _run("fly")
    assert proc.returncode == 2 and "invalid choice" in proc.stderr


def test_output_path_that_is_a_file_is_a_clean_error(tmp_path: Path) -> None:
    target = tmp_path / "taken"
    target.write_text("")
    proc = _run("simulate", str(bundled_task_path("uni-l")), "--out", str(target))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "not a directory" in proc.stderr


def test_a_profile_of_one_s_own_gets_its_video_and_replay(tmp_path: Path) -> None:
    """The renderer and the replay writer draw the run's own profile, not a bundled name."""
    pytest.importorskip("rerun")
    from controller.profile import bundled_profile_path
    from sim.render import rendering_unavailable

    text = bundled_profile_path("talos").read_text().replace("name: talos", "name: my-robot")
    profile = tmp_path / "my-robot.yaml"
    profile.write_text(text)
    gif, rrd = tmp_path / "run.gif", tmp_path / "run.rrd"
    run = _run(
        "simulate", str(bundled_task_path("uni-r")), "--robot", str(profile),
        "--video", str(gif), "--rerun", str(rrd),
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert "unknown robot" not in run.stderr and "my-robot" in run.stdout
    assert rrd.stat().st_size > 0
    if rendering_unavailable() is None:
        assert gif.read_bytes()[:6] in (b"GIF87a", b"GIF89a")


_DROP_TASK = """
version: 1
name: let-go-beside-the-shelf
start:
  left:  {position: [0.42, 0.20, 0.05], rpy: [0, 0, 0]}
  right: {position: [0.42, -0.20, 0.05], rpy: [0, 0, 0]}
scene:
  boxes:
    - {name: shelf, position: [0.42, 0.0, -0.03], size: [0.08, 0.3, 0.02]}
objects:
  # standing on the shelf: its local z (the grip axis) along world -y, local y up
  - {name: box, shape: box, size: [0.03, 0.06, 0.2], mass: 0.5, max_force: 40,
     at: {position: [0.42, 0.0, 0.05], rpy: [1.5707963267948966, 0, 0]}}
segments:
  - name: carry past the edge
    category: sym
    grounding: leader-switch
    duration: 1.0
    hold: {left: box, right: box}
    left:
      waypoints:
        - {t: 0.5, position: [0.42, 0.20, 0.10], rpy: [0, 0, 0]}
        - {t: 1.0, position: [0.58, 0.20, 0.08], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 0.5, position: [0.42, -0.20, 0.10], rpy: [0, 0, 0]}
        - {t: 1.0, position: [0.58, -0.20, 0.08], rpy: [0, 0, 0]}
  - name: let go
    category: uncoord_bi
    duration: 1.0
    left:
      waypoints:
        - {t: 1.0, position: [0.58, 0.26, 0.14], rpy: [0, 0, 0]}
    right:
      waypoints:
        - {t: 1.0, position: [0.58, -0.26, 0.14], rpy: [0, 0, 0]}
"""


def test_a_dropped_object_exits_1_with_its_drop_and_the_objects_plot(tmp_path: Path) -> None:
    path = tmp_path / "drop.yaml"
    path.write_text(_DROP_TASK)
    out = tmp_path / "run"
    proc = _run("simulate", str(path), "--no-feasibility", "--out", str(out), "--json")
    assert proc.returncode == 1, proc.stderr
    summary = json.loads(proc.stdout)
    assert summary["outcome"] == "dropped" and summary["completed"] is False
    assert summary["drop"]["object"] == "box" and summary["drop"]["t"] > 1.0
    assert summary["objects"]["box"]["ended"] == "dropped"
    assert summary["cause"].startswith("dropped: the box fell")
    assert (out / "objects.png").stat().st_size > 10_000
    human = _run("simulate", str(path), "--no-feasibility")
    assert human.returncode == 1
    assert human.stdout.startswith("let-go-beside-the-shelf on talos: DROPPED after")
    assert "box: internal force max" in human.stdout and ", dropped (" in human.stdout
