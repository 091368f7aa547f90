"""``bimanual robot check``: passes on a bundled profile, one clear line per failure, and a
two-hand grasp test that fails a robot whose hands crush what they hold."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from controller.profile import bundled_profile_names, load_profile
from controller.robot_model import load_arm_model
from sim.robot_check import (
    GRASP_TEST_BOUND_N,
    GRASP_TEST_MASS_KG,
    GRASP_TEST_SECONDS,
    check_robot,
    grasp_test_task,
)
from spatial_graph.vocabulary import Category


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bimanual.cli", "robot", *args],
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_talos_passes_every_check() -> None:
    results = check_robot("talos")
    assert [r.name for r in results] == [
        "profile",
        "pinocchio",
        "mujoco",
        "kinematics",
        "gravity",
        "nominal posture",
        "hold still",
        "two-hand grasp",
    ]
    assert all(r.ok for r in results), [(r.name, r.detail) for r in results if not r.ok]
    grasp = results[-1]
    assert 0.0 < grasp.values["internal_force_max_N"] < GRASP_TEST_BOUND_N
    assert 0.0 < grasp.values["internal_force_mean_N"] <= grasp.values["internal_force_max_N"]
    assert "internal force peak" in grasp.detail and "bound 15 N" in grasp.detail


def test_the_grasp_test_holds_a_1_kg_box_between_the_nominal_tcps() -> None:
    profile = load_profile("g1")
    task = grasp_test_task(profile)
    (segment,) = task.segments
    (box,) = task.objects
    assert segment.category is Category.SYM and segment.hold.both == "box"
    assert segment.duration == GRASP_TEST_SECONDS == 2.0
    assert box.mass == GRASP_TEST_MASS_KG == 1.0 and box.at is None
    arm = load_arm_model(profile)
    left, right = arm.tcp_poses(arm.nominal_q)
    assert np.allclose(task.start_left.matrix(), left) and np.allclose(
        task.start_right.matrix(), right
    )
    # the box's grip axis spans the TCPs: its ends are the default grasp points
    assert abs(2 * box.grip_half_length - np.linalg.norm(left[:3, 3] - right[:3, 3])) < 1e-12


@pytest.mark.slow  # a whole robot check of a custom profile
def test_stiff_wrists_that_crush_the_box_fail_the_grasp_test(tmp_path: Path) -> None:
    """Hands can fight each other through what they hold: wrist rotation gains 25 times
    TALOS's crush the box at the grasp (tens of newtons)."""
    text = Path(load_profile("talos").source_dir, "talos.yaml").read_text()
    text = text.replace(
        "rot_stiffness: 200.0, rot_damping: 5.0", "rot_stiffness: 5000.0, rot_damping: 25.0"
    )
    text = text.replace("name: talos", "name: stiff-wrists", 1)
    path = tmp_path / "stiff-wrists.yaml"
    path.write_text(text)
    run = _cli("check", str(path), "--json")
    assert run.returncode == 1 and "Traceback" not in run.stderr
    rows = {r["check"]: r for r in json.loads(run.stdout)}
    grasp = rows["two-hand grasp"]
    assert not grasp["ok"] and grasp["internal_force_max_N"] > GRASP_TEST_BOUND_N
    assert grasp["bound_N"] == GRASP_TEST_BOUND_N
    assert "the hands crush what they hold" in grasp["detail"]


def test_a_joint_that_does_not_exist_fails_with_a_clear_line(tmp_path: Path) -> None:
    text = Path(load_profile("talos").source_dir, "talos.yaml").read_text()
    text = text.replace("arm_left_4_joint,\n", "arm_left_44_joint,\n", 1)
    text = text.replace("    arm_left_4_joint: 60.0", "    arm_left_44_joint: 60.0")
    text = text.replace("name: talos", "name: broken", 1)
    path = tmp_path / "broken.yaml"
    path.write_text(text)
    run = _cli("check", str(path))
    assert run.returncode == 1 and "Traceback" not in run.stderr
    lines = run.stdout.strip().splitlines()
    assert lines[0].startswith("pass  profile")
    assert lines[1].startswith("FAIL  pinocchio") and "'arm_left_44_joint'" in lines[1]
    assert "did you mean 'arm_left_4_joint'?" in lines[1]
    assert all(line.startswith("FAIL") and "skipped" in line for line in lines[2:])


def test_list_names_every_bundled_profile() -> None:
    run = _cli("list")
    assert run.returncode == 0
    for name in bundled_profile_names():
        assert name in run.stdout


@pytest.mark.parametrize("args", [("check",), ("frobnicate",), ()])
def test_usage_errors_exit_2(args: tuple[str, ...]) -> None:
    run = _cli(*args)
    assert run.returncode == 2 and "Traceback" not in run.stderr


@pytest.mark.parametrize("target", ["missing", "device", "not yaml"])
def test_a_profile_that_cannot_be_read_exits_2(tmp_path: Path, target: str) -> None:
    path = tmp_path / "mine.yaml"
    if target == "device":
        path.symlink_to("/dev/zero")
    elif target == "not yaml":
        path.write_text("model: [unclosed\n")
    run = _cli("check", str(path))
    assert run.returncode == 2 and "Traceback" not in run.stderr
    first = run.stdout.strip().splitlines()[0]
    named = "/dev/zero" if target == "device" else str(path)  # a link: its target
    assert first.startswith("FAIL  profile") and named in first
