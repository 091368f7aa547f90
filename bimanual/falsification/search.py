"""The search loop of a falsification: points of the unit box, evaluated a batch at a time,
until one is falsified (a value below 0) or the budget of evaluations is spent.

Two methods propose the points:

* ``cmaes``: the covariance matrix adaptation evolution strategy of the ``cma`` package,
  ask/tell with the bounds [0, 1], step size ``sigma0`` (default :data:`SIGMA0`), one
  generation of ``popsize`` points per batch (default :data:`BATCH`); it minimises the
  value. With ``start="centre"`` (the default) it starts from the centre of the box; with
  ``start="sample"`` its first batch is drawn uniformly from the box (the same points as
  ``random``'s first batch for the seed) and the strategy starts from the best of them.
  When the strategy stops (it has converged), it restarts from a random point of the box.
  In a push box the centre is no force at all, and where a push either way breaks the spec
  alike (two mirror directions of equal height), the best points of a generation drawn
  around the centre can fall on both sides and their mean stay there while the step size
  shrinks; a start at the best of a uniform sample has chosen a side. On the held tube of
  the falsification benchmark (30 seeds) that shortened the tail (the most simulations to
  the first violation 110 against 150, the mean 22 against 31) but not the median (14.5
  against 15), so the centre stays the default.
* ``random``: points drawn uniformly from the box with ``numpy.random.default_rng(seed)``,
  ``popsize`` at a time (the points do not depend on it, only how many run together).

Both are deterministic per ``seed``, whatever evaluates the points: the strategy's
random numbers live in their own generator (``cma`` draws from numpy's global one; the
search swaps its own state in for each call), and a batch's values are told in the order
of its points. The last batch is cut to what is left of the budget.

Examples
--------
>>> found = search(lambda xs: [float(sum(x)) - 0.3 for x in xs], 2, budget=16, seed=1)
>>> len(found) <= 16, min(v for _, v in found) < 0
(True, True)
>>> [round(v, 3) for _, v in search(lambda xs: [1.0] * len(xs), 3, budget=5, method="random")]
[1.0, 1.0, 1.0, 1.0, 1.0]
"""

from __future__ import annotations

import contextlib
import math
import warnings
from collections.abc import Callable, Iterator, Sequence

import numpy as np

from spatial_graph.errors import ConfigurationError

__all__ = ["BATCH", "METHODS", "SIGMA0", "STARTS", "check_search_options", "search"]

#: The search methods.
METHODS: tuple[str, ...] = ("cmaes", "random")
#: Points per batch by default (CMA-ES's population size): evaluated together, in parallel.
#: Four rather than ``cma``'s default for five dimensions (8): a generation is told to the
#: strategy twice as often within a budget, which took fewer simulations to the first
#: violation in the falsification benchmark's model study (docs/benchmarks.md).
BATCH = 4
#: CMA-ES's initial step size by default, in units of the box.
SIGMA0 = 0.3
#: Where CMA-ES starts: from the centre of the box (the default), or from the best of a
#: first batch drawn uniformly from the box.
STARTS: tuple[str, ...] = ("centre", "sample")
#: What CMA-ES is told for an infinite value (a vacuous spec): large, but finite.
_CAP = 1e9

Objective = Callable[[list[np.ndarray]], Sequence[float]]


class _Random:
    """Uniform points of the box."""

    def __init__(self, dim: int, seed: int) -> None:
        self._dim = dim
        self._rng = np.random.default_rng(seed)

    def ask(self, n: int) -> list[np.ndarray]:
        return list(self._rng.random((n, self._dim)))

    def tell(self, points: list[np.ndarray], values: Sequence[float]) -> None:
        pass


class _CMAES:
    """CMA-ES with the bounds [0, 1], on a numpy random state of its own."""

    def __init__(
        self, dim: int, seed: int, popsize: int, sigma0: float, start: str = "centre"
    ) -> None:
        self._dim = dim
        self._popsize = popsize
        self._sigma0 = sigma0
        self._rng = np.random.default_rng(seed)  # the first sample and the restarts
        legacy = np.random.RandomState(np.random.SeedSequence(seed).generate_state(1)[0])
        self._state = legacy.get_state()
        #: whether the next batch is the uniform first sample (``start="sample"``)
        self._sampling = start == "sample"
        self._es = self._start(np.full(dim, 0.5))

    @contextlib.contextmanager
    def _own_state(self) -> Iterator[None]:
        outside = np.random.get_state()
        np.random.set_state(self._state)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                yield
        finally:
            self._state = np.random.get_state()
            np.random.set_state(outside)

    def _start(self, x0: np.ndarray):  # type: ignore[no-untyped-def]
        import cma

        options = {
            "bounds": [0.0, 1.0],
            "popsize": self._popsize,
            "seed": math.nan,  # "do nothing": the state is ours (_own_state)
            "verbose": -9,
        }
        with self._own_state():
            return cma.CMAEvolutionStrategy(list(x0), self._sigma0, options)

    def ask(self, n: int) -> list[np.ndarray]:
        if self._sampling:
            return list(self._rng.random((n, self._dim)))
        with self._own_state():
            points = self._es.ask()
        return [np.clip(np.asarray(p, dtype=float), 0.0, 1.0) for p in points[:n]]

    def tell(self, points: list[np.ndarray], values: Sequence[float]) -> None:
        if len(points) < self._popsize:
            return  # the last, cut batch: nothing follows it
        told = [min(_CAP, max(-_CAP, v)) for v in values]
        if self._sampling:
            self._sampling = False
            self._es = self._start(np.asarray(points[int(np.argmin(told))]))
            return
        with self._own_state():
            self._es.tell(points, told)
            stopped = bool(self._es.stop())
        if stopped:
            self._es = self._start(self._rng.random(self._dim))


def search(
    evaluate: Objective,
    dim: int,
    *,
    budget: int,
    method: str = "cmaes",
    seed: int = 0,
    stop: bool = True,
    popsize: int = BATCH,
    sigma0: float = SIGMA0,
    start: str = "centre",
) -> list[tuple[np.ndarray, float]]:
    """Every point evaluated, with its value, in order: batches of ``popsize`` points
    from ``method`` passed to ``evaluate`` (which returns their values in order), until a
    batch holds a value below 0 (unless ``stop=False``: then the whole budget goes to
    minimising) or ``budget`` points were evaluated. ``sigma0`` is CMA-ES's initial step
    size in units of the box, ``start`` where its first mean lies (:data:`STARTS`)."""
    if method not in METHODS:
        raise ConfigurationError(f"unknown search method {method!r}; choose one of {METHODS}")
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise ConfigurationError(f"the budget is a number of simulations >= 1, got {budget!r}")
    if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed < 2**63:
        raise ConfigurationError(f"the seed is an integer in [0, 2^63), got {seed!r}")
    check_search_options(popsize, sigma0, start)
    proposer = (
        _CMAES(dim, seed, popsize, sigma0, start) if method == "cmaes" else _Random(dim, seed)
    )
    found: list[tuple[np.ndarray, float]] = []
    while len(found) < budget:
        points = proposer.ask(min(popsize, budget - len(found)))
        values = [float(v) for v in evaluate(points)]
        if len(values) != len(points):
            raise ConfigurationError(
                f"the objective returned {len(values)} values for {len(points)} points"
            )
        found += zip(points, values, strict=True)
        if stop and any(v < 0 for v in values):
            break
        proposer.tell(points, values)
    return found


def check_search_options(popsize: object, sigma0: object, start: object = "centre") -> None:
    """Raise :class:`~spatial_graph.errors.ConfigurationError` unless ``popsize`` is an
    integer in [2, 256], ``sigma0`` a step size in (0, 1] and ``start`` one of
    :data:`STARTS`."""
    if isinstance(popsize, bool) or not isinstance(popsize, int) or not 2 <= popsize <= 256:
        raise ConfigurationError(f"the population size is an integer in [2, 256], got {popsize!r}")
    if (
        isinstance(sigma0, bool)
        or not isinstance(sigma0, int | float)
        or not math.isfinite(sigma0)
        or not 0 < sigma0 <= 1
    ):
        raise ConfigurationError(
            f"the step size sigma0 is a number in (0, 1] (units of the box), got {sigma0!r}"
        )
    if start not in STARTS:
        raise ConfigurationError(
            f"the start of CMA-ES is one of {', '.join(STARTS)}, got {start!r}"
        )
