"""The tutorial notebooks execute without error (they run in the suite, so they
never rot).

Each notebook runs headless (``MPLBACKEND=Agg``) in a fresh temporary working directory
holding a copy of ``notebooks/data``, as Jupyter would run it from ``notebooks/``. The kernel
is this interpreter (``sys.executable``), described by a kernel spec written into the test's
temporary directory, so the tests depend neither on a machine-wide ``python3`` kernel nor on
``PATH``. One test per notebook, so ``pytest -n auto`` runs them in parallel.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")
from jupyter_client.kernelspec import KernelSpecManager  # noqa: E402
from jupyter_client.manager import KernelManager  # noqa: E402

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
NAMES = sorted(p.name for p in NOTEBOOKS.glob("[0-9][0-9]_*.ipynb"))
CELL_TIMEOUT_S = 300
KERNEL = "bimanual-test"


def _kernel_manager(root: Path) -> KernelManager:
    """A kernel manager that starts ``sys.executable -m ipykernel_launcher``."""
    spec = root / "kernels" / KERNEL
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(
        json.dumps(
            {
                "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
                "display_name": f"Python ({sys.executable})",
                "language": "python",
            }
        ),
        encoding="utf-8",
    )
    specs = KernelSpecManager(kernel_dirs=[str(root / "kernels")], ensure_native_kernel=False)
    return KernelManager(kernel_name=KERNEL, kernel_spec_manager=specs)


def execute_notebook(path: Path, workdir: Path) -> object:
    """Execute the notebook at ``path`` with ``workdir`` as working directory; returns it.

    Raises ``nbclient.exceptions.CellExecutionError`` naming the failing cell.
    """
    nb = nbformat.read(path, as_version=4)
    data = path.parent / "data"
    if data.is_dir():
        shutil.copytree(data, workdir / "data")
    client = nbclient.NotebookClient(
        nb,
        km=_kernel_manager(workdir / ".jupyter-test"),
        timeout=CELL_TIMEOUT_S,
        resources={"metadata": {"path": str(workdir)}},
        allow_errors=False,
    )
    env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONHASHSEED": "0"}
    env.pop("DISPLAY", None)
    client.execute(env=env)
    return nb


def test_the_notebooks_are_numbered_in_order() -> None:
    assert [n[:2] for n in NAMES] == ["01", "02", "03", "04", "05", "06"]


@pytest.mark.parametrize("name", NAMES)
def test_notebook_is_committed_without_outputs(name: str) -> None:
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, f"{name} has no code cells"
    assert all(c.outputs == [] and c.execution_count is None for c in code), (
        f"{name} was committed with outputs; clear them before committing"
    )


@pytest.mark.slow  # runs every cell, simulations included
@pytest.mark.parametrize("name", NAMES)
def test_notebook_executes(name: str, tmp_path: Path) -> None:
    nb = execute_notebook(NOTEBOOKS / name, tmp_path)
    errors = [
        o
        for c in nb.cells  # type: ignore[attr-defined]
        if c.cell_type == "code"
        for o in c.outputs
        if o.output_type == "error"
    ]
    assert errors == []
    ran = [c for c in nb.cells if c.cell_type == "code"]  # type: ignore[attr-defined]
    assert all(c.execution_count is not None for c in ran)
