"""Falsification: the push on a wrist that breaks a run's specification, if one does.

:func:`falsify` searches the pushes of a box (:mod:`~bimanual.falsification.space`: the
hand, the push's start and duration inside the task's nominal duration, a force of at
most ``force_max`` newtons) for the least robust run of one STL spec (:mod:`sim.specs`),
with CMA-ES or uniform random points (:mod:`~bimanual.falsification.search`), a batch of
simulations at a time, in parallel (:mod:`~bimanual.falsification.runs`). The search
stops at the first falsification (robustness below 0) or when its budget of simulations
is spent. The :class:`FalsificationResult` (:mod:`~bimanual.falsification.result`) holds
every simulation, the least robust one and a ``bimanual simulate`` command line that
reproduces it exactly. ``bimanual falsify`` is its command line (docs/falsification.md).
"""

from __future__ import annotations

from bimanual.falsification.api import falsify, resolve_spec
from bimanual.falsification.result import FalsificationResult, Simulation
from bimanual.falsification.space import PushSpace

__all__ = ["FalsificationResult", "PushSpace", "Simulation", "falsify", "resolve_spec"]
