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
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bimanual.experiments.extras import require
from bimanual.experiments.parallel import Executor, Job, run_jobs
from bimanual.experiments.study import COLUMNS, Study, run_point
from spatial_graph.files import write_bytes, write_figure, write_text

__all__ = [
    "JOURNAL",
    "SweepResult",
    "read_csv_table",
    "read_journal",
    "read_parquet_table",
    "run_study",
    "summary_markdown",
]

JOURNAL = "runs.jsonl"
_TYPES = dict(COLUMNS)


@dataclass(frozen=True)
class SweepResult:
    """A finished study: its ``rows`` in order, how many runs were ``executed`` now and
    ``skipped`` (already in the journal), and the files written."""

    study: str
    rows: tuple[dict[str, Any], ...]
    executed: int
    skipped: int
    paths: tuple[Path, ...]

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


def _groups(rows: Sequence[dict[str, Any]]) -> dict[tuple[str, float], list[dict[str, Any]]]:
    groups: dict[tuple[str, float], list[dict[str, Any]]] = {}
    for row in rows:
        category = row["category"] or f"({row['task']})"
        groups.setdefault((category, row["force_N"]), []).append(row)
    return dict(sorted(groups.items()))


def _fmt(value: float | None, digits: int = 1) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def summary_markdown(study: str, rows: Sequence[dict[str, Any]]) -> str:
    """The ``summary.md`` text: outcomes, mean maximum error and mean completion time per
    category and push magnitude."""
    outcomes = ("completed", "stalled", "diverged", "dropped", "failed")
    lines = [
        f"# Study {study}",
        "",
        f"{len(rows)} runs: "
        + ", ".join(f"{sum(r['outcome'] == o for r in rows)} {o}" for o in outcomes)
        + ".",
        "",
        "| category | push [N] | runs | completed | stalled | diverged | failed "
        "| mean max error [mm] | mean completion [s] |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for (category, force), group in _groups(rows).items():
        counts = [sum(r["outcome"] == o for r in group) for o in outcomes]
        lines.append(
            f"| {category} | {force:g} | {len(group)} | "
            + " | ".join(str(c) for c in counts)
            + f" | {_fmt(_mean([r['max_error_mm'] for r in group]))}"
            + f" | {_fmt(_mean([r['completion_time_s'] for r in group]), 2)} |"
        )
    failed = [r for r in rows if r["outcome"] == "failed"]
    if failed:
        lines += ["", "## Failed runs", ""]
        lines += [f"- run {r['run']} ({r['run_id']}): {r['error']}" for r in failed[:50]]
    return "\n".join(lines) + "\n"


def _summary_figure(study: str, rows: Sequence[dict[str, Any]]) -> Any:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 4))
    ax_err, ax_time = fig.subplots(1, 2)
    by_category: dict[str, list[tuple[float, float | None, float | None]]] = {}
    for (category, force), group in _groups(rows).items():
        by_category.setdefault(category, []).append(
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


def run_study(
    study: Study,
    out: Path,
    executor: Executor,
    *,
    desc: str | None = "sweep",
    on_result: Any = None,
) -> SweepResult:
    """Run the runs of ``study`` not yet journalled in ``out`` on ``executor`` and write
    the table, summary and plot (module docstring). ``on_result(key, row)``, when given,
    is called after each run is journalled."""
    require("pyarrow", "writing results.parquet")  # fail before any run, not after
    out.mkdir(parents=True, exist_ok=True)
    journal_path = out / JOURNAL
    done = read_journal(journal_path)
    runs = study.runs()
    todo = [r for r in runs if r.run_id not in done]
    jobs = [
        Job(r.index, run_point, (r, study.task_files[r.task], study.robot_files[r.robot]))
        for r in todo
    ]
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
    paths = (
        write_text(out / "results.csv", _csv_text(rows)),
        write_bytes(out / "results.parquet", _parquet_bytes(rows)),
        write_text(out / "summary.md", summary_markdown(name, rows)),
        write_figure(out / "summary.png", _summary_figure(name, rows)),
    )
    return SweepResult(name, tuple(rows), len(todo), len(runs) - len(todo), paths)
