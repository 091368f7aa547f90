"""What a falsification found: every simulation, the least robust one, the command line
that reproduces it, and the files ``--out`` writes.

``history`` is the best-so-far robustness: entry ``i`` is the least robustness of the
simulations ``0..i``, so it never rises and its last entry is ``robustness``.

The files (:meth:`FalsificationResult.write`):

* ``runs.csv``: one row in the columns of the ARCH-COMP falsification track (``system``,
  ``property``, ``simulations``, ``time`` [s], ``robustness``, ``falsified`` ``yes`` or
  ``no``, ``input``); ``input`` is the least robust run's input signal, piecewise
  constant, as ARCH-COMP writes one: ``[t fx_L fy_L fz_L fx_R fy_R fz_R; ...]``, each row
  the wrist forces [N] from its time [s] on;
* ``simulations.csv``: every simulation, in order: ``simulation``, ``hand``, ``t0``,
  ``t1``, ``fx``, ``fy``, ``fz``, ``robustness``, ``outcome``, ``first_violation_s``,
  ``wall_s`` (numbers written with ``repr``: they read back bit for bit);

an infinite robustness (a vacuous spec: no sample falls in its window) is an empty cell
in both files, as it is ``null`` in the JSON: no file holds ``inf`` or ``nan``.
* ``falsification.json``: :meth:`FalsificationResult.to_json`, the ``--json`` object.
"""

from __future__ import annotations

import csv
import io
import math
import shlex
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bimanual.falsification.space import PushSpace
from sim.perturbation import Perturbation
from sim.specs import Spec

__all__ = ["ARCH_COLUMNS", "SIMULATION_COLUMNS", "FalsificationResult", "Simulation", "command"]

#: The columns of ``runs.csv`` (ARCH-COMP's falsification track).
ARCH_COLUMNS: tuple[str, ...] = (
    "system",
    "property",
    "simulations",
    "time",
    "robustness",
    "falsified",
    "input",
)
#: The columns of ``simulations.csv``.
SIMULATION_COLUMNS: tuple[str, ...] = (
    "simulation",
    "hand",
    "t0",
    "t1",
    "fx",
    "fy",
    "fz",
    "robustness",
    "outcome",
    "first_violation_s",
    "wall_s",
)


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def push_json(p: Perturbation) -> dict[str, Any]:
    """A push as the ``--json`` object names it."""
    return {"hand": p.hand.value, "t0": p.t0, "t1": p.t1, "force": list(p.force)}


def perturb_text(p: Perturbation) -> str:
    """The push as ``simulate --perturb`` reads it, every number with ``repr``."""
    return ",".join([p.hand.value, *(repr(float(v)) for v in (p.t0, p.t1, *p.force))])


def command(task_file: str, push: Perturbation, formula: str, seed: int, robot: str | None) -> str:
    """The ``bimanual simulate`` command line of one run, shell-quoted."""
    task_file = f"./{task_file}" if task_file.startswith("-") else task_file
    argv = ["bimanual", "simulate", task_file, "--perturb", perturb_text(push)]
    # a formula that starts with "-" would read as an option: glue it to its flag
    argv += [f"--spec={formula}"] if formula.startswith("-") else ["--spec", formula]
    argv += ["--seed", str(seed)]
    if robot is not None:
        argv += ["--robot", robot]
    return shlex.join([*argv, "--json"])


def _cell(value: float) -> str:
    """A robustness as a CSV cell: ``repr`` (reads back bit for bit), empty when infinite."""
    return repr(float(value)) if math.isfinite(value) else ""


@dataclass(frozen=True)
class Simulation:
    """One simulation of the search: its ``index`` (0-based), the ``push``, the spec's
    ``robustness`` on the run (``inf`` when vacuous), the run's ``outcome``, its first
    violation [s] (``None`` when the spec holds) and its wall time [s]."""

    index: int
    push: Perturbation
    robustness: float
    outcome: str
    first_violation_s: float | None
    wall_s: float

    def row(self) -> list[object]:
        """Its ``simulations.csv`` row."""
        p = self.push
        numbers = [repr(float(v)) for v in (p.t0, p.t1, *p.force)]
        when = "" if self.first_violation_s is None else repr(self.first_violation_s)
        rho = _cell(self.robustness)
        return [self.index, p.hand.value, *numbers, rho, self.outcome, when, f"{self.wall_s:.3f}"]


@dataclass(frozen=True)
class FalsificationResult:
    """A search for the least robust run of ``spec`` on ``task`` (the task's name; its
    file ``task_file``) on ``robot``, by ``method`` with ``seed`` and a ``budget`` of
    simulations over the pushes of ``space`` (batches of ``popsize``; CMA-ES's initial step
    ``sigma0`` and its ``start``, the box's centre or the best of a uniform first batch): every
    simulation (``runs``, in order), the wall time ``seconds`` and the ``command`` that
    reproduces the least robust run."""

    task: str
    task_file: str
    spec: Spec
    robot: str
    seed: int
    method: str
    budget: int
    space: PushSpace
    runs: tuple[Simulation, ...]
    seconds: float
    command: str
    popsize: int = 4
    sigma0: float = 0.3
    start: str = "centre"

    @property
    def best(self) -> Simulation:
        """The least robust simulation (the first of equals)."""
        return min(self.runs, key=lambda r: r.robustness)

    @property
    def robustness(self) -> float:
        """The least robustness found."""
        return self.best.robustness

    @property
    def falsified(self) -> bool:
        """Whether a push breaks the spec (robustness below 0)."""
        return self.robustness < 0

    @property
    def perturbation(self) -> Perturbation:
        """The push of the least robust run."""
        return self.best.push

    @property
    def simulations(self) -> int:
        """How many simulations ran."""
        return len(self.runs)

    @property
    def history(self) -> tuple[float, ...]:
        """The best-so-far robustness after each simulation (module docs)."""
        out, best = [], math.inf
        for r in self.runs:
            best = min(best, r.robustness)
            out.append(best)
        return tuple(out)

    def to_json(self) -> dict[str, Any]:
        """What ``bimanual falsify --json`` prints (infinite robustness as ``null``)."""
        best = self.best
        return {
            "falsified": self.falsified,
            "robustness": _finite(self.robustness),
            "simulations": self.simulations,
            "method": self.method,
            "popsize": self.popsize,
            "sigma0": self.sigma0,
            "start": self.start,
            "perturbation": push_json(best.push),
            "command": self.command,
            "history": [_finite(h) for h in self.history],
            "spec": {
                "name": self.spec.name,
                "formula": self.spec.formula,
                "source": self.spec.source,
            },
            "task": self.task,
            "task_file": self.task_file,
            "robot": self.robot,
            "seed": self.seed,
            "budget": self.budget,
            "hands": list(self.space.hands),
            "force_max": self.space.force_max,
            "window": list(self.space.durations),
            # the pushes lay inside [0, this] [s]: the task's duration, or a bounded spec's
            # horizon where it is shorter (the runs stopped just after it)
            "pushed_until_s": self.space.duration,
            "outcome": best.outcome,
            "first_violation_s": best.first_violation_s,
            "seconds": round(self.seconds, 3),
        }

    def arch_row(self) -> list[object]:
        """The ``runs.csv`` row (module docs)."""
        rho = self.robustness
        return [
            self.task,
            self.spec.name,
            self.simulations,
            f"{self.seconds:.3f}",
            _cell(rho),
            "yes" if self.falsified else "no",
            arch_input(self.perturbation),
        ]

    def write(self, folder: str | Path) -> list[Path]:
        """Write ``runs.csv``, ``simulations.csv`` and ``falsification.json`` into
        ``folder`` (created if needed; each file atomically); returns their paths."""
        from spatial_graph.files import output_folder, write_json, write_text

        folder = output_folder(folder)
        return [
            write_text(folder / "runs.csv", _csv(ARCH_COLUMNS, [self.arch_row()])),
            write_text(
                folder / "simulations.csv",
                _csv(SIMULATION_COLUMNS, [r.row() for r in self.runs]),
            ),
            write_json(folder / "falsification.json", self.to_json()),
        ]


def arch_input(p: Perturbation) -> str:
    """The input signal of one push in ARCH-COMP's matrix form (module docs)."""
    zero = [0.0] * 6
    pushed = [*p.force, 0.0, 0.0, 0.0] if p.hand.value == "left" else [0.0, 0.0, 0.0, *p.force]
    rows = ([] if p.t0 == 0 else [[0.0, *zero]]) + [[p.t0, *pushed], [p.t1, *zero]]
    return "[" + "; ".join(" ".join(repr(float(v)) for v in row) for row in rows) + "]"


def _csv(header: tuple[str, ...], rows: list[list[object]]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return buf.getvalue()
