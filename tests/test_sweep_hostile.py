"""Sweeps under hostile resumes: changed inputs, forged journal rows, two sweeps at once,
schedulers that are not Dask or lose their workers, files gone before the runs, the
summary per robot, every problem of a bad study file, the count of files written."""

from __future__ import annotations

import fcntl
import json
import logging
import os
import socket
import subprocess
import sys
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest

from bimanual.cli import main
from bimanual.experiments.cluster import ClusterExecutor, WorkersGone, check_address
from bimanual.experiments.parallel import InProcess, Job, run_jobs
from bimanual.experiments.study import StudyError, load_study
from bimanual.experiments.sweep import (
    JOURNAL,
    LOCK,
    SweepLocked,
    journal_row_problem,
    read_parquet_table,
    run_study,
    summary_markdown,
)
from controller.profile import bundled_profile_path
from spatial_graph.errors import ConfigurationError

UNI_R = Path(__file__).resolve().parents[1] / "spatial_graph" / "tasks" / "uni-r.yaml"
# two runs of 0.05 s simulated each: enough to have rows, quick to redo
_STUDY = "study: s\ntasks: [task.yaml]\nrobots: [robot.yaml]\nseeds: 2\nmax_time_s: 0.05\n"


@pytest.fixture()
def folder(tmp_path: Path) -> Path:
    """A study of a task file and a profile file (a copy of talos) beside it."""
    (tmp_path / "task.yaml").write_text(UNI_R.read_text())
    (tmp_path / "robot.yaml").write_text(bundled_profile_path("talos").read_text())
    (tmp_path / "study.yaml").write_text(_STUDY)
    return tmp_path


def _sweep(folder: Path, warnings: list[str] | None = None) -> object:
    sink = [] if warnings is None else warnings
    return run_study(
        load_study(folder / "study.yaml"),
        folder / "out",
        InProcess(),
        desc=None,
        on_warning=sink.append,
    )


def test_a_changed_robot_profile_reruns_its_runs_and_says_how_many(folder: Path) -> None:
    first = _sweep(folder)
    assert first.executed == 2  # type: ignore[attr-defined]
    profile = folder / "robot.yaml"
    profile.write_text(profile.read_text() + "\n# gains retuned\n")
    warnings: list[str] = []
    again = _sweep(folder, warnings)
    assert (again.executed, again.skipped) == (2, 0)  # type: ignore[attr-defined]
    assert (
        len(warnings) == 1
        and "2 runs journalled there were made from other inputs" in (warnings[0])
    )
    assert again.warnings == tuple(warnings)  # type: ignore[attr-defined]
    third: list[str] = []
    assert _sweep(folder, third).executed == 0 and third == []  # type: ignore[attr-defined]


def test_the_package_version_is_part_of_a_run_id(
    folder: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from bimanual.experiments import study as study_module

    before = {r.run_id for r in load_study(folder / "study.yaml").runs()}
    monkeypatch.setattr(study_module, "_version", lambda: "bimanual 99.0")
    after = {r.run_id for r in load_study(folder / "study.yaml").runs()}
    assert before.isdisjoint(after)


def test_forged_journal_rows_are_run_again_and_said(folder: Path) -> None:
    _sweep(folder)
    journal = folder / "out" / JOURNAL
    rows = [json.loads(line) for line in journal.read_text().splitlines()]
    rows[0]["max_error_mm"] = "abc"  # text in a float column: once an ArrowInvalid crash
    journal.write_text(
        json.dumps(rows[0]) + "\n" + json.dumps({"run_id": rows[1]["run_id"]}) + "\n"
    )
    warnings: list[str] = []
    again = _sweep(folder, warnings)
    assert (again.executed, again.skipped) == (2, 0)  # type: ignore[attr-defined]
    assert len(warnings) == 1
    assert "2 journal rows not usable" in warnings[0] and "line 1: max_error_mm" in warnings[0]
    table = read_parquet_table(folder / "out" / "results.parquet")
    assert [r["outcome"] for r in table] == ["stalled", "stalled"]
    assert all(isinstance(r["max_error_mm"], float) for r in table)


@pytest.mark.parametrize(
    ("change", "fragment"),
    [
        ({"max_error_mm": "abc"}, "max_error_mm: 'abc' is not a number"),
        ({"seed": 1.5}, "seed: 1.5 is not a whole number"),
        ({"mujoco_warnings": True}, "mujoco_warnings: True is not a number"),
        ({"outcome": "won"}, "outcome: 'won'"),
        ({"task": 7}, "task: 7 is not text"),
        ({"force_N": float("nan")}, "force_N: nan is not finite"),
        ({"seed": 0, "run_id": None}, None),  # the input check below needs a run
    ],
)
def test_journal_row_problems(folder: Path, change: dict, fragment: str | None) -> None:
    run = load_study(folder / "study.yaml").runs()[1]
    row = dict(_sweep(folder).rows[1])  # type: ignore[attr-defined]
    assert journal_row_problem(row, run) is None
    bad = {**row, **change}
    if fragment is None:  # the row of another run under this run's id
        assert "seed: 0 is not the run's 1" in str(journal_row_problem(bad, run))
    else:
        assert fragment in str(journal_row_problem(bad, run))
    assert "no 'run' column and 33 more" in str(journal_row_problem({"run_id": row["run_id"]}, run))


def test_a_second_sweep_into_the_same_folder_is_refused(
    folder: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = folder / "out"
    out.mkdir()
    with open(out / LOCK, "w") as held:  # another sweep holds the folder
        fcntl.flock(held, fcntl.LOCK_EX)
        held.write("4242\n")
        held.flush()
        with pytest.raises(SweepLocked, match="process 4242"):
            _sweep(folder)
        code = main(["experiment", "sweep", str(folder / "study.yaml"), "--out", str(out)])
        err = capsys.readouterr().err
        assert code == 2 and len(err.strip().splitlines()) == 1
        assert str(out) in err and "process 4242" in err
        assert not (out / JOURNAL).exists()  # nothing ran
    assert _sweep(folder).executed == 2  # type: ignore[attr-defined]  # released: it runs


def test_a_summary_is_per_robot_and_names_the_profile(folder: Path) -> None:
    (folder / "study.yaml").write_text(_STUDY.replace("[robot.yaml]", "[robot.yaml, g1]"))
    result = _sweep(folder)
    summary = (folder / "out" / "summary.md").read_text()
    assert "| talos | uni_r | 0 | 2 |" in summary and "| g1 | uni_r | 0 | 2 |" in summary
    assert "robot.yaml" not in summary
    # two profiles of one name are told apart by the name the study gives them
    rows = [dict(r, robot=w) for r in result.rows[:1] for w in ("a.yaml", "b.yaml")]  # type: ignore[attr-defined]
    text = summary_markdown("s", rows, {"a.yaml": "talos", "b.yaml": "talos"})
    assert "| talos (a.yaml) |" in text and "| talos (b.yaml) |" in text


def test_a_bad_study_file_lists_every_problem(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "study.yaml"
    path.write_text(
        "study: s\ntasks: [uni-r]\nseeds: -5\npushes: {force_N: [-1], window_s: [[2, 1]]}\n"
        "colour: red\n"
    )
    with pytest.raises(StudyError) as info:
        load_study(path)
    assert "(and 3 more)" in info.value.message and len(info.value.problems) == 4
    assert main(["experiment", "sweep", str(path), "--out", str(tmp_path / "o")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 4 and all(str(path) in line and "[config]" in line for line in lines)
    for field in ("seeds", "pushes.force_N.0", "pushes.window_s", "colour"):
        assert sum(f": {field}: " in line for line in lines) == 1, field


def test_sweep_counts_the_files_it_wrote(folder: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["experiment", "sweep", str(folder / "study.yaml"), "--out", str(folder / "o")]
    assert main([*argv, "--jobs", "1"]) == 0
    out = capsys.readouterr().out
    assert "wrote 5 files" in out  # results.csv, .parquet, summary.md, .png, runs.jsonl
    assert main([*argv, "--json"]) == 0  # nothing run: the journal is not written again
    data = json.loads(capsys.readouterr().out)
    assert len(data["files"]) == 4 and data["warnings"] == []
    assert all(Path(f).exists() for f in data["files"])


def test_runs_carry_their_task_and_profile(folder: Path) -> None:
    study = load_study(folder / "study.yaml")
    for name in ("task.yaml", "robot.yaml"):
        (folder / name).rename(folder / f"{name}.gone")  # no file left to read at its path
    rows = run_study(study, folder / "out", InProcess(), desc=None).rows
    assert [r["outcome"] for r in rows] == ["stalled", "stalled"]


def test_scheduler_addresses_are_checked_before_anything_runs(
    folder: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for bad in ("http://127.0.0.1:8786", "localhost", "tcp://host", "tcp://h:0"):
        with pytest.raises(ConfigurationError, match="tcp://HOST:PORT or tls://HOST:PORT"):
            check_address(bad)
    argv = ["experiment", "sweep", str(folder / "study.yaml"), "--out", str(folder / "o")]
    assert main([*argv, "--scheduler", "http://127.0.0.1:8786"]) == 2
    err = capsys.readouterr().err
    assert "scheme 'http'" in err and len(err.strip().splitlines()) == 1
    assert main([*argv, "--tls-ca-file", "ca.pem"]) == 2
    assert "need --scheduler" in capsys.readouterr().err
    assert main([*argv, "--scheduler", "tcp://127.0.0.1:1", "--tls-cert", "c.pem"]) == 2
    assert "for a tls:// scheduler" in capsys.readouterr().err
    assert not (folder / "o").exists()


def test_http_scheduler_exits_at_once_without_a_traceback(folder: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "bimanual.cli", "experiment", "sweep", str(folder / "study.yaml"),
         "--scheduler", "http://127.0.0.1:9", "--out", str(folder / "o")],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


@pytest.fixture()
def silent_port() -> Iterator[int]:
    """A loopback port that accepts TCP connections and never says a word."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    accepted: list[socket.socket] = []

    def accept() -> None:
        try:
            while True:
                accepted.append(server.accept()[0])
        except OSError:
            pass

    threading.Thread(target=accept, daemon=True).start()
    yield server.getsockname()[1]
    server.close()
    for conn in accepted:
        conn.close()


def test_a_port_that_is_not_dask_is_one_line_after_the_handshake_timeout(
    silent_port: int,
) -> None:
    pytest.importorskip("distributed")
    executor = ClusterExecutor(f"tcp://127.0.0.1:{silent_port}", timeout_s=1.0)
    with pytest.raises(ConfigurationError, match="no Dask scheduler answered within 1 s"):
        run_jobs([Job(1, pow, (2, 3))], executor=executor, desc=None)


@pytest.mark.slow
def test_a_scheduler_without_workers_stops_the_sweep_with_a_line(
    folder: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=0,
        host="127.0.0.1",
        dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cluster:
        executor = ClusterExecutor(cluster.scheduler_address, no_workers_s=1.0)
        with pytest.raises(WorkersGone, match="has had no worker for 1 s; 1 runs not done"):
            run_jobs([Job(1, pow, (2, 3))], executor=executor, desc=None)
        assert cluster.scheduler_address in str(executor.address)


@pytest.mark.slow
def test_dask_workers_need_neither_the_task_nor_the_profile_file(folder: Path) -> None:
    distributed = pytest.importorskip("distributed")
    expected = _sweep(folder).rows  # type: ignore[attr-defined]
    study = load_study(folder / "study.yaml")
    for name in ("task.yaml", "robot.yaml"):
        (folder / name).rename(folder / f"{name}.gone")
    elsewhere = folder / "worker-cwd"
    elsewhere.mkdir()
    here = os.getcwd()
    os.chdir(elsewhere)  # the workers start in another working directory
    try:
        with distributed.LocalCluster(
            n_workers=1,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=logging.ERROR,
        ) as cluster:
            rows = run_study(
                study, folder / "dask", ClusterExecutor(cluster.scheduler_address), desc=None
            ).rows
    finally:
        os.chdir(here)
    assert rows == expected


def test_a_changed_model_file_changes_the_run_ids(folder: Path) -> None:
    (folder / "model.urdf").write_text("<robot name='r'/>\n")
    profile = bundled_profile_path("talos").read_text()
    profile = "\n".join(
        "model: {urdf: model.urdf}" if line.startswith("model:") else line
        for line in profile.splitlines()
        if not line.startswith("srdf:")
    )
    (folder / "robot.yaml").write_text(profile + "\n")
    before = {r.run_id for r in load_study(folder / "study.yaml").runs()}
    assert before == {r.run_id for r in load_study(folder / "study.yaml").runs()}
    (folder / "model.urdf").write_text("<robot name='r'><!-- new mesh --></robot>\n")
    after = {r.run_id for r in load_study(folder / "study.yaml").runs()}
    assert before.isdisjoint(after)
    assert {r.rpartition("|")[0] for r in before} == {r.rpartition("|")[0] for r in after}


def test_a_profile_whose_model_is_a_device_is_a_study_error(
    folder: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    profile = bundled_profile_path("talos").read_text()
    (folder / "robot.yaml").write_text(
        "\n".join(
            "model: {urdf: /dev/zero}" if line.startswith("model:") else line
            for line in profile.splitlines()
            if not line.startswith("srdf:")
        )
        + "\n"
    )
    with pytest.raises(StudyError, match="robots: 'robot.yaml'.*/dev/zero"):
        load_study(folder / "study.yaml")  # refused, not read for ever
    assert main(["experiment", "sweep", str(folder / "study.yaml")]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
