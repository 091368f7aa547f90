"""``bimanual experiment`` as a subprocess: small settings, outputs, JSON shape, usage errors."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # experiments run as subprocesses

_ENV = {**os.environ, "PYTHONWARNINGS": "ignore"}


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bimanual.cli", "experiment", *args],
        capture_output=True,
        text=True,
        env=_ENV,
        timeout=300,
    )


def test_table5_json_shape_and_files(tmp_path: Path) -> None:
    out = tmp_path / "t5"
    # a shortened configuration: the shape of the outputs, not the paper's numbers
    proc = _run(
        "table5", "--seeds", "1", "--duration", "2", "--jobs", "2", "--out", str(out), "--json"
    )
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert set(data) == {"robot", "push_N", "seeds", "rows", "paper"} and data["seeds"] == 1
    assert (data["robot"], data["push_N"]) == ("talos", 100.0)
    assert len(data["rows"]) == 8
    cells = {(r["category"], r["perturbed"]) for r in data["rows"]}
    assert cells == {
        (c, p) for c in ("uncoord_bi", "asym_l_dom", "asym_r_dom", "sym") for p in (False, True)
    }
    sym = next(r for r in data["paper"] if r["category"] == "sym" and r["perturbed"])
    assert sym["e_rel"] == 3.40
    assert str(out) in proc.stderr
    for name in ("table5.md", "table5.csv", "table5.json", "fig10-uncoord_bi.png"):
        assert (out / name).stat().st_size > 0
    assert json.loads((out / "table5.json").read_text()) == data


def test_scenarios_text_and_plots(tmp_path: Path) -> None:
    proc = _run("scenarios", "--jobs", "2", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    assert "symmetric (scenario-symmetric)" in proc.stdout
    assert f"files to {tmp_path}" in proc.stdout
    for name in ("unimanual", "uncoordinated", "asymmetric", "symmetric"):
        assert (tmp_path / f"{name}.png").stat().st_size > 0


def test_baselines_json(tmp_path: Path) -> None:
    proc = _run("baselines", "--seeds", "1", "--out", str(tmp_path), "--json")
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(proc.stdout)["rows"]
    assert [r["strategy"] for r in rows] == ["categories", "A", "B"]
    assert all(r["seed"] == 0 and r["seconds"] > 0 for r in rows)
    assert (tmp_path / "baselines.png").stat().st_size > 0


def test_robot_flag_names_the_robot_and_its_push(tmp_path: Path) -> None:
    proc = _run("baselines", "--robot", "g1", "--seeds", "1", "--out", str(tmp_path), "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert (data["robot"], data["push_N"]) == ("g1", 50.0)
    assert all(r["seconds"] > 0 for r in data["rows"])  # every strategy completed
    assert "simulated g1" in (tmp_path / "baselines.md").read_text()


def test_objects_json(tmp_path: Path) -> None:
    proc = _run("objects", "--seeds", "1", "--out", str(tmp_path), "--json")
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(proc.stdout)["rows"]
    assert [(r["strategy"], r["validation"]) for r in rows] == [
        ("categories", "valid"),
        ("A", "rejected"),
        ("B", "valid"),
    ]
    keys = {"seed", "seconds", "internal_force_max_N", "internal_force_mean_N", "slipped"}
    for r in rows:
        assert keys | {
            "strategy",
            "dropped",
            "validation",
            "specs_checked",
            "specs_violated",
        } == set(r)
        assert r["internal_force_max_N"] >= r["internal_force_mean_N"] >= 0
    assert "| A | rejected |" in (tmp_path / "objects.md").read_text()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("table6",), "invalid choice"),
        (("table5", "--seeds", "0"), "positive integer"),
        (("table5", "--jobs", "two"), "positive integer"),
        ((), "required"),
        (("table5", "--robot", "tallos"), "unknown robot 'tallos'"),
        (("table5", "--robot", "missing/robot.yaml"), "not found"),
    ],
)
def test_bad_arguments_exit_2_without_traceback(args: tuple[str, ...], message: str) -> None:
    proc = _run(*args)
    assert proc.returncode == 2
    assert message in proc.stderr
    assert "Traceback" not in proc.stderr


def test_output_path_that_is_a_file(tmp_path: Path) -> None:
    target = tmp_path / "file"
    target.write_text("x")
    proc = _run("scenarios", "--out", str(target))
    assert proc.returncode == 2
    assert "not a directory" in proc.stderr and "Traceback" not in proc.stderr


def test_an_experiment_infeasible_on_the_robot_is_refused(tmp_path: Path) -> None:
    import yaml

    from controller.profile import load_profile

    talos = load_profile("talos")
    data = yaml.safe_load(Path(talos.source_dir, "talos.yaml").read_text())
    data["name"] = "talos-far"
    data["workspace"] = {"position": [-1.0, 0.0, 0.0], "rpy": [0, 0, 0]}  # tasks 1 m further
    profile = tmp_path / "far.yaml"
    profile.write_text(yaml.safe_dump(data))
    proc = _run("table5", "--robot", str(profile), "--out", str(tmp_path / "o"))
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert "[unreachable]" in proc.stderr and "--no-feasibility" in proc.stderr
    assert not (tmp_path / "o" / "table5.json").exists()


def test_a_sweep_into_a_folder_another_process_holds_is_refused(tmp_path: Path) -> None:
    import fcntl

    (tmp_path / "s.yaml").write_text("study: s\ntasks: [uni-r]\nmax_time_s: 0.05\n")
    out = tmp_path / "out"
    out.mkdir()
    with open(out / ".sweep.lock", "w") as held:  # this test process is "the other sweep"
        fcntl.flock(held, fcntl.LOCK_EX)
        held.write(f"{os.getpid()}\n")
        held.flush()
        proc = _run("sweep", str(tmp_path / "s.yaml"), "--jobs", "1", "--out", str(out))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert f"process {os.getpid()}" in proc.stderr and str(out) in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert not (out / "runs.jsonl").exists()
    proc = _run("sweep", str(tmp_path / "s.yaml"), "--jobs", "1", "--out", str(out))
    assert proc.returncode == 0, proc.stderr  # the lock went with its holder
    assert "wrote 5 files" in proc.stdout


@pytest.mark.parametrize("option", ["--tls-ca-file", "--tls-cert", "--tls-key"])
def test_tls_options_are_for_sweep_only(option: str) -> None:
    proc = _run("table5", option, "x.pem")
    assert proc.returncode == 2 and "for sweep only" in proc.stderr
    assert "Traceback" not in proc.stderr
