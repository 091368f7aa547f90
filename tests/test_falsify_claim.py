"""bimanual.experiments.falsify_claim: the least push that breaks a task's relative spec."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bimanual.cli import main
from bimanual.experiments import falsify_claim as fc
from bimanual.experiments.objects import validated_strategy_task
from petrinet_bim.validation import validate_task
from sim.runner import simulate
from sim.stl import parse_spec
from spatial_graph.bundled import load_bundled
from spatial_graph.errors import ConfigurationError


def test_the_relative_spec_names_every_coupled_segment_with_its_threshold() -> None:
    for name in fc.TASKS:
        task = load_bundled(name)
        spec = fc.relative_spec(task)
        parse_spec(spec.formula)
        coupled = [
            k
            for k, s in enumerate(task.segments, 1)
            if s.category.value in ("sym", "asym_l_dom", "asym_r_dom")
        ]
        for k in coupled:
            assert f"abs(segment_L - {k}) < 0.5" in spec.formula
        assert "push_" not in spec.formula  # pushed or not
    with pytest.raises(ConfigurationError, match="no tightly coupled"):
        fc.relative_spec(load_bundled("uni-r"))


@given(st.floats(0, 1), st.floats(0, 1))
def test_directions_are_unit_vectors(u: float, v: float) -> None:
    assert math.isclose(float(np.linalg.norm(fc.direction([u, v]))), 1.0, rel_tol=1e-9)


def test_the_config_refuses_bad_settings() -> None:
    with pytest.raises(ConfigurationError):
        fc.FalsifyClaimConfig(tasks=("no-such-task",))
    with pytest.raises(ConfigurationError):
        fc.FalsifyClaimConfig(strategies=("C",))
    with pytest.raises(ConfigurationError):
        fc.FalsifyClaimConfig(force_max=-1.0)
    with pytest.raises(ConfigurationError):
        fc.FalsifyClaimConfig(budget=0)


def test_budget_is_for_falsify_only(capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["experiment", "table5", "--budget", "3"]) == 2
    assert "--budget is for falsify only" in capsys.readouterr().err


@pytest.mark.slow
def test_a_cell_finds_the_force_at_which_a_push_breaks_the_spec() -> None:
    cfg = fc.FalsifyClaimConfig(tasks=("sym-leader-switch",), strategies=("A",), budget=8, steps=2)
    row = fc.run_cell("sym-leader-switch", "A", "right", cfg, None)
    # independent arms: a push of at most 300 N breaks the relative pose
    assert row.least_force_n is not None and 0 < row.least_force_n <= row.force_max_n
    assert row.simulations == 8 + 2 and row.validation == "valid"
    assert row.push is not None and row.push.hand.value == "right" and row.hand == "right"
    assert math.isclose(float(np.linalg.norm(row.push.force)), row.least_force_n, rel_tol=1e-9)
    # the reported push does break it: rerun it
    task = load_bundled("sym-leader-switch")
    validated, _ = validated_strategy_task(task, "A")
    run = simulate(validated, [row.push], specs=[fc.relative_spec(task)], category_specs=False)
    assert not run.specs[-1].satisfied
    result = fc.FalsifyClaimResult(cfg, (row,))
    data = fc.to_json(result)
    assert data["rows"][0]["least_force_N"] == round(row.least_force_n, 2)
    assert "sym-leader-switch" in fc.markdown_table(result)
    assert fc.least({"right": row}) == row.least_force_n
    assert validate_task(task)  # the original stays valid
