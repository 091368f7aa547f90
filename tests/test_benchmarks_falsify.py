"""Smoke test of ``benchmarks.falsify`` on a tiny budget: the documented JSON shape, and
``simulations`` is the 1-based index of the first violating simulation (not the batch)."""

from __future__ import annotations

import json

import pytest

from benchmarks import falsify as bench

pytestmark = pytest.mark.slow


def test_tiny_run_prints_rows_and_ratios(capsys) -> None:  # noqa: ANN001 (pytest fixture)
    argv = ["--json", "--tasks", "uni-r", "--seeds", "1", "--budget", "2", "--jobs", "1"]
    assert bench.main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    rows = out["rows"]
    assert [(r["task"], r["method"], r["seed"]) for r in rows] == [
        ("uni-r", "cmaes", 0),
        ("uni-r", "random", 0),
    ]
    for r in rows:
        assert set(r) >= {"task", "spec", "method", "seed", "simulations", "falsified"}
        assert r["spec"] == bench.ROWS[0].spec
        assert isinstance(r["falsified"], bool)
        assert 1 <= r["simulations"] <= 2 and r["evaluated"] <= 2
        if not r["falsified"]:
            assert r["simulations"] == 2  # the budget
    assert set(out["ratios"]) == {"uni-r"}
    assert out["ratio"] == out["ratios"]["uni-r"]
    assert out["budget"] == 2 and out["seeds"] == 1
    (task,) = out["tasks"]
    assert task["median_cmaes"] == rows[0]["simulations"]
    assert task["median_random"] == rows[1]["simulations"]
    assert isinstance(out["goal_met"], bool)


def test_simulations_is_the_first_violation_not_the_batch() -> None:
    # 30 mm on uni-r breaks under a push of about 75 N or more on the right wrist; the
    # first batch of random seed 2 pushes the left wrist six times, then the right
    row = bench.Row("uni-r", "always(e_a_R < 0.03)")
    found = bench.search_row(row, "random", 2, 8, jobs=1)
    got = bench.row_of(row, found)
    rho = [r.robustness for r in found.runs]
    assert [r.index for r in found.runs] == list(range(8))
    assert got["falsified"] and got["evaluated"] == len(rho) == 8
    first = next(i for i, v in enumerate(rho) if v < 0)
    assert first > 0  # the index is not trivially the first of the batch
    assert got["simulations"] == first + 1 == bench.first_violation(found)
    assert got["robustness"] == min(rho)
    assert (got["method"], got["seed"]) == ("random", 2)
