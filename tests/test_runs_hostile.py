"""Runs under hostile conditions (issue 26, 'Runs and studies'): a run's files never mix
two runs, outputs that cannot be written fail before the run, a missing SRDF fails
``robot check``, and the causes a run or a check names are the right ones."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from controller.profile import load_profile
from spatial_graph.bundled import bundled_task_path


def _cli(*args: str, timeout: float = 600) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bimanual.cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


# --------------------------------------------------------------------------- one set
@pytest.fixture(scope="module")
def two_runs():  # type: ignore[no-untyped-def]
    from bimanual.simulation import simulate

    task = bundled_task_path("uni-r")
    return simulate(task, seed=0), simulate(task, seed=1)


def _seed_and_trace(out: Path) -> tuple[int, bytes]:
    return json.loads((out / "summary.json").read_text())["seed"], (out / "trace.csv").read_bytes()


@pytest.mark.slow  # two simulated runs
def test_a_write_that_fails_midway_leaves_the_earlier_set_whole(
    two_runs, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:  # type: ignore[no-untyped-def]
    import spatial_graph.files as files
    from bimanual.outputs import write_outputs

    first, second = two_runs
    out = tmp_path / "run"
    write_outputs(first, out)
    (out / "notes.txt").write_text("mine")
    earlier = _seed_and_trace(out)
    assert earlier[0] == 0
    real = files.write_figure

    def fail_on_errors_png(path, fig, dpi=110):  # type: ignore[no-untyped-def]
        if Path(path).name == "errors.png":
            raise OSError(28, "No space left on device")
        return real(path, fig, dpi)

    monkeypatch.setattr(files, "write_figure", fail_on_errors_png)
    with pytest.raises(OSError):
        write_outputs(second, out)
    assert _seed_and_trace(out) == earlier  # not summary seed 1 beside trace seed 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # nothing staged is left
    monkeypatch.setattr(files, "write_figure", real)
    paths = write_outputs(second, out)
    seed, trace = _seed_and_trace(out)
    assert seed == 1 and trace != earlier[1]
    assert all(p.parent == out and p.exists() for p in paths)
    assert (out / "notes.txt").read_text() == "mine"  # files of one's own stay
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


@pytest.mark.slow  # a simulated run killed while it writes
def test_a_run_killed_while_writing_leaves_one_set(tmp_path: Path) -> None:
    out = tmp_path / "run"
    done = _cli("simulate", str(bundled_task_path("uni-r")), "--seed", "0", "--out", str(out))
    assert done.returncode == 0, done.stderr
    earlier = _seed_and_trace(out)
    proc = subprocess.Popen(
        [sys.executable, "-m", "bimanual.cli", "simulate", str(bundled_task_path("uni-r"))]
        + ["--seed", "1", "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 600
        while time.monotonic() < deadline and proc.poll() is None:
            staged = [p for p in tmp_path.glob(".run.*.partial") if (p / "trace.csv").exists()]
            if staged:
                proc.kill()  # the trace of seed 1 is written, the set is not complete
                break
            time.sleep(0.005)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    now = _seed_and_trace(out)
    assert now == earlier or now[0] == 1  # the earlier set, or (too late to kill) the new
    assert now[0] == 0 or now[1] != earlier[1]


# --------------------------------------------------------------------------- outputs first
@pytest.mark.parametrize("flag", ["--video", "--rerun", "--out"])
def test_an_output_that_cannot_be_written_fails_before_the_run(tmp_path: Path, flag: str) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    path = {
        "--video": tmp_path / "missing" / "run.gif",
        "--rerun": blocker / "run.rrd",  # a file where a folder should be
        "--out": blocker,
    }[flag]
    run = _cli("simulate", str(bundled_task_path("uni-r")), flag, str(path), timeout=120)
    assert run.returncode == 2 and "Traceback" not in run.stderr, run.stderr
    (line,) = run.stderr.strip().splitlines()[-1:]
    assert flag in line and "bimanual simulate: error:" in line
    assert "completed" not in run.stdout  # nothing ran


def test_check_writable_accepts_a_folder_to_be_created(tmp_path: Path) -> None:
    from bimanual.outputs import check_writable

    check_writable(tmp_path / "new" / "deeper", "--out", folder=True)
    check_writable(tmp_path / "x.gif", "--video")
    assert not (tmp_path / "new").exists() and list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- robot check
def test_robot_check_fails_a_profile_whose_srdf_is_missing(tmp_path: Path) -> None:
    from sim.robot_check import check_robot

    text = Path(load_profile("talos").source_dir, "talos.yaml").read_text()
    text = text.replace("srdf: robots/talos_data/srdf/talos.srdf", "srdf: robots/no-such.srdf")
    text = text.replace("name: talos", "name: no-srdf", 1)
    path = tmp_path / "no-srdf.yaml"
    path.write_text(text)
    results = {r.name: r for r in check_robot(str(path))}
    assert results["profile"].ok
    assert not results["pinocchio"].ok and "no-such.srdf" in results["pinocchio"].detail
    assert "skipped" in results["mujoco"].detail


def test_robot_check_names_the_srdf_pairs_of_a_bundled_profile() -> None:
    from sim.robot_check import check_robot

    pinocchio = check_robot("talos")[1]
    assert pinocchio.name == "pinocchio" and pinocchio.ok and "SRDF disables" in pinocchio.detail


# --------------------------------------------------------------------------- causes
def test_a_one_picogram_object_is_a_units_problem_at_validation(tmp_path: Path) -> None:
    from bimanual.validation import validate

    text = bundled_task_path("jar-lid").read_text().replace("mass: 0.05", "mass: 1.0e-12")
    path = tmp_path / "light.yaml"
    path.write_text(text)
    v = validate(path, feasibility=False)
    found = [p for p in v.problems if "1e-12 kg" in p.message]
    assert found and found[0].code.value == "units" and "below 0.001 kg" in found[0].message


def test_the_divergence_line_says_the_bound_is_on_the_norm() -> None:
    from sim.plant import LoopNoise
    from sim.robot_loop import ArmLoop

    loop = ArmLoop(seed=0, robot="talos", noise=LoopNoise(0.0, 0.0, 0.0))
    loop.data.qvel[:] = 0.0
    loop.data.qvel[:4] = 30.0  # each joint under 50 rad/s, their norm 60
    line = loop.plant.health()
    assert line is not None and "norm of 60" in line and "bound 50 on that norm" in line
    assert "at 30 rad/s" in line and "joint" in line


def test_a_stall_cause_blames_only_the_hand_whose_target_is_out_of_reach() -> None:
    """On G1: the left target 1 m away, the right at its pose. The IK of both hands at
    once failed and the right hand's stall read 'target out of reach: the right target',
    on MuJoCo and on any plant that calls arm_stall_cause with both targets."""
    from controller.loop import arm_stall_cause
    from controller.robot_model import load_arm_model
    from sim.diagnose import own_targets

    arm = load_arm_model(load_profile("g1"))
    q = arm.nominal_q
    left, right = arm.tcp_poses(q)
    far = left.copy()
    far[0, 3] += 1.0
    targets = np.stack([far, right])
    for given in (targets, None):  # the targets as a plant passes them, or own_targets'
        right = targets if given is not None else own_targets(arm, q, 1, targets)
        assert arm_stall_cause(arm, q, 1, right).startswith("the other hand")
        left = targets if given is not None else own_targets(arm, q, 0, targets)
        assert arm_stall_cause(arm, q, 0, left).startswith("target out of reach: the left")
