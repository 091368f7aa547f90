"""Writing run outputs atomically: JSON, CSV traces and matplotlib figures.

Every file goes through :func:`petrinet_bim.pnml.write_atomic` (temporary file and rename),
so an interrupted run never leaves a half-written output behind.

Examples
--------
>>> import tempfile
>>> out = Path(tempfile.mkdtemp())
>>> path = write_csv(out / "t.csv", ["t", "x"], np.array([[0.0, 1.5], [0.001, 2.0]]))
>>> path.read_text().splitlines()
['t,x', '0,1.5', '0.001,2']
>>> sorted(p.name for p in out.iterdir())  # no temporary files left behind
['t.csv']
"""

from __future__ import annotations

import io
import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from petrinet_bim.pnml import write_atomic

__all__ = ["write_json", "write_csv", "write_figure", "write_text"]


def write_text(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically; returns ``path``."""
    write_atomic(path, text)
    return path


def write_json(path: Path, data: object) -> Path:
    """Write ``data`` as indented JSON."""
    return write_text(path, json.dumps(data, indent=2) + "\n")


def write_csv(path: Path, header: Sequence[str], rows: np.ndarray, fmt: str = "%.6g") -> Path:
    """Write a numeric table with a header line."""
    buf = io.StringIO()
    np.savetxt(buf, rows, delimiter=",", header=",".join(header), comments="", fmt=fmt)
    return write_text(path, buf.getvalue())


def write_figure(path: Path, fig: Figure, dpi: int = 110) -> Path:
    """Render ``fig`` to PNG in memory, then write it atomically."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    write_atomic(path, buf.getvalue())
    return path
