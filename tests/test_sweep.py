"""Studies: study files, ``experiment sweep``, the same table on every executor, resume."""

from __future__ import annotations

import json
import logging
import math
import re
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from bimanual.cli import main
from bimanual.experiments.cluster import ClusterExecutor
from bimanual.experiments.dask_executor import DaskExecutor
from bimanual.experiments.extras import MissingExtraError, require
from bimanual.experiments.parallel import InProcess, Job, ProcessPool, run_jobs
from bimanual.experiments.study import COLUMNS, StudyError, load_study, run_point
from bimanual.experiments.sweep import (
    JOURNAL,
    read_csv_table,
    read_journal,
    read_parquet_table,
    run_study,
)
from spatial_graph.errors import ConfigurationError

pytestmark = pytest.mark.slow  # sweeps: simulated studies, process pools and Dask

VALID_UNI_R = Path(__file__).resolve().parents[1] / "spatial_graph" / "tasks" / "uni-r.yaml"

# 2 tasks x 2 hands x (no push, 60 N) x 2 seeds = 16 runs of 0.3 s simulated each
_STUDY = """\
study: tiny
tasks: [uni-r, uni-l]
pushes: {hand: [left, right], force_N: [0, 60], direction: [[0, 0, -2]], window_s: [[0.1, 0.25]]}
seeds: 2
max_time_s: 0.3
"""


@pytest.fixture(scope="module")
def study_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("study") / "tiny.yaml"
    path.write_text(_STUDY)
    return path


@pytest.fixture(scope="module")
def one_process_rows(study_file: Path, tmp_path_factory: pytest.TempPathFactory) -> list[dict]:
    out = tmp_path_factory.mktemp("one")
    return list(run_study(load_study(study_file), out, InProcess(), desc=None).rows)


@pytest.fixture(scope="module")
def cluster_address() -> Iterator[str]:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cluster:
        yield cluster.scheduler_address


def test_study_grid_order_and_rows(one_process_rows: list[dict]) -> None:
    rows = one_process_rows
    assert len(rows) == 16
    assert [r["run"] for r in rows] == list(range(16))
    assert [(r["task"], r["hand"], r["force_N"], r["seed"]) for r in rows[:4]] == [
        ("uni-r", "left", 0.0, 0),
        ("uni-r", "left", 0.0, 1),
        ("uni-r", "left", 60.0, 0),
        ("uni-r", "left", 60.0, 1),
    ]
    assert {r["category"] for r in rows} == {"uni_r", "uni_l"}
    assert all(list(r) == [name for name, _ in COLUMNS] for r in rows)
    # the direction is normalised; the time budget stops every run: stalled, with a cause
    assert all(r["direction_z"] == -1.0 for r in rows)
    assert all(r["outcome"] == "stalled" and "time budget" in r["cause"] for r in rows)
    # a push on the acting (right) hand of uni-r moves it: its error exceeds the unpushed one
    quiet = rows[0]["max_error_right_mm"]
    pushed = next(r for r in rows if r["hand"] == "right" and r["force_N"] == 60.0)
    assert pushed["task"] == "uni-r" and pushed["max_error_right_mm"] > 5 * quiet


def test_same_table_in_pool_and_on_dask(
    study_file: Path, one_process_rows: list[dict], cluster_address: str, tmp_path: Path
) -> None:
    study = load_study(study_file)
    pool = run_study(study, tmp_path / "pool", ProcessPool(2), desc=None)
    dask = run_study(study, tmp_path / "dask", ClusterExecutor(cluster_address), desc=None)
    assert list(pool.rows) == one_process_rows
    assert list(dask.rows) == one_process_rows
    for name in ("results.csv", "results.parquet"):
        assert (tmp_path / "pool" / name).read_bytes() == (tmp_path / "dask" / name).read_bytes()


def test_csv_and_parquet_hold_the_same_table(study_file: Path, tmp_path: Path) -> None:
    rows = list(run_study(load_study(study_file), tmp_path, InProcess(), desc=None).rows)
    assert read_csv_table(tmp_path / "results.csv") == rows
    assert read_parquet_table(tmp_path / "results.parquet") == rows
    summary = (tmp_path / "summary.md").read_text()
    assert "16 runs: 0 completed, 16 stalled" in summary and "| talos | uni_r | 60 |" in summary
    assert (tmp_path / "summary.png").read_bytes()[:4] == b"\x89PNG"
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_existing_experiments_give_the_same_numbers_on_dask(cluster_address: str) -> None:
    from bimanual.experiments import robustness

    cases = robustness.sweep_cases(tasks=("uni-r",), forces_n=(100.0,), impulses_ns=())[:2]
    local = robustness.run_sweep(cases, workers=1, desc=None)
    jobs = [Job(c, robustness.run_case, (c,)) for c in cases]
    on_dask = [r for _, r in run_jobs(jobs, executor=DaskExecutor(cluster_address), desc=None)]
    assert on_dask == local


class _Interrupt(Exception):
    pass


def test_interrupted_study_resumes(
    study_file: Path, one_process_rows: list[dict], tmp_path: Path
) -> None:
    study = load_study(study_file)
    seen: list[Any] = []

    def stop_after_five(key: Any, row: dict) -> None:
        seen.append(key)
        if len(seen) == 5:
            raise _Interrupt

    with pytest.raises(_Interrupt):
        run_study(study, tmp_path, InProcess(), desc=None, on_result=stop_after_five)
    assert not (tmp_path / "results.csv").exists()  # no half-finished table
    assert len(read_journal(tmp_path / JOURNAL)) == 5
    # a crash in the middle of writing a line leaves a partial line: it is ignored
    with (tmp_path / JOURNAL).open("a") as fh:
        fh.write('{"run_id": "uni-r|tal')
    again = run_study(study, tmp_path, ProcessPool(2), desc=None)
    assert (again.executed, again.skipped) == (11, 5)
    assert list(again.rows) == one_process_rows
    third = run_study(study, tmp_path, InProcess(), desc=None)
    assert (third.executed, third.skipped) == (0, 16)
    assert list(third.rows) == one_process_rows


def test_a_failed_run_is_a_row_with_its_error(study_file: Path) -> None:
    run = load_study(study_file).runs()[0]
    row = run_point(run, "/nonexistent/task.yaml", "talos")
    assert row["outcome"] == "failed" and "cannot read /nonexistent/task.yaml" in row["error"]
    assert row["run_id"] == run.run_id and row["completion_time_s"] is None


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("study: s\ntasks: []\n", "tasks: List should have at least 1 item"),
        ("study: s\ntasks: [no-such-task]\n", "'no-such-task' is neither a bundled task"),
        ("study: s\ntasks: [uni-r]\nrobots: [nobot]\n", "robots: 'nobot'"),
        ("study: s\ntasks: [uni-r]\nseeds: [1, 1]\n", "seeds must not repeat"),
        ("study: s\ntasks: [uni-r]\nseeds: -5\n", "seeds"),
        ("study: s\ntasks: [uni-r]\npushes: {force_N: [-1]}\n", "pushes.force_N.0"),
        ("study: s\ntasks: [uni-r]\npushes: {force_N: [.nan]}\n", "pushes.force_N.0"),
        ("study: s\ntasks: [uni-r]\npushes: {force_N: [1], direction: [[0, 0, 0]]}\n", "zero"),
        ("study: s\ntasks: [uni-r]\npushes: {force_N: [1], window_s: [[2, 1]]}\n", "t0 < t1"),
        ("study: s\ntasks: [uni-r]\nmax_time_s: 1e308\n", "max_time_s"),
        ("study: s\ntasks: [uni-r]\ncolour: red\n", "colour: Extra inputs"),
        ("- a list\n", "must be a mapping"),
        ("study: [unclosed\n", "not valid YAML"),
    ],
)
def test_bad_study_files_are_one_line_errors(
    text: str, fragment: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "study.yaml"
    path.write_text(text)
    with pytest.raises(StudyError) as info:
        load_study(path)
    assert fragment in info.value.message and str(path) in info.value.message
    code = main(["experiment", "sweep", str(path), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "[config]" in err
    assert not (tmp_path / "o").exists()


def test_invalid_task_in_study(tmp_path: Path) -> None:
    (tmp_path / "bad.yaml").write_text("version: 1\nname: x\nsegments: []\n")
    (tmp_path / "study.yaml").write_text("study: s\ntasks: [bad.yaml]\n")
    with pytest.raises(StudyError, match=r"tasks: 'bad.yaml'.*\[schema\]"):
        load_study(tmp_path / "study.yaml")


def test_sweep_cli_json_and_rerun(
    study_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "o"
    assert main(["experiment", "sweep", str(study_file), "--jobs", "1", "--out", str(out),
                 "--json"]) == 0  # fmt: skip
    data = json.loads(capsys.readouterr().out)
    assert data["runs"] == 16 and data["executed"] == 16 and data["outcomes"] == {"stalled": 16}
    assert main(["experiment", "sweep", str(study_file), "--out", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert (data["executed"], data["skipped"]) == (0, 16)


def test_sweep_cli_in_a_warm_pool_and_on_dask_in_batches_gives_one_process_table(
    study_file: Path, one_process_rows: list[dict], cluster_address: str, tmp_path: Path
) -> None:
    """``--jobs 2`` (workers warmed as they start) and ``--scheduler`` send the study's
    0.3 s runs in batches (of up to 8): the table and the journal are those of one
    process, one row per run."""
    assert load_study(study_file).batch_size() == 8
    for name, where in (("pool", ["--jobs", "2"]), ("dask", ["--scheduler", cluster_address])):
        out = tmp_path / name
        assert main(["experiment", "sweep", str(study_file), *where, "--out", str(out)]) == 0
        assert read_csv_table(out / "results.csv") == one_process_rows
        assert sorted(read_journal(out / JOURNAL)) == sorted(r["run_id"] for r in one_process_rows)
        assert len((out / JOURNAL).read_text().splitlines()) == len(one_process_rows)


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["experiment", "sweep"], "name the study file"),
        (["experiment", "sweep", "S", "--jobs", "2", "--scheduler", "tcp://x:1"], "not both"),
        (["experiment", "table5", "S"], "for sweep only"),
        (["experiment", "sweep", "S", "--seeds", "2"], "--seeds is not used by sweep"),
    ],
)
def test_sweep_usage_errors(
    argv: list[str], fragment: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert fragment in err and len(err.strip().splitlines()) == 1


def test_unreachable_scheduler(
    study_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import socket

    with socket.socket() as s:  # a free port on loopback that nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    for executor in (
        ClusterExecutor(f"tcp://127.0.0.1:{port}", timeout_s=0.5),
        DaskExecutor(f"tcp://127.0.0.1:{port}", timeout_s=0.5),  # the one falsify uses
    ):
        with pytest.raises(ConfigurationError, match=re.escape(f"tcp://127.0.0.1:{port}")):
            run_jobs([Job(1, pow, (2, 3))], executor=executor, desc=None)
    assert main(["experiment", "sweep", str(study_file), "--scheduler", "localhost"]) == 2
    err = capsys.readouterr().err
    assert "tcp://HOST:PORT" in err and len(err.strip().splitlines()) == 1


def test_missing_optional_package_names_the_extra(
    study_file: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    with pytest.raises(MissingExtraError, match=r"pip install 'bimanual\[studies\]'"):
        require("no_such_module_of_the_studies_extra")
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # import pyarrow now fails
    assert main(["experiment", "sweep", str(study_file), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "'pyarrow'" in err and "bimanual[studies]" in err
    assert not (tmp_path / "o" / JOURNAL).exists()  # stopped before any run


def test_run_ids_distinguish_every_input(study_file: Path) -> None:
    runs = load_study(study_file).runs()
    assert len({r.run_id for r in runs}) == len(runs)
    assert all(math.isfinite(r.force_N) for r in runs)


def test_readme_study_example_is_a_valid_study(tmp_path: Path) -> None:
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    section = readme[readme.index("## Studies") :]
    example = section[section.index("```yaml\n") + 8 : section.index("```\n", 8)]
    (tmp_path / "study.yaml").write_text(example)
    study = load_study(tmp_path / "study.yaml")
    assert study.spec.size == len(study.runs()) == 40
    assert study.spec.pushes is not None and study.spec.pushes.window_s == [(3.0, 4.0)]


def test_an_edited_task_file_is_run_again(tmp_path: Path) -> None:
    task = tmp_path / "task.yaml"
    task.write_text(Path(VALID_UNI_R).read_text())
    (tmp_path / "s.yaml").write_text("study: s\ntasks: [task.yaml]\nmax_time_s: 0.05\n")
    first = run_study(load_study(tmp_path / "s.yaml"), tmp_path / "o", InProcess(), desc=None)
    assert first.executed == 1
    task.write_text(task.read_text() + "\n# edited\n")
    again = run_study(load_study(tmp_path / "s.yaml"), tmp_path / "o", InProcess(), desc=None)
    assert (again.executed, again.skipped) == (1, 0)


def test_a_task_with_held_objects_gets_its_object_columns(tmp_path: Path) -> None:
    path = tmp_path / "objects.yaml"
    path.write_text(
        "study: pin\ntasks: [scenario-symmetric-objects, uni-r]\nmax_time_s: 2.0\nseeds: 1\n"
    )
    rows = {
        r["task"]: r
        for r in run_study(load_study(path), tmp_path / "o", InProcess(), desc=None).rows
    }
    held = rows["scenario-symmetric-objects"]
    assert held["objects"] == "tube" and held["internal_force_max_N"] > 0
    assert held["objects_slipped"] == 0 and held["objects_dropped"] == 0
    free = rows["uni-r"]
    assert free["objects"] is None and free["internal_force_max_N"] is None


def test_a_study_with_an_infeasible_task_is_refused_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    infeasible = Path(__file__).parent / "data" / "infeasible" / "out-of-reach.yaml"
    study = tmp_path / "reach.yaml"
    study.write_text(f"study: reach\ntasks: [{infeasible}]\nrobots: [talos]\nmax_time_s: 2\n")
    out = tmp_path / "out"
    assert main(["experiment", "sweep", str(study), "--jobs", "1", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "[unreachable]" in err and "--no-feasibility" in err
    assert not (out / "results.csv").exists()
