"""``bimanual falsify``: usage errors before any run, and (slow) a search whose printed
command reproduces the least robust run bit for bit, its files, and ``--spec NAME``."""

from __future__ import annotations

import csv
import json
import shlex
from pathlib import Path

import pytest

from bimanual.cli import main
from bimanual.falsification.result import ARCH_COLUMNS, SIMULATION_COLUMNS
from sim.specs import category_specs
from spatial_graph.loader import load_task

ROOT = Path(__file__).resolve().parents[1]
UNI_R = str(ROOT / "spatial_graph" / "tasks" / "uni-r.yaml")
EDGE = "always(e_a_R < 0.02)"


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's usage errors
        code = int(exc.code or 0)
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--force-max", "0"], "--force-max: expected a finite number > 0"),
        (["--force-max", "-5"], "--force-max: expected a finite number > 0"),
        (["--window-min", "3", "--window-max", "1"], "--window-min must not be more than"),
        (["--window-min", "3"], "--window-min must not be more than"),
        (["--budget", "0"], "--budget: expected a positive integer"),
        (["--hands", "both"], "--hands: expected left, right or left,right"),
        (["--method", "grid"], "invalid choice: 'grid'"),
        (["--seed", "-1"], "--seed: must be an integer in [0, 2^63)"),
        (["--jobs", "2", "--scheduler", "tcp://localhost:1"], "give --jobs or --scheduler"),
        (["--popsize", "1"], "the population size is an integer in [2, 256], got 1"),
        (["--popsize", "0"], "--popsize: expected a positive integer"),
        (["--sigma0", "0"], "--sigma0: expected a finite number > 0"),
        (["--sigma0", "2"], "the step size sigma0 is a number in (0, 1]"),
        (["--start", "middle"], "invalid choice: 'middle'"),
    ],
)
def test_bad_options_are_usage_errors(extra, message, capsys) -> None:
    code, out, err = _run(["falsify", UNI_R, "--spec", EDGE, *extra], capsys)
    assert code == 2 and message in err and out == ""


def test_a_bad_formula_shows_the_column(capsys) -> None:
    code, _, err = _run(["falsify", UNI_R, "--spec", "always(e_a_R < )"], capsys)
    assert code == 2 and "at column 16" in err and "^" in err


def test_an_unknown_spec_name_lists_the_names(capsys) -> None:
    code, _, err = _run(["falsify", UNI_R, "--spec", "no such spec"], capsys)
    name = category_specs(load_task(UNI_R))[0].name
    assert code == 2 and "neither the name of a spec of the task" in err and repr(name) in err


def test_an_unreadable_or_invalid_task(tmp_path, capsys) -> None:
    assert _run(["falsify", str(tmp_path / "missing.yaml"), "--spec", EDGE], capsys)[0] == 2
    bad = tmp_path / "bad.yaml"
    bad.write_text(Path(UNI_R).read_text().replace("category: uni_r", "category: sym"))
    code, _, err = _run(["falsify", str(bad), "--spec", EDGE], capsys)
    assert code == 1 and err


def test_the_spec_is_required(capsys) -> None:
    code, _, err = _run(["falsify", UNI_R], capsys)
    assert code == 2 and "--spec" in err


def _specs_of(command: str, capsys) -> dict[str, float]:
    argv = shlex.split(command)
    assert argv[:2] == ["bimanual", "simulate"]
    _, out, _ = _run(argv[1:], capsys)
    return {s["name"]: s["robustness"] for s in json.loads(out)["specs"]}


@pytest.mark.slow
def test_a_falsified_spec_its_files_and_the_command_that_reproduces_it(tmp_path, capsys) -> None:
    out = tmp_path / "out"
    argv = ["falsify", UNI_R, "--spec", EDGE, "--budget", "8", "--jobs", "1", "--popsize", "8"]
    code, stdout, _ = _run([*argv, "--out", str(out), "--json"], capsys)
    data = json.loads(stdout)
    assert code == 1 and data["falsified"] is True and data["simulations"] == 8
    assert data["popsize"] == 8 and data["sigma0"] == 0.3 and data["start"] == "centre"
    assert data["robustness"] < 0 and data["history"][-1] == data["robustness"]
    assert set(data) >= {"perturbation", "command", "method", "spec", "seed", "robot"}
    assert " --seed 0 " in data["command"] and " --robot talos " in data["command"]
    # the printed command gives the same robustness, bit for bit
    assert _specs_of(data["command"], capsys)[EDGE] == data["robustness"]
    [row] = list(csv.DictReader((out / "runs.csv").open()))
    assert tuple(row) == ARCH_COLUMNS and row["falsified"] == "yes" and row["simulations"] == "8"
    sims = list(csv.DictReader((out / "simulations.csv").open()))
    assert tuple(sims[0]) == SIMULATION_COLUMNS and len(sims) == 8
    assert min(float(s["robustness"]) for s in sims) == data["robustness"]
    assert json.loads((out / "falsification.json").read_text())["command"] == data["command"]


@pytest.mark.slow
def test_a_spec_that_holds_named_by_its_name(capsys) -> None:
    name = category_specs(load_task(UNI_R))[0].name
    argv = ["falsify", UNI_R, "--spec", name, "--budget", "2", "--method", "random"]
    code, stdout, _ = _run([*argv, "--force-max", "5", "--hands", "left", "--jobs", "1"], capsys)
    assert code == 0
    assert (
        "not falsified after 2 simulations" in stdout and "reproduce: bimanual simulate" in stdout
    )
    command = stdout.split("reproduce: ", 1)[1].strip()
    assert "--perturb left," in command
    specs = _specs_of(command, capsys)
    assert specs[name] >= 0


@pytest.mark.slow
def test_a_bounded_spec_stops_the_runs_after_its_horizon_and_still_reproduces(capsys) -> None:
    import bimanual

    spec = "always[0:1.5](e_a_R < 0.02)"
    r = bimanual.falsify(UNI_R, spec, budget=4, method="random", seed=1, progress=None)
    assert r.space.duration == r.to_json()["pushed_until_s"] == 1.5  # inside the horizon
    assert all(s.push.t1 <= 1.5 for s in r.runs)
    assert {s.outcome for s in r.runs} == {"horizon"}  # each run stopped just after it
    best = min(r.runs, key=lambda s: s.robustness)
    # the whole run of the printed command gives the same robustness, bit for bit
    assert _specs_of(r.command, capsys)[spec] == best.robustness


@pytest.mark.slow
def test_start_sample_runs_random_searchs_first_batch(capsys) -> None:
    """``--start sample``: CMA-ES's first batch is the first batch of ``--method random``."""
    argv = ["falsify", UNI_R, "--spec", "always(e_a_R < 0.5)", "--budget", "4", "--jobs", "1"]
    pushes = []
    for extra in (["--start", "sample"], ["--method", "random"]):
        code, stdout, _ = _run([*argv, *extra, "--json"], capsys)
        data = json.loads(stdout)
        assert code == 0 and data["simulations"] == 4
        pushes.append(data["perturbation"])
    assert data["start"] == "centre"  # the random method reports the default
    assert pushes[0] == pushes[1]
