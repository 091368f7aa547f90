"""Signal Temporal Logic over run traces: a language (rtamt's) and a fast robustness monitor.

A specification is text such as ``always[1.5:3.5](e_rel < 0.002)``, read by
:func:`parse_spec` into a frozen :class:`Formula` (:mod:`sim.stl.syntax`, grammar and
precedence in :mod:`sim.stl.parse`). :func:`robustness` gives its robustness degree at the
start of a run (satisfied iff >= 0), :func:`robustness_signal` the degree at every sample
and :func:`first_violation` the time at which the run is first seen to break it
(:mod:`sim.stl.monitor`: vectorised numpy, about a millisecond per formula on 10,000
samples). :mod:`sim.stl.strategies` has hypothesis strategies of random formulas.

Only numpy is imported (no physics): the monitor runs anywhere a trace is.

>>> import numpy as np
>>> t = np.arange(6) * 0.5
>>> signals = {"e_rel": np.array([0.01, 0.004, 0.001, 0.001, 0.0015, 0.003])}
>>> f = parse_spec("always[1:2](e_rel < 0.002)", signals)
>>> round(robustness(f, t, signals), 6)
0.0005
>>> first_violation("always[1:2.5](e_rel < 0.002)", t, signals)
2.5
"""

from __future__ import annotations

from sim.stl.monitor import first_violation, robustness, robustness_signal
from sim.stl.parse import SpecSyntaxError, parse_spec
from sim.stl.syntax import (
    Abs,
    Always,
    And,
    BinOp,
    Compare,
    Const,
    Eventually,
    Expr,
    FalseF,
    Formula,
    Implies,
    Neg,
    Not,
    Or,
    Signal,
    SpecError,
    TrueF,
    Until,
    horizon,
)

__all__ = [
    "horizon",
    "Abs",
    "Always",
    "And",
    "BinOp",
    "Compare",
    "Const",
    "Eventually",
    "Expr",
    "FalseF",
    "Formula",
    "Implies",
    "Neg",
    "Not",
    "Or",
    "Signal",
    "SpecError",
    "SpecSyntaxError",
    "TrueF",
    "Until",
    "first_violation",
    "parse_spec",
    "robustness",
    "robustness_signal",
]
