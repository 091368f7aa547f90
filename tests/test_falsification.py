"""bimanual.falsify: the push box, the search loop (on a stand-in objective), spec names,
the refusals, the result's files, and (slow) real searches: jobs do not change the result."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import bimanual
from bimanual.falsification import FalsificationResult, PushSpace, Simulation, resolve_spec
from bimanual.falsification.result import ARCH_COLUMNS, SIMULATION_COLUMNS, arch_input
from bimanual.falsification.search import BATCH, search
from sim.perturbation import Perturbation, parse_perturbation
from sim.specs import Spec, category_specs
from sim.stl import SpecError
from spatial_graph.errors import ConfigurationError
from spatial_graph.loader import load_task

ROOT = Path(__file__).resolve().parents[1]
UNI_R = str(ROOT / "spatial_graph" / "tasks" / "uni-r.yaml")
EDGE = "always(e_a_R < 0.02)"  # a push of 100 N on the right wrist breaks it

unit = st.floats(0.0, 1.0)


@settings(max_examples=200, deadline=None)
@given(
    x=st.lists(unit, min_size=6, max_size=6),
    duration=st.floats(0.05, 30.0),
    force_max=st.floats(0.1, 500.0),
    lo=st.floats(0.01, 3.0),
    extra=st.floats(0.0, 3.0),
)
def test_every_push_lies_in_the_box(x, duration, force_max, lo, extra) -> None:
    space = PushSpace(duration, force_max, ("left", "right"), (lo, lo + extra))
    p = space.push(x)
    d_lo, d_hi = space.durations
    assert 0.0 <= p.t0 < p.t1 <= duration * (1 + 1e-12)
    assert d_lo * (1 - 1e-9) <= p.t1 - p.t0 <= d_hi * (1 + 1e-9)
    assert d_hi <= min(lo + extra, duration)
    assert math.hypot(*p.force) <= force_max * (1 + 1e-12)
    assert p.hand.value == ("left" if x[0] < 0.5 else "right")
    # the command line reads it back bit for bit
    text = ",".join([p.hand.value, *(repr(v) for v in (p.t0, p.t1, *p.force))])
    assert parse_perturbation(text) == p


def test_the_box_reaches_both_hands_the_whole_ball_and_the_whole_task() -> None:
    space = PushSpace(4.0, 100.0)
    assert space.dim == 6 and PushSpace(4.0, 100.0, ("right",)).dim == 5
    assert {space.push([h, 0.5, 0.5, 1, 0.5, 0.5]).hand.value for h in (0.0, 1.0)} == {
        "left",
        "right",
    }
    assert space.push([0, 0, 0, 0.5, 0.5, 0.5]).force == (0.0, 0.0, 0.0)
    corner = space.push([0, 0, 0, 1, 1, 1]).force
    assert math.isclose(math.hypot(*corner), 100.0)
    first, last = space.push([0, 0, 0, 1, 1, 1]), space.push([0, 1, 1, 1, 1, 1])
    assert (first.t0, first.t1) == (0.0, 0.2) and (last.t0, last.t1) == (2.0, 4.0)
    assert PushSpace(1.0, 10.0, window=(0.5, 2.0)).durations == (0.5, 1.0)
    assert PushSpace(0.1, 10.0).durations == (0.1, 0.1)
    only = PushSpace(4.0, 100.0, ("left",))
    assert all(only.push(list(x)).hand.value == "left" for x in np.eye(5))


@pytest.mark.parametrize(
    "kwargs",
    [
        {"force_max": 0.0},
        {"force_max": -1.0},
        {"force_max": math.inf},
        {"window": (2.0, 1.0)},
        {"window": (0.0, 1.0)},
        {"hands": ()},
        {"hands": ("both",)},
    ],
)
def test_a_bad_box_is_refused(kwargs) -> None:
    args = {"duration": 4.0, "force_max": 100.0, **kwargs}
    with pytest.raises(ConfigurationError):
        PushSpace(**args)


def _bowl(points):
    """A stand-in objective: negative near (0.8, 0.2, ...)."""
    target = np.array([0.8, 0.2, 0.6, 0.4, 0.7, 0.3])[: len(points[0])]
    return [float(np.sum((p - target) ** 2)) - 0.01 for p in points]


@pytest.mark.parametrize("method", ["cmaes", "random"])
def test_search_is_deterministic_and_keeps_its_budget(method) -> None:
    first = search(lambda xs: [1.0] * len(xs), 6, budget=21, method=method, seed=4)
    np.random.seed(123)  # the global state does not matter
    again = search(lambda xs: [1.0] * len(xs), 6, budget=21, method=method, seed=4)
    assert len(first) == 21
    assert all((a == b).all() for (a, _), (b, _) in zip(first, again, strict=True))
    assert all(((0 <= x) & (x <= 1)).all() for x, _ in first)
    other = search(lambda xs: [1.0] * len(xs), 6, budget=21, method=method, seed=5)
    assert not (first[0][0] == other[0][0]).all()


def test_search_stops_after_the_batch_that_falsifies() -> None:
    calls: list[int] = []

    def objective(points):
        calls.append(len(points))
        return [-1.0 if len(calls) == 2 and i == 3 else 1.0 for i in range(len(points))]

    found = search(objective, 5, budget=100, method="random", seed=0)
    assert calls == [BATCH, BATCH] and len(found) == 2 * BATCH
    assert min(v for _, v in found) == -1.0


def test_cmaes_finds_the_stand_in_minimum_faster_than_random() -> None:
    cma = search(_bowl, 6, budget=400, method="cmaes", seed=0)
    assert min(v for _, v in cma) < 0 and len(cma) < 400
    assert len(search(_bowl, 6, budget=400, method="random", seed=0)) == 400


@pytest.mark.parametrize(
    "kwargs", [{"budget": 0}, {"budget": 2.5}, {"method": "grid"}, {"seed": -1}]
)
def test_search_refuses_bad_options(kwargs) -> None:
    with pytest.raises(ConfigurationError):
        search(_bowl, 6, **{"budget": 8, **kwargs})


@pytest.fixture(scope="module")
def task_with_specs(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("falsify") / "uni-r-specs.yaml"
    path.write_text(
        Path(UNI_R).read_text()
        + "specs:\n  - name: right hand close\n    formula: always(e_a_R < 0.05)\n"
    )
    return path


def test_spec_names_resolve_to_the_task_and_category_specs(task_with_specs) -> None:
    task = load_task(task_with_specs)
    mine = resolve_spec("right hand close", task)
    assert (mine.formula, mine.source) == ("always(e_a_R < 0.05)", "task")
    name = category_specs(task)[0].name
    assert resolve_spec(name, task).source == "category"
    formula = resolve_spec(f" {EDGE} ", task)
    assert (formula.name, formula.source) == (EDGE, "cli")
    assert resolve_spec(Spec("x", EDGE), task).name == "x"


def test_an_unknown_spec_name_lists_the_names(task_with_specs) -> None:
    task = load_task(task_with_specs)
    with pytest.raises(SpecError) as info:
        resolve_spec("right hand far", task)
    assert "'right hand close'" in str(info.value) and "column" in str(info.value)
    with pytest.raises(SpecError, match="column 16"):
        resolve_spec("always(e_a_R < )", task)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"budget": 0},
        {"method": "grid"},
        {"jobs": 0},
        {"jobs": 2, "scheduler": "tcp://localhost:1"},
        {"seed": -3},
    ],
)
def test_falsify_refuses_bad_options_before_any_run(kwargs) -> None:
    with pytest.raises(ConfigurationError):
        bimanual.falsify(UNI_R, EDGE, **kwargs)


@pytest.mark.parametrize("kwargs", [{"force_max": 0}, {"window": (1.0, 0.5)}, {"hands": "up"}])
def test_falsify_refuses_a_bad_box(kwargs) -> None:
    with pytest.raises(ConfigurationError):
        bimanual.falsify(UNI_R, EDGE, **kwargs)


def _result() -> FalsificationResult:
    pushes = [
        Perturbation("right", 0.5, 1.25, (0.0, 10.0, -20.0)),
        Perturbation("left", 0.0, 0.3, (1.0, 0.0, 0.0)),
    ]
    runs = (
        Simulation(0, pushes[0], -0.25, "completed", 0.6, 1.0),
        Simulation(1, pushes[1], math.inf, "stalled", None, 1.0),
    )
    return FalsificationResult(
        "uni-r", UNI_R, Spec(EDGE, EDGE), "talos", 0, "random", 8,
        PushSpace(4.0, 100.0), runs, 2.0, "bimanual simulate ...",
    )  # fmt: skip


def test_the_result_json_and_files(tmp_path) -> None:
    r = _result()
    data = r.to_json()
    assert data["falsified"] is True and data["robustness"] == -0.25
    assert data["history"] == [-0.25, -0.25] and data["simulations"] == 2
    assert data["perturbation"] == {"hand": "right", "t0": 0.5, "t1": 1.25, "force": [0, 10, -20]}
    paths = r.write(tmp_path)
    assert [p.name for p in paths] == ["runs.csv", "simulations.csv", "falsification.json"]
    [row] = list(csv.DictReader((tmp_path / "runs.csv").open()))
    assert tuple(row) == ARCH_COLUMNS
    assert (row["falsified"], row["simulations"], row["robustness"]) == ("yes", "2", "-0.25")
    assert row["input"] == arch_input(r.perturbation)
    assert row["input"].startswith("[0.0 0.0 0.0 0.0 0.0 0.0 0.0; 0.5 0.0 0.0 0.0 0.0 10.0 -20.0;")
    sims = list(csv.DictReader((tmp_path / "simulations.csv").open()))
    assert tuple(sims[0]) == SIMULATION_COLUMNS
    assert [s["robustness"] for s in sims] == ["-0.25", ""]  # the vacuous run: no inf
    assert json.loads((tmp_path / "falsification.json").read_text()) == data


def test_an_infinite_robustness_is_null_in_json() -> None:
    r = _result()
    vacuous = FalsificationResult(**{**r.__dict__, "runs": r.runs[1:]})
    data = vacuous.to_json()
    assert data["robustness"] is None and data["history"] == [None]
    assert data["falsified"] is False


@pytest.mark.slow
def test_jobs_do_not_change_the_result() -> None:
    kwargs = {"budget": 4, "method": "random", "seed": 3, "force_max": 60.0, "progress": None}
    one = bimanual.falsify(UNI_R, EDGE, jobs=1, **kwargs)
    two = bimanual.falsify(UNI_R, EDGE, jobs=2, **kwargs)
    assert one.simulations == two.simulations == 4
    strip = lambda r: {k: v for k, v in r.to_json().items() if k != "seconds"}  # noqa: E731
    assert strip(one) == strip(two)
    assert [s.push for s in one.runs] == [s.push for s in two.runs]


@pytest.mark.slow
def test_cmaes_stops_at_the_first_falsification() -> None:
    r = bimanual.falsify(UNI_R, EDGE, budget=16, seed=0, progress=None)
    assert r.falsified and r.simulations == BATCH and r.method == "cmaes"
    assert r.history[-1] == r.robustness < 0 and list(r.history) == sorted(r.history, reverse=True)
    assert r.robot == "talos" and r.space.force_max == 100.0  # TALOS's push_N


def test_without_stop_the_search_spends_its_whole_budget() -> None:
    always_broken = search(lambda xs: [-1.0] * len(xs), 4, budget=20, method="cmaes", seed=0)
    assert len(always_broken) == BATCH  # the first batch breaks it: stop there
    spent = search(lambda xs: [-1.0] * len(xs), 4, budget=20, method="cmaes", seed=0, stop=False)
    assert len(spent) == 20


@pytest.mark.parametrize("method", ["cmaes", "random"])
@pytest.mark.parametrize("popsize", [2, 6, 11])
def test_a_batch_is_the_population_size(method: str, popsize: int) -> None:
    sizes: list[int] = []

    def objective(xs: list[np.ndarray]) -> list[float]:
        sizes.append(len(xs))
        return [1.0] * len(xs)

    found = search(objective, 5, budget=30, method=method, seed=2, popsize=popsize)
    assert len(found) == 30 and sum(sizes) == 30
    assert sizes[:-1] == [popsize] * (len(sizes) - 1) and 0 < sizes[-1] <= popsize


def test_random_points_do_not_depend_on_the_batch_size() -> None:
    small = search(lambda xs: [1.0] * len(xs), 5, budget=24, method="random", seed=3, popsize=3)
    large = search(lambda xs: [1.0] * len(xs), 5, budget=24, method="random", seed=3, popsize=8)
    assert all((a == b).all() for (a, _), (b, _) in zip(small, large, strict=True))


def test_the_step_size_changes_the_cmaes_points() -> None:
    def flat(start: str, sigma0: float) -> list[tuple[np.ndarray, float]]:
        return search(lambda xs: [1.0] * len(xs), 5, budget=4, seed=0, sigma0=sigma0, start=start)

    spread = [max(float(abs(x - 0.5).max()) for x, _ in flat("centre", s)) for s in (0.05, 0.5)]
    assert spread[0] < 0.25 < spread[1]


def test_cmaes_can_start_from_the_best_of_a_uniform_first_batch() -> None:
    """With ``start="sample"`` the first batch is random search's first batch for the
    seed, and the second batch lies around its best point (not the no-push centre); by
    default the first batch lies around the centre."""
    best_at = 2

    def objective(xs: list[np.ndarray]) -> list[float]:
        return [1.0 + i if i != best_at else 0.5 for i in range(len(xs))]

    cma = search(objective, 5, budget=2 * BATCH, seed=3, sigma0=0.01, start="sample")
    rnd = search(objective, 5, budget=BATCH, seed=3, method="random")
    assert all((a == b).all() for (a, _), (b, _) in zip(cma[:BATCH], rnd, strict=True))
    second = np.array([x for x, _ in cma[BATCH:]])
    assert np.abs(second - cma[best_at][0]).max() < 0.05
    centred = search(objective, 5, budget=BATCH, seed=3, sigma0=0.01)
    assert np.abs(np.array([x for x, _ in centred]) - 0.5).max() < 0.05


@pytest.mark.parametrize(
    "options", [{"popsize": 1}, {"popsize": 2.5}, {"popsize": True}, {"sigma0": 0.0},
                {"sigma0": 1.5}, {"sigma0": float("nan")}, {"start": "middle"}]
)  # fmt: skip
def test_bad_search_options_are_refused(options: dict[str, object]) -> None:
    with pytest.raises(ConfigurationError, match="population size|step size|start of CMA-ES"):
        search(lambda xs: [1.0] * len(xs), 3, budget=8, **options)  # type: ignore[arg-type]
