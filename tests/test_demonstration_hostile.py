"""Hostile demonstrations (issue 26): what ``bimanual infer`` refuses and how.

Files that are not files (``/dev/zero``, a FIFO, a socket), files over the size limit,
absurd but finite samples (a hand a kilometre or 1e308 m away, a jump no hand makes, an
angle in degrees), a recording longer than a simulation runs, and a task file larger than
``validate`` reads: each is one line on stderr naming the file, the line and the column,
with exit code 2 (or 1 for a task that would be refused), no traceback, nothing written,
and no NaN or infinity in any output. Excel's byte-order mark is accepted.
"""

from __future__ import annotations

import csv
import json
import math
import os
import re
import socket
import subprocess
import sys
import textwrap
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from bimanual import cli
from spatial_graph import demonstration as demo_module
from spatial_graph.demonstration import (
    MAX_DEMONSTRATION_BYTES,
    MAX_DEMONSTRATION_S,
    MAX_SAMPLES,
    Demonstration,
    read_demonstration,
)
from spatial_graph.errors import ErrorCode, TaskError
from spatial_graph.vocabulary import Hand

ROOT = Path(__file__).resolve().parents[1]
LIFT_BOX = ROOT / "notebooks" / "data" / "lift-box.csv"
ROWS = list(csv.reader(LIFT_BOX.read_text().splitlines()))
HEADER = ROWS[0]
COL = {name: i for i, name in enumerate(HEADER)}
FOUR_GIB = 4 * 1024**3


def _no_constant(name: str) -> object:
    raise AssertionError(f"not strict JSON: {name}")


def strict_json(text: str) -> object:
    """``text`` parsed as JSON that has no NaN or Infinity (the parse fails on them)."""
    return json.loads(text, parse_constant=_no_constant)


def write_rows(path: Path, rows: list[list[str]], *, bom: bool = False, eol: str = "\n") -> Path:
    text = eol.join(",".join(r) for r in rows) + eol
    path.write_bytes(("\ufeff" if bom else "").encode() + text.encode())
    return path


def edited(tmp_path: Path, edit: Callable[[list[list[str]]], None], name: str = "bad.csv") -> Path:
    """The lift-box recording with ``edit`` applied to its rows (row 0 is the header, so
    row ``k`` is line ``k + 1`` of the file)."""
    rows = [list(r) for r in ROWS]
    edit(rows)
    return write_rows(tmp_path / name, rows)


def run_infer(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, list[str]]:
    """Exit code, stdout and the stderr lines of ``bimanual infer ARGS``."""
    code = cli.main(["infer", *args])
    captured = capsys.readouterr()
    return code, captured.out, captured.err.strip().splitlines()


def assert_one_line(code: int, out: str, err: list[str], expected_code: int = 2) -> str:
    assert code == expected_code, err
    assert len(err) == 1, err
    assert "Traceback" not in err[0]
    for text in (out, err[0]):
        assert not re.search(r"\b(nan|inf|infinity)\b", text, re.IGNORECASE), text
    return err[0]


# --- files that are not files, files that are too large -----------------------------------


def test_dev_zero_and_a_link_to_it_are_refused_without_reading(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    link = tmp_path / "demo.csv"
    link.symlink_to("/dev/zero")
    for path in ("/dev/zero", str(link)):
        line = assert_one_line(*run_infer(capsys, path, "--out", str(tmp_path / "t.yaml")))
        assert f"[schema] demonstration {path}: not a regular file (a character device)" in line
    assert not (tmp_path / "t.yaml").exists()


def test_fifo_socket_and_directory_are_refused_at_once(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)  # nobody writes to it: reading it would block forever
    line = assert_one_line(*run_infer(capsys, str(fifo)))
    assert "not a regular file (a FIFO)" in line
    sock_path = tmp_path / "s.csv"
    with socket.socket(socket.AF_UNIX) as sock:
        sock.bind(str(sock_path))
        line = assert_one_line(*run_infer(capsys, str(sock_path)))
    assert "not a regular file (a socket)" in line
    line = assert_one_line(*run_infer(capsys, str(tmp_path)))
    assert "not a regular file (a directory)" in line


def test_a_file_over_the_limit_is_refused_while_reading(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    size = LIFT_BOX.stat().st_size
    monkeypatch.setattr(demo_module, "MAX_DEMONSTRATION_BYTES", size - 1)
    line = assert_one_line(*run_infer(capsys, str(LIFT_BOX)))
    assert f"larger than {size - 1} bytes, the most a demonstration file may hold" in line
    monkeypatch.setattr(demo_module, "MAX_DEMONSTRATION_BYTES", size)
    assert read_demonstration(LIFT_BOX).t.shape == (len(ROWS) - 1,)  # the limit itself is fine


def _capped(script: str, *args: str) -> subprocess.CompletedProcess[str]:
    """``script`` run in a fresh interpreter whose address space is capped at 4 GiB."""
    code = textwrap.dedent(
        f"""
        import resource, sys
        resource.setrlimit(resource.RLIMIT_AS, ({FOUR_GIB}, {FOUR_GIB}))
        from bimanual import cli
        """
    ) + textwrap.dedent(script)
    return subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=600
    )


@pytest.mark.slow  # subprocesses
def test_dev_zero_and_a_huge_sparse_file_under_a_4_gib_cap(tmp_path: Path) -> None:
    sparse = tmp_path / "huge.csv"
    with sparse.open("wb") as fh:  # 64 GiB that the file system reports, no disk used
        fh.truncate(64 * 1024**3)
    script = "sys.exit(cli.main(['infer', sys.argv[1]]))"
    for path, words in (
        ("/dev/zero", "not a regular file (a character device)"),
        (str(sparse), f"larger than {MAX_DEMONSTRATION_BYTES // 1024**2} MiB"),
    ):
        run = _capped(script, path)
        assert run.returncode == 2, run.stderr
        lines = run.stderr.strip().splitlines()
        assert len(lines) == 1 and words in lines[0], run.stderr
        assert "Traceback" not in run.stderr and "MemoryError" not in run.stderr


# --- absurd but finite samples --------------------------------------------------------------


def _set(row: int, column: str, value: str) -> Callable[[list[list[str]]], None]:
    def edit(rows: list[list[str]]) -> None:
        rows[row][COL[column]] = value

    return edit


@pytest.mark.parametrize("z", ["1000", "1e10", "1e200", "1e308", "-1.7976931348623157e308"])
def test_a_sample_far_from_the_robot_names_line_and_column(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, z: str
) -> None:
    out = tmp_path / "t.yaml"
    path = edited(tmp_path, _set(101, "left_z", z))
    line = assert_one_line(*run_infer(capsys, str(path), "--json", "--out", str(out)))
    assert f"[units] demonstration {path}, line 102 (t=" in line
    assert "left_z is" in line and "from the robot's base, farther than any arm reaches" in line
    assert "tracking glitch" in line  # one sample, not a whole file in millimetres
    assert not out.exists()


def test_a_recording_in_millimetres_says_so(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    def millimetres(rows: list[list[str]]) -> None:
        for r in rows[1:]:
            for c in ("left_x", "left_y", "left_z"):
                r[COL[c]] = f"{float(r[COL[c]]) * 1000:.2f}"

    line = assert_one_line(*run_infer(capsys, str(edited(tmp_path, millimetres))))
    assert "line 2 (t=0 s): left_" in line
    assert "so this looks like millimetres ([0.4, 0.22, 0.0997] m)" in line
    assert f"(and {len(ROWS) - 2} more like it)" in line


def test_angles_in_degrees_say_so(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    line = assert_one_line(*run_infer(capsys, str(edited(tmp_path, _set(40, "right_yaw", "90")))))
    assert "[units]" in line and "line 41" in line
    assert "right_yaw is 90, beyond 2 pi" in line and "looks like degrees (1.57 rad)" in line


def test_a_jump_no_hand_makes_is_a_tracking_glitch(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    # 0.5 m in 0.04 s (12.5 m/s), still within reach of the robot
    z = float(ROWS[60][COL["right_z"]]) + 0.5
    line = assert_one_line(*run_infer(capsys, str(edited(tmp_path, _set(60, "right_z", f"{z}")))))
    assert (
        "[numeric]" in line
        and "line 61 (t=2.36 s): the right hand moves 0.5 m since line 60" in line
    )
    assert "12.5 m/s; no hand moves faster than 10 m/s" in line
    assert "right_z goes from" in line


def test_a_turn_no_hand_makes_is_a_tracking_glitch(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    line = assert_one_line(*run_infer(capsys, str(edited(tmp_path, _set(80, "left_roll", "3")))))
    assert "[numeric]" in line and "line 81" in line and "the left hand turns 172 deg" in line
    assert "no hand turns faster than 30 rad/s" in line and "left_roll goes from 0 to 3" in line


def test_just_under_the_speed_bound_is_accepted() -> None:
    t = np.linspace(0.0, 2.0, 101)  # 20 ms apart: 10 m/s is 0.2 m per sample
    left = np.zeros((101, 6))
    left[:, :3] = [0.4, 0.2, 0.1]
    left[51:, 0] += 0.2 + 0.004  # within the 5 mm allowance
    right = left * [1, -1, 1, 1, 1, 1]
    Demonstration(t, left, right)
    left[51:, 0] += 0.002
    with pytest.raises(TaskError) as err:
        Demonstration(t, left, right)
    assert (err.value.code, err.value.hand) == (ErrorCode.NUMERIC, Hand.LEFT)
    assert err.value.message.startswith("row 52 (t=1.02 s): the left hand moves 0.206 m")


@pytest.mark.parametrize("value", ["nan", "inf", "-Infinity", "1e400"])
def test_non_finite_values_name_line_and_column(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, value: str
) -> None:
    path = edited(tmp_path, _set(7, "right_pitch", value))
    code, _, err = run_infer(capsys, str(path))
    assert code == 2 and len(err) == 1
    assert f"[numeric] demonstration {path}, line 8 (t=0.24 s): right_pitch is not finite" in err[0]


def test_times_absurdly_late_are_refused(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    line = assert_one_line(*run_infer(capsys, str(edited(tmp_path, _set(250, "t", "1e308")))))
    assert "line 251 (t=1e+308 s): the demonstration lasts more than 3600 s" in line
    # read as it comes: the first time past the hour ends the reading
    line = assert_one_line(*run_infer(capsys, str(edited(tmp_path, _set(100, "t", "1e308")))))
    assert "line 101 (t=1e+308 s): the demonstration lasts more than 3600 s" in line
    line = assert_one_line(*run_infer(capsys, str(edited(tmp_path, _set(100, "t", "-1e308")))))
    assert (
        "line 101 (t=-1e+308 s): demonstration times must increase strictly, and line 100" in line
    )


def test_json_is_strict_for_demonstrations_at_the_bounds(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """Hands near the edge of reach (2.9 m out), moving fast and turning: finite output."""
    n = 301
    t = np.linspace(0.0, 6.0, n)
    u = np.clip(t / 3.0, 0.0, 1.0)
    s = u**3 * (10 - 15 * u + 6 * u**2)
    left = np.column_stack([2.0 + 0.8 * s, np.full(n, 0.6), np.full(n, 0.1), 3.0 * s, -3.1 * s,
                            np.full(n, 3.14)])  # fmt: skip
    right = np.column_stack([np.full(n, 0.4), -2.8 * s, np.full(n, 0.1), np.zeros((n, 3))])
    rng = np.random.default_rng(1)
    left[:, :3] += rng.normal(0, 1e-4, (n, 3))
    right[:, :3] += rng.normal(0, 1e-4, (n, 3))
    rows = [HEADER[:13]] + [
        [f"{v:.6f}" for v in (t[i], *left[i], *right[i])] for i in range(n)
    ]  # fmt: skip
    path = write_rows(tmp_path / "edge.csv", rows)
    code = cli.main(["infer", str(path), "--json"])
    data = strict_json(capsys.readouterr().out)
    assert code in (0, 1)
    assert all(math.isfinite(s["confidence"]) for s in data["segments"])  # type: ignore[index]


# --- long recordings and large task files --------------------------------------------------


def test_the_duration_limit_is_the_simulation_limit() -> None:
    from sim.runner import MAX_SIMULATED_S

    assert MAX_DEMONSTRATION_S == MAX_SIMULATED_S


def _long_rows(seconds: float, rate_hz: float) -> list[list[str]]:
    """A two-handed reaching demonstration, ``seconds`` long at ``rate_hz``."""
    n = int(round(seconds * rate_hz)) + 1
    t = np.arange(n) / rate_hz
    rng = np.random.default_rng(0)
    lx = 0.42 + 0.08 * np.sin(2 * np.pi * t / 4)
    rx = 0.42 + 0.08 * np.sin(2 * np.pi * t / 6)
    table = np.column_stack([t, lx, np.full(n, 0.22), np.full(n, 0.1), np.zeros((n, 3)),
                             rx, np.full(n, -0.22), np.full(n, 0.1), np.zeros((n, 3))])  # fmt: skip
    table[:, [1, 2, 3, 7, 8, 9]] += rng.normal(0, 3e-4, (n, 6))
    return [HEADER[:13]] + [[f"{v:.5f}" for v in r] for r in table]


def test_a_recording_longer_than_an_hour_is_refused_where_it_passes_the_hour(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    rows = _long_rows(3600.2, 10.0)  # 36,003 samples, 10 Hz
    rows += [["not", "read"]]  # past the limit: never reached
    path = write_rows(tmp_path / "long.csv", rows)
    out = tmp_path / "t.yaml"
    line = assert_one_line(*run_infer(capsys, str(path), "--out", str(out)))
    assert f"[numeric] demonstration {path}, line 36003 (t=3600.1 s): " in line
    assert "lasts more than 3600 s from its first sample (t=0 s)" in line
    assert not out.exists()


def test_too_many_samples(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(demo_module, "MAX_SAMPLES", 100)
    line = assert_one_line(*run_infer(capsys, str(LIFT_BOX)))
    assert f"demonstration {LIFT_BOX}, line 102: more than 100 samples" in line
    assert MAX_SAMPLES >= 600 * 1000  # ten minutes at 1 kHz


def _poses_only(tmp_path: Path) -> Path:
    """The lift-box recording without its object columns (its validity then does not
    depend on the waypoint step)."""
    return write_rows(tmp_path / "poses.csv", [r[:13] for r in ROWS])


@pytest.mark.parametrize(
    ("suffix", "limit", "estimated"),
    [(".yaml", 20_000, True), (".yaml", 30_000, False), (".json", 30_000, False)],
)
def test_a_task_file_over_the_size_limit_is_not_written(
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    suffix: str,
    limit: int,
    estimated: bool,
) -> None:
    """About 400 waypoints at a step of 0.05 s: at least 27,000 bytes (refused before the task is
    built under 20,000), about 38,000 bytes of YAML or 110,000 of JSON (refused once built
    under 30,000). The step the line suggests leads to a file that fits."""
    import spatial_graph.loader as loader

    monkeypatch.setattr(loader, "MAX_FILE_BYTES", limit)  # the lift-box task is ~5 KB
    demo = _poses_only(tmp_path)
    out = tmp_path / f"t{suffix}"
    code, stdout, err = run_infer(capsys, str(demo), "--step", "0.05", "--out", str(out))
    line = assert_one_line(code, stdout, err, expected_code=1)
    match = re.search(
        r"\[schema\] the task file would be (at least )?(\d+\.\d) KiB \(\d+ waypoints at a "
        rf"step of 0.05 s\), over the {limit} bytes a task file may have \(bimanual validate "
        r"refuses it\); a waypoint step \(--step\) of ([\d.]+) s or more (should fit|fits)",
        line,
    )
    assert match, line
    assert bool(match.group(1)) is estimated
    assert "not written" in stdout and not out.exists()
    step = match.group(3)
    for _ in range(3):  # an estimate says what is needed at least: follow it until it fits
        code, _, err = run_infer(capsys, str(demo), "--step", step, "--out", str(out))
        if code == 0 or not estimated:
            break
        found = re.search(r"--step\) of ([\d.]+) s or more (should fit|fits)", err[0])
        assert found, err
        step = found.group(1)
    assert code == 0, err
    assert 0 < out.stat().st_size <= limit


@pytest.mark.slow  # an hour of recording: 90,001 samples inferred (about 15 s)
def test_an_hour_at_a_fine_step_is_refused_before_the_task_is_built(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    path = write_rows(tmp_path / "hour.csv", _long_rows(3600.0, 25.0))
    out = tmp_path / "hour.yaml"
    code, stdout, err = run_infer(capsys, str(path), "--step", "0.01", "--json", "--out", str(out))
    data = strict_json(stdout)
    assert code == 1 and not out.exists()
    assert data["valid"] is False and data["out"] is None  # type: ignore[index]
    (problem,) = data["problems"]  # type: ignore[index]
    assert problem["code"] == "schema"
    assert "the task file would be at least" in problem["message"]
    step = re.search(r"--step\) of ([\d.]+) s or more should fit", problem["message"]).group(1)  # type: ignore[union-attr]
    for _ in range(3):  # the step is estimated: follow the advice until the file fits
        code, _, err = run_infer(capsys, str(path), "--step", step, "--out", str(out))
        if code == 0:
            break
        step = re.search(r"--step\) of ([\d.]+) s or more", err[0]).group(1)  # type: ignore[union-attr]
    assert code == 0 and out.stat().st_size <= 4 * 1024**2
    capsys.readouterr()
    assert cli.main(["validate", str(out)]) == 0  # what infer writes, validate reads


@pytest.mark.slow  # the largest demonstration accepted, inferred under a 4 GiB cap (minutes)
def test_the_largest_demonstration_infers_under_a_4_gib_cap(tmp_path: Path) -> None:
    seconds = (MAX_SAMPLES - 1) / 1000.0  # 1 kHz, MAX_SAMPLES samples
    rows = _long_rows(seconds, 1000.0)
    assert len(rows) - 1 == MAX_SAMPLES
    path = write_rows(tmp_path / "max.csv", rows)
    del rows
    out = tmp_path / "max.yaml"
    run = _capped(
        "sys.exit(cli.main(['infer', sys.argv[1], '--json', '--out', sys.argv[2]]))",
        str(path),
        str(out),
    )
    assert run.returncode == 0, run.stderr[-2000:]
    assert strict_json(run.stdout)["valid"] is True  # type: ignore[index]
    assert cli.main(["validate", str(out)]) == 0


# --- what Excel writes, what is missing ----------------------------------------------------


def test_a_byte_order_mark_and_crlf_lines_are_accepted(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    plain = run_infer(capsys, str(LIFT_BOX), "--json")
    path = write_rows(tmp_path / "excel.csv", ROWS, bom=True, eol="\r\n")
    excel = run_infer(capsys, str(path), "--json")
    assert plain[0] == excel[0] == 0
    a, b = strict_json(plain[1]), strict_json(excel[1])
    assert a["segments"] == b["segments"]  # type: ignore[index]


def test_a_header_without_samples_names_the_file(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    path = write_rows(tmp_path / "header-only.csv", [HEADER, [""] * len(HEADER)])
    line = assert_one_line(*run_infer(capsys, str(path)))
    assert f"[schema] demonstration {path}: no samples after the header" in line
    path = write_rows(tmp_path / "one.csv", ROWS[:2])
    line = assert_one_line(*run_infer(capsys, str(path)))
    assert f"demonstration {path}: demonstration times must be a 1-D array of >= 2" in line


def test_a_file_name_with_a_line_break_stays_in_its_comment(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    path = tmp_path / "lift\nversion: 2.csv"
    path.write_bytes(LIFT_BOX.read_bytes())
    out = tmp_path / "t.yaml"
    assert cli.main(["infer", str(path), "--out", str(out)]) == 0
    assert cli.main(["validate", str(out)]) == 0
    capsys.readouterr()


def test_an_upper_case_json_suffix_writes_json(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "t.JSON"
    assert cli.main(["infer", str(LIFT_BOX), "--out", str(out)]) == 0
    assert strict_json(out.read_text())["version"] == 1  # type: ignore[index]
    assert cli.main(["validate", str(out)]) == 0
    capsys.readouterr()


def test_a_speed_that_is_not_a_number_has_no_moving_span() -> None:
    """The decision step never indexes an empty selection (a NaN speed once gave an
    ``IndexError`` traceback); demonstrations that could produce one are refused before."""
    from spatial_graph.infer.decision import _moving_span
    from spatial_graph.infer.evidence import EvidenceModel

    t = np.linspace(0.0, 1.0, 5)
    assert _moving_span(np.full(5, np.nan), t, EvidenceModel(), 0.2) is None
    assert _moving_span(np.array([0.0, 0.1, 0.2, 0.1, 0.0]), t, EvidenceModel(), 0.2) == (
        0.25,
        0.75,
    )
