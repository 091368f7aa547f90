"""Running a study: every run on an executor, a journal to resume from, the tidy table.

:func:`run_study` sends the runs of a :class:`~bimanual.experiments.study.Study` that are not
yet in the output folder's journal (``runs.jsonl``, one JSON row per finished run, appended
as each run finishes) to an executor (:func:`bimanual.experiments.parallel.run_jobs`: this
process, a local process pool, or a Dask cluster), then writes, atomically:

* ``results.csv`` and ``results.parquet``: the same table, one row per run, columns
  :data:`~bimanual.experiments.study.COLUMNS`, rows in the study's order;
* ``summary.md``: outcomes and mean errors per category and push magnitude;
* ``summary.png``: maximum error and completion time against push magnitude per category.

Rerunning with the same folder skips every run already in the journal, so an interrupted
study resumes where it stopped; a run that failed is a finished run (a row with its error).
The table depends only on the study: not on the executor, the number of workers, the order
in which runs finished, or how many sessions it took.

Resuming trusts nothing it reads: a journal row is used only when it has every column with
its type and the inputs of its run (:func:`journal_row_problem`); any other row is run
again and said in :attr:`SweepResult.warnings`, and so are the journalled runs of other
inputs (a task file, a robot profile, its model or the package changed since: their run id
differs). One sweep at a time writes into a folder: :func:`run_study` holds an exclusive
lock on ``OUT/.sweep.lock`` (``fcntl.flock``) while it runs, and a second one is refused at
once with :class:`SweepLocked`, naming the folder and the process that holds it.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bimanual.experiments.extras import require
from bimanual.experiments.parallel import Executor, Job, run_jobs
from bimanual.experiments.study import COLUMNS, Study, StudyRun, run_point
from spatial_graph.errors import ConfigurationError
from spatial_graph.files import write_bytes, write_figure, write_text

__all__ = [
    "JOURNAL",
    "LOCK",
    "SweepLocked",
    "SweepResult",
    "journal_row_problem",
    "read_csv_table",
    "read_journal",
    "read_parquet_table",
    "run_study",
    "summary_markdown",
]

JOURNAL = "runs.jsonl"
#: The lock file a running sweep holds in its output folder.
LOCK = ".sweep.lock"
_TYPES = dict(COLUMNS)
_OUTCOMES = ("completed", "stalled", "diverged", "dropped", "failed")


class SweepLocked(ConfigurationError):
    """Another sweep is writing into the same output folder (code ``config``)."""


@dataclass(frozen=True)
class SweepResult:
    """A finished study: its ``rows`` in order, how many runs were ``executed`` now and
    ``skipped`` (already in the journal), and the files written."""

    study: str
    rows: tuple[dict[str, Any], ...]
    executed: int
    skipped: int
    paths: tuple[Path, ...]
    #: what resuming found and did about it (one line each): malformed journal rows and
    #: runs of other inputs, both run again
    warnings: tuple[str, ...] = ()

    def outcomes(self) -> dict[str, int]:
        """Runs per outcome (``completed``, ``stalled``, ``diverged``, ``failed``)."""
        counts: dict[str, int] = {}
        for row in self.rows:
            counts[row["outcome"]] = counts.get(row["outcome"], 0) + 1
        return dict(sorted(counts.items()))

    def to_json(self) -> dict[str, object]:
        """The ``experiment sweep --json`` object."""
        return {
            "study": self.study,
            "runs": len(self.rows),
            "executed": self.executed,
            "skipped": self.skipped,
            "outcomes": self.outcomes(),
            "files": [str(p) for p in self.paths],
            "warnings": list(self.warnings),
        }


def read_journal(path: Path) -> dict[str, dict[str, Any]]:
    """The rows in the journal at ``path`` by ``run_id`` (an unfinished last line, left by
    an interrupted run, is ignored; no journal: empty)."""
    rows: dict[str, dict[str, Any]] = {}
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return rows
    for line in text.splitlines():
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            continue
        if isinstance(row, dict) and isinstance(row.get("run_id"), str):
            rows[row["run_id"]] = row
    return rows


def _type_problem(name: str, kind: str, value: Any) -> str | None:
    if value is None:
        return None
    if kind == "str":
        return None if isinstance(value, str) else f"{name}: {_short(value)} is not text"
    if isinstance(value, bool) or not isinstance(value, int | float):
        return f"{name}: {_short(value)} is not a number"
    if kind == "int" and not isinstance(value, int):
        return f"{name}: {value!r} is not a whole number"
    if not math.isfinite(value):
        return f"{name}: {value!r} is not finite"
    return None


def journal_row_problem(row: Any, run: StudyRun | None = None) -> str | None:
    """Why the journal row ``row`` cannot be used as the row of ``run`` (``None``: it can):
    not an object, a column missing, a value of the wrong type or not finite, an unknown
    outcome, or input columns that are not the run's."""
    if not isinstance(row, dict):
        return f"not a row but {type(row).__name__}"
    missing = [name for name, _ in COLUMNS if name not in row]
    if missing:
        more = f" and {len(missing) - 1} more" if len(missing) > 1 else ""
        return f"no {missing[0]!r} column{more}"
    for name, kind in COLUMNS:
        problem = _type_problem(name, kind, row[name])
        if problem is not None:
            return problem
    if row["outcome"] not in _OUTCOMES:
        return f"outcome: {row['outcome']!r} is not one of {', '.join(_OUTCOMES)}"
    if run is not None:
        for name, value in run.inputs().items():
            if name != "run" and row[name] != value:
                return f"{name}: {row[name]!r} is not the run's {value!r}"
    return None


def _short(value: Any, limit: int = 40) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _journal_lines(path: Path) -> list[tuple[int, Any]]:
    """``(line number, parsed JSON or None)`` of every complete line of the journal (the
    last line, when it has no newline, was cut short by an interruption: left out)."""
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except FileNotFoundError:
        return []
    lines = text.split("\n")
    lines.pop()  # after the last newline: empty, or a line an interruption cut short
    out: list[tuple[int, Any]] = []
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            out.append((number, json.loads(line)))
        except ValueError:
            out.append((number, None))
    return out


class _Journal:
    """Appends one row per finished run and forces it to disk, so a crash loses at most the
    runs still in flight."""

    def __init__(self, path: Path) -> None:
        self.path = path
        # a line cut short by a crash would glue onto the next one: start on a fresh line
        if path.exists() and path.stat().st_size and not path.read_bytes().endswith(b"\n"):
            with path.open("ab") as fh:
                fh.write(b"\n")

    def __call__(self, _key: object, row: dict[str, Any]) -> None:
        with self.path.open("a", encoding="utf-8") as fh:
            fh.write(json.dumps(row, allow_nan=False) + "\n")
            fh.flush()
            os.fsync(fh.fileno())


@contextlib.contextmanager
def _locked(out: Path) -> Iterator[None]:
    """Hold an exclusive ``flock`` on ``out/.sweep.lock`` (with this process's id in it)
    while the block runs; raise :class:`SweepLocked` at once when another process holds
    it. The kernel releases the lock when the process ends, however it ends."""
    import fcntl

    path = out / LOCK
    fd = os.open(path, os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            raise SweepLocked(
                f"{out} is in use by another sweep (process {holder}): wait for it to "
                "finish, or give another --out"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)  # releases the lock


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _csv_text(rows: Sequence[dict[str, Any]]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow([name for name, _ in COLUMNS])
    for row in rows:
        writer.writerow([_cell(row[name]) for name, _ in COLUMNS])
    return buf.getvalue()


def _parse(kind: str, text: str) -> Any:
    if text == "":
        return None
    if kind == "int":
        return int(text)
    if kind == "float":
        return float(text)
    return text


def read_csv_table(path: Path) -> list[dict[str, Any]]:
    """``results.csv`` back as typed rows (empty cells are ``None``)."""
    with path.open(encoding="utf-8", newline="") as fh:
        return [
            {name: _parse(_TYPES[name], row[name]) for name in _TYPES} for row in csv.DictReader(fh)
        ]


def _arrow_table(rows: Sequence[dict[str, Any]]) -> Any:
    pa = require("pyarrow", "writing results.parquet")
    types = {"int": pa.int64(), "float": pa.float64(), "str": pa.string()}
    schema = pa.schema([(name, types[kind]) for name, kind in COLUMNS])
    return pa.Table.from_pylist([dict(r) for r in rows], schema=schema)


def read_parquet_table(path: Path) -> list[dict[str, Any]]:
    """``results.parquet`` back as rows."""
    pq = require("pyarrow.parquet", "reading results.parquet")
    return list(pq.read_table(path).to_pylist())


def _parquet_bytes(rows: Sequence[dict[str, Any]]) -> bytes:
    pa = require("pyarrow", "writing results.parquet")
    pq = require("pyarrow.parquet", "writing results.parquet")
    sink = pa.BufferOutputStream()
    pq.write_table(_arrow_table(rows), sink)
    return bytes(sink.getvalue().to_pybytes())


def _mean(values: Sequence[float | None]) -> float | None:
    kept = [v for v in values if v is not None and math.isfinite(v)]
    return sum(kept) / len(kept) if kept else None


def _robot_labels(rows: Sequence[dict[str, Any]], names: Mapping[str, str]) -> dict[str, str]:
    """Each robot as a study names it -> its profile's name (``names``), with the name as
    written beside it where two robots of the study have the same profile name."""
    written = list(dict.fromkeys(row["robot"] for row in rows))
    name = {w: names.get(w, w) for w in written}
    shared = {n for n in name.values() if list(name.values()).count(n) > 1}
    return {w: f"{n} ({w})" if n in shared and n != w else n for w, n in name.items()}


def _groups(
    rows: Sequence[dict[str, Any]], names: Mapping[str, str] | None = None
) -> dict[tuple[str, str, float], list[dict[str, Any]]]:
    labels = _robot_labels(rows, names or {})
    groups: dict[tuple[str, str, float], list[dict[str, Any]]] = {}
    for row in rows:
        category = row["category"] or f"({row['task']})"
        groups.setdefault((labels[row["robot"]], category, row["force_N"]), []).append(row)
    return dict(sorted(groups.items()))


def _fmt(value: float | None, digits: int = 1) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def summary_markdown(
    study: str, rows: Sequence[dict[str, Any]], robot_names: Mapping[str, str] | None = None
) -> str:
    """The ``summary.md`` text: outcomes, mean maximum error and mean completion time per
    robot, category and push magnitude (never averaged over robots); each robot is shown
    by its profile's name (``robot_names``: robot as the study names it -> profile name)."""
    outcomes = _OUTCOMES
    lines = [
        f"# Study {study}",
        "",
        f"{len(rows)} runs: "
        + ", ".join(f"{sum(r['outcome'] == o for r in rows)} {o}" for o in outcomes)
        + ".",
        "",
        "| robot | category | push [N] | runs | completed | stalled | diverged | dropped "
        "| failed | mean max error [mm] | mean completion [s] |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for (robot, category, force), group in _groups(rows, robot_names).items():
        counts = [sum(r["outcome"] == o for r in group) for o in outcomes]
        lines.append(
            f"| {robot} | {category} | {force:g} | {len(group)} | "
            + " | ".join(str(c) for c in counts)
            + f" | {_fmt(_mean([r['max_error_mm'] for r in group]))}"
            + f" | {_fmt(_mean([r['completion_time_s'] for r in group]), 2)} |"
        )
    failed = [r for r in rows if r["outcome"] == "failed"]
    if failed:
        lines += ["", "## Failed runs", ""]
        lines += [f"- run {r['run']} ({r['run_id']}): {r['error']}" for r in failed[:50]]
    return "\n".join(lines) + "\n"


def _summary_figure(
    study: str, rows: Sequence[dict[str, Any]], robot_names: Mapping[str, str] | None = None
) -> Any:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 4))
    ax_err, ax_time = fig.subplots(1, 2)
    by_category: dict[str, list[tuple[float, float | None, float | None]]] = {}
    groups = _groups(rows, robot_names)
    several = len({robot for robot, _, _ in groups}) > 1
    for (robot, category, force), group in groups.items():
        line = f"{category} on {robot}" if several else category
        by_category.setdefault(line, []).append(
            (
                force,
                _mean([r["max_error_mm"] for r in group]),
                _mean([r["completion_time_s"] for r in group]),
            )
        )
    for category, points in by_category.items():
        err = [(f, e) for f, e, _ in points if e is not None]
        done = [(f, c) for f, _, c in points if c is not None]
        if err:
            ax_err.plot(*zip(*err, strict=True), marker="o", label=category)
        if done:
            ax_time.plot(*zip(*done, strict=True), marker="o", label=category)
    ax_err.set(xlabel="push magnitude [N]", ylabel="mean max tracking error [mm]")
    ax_time.set(xlabel="push magnitude [N]", ylabel="mean completion time [s] (completed runs)")
    for ax in (ax_err, ax_time):
        ax.grid(alpha=0.3)
    if by_category:
        ax_err.legend(fontsize="small")
    fig.suptitle(f"study {study}")
    return fig


def _resume(study: Study, journal_path: Path) -> tuple[dict[str, dict[str, Any]], tuple[str, ...]]:
    """The journal's usable rows by run id, and a line for each kind of row not used."""
    runs = {r.run_id: r for r in study.runs()}
    points = {r.point for r in runs.values()}
    done: dict[str, dict[str, Any]] = {}
    bad: list[tuple[str | None, str]] = []
    other: set[str] = set()
    for number, row in _journal_lines(journal_path):
        run_id = row.get("run_id") if isinstance(row, dict) else None
        if isinstance(run_id, str) and run_id not in runs:
            point = run_id.rpartition("|")[0]
            if point in points:
                other.add(point)  # this grid point, made from other inputs
            continue  # a run of another study sharing the folder: not ours to judge
        if row is None:
            problem: str | None = "not JSON"
        elif not isinstance(run_id, str):
            problem = "no run_id" if isinstance(row, dict) else f"not a row: {_short(row)}"
        else:
            problem = journal_row_problem(row, runs[run_id])
        if problem is None and isinstance(run_id, str):
            done[run_id] = row
            continue
        bad.append((run_id if isinstance(run_id, str) else None, f"line {number}: {problem}"))
    for r in runs.values():  # a good row of the run, later, stands
        if r.run_id in done:
            other.discard(r.point)
    bad = [(run_id, why) for run_id, why in bad if run_id is None or run_id not in done]
    warnings = []
    if bad:
        more = f"; and {len(bad) - 1} more" if len(bad) > 1 else ""
        warnings.append(
            f"{journal_path}: {len(bad)} journal row{'s' if len(bad) > 1 else ''} not usable, "
            f"{'their runs are' if len(bad) > 1 else 'its run is'} run again "
            f"({bad[0][1]}{more})"
        )
    if other:
        n = len(other)
        warnings.append(
            f"{journal_path.parent}: {n} run{'s' if n > 1 else ''} journalled there "
            f"{'were' if n > 1 else 'was'} made from other inputs (a task file, a robot "
            f"profile, its model or the package changed since): run again"
        )
    return done, tuple(warnings)


def run_study(
    study: Study,
    out: Path,
    executor: Executor,
    *,
    desc: str | None = "sweep",
    on_result: Any = None,
    on_warning: Any = None,
) -> SweepResult:
    """Run the runs of ``study`` not yet journalled in ``out`` on ``executor`` and write
    the table, summary and plot (module docstring). ``on_result(key, row)``, when given,
    is called after each run is journalled; ``on_warning(line)`` as soon as resuming finds
    rows it does not use (before any run; the lines are also in the result). Raises
    :class:`SweepLocked` when another sweep is writing into ``out``."""
    require("pyarrow", "writing results.parquet")  # fail before any run, not after
    out.mkdir(parents=True, exist_ok=True)
    with _locked(out):
        return _run_locked(study, out, executor, desc, on_result, on_warning)


def _run_locked(
    study: Study, out: Path, executor: Executor, desc: str | None, on_result: Any, on_warning: Any
) -> SweepResult:
    journal_path = out / JOURNAL
    done, warnings = _resume(study, journal_path)
    if on_warning is not None:
        for line in warnings:
            on_warning(line)
    runs = study.runs()
    todo = [r for r in runs if r.run_id not in done]
    jobs = [Job(r.index, run_point, study.job_args(r)) for r in todo]
    journal = _Journal(journal_path)

    def record(key: object, row: dict[str, Any]) -> None:
        journal(key, row)
        if on_result is not None:
            on_result(key, row)

    fresh = dict(run_jobs(jobs, executor=executor, desc=desc, on_result=record))
    rows = []
    for run in runs:
        row = dict(fresh[run.index] if run.index in fresh else done[run.run_id])
        row["run"] = run.index  # the position in this study, whatever the journal said
        rows.append({name: row.get(name) for name, _ in COLUMNS})
    name = study.spec.study
    names = study.robot_names
    paths = (
        write_text(out / "results.csv", _csv_text(rows)),
        write_bytes(out / "results.parquet", _parquet_bytes(rows)),
        write_text(out / "summary.md", summary_markdown(name, rows, names)),
        write_figure(out / "summary.png", _summary_figure(name, rows, names)),
    )
    if todo:  # the journal was written too (one row per run now)
        paths = (*paths, journal_path)
    return SweepResult(name, tuple(rows), len(todo), len(runs) - len(todo), paths, warnings)
