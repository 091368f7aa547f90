"""Specs of runs (sim.specs): the category specs, the task file's specs, their checks."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from bimanual import simulate, validate
from bimanual.cli import main
from sim.columns import TRACE_COLUMNS
from sim.perturbation import Perturbation
from sim.specs import (
    Spec,
    SpecVerdict,
    category_specs,
    check_spec,
    parse_specs,
    signal_names,
    task_specs,
    violated,
)
from sim.stl import SpecError
from spatial_graph.bundled import bundled_task_names, bundled_task_path, load_bundled
from spatial_graph.errors import ConfigurationError, ErrorCode
from spatial_graph.model import TaskSpec, Thresholds

SLS = bundled_task_path("sym-leader-switch")


def _names(task_name: str) -> list[str]:
    return [s.name for s in category_specs(load_bundled(task_name))]


def test_every_category_spec_of_every_bundled_task_parses_against_its_signals() -> None:
    for name in bundled_task_names():
        task = load_bundled(name)
        specs = category_specs(task)
        assert specs, name
        parse_specs(specs, task)  # raises on a formula that names a missing column
        assert all(s.source == "category" for s in specs)
        assert len({s.name for s in specs}) == len(specs), name


def test_the_specs_follow_the_categories() -> None:
    sym = _names("sym-leader-switch")
    assert any("relative pose within 30 mm" in n for n in sym)
    assert any("one hand paused, both paused" in n for n in sym)
    asym = category_specs(load_bundled("asym-l-dom"))
    follower = [s for s in asym if "pauses its leader" in s.name]
    # asym_l_dom: the left hand dominates and follows the right, which leads
    assert len(follower) == 1 and follower[0].hand is not None
    assert follower[0].hand.value == "left"
    assert "abs(mode_L - 2) < 0.5) implies (abs(mode_R - 2) < 0.5" in follower[0].formula
    uni = category_specs(load_bundled("uni-r"))
    assert [s.hand.value for s in uni if s.hand is not None] == ["right"]
    assert all("goal" in s.name for s in uni)
    objects = _names("roll-dough-objects")
    assert "object 'rolling-pin': internal force below 40 N" in objects
    assert any("right hand holds 'rolling-pin'" in n for n in objects)


def test_thresholds_come_from_the_segment() -> None:
    task = load_bundled("sym-leader-switch")
    seg = replace(task.segments[0], thresholds=Thresholds(pause=0.012, resume=0.004))
    specs = category_specs(replace(task, segments=(seg,)))
    rel = next(s for s in specs if "relative pose" in s.name)
    assert "within 12 mm" in rel.name and rel.formula.endswith("implies e_rel < 0.012)")


def test_object_columns_have_identifier_aliases() -> None:
    names = signal_names(load_bundled("roll-dough-objects"))
    assert "rolling-pin_f_int" in names and "rolling_pin_f_int" in names
    assert set(TRACE_COLUMNS) <= set(names)
    assert "rolling-pin_f_int" not in signal_names(load_bundled("uni-r"))


def test_check_spec_follows_the_definition() -> None:
    t = np.arange(6) * 0.001
    e = np.array([0.0, 0.001, 0.0025, 0.003, 0.001, 0.0])
    v = check_spec(Spec("tight", "always[0.001:0.004](e_rel < 0.002)"), t, {"t": t, "e_rel": e})
    assert not v.satisfied and v.robustness == pytest.approx(0.002 - 0.003)
    assert v.first_violation_s == pytest.approx(0.002)
    held = check_spec(Spec("loose", "always(e_rel < 0.01)"), t, {"t": t, "e_rel": e})
    assert held.satisfied and held.first_violation_s is None
    assert held.to_json()["robustness"] == pytest.approx(0.007)
    assert violated((v, held)) == ("tight",)


def test_a_vacuous_spec_has_null_robustness_in_json() -> None:
    t = np.arange(3) * 0.001
    v = check_spec(Spec("late", "always[5:6](e_rel < 0.002)"), t, {"t": t, "e_rel": np.ones(3)})
    assert v.satisfied and math.isinf(v.robustness)
    assert v.to_json()["robustness"] is None
    json.dumps(v.to_json(), allow_nan=False)


def test_spec_values_refuse_bad_input() -> None:
    with pytest.raises(ConfigurationError):
        Spec("x", "always(e_rel < 1)", "somewhere")
    with pytest.raises(ConfigurationError):
        Spec("x", "  ")
    task = load_bundled("uni-r")
    with pytest.raises(SpecError, match=r"spec 'typo'.*e_rel"):
        parse_specs((Spec("typo", "always(e_rell < 0.002)"),), task)


def test_task_specs_come_from_the_file_in_order() -> None:
    task = replace(
        load_bundled("uni-r"),
        specs=(TaskSpec("a", "always(e_a_R < 0.05)"), TaskSpec("b", "eventually(phi_R > 0.5)")),
    )
    specs = task_specs(task)
    assert [(s.name, s.source) for s in specs] == [("a", "task"), ("b", "task")]


def test_validate_reports_a_spec_that_does_not_parse(tmp_path: Path) -> None:
    text = bundled_task_path("uni-r").read_text(encoding="utf-8")
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        text
        + "specs:\n  - {name: tight, formula: 'always(e_rell < 0.002)'}\n"
        + "  - {name: tight, formula: 'always(e_rel < 0.002)'}\n",
        encoding="utf-8",
    )
    v = validate(bad)
    assert not v.valid
    codes = [p.code for p in v.problems]
    assert codes == [ErrorCode.SPEC, ErrorCode.SPEC]
    assert "did you mean" in v.problems[0].message or "e_rel" in v.problems[0].message
    assert "^" in v.problems[0].message  # the caret under the column
    assert "used twice" in v.problems[1].message
    good = tmp_path / "good.yaml"
    good.write_text(text + "specs:\n  - {name: tight, formula: 'always(e_rel < 0.5)'}\n")
    assert validate(good).valid


def test_a_spec_that_does_not_parse_is_refused_before_the_run(capsys) -> None:  # type: ignore[no-untyped-def]
    code = main(["simulate", str(bundled_task_path("uni-r")), "--spec", "always(e_rel <)"])
    err = capsys.readouterr().err
    assert code == 2 and "--spec" in err and "^" in err
    with pytest.raises(SpecError):
        simulate(bundled_task_path("uni-r"), specs=["always(nothing < 1)"])


def test_push_signal_is_the_applied_force() -> None:
    from sim.runner import SimResult

    t = np.arange(10) * 0.5
    push = (Perturbation("left", 1.0, 2.0, (3.0, 4.0, 0.0)),)
    fake = SimResult.__new__(SimResult)
    object.__setattr__(fake, "t", t)
    object.__setattr__(fake, "perturbations", push)
    np.testing.assert_allclose(fake.push[:, 0], [0, 0, 5, 5, 0, 0, 0, 0, 0, 0])
    assert not fake.push[:, 1].any()


@pytest.mark.slow
def test_done_when_the_cli_robustness_is_the_definition_on_trace_csv(
    tmp_path: Path, capsys
) -> None:  # type: ignore[no-untyped-def]
    spec = "always[1.5:3.5](e_rel < 0.002)"
    code = main(
        [
            "simulate",
            str(SLS),
            "--perturb",
            "left,1.5,3.5,0,0,-100",
            "--spec",
            spec,
            "--json",
            "--out",
            str(tmp_path),
        ]
    )
    summary = json.loads(capsys.readouterr().out)
    assert summary["outcome"] == "completed"
    assert code == 1  # completed, but the spec is violated
    verdicts = {v["name"]: v for v in summary["specs"]}
    mine = verdicts[spec]
    assert mine["source"] == "cli" and mine["satisfied"] is False
    # by the definition, from the written trace: min over 1.5 <= t <= 3.5 of 0.002 - e_rel
    with (tmp_path / "trace.csv").open() as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(r["t"]) for r in rows])
    e_rel = np.array([float(r["e_rel"]) for r in rows])
    window = (t >= 1.5 - 5e-4) & (t <= 3.5 + 5e-4)
    # trace.csv holds 6 significant digits (%.6g); the monitor reads the run's own values
    assert mine["robustness"] == pytest.approx(float(np.min(0.002 - e_rel[window])), rel=1e-5)
    first = t[window][np.argmax(0.002 - e_rel[window] < 0)]
    assert mine["first_violation_s"] == pytest.approx(first, abs=1e-9)
    # the category specs of the sym segment hold under the push
    assert all(v["satisfied"] for v in summary["specs"] if v["source"] == "category")
    assert (tmp_path / "errors.png").stat().st_size > 0


@pytest.mark.slow
def test_python_specs_equal_the_cli_and_exit_follows_them(capsys) -> None:  # type: ignore[no-untyped-def]
    run = simulate(SLS, [Perturbation("left", 1.5, 3.5, (0, 0, -100))], specs=["always(e_rel < 1)"])
    assert run.specs_satisfied and isinstance(run.specs[-1], SpecVerdict)
    code = main(
        [
            "simulate",
            str(SLS),
            "--perturb",
            "left,1.5,3.5,0,0,-100",
            "--spec",
            "always(e_rel < 1)",
            "--json",
        ]
    )
    assert code == 0
    assert json.loads(capsys.readouterr().out)["specs"] == run.to_json()["specs"]
    bare = simulate(SLS, category_specs=False)
    assert bare.specs == ()
