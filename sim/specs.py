"""Specifications of runs: the category specs every segment states, the task file's
``specs:`` and those a user adds, each checked on the trace of a run.

A specification is a named Signal Temporal Logic formula (:mod:`sim.stl`) over the
signals of a run: the columns of ``trace.csv`` (:func:`signal_names`; an object's columns
also under a name with ``_`` for every character that cannot start or continue an
identifier, so ``rolling-pin_f_int`` is also ``rolling_pin_f_int``). It is evaluated at
t = 0; its robustness says by how much the run keeps it (>= 0) or breaks it (< 0), and
the first violation the time the run is first seen to break it.

Category specs (:func:`category_specs`), per segment ``k`` (1-based, as the validator
numbers segments) and in the paper's terms, with the thresholds the segment takes from
the task:

* coupled (``sym``, ``asym_l_dom``, ``asym_r_dom``): the relative pose within the
  segment's pause threshold while both hands move in the segment (both ``active``) and
  neither is pushed (``relative pose``): the pair never moves on with its relative pose
  broken; when it is broken the phase stops (the hands pause) until it is restored;
* ``sym``: one hand paused pauses both (``one paused, both paused``);
* asymmetric: a paused follower pauses its leader (``follower pauses leader``);
* a hand that acts in a ``uni_l``/``uni_r``/``uncoord_bi``/``loosely`` segment reaches
  its goal: at some time in the segment its phase is past 0.99 with its error below the
  pause threshold (``goal reached``);
* a held object (one with trace columns): the grasp of each holding hand holds while the
  hand is in its holding segment and has started it (mode not ``ready``; the grasp is
  made when the segment starts) (``held``), and for the whole run the object's internal
  force stays below its ``max_force`` (``internal force``).

Segment and mode guards are written as ``abs(segment_L - k) < 0.5`` and ``abs(mode_L -
2) < 0.5`` (mode 2 is ``paused``): the trace stores them as numbers, and a guard of
robustness 0.5 leaves the robustness of what it guards intact up to 0.5 of its unit.
"Pushed" is ``push_L_N > 0.5`` (more than half a newton on the wrist).

Examples
--------
>>> spec = Spec("tight", "always(e_rel < 0.002)", "cli")
>>> import numpy as np
>>> t = np.arange(5) * 0.001
>>> verdict = check_spec(spec, t, {"t": t, "e_rel": np.array([0, 0, 0.003, 0, 0.0])})
>>> verdict.satisfied, round(verdict.robustness, 6), verdict.first_violation_s
(False, -0.001, 0.002)
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from sim.columns import TRACE_COLUMNS, object_columns, traced_objects
from sim.stl import SpecError, first_violation, parse_spec, robustness
from sim.stl.syntax import quote_name
from spatial_graph.errors import ConfigurationError
from spatial_graph.model import Task
from spatial_graph.vocabulary import Category, Hand, is_tightly_coupled, leader_of

if TYPE_CHECKING:
    from sim.runner import SimResult

__all__ = [
    "SOURCES",
    "Spec",
    "SpecVerdict",
    "category_specs",
    "check_spec",
    "check_specs",
    "parse_specs",
    "robustness_text",
    "signal_names",
    "task_specs",
    "violated",
]

#: Where a spec comes from: generated from the categories, the task file, the caller.
SOURCES: tuple[str, ...] = ("category", "task", "cli")

_NOT_IDENT = re.compile(r"[^A-Za-z0-9_]")
_ACTIVE = 1  # MODE_CODES[Mode.ACTIVE], in the trace's numbering (docs: mode codes)
_PAUSED = 2  # MODE_CODES[Mode.PAUSED]
_GOAL_PHASE = 0.99


@dataclass(frozen=True)
class Spec:
    """A named STL ``formula`` and where it comes from (``source``, one of
    :data:`SOURCES`); category specs also name their ``segment`` (1-based) and
    ``hand``."""

    name: str
    formula: str
    source: str = "cli"
    segment: int | None = None
    hand: Hand | None = None

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            raise ConfigurationError(f"spec source must be one of {SOURCES}, got {self.source!r}")
        if not isinstance(self.formula, str) or not self.formula.strip():
            raise ConfigurationError(f"spec {self.name!r}: the formula must be non-empty text")


@dataclass(frozen=True)
class SpecVerdict:
    """A spec checked on a run: its ``robustness`` at t = 0 (``inf`` when vacuous, e.g. a
    window past the end of the run), ``satisfied`` (robustness >= 0) and the time
    ``first_violation_s`` [s] at which the run is first seen to break it (``None`` when
    satisfied)."""

    spec: Spec
    robustness: float
    satisfied: bool
    first_violation_s: float | None

    def to_json(self) -> dict[str, object]:
        """The ``simulate --json`` shape: robustness ``null`` when infinite (vacuous)."""
        rho = self.robustness
        return {
            "name": self.spec.name,
            "formula": self.spec.formula,
            "source": self.spec.source,
            "robustness": rho if math.isfinite(rho) else None,
            "satisfied": self.satisfied,
            "first_violation_s": self.first_violation_s,
        }

    def describe(self) -> str:
        """One line for the human summary."""
        rho = self.robustness
        value = robustness_text(rho)
        if self.satisfied:
            return f"holds    {self.spec.name} (robustness {value})"
        when = self.first_violation_s
        at = "" if when is None else f", first at t = {when:.3f} s"
        return f"VIOLATED {self.spec.name} (robustness {value}{at}): {self.spec.formula}"


def robustness_text(rho: float, digits: int = 6) -> str:
    """A robustness for people: signed, ``digits`` significant digits; an infinite one
    (no sample in a window) as ``vacuous`` or ``never holds``, never ``inf``."""
    if math.isfinite(rho):
        return f"{rho:+.{digits}g}"
    return "vacuous" if rho > 0 else "never holds"


def _alias(name: str) -> str:
    return _NOT_IDENT.sub("_", name)


def signal_names(task: Task) -> tuple[str, ...]:
    """Every signal a spec on a run of ``task`` may name: the trace's columns and the
    identifier aliases of the objects' columns."""
    names = list(TRACE_COLUMNS)
    for obj in traced_objects(task):
        cols = list(object_columns(obj))
        names += cols
        names += [a for a in (_alias(c) for c in cols) if a not in cols]
    return tuple(dict.fromkeys(names))


def _in(k: int, hands: Iterable[str] = ("L", "R")) -> str:
    return " and ".join(f"abs(segment_{h} - {k}) < 0.5" for h in hands)


def _paused(h: str) -> str:
    return f"abs(mode_{h} - {_PAUSED}) < 0.5"


def _active(h: str) -> str:
    return f"abs(mode_{h} - {_ACTIVE}) < 0.5"


def _mm(meters: float) -> str:
    return f"{meters * 1000:g} mm"


def category_specs(task: Task) -> tuple[Spec, ...]:
    """The specs the categories of ``task``'s segments state, in segment order (module
    docs), then one per traced object for its internal force."""
    specs: list[Spec] = []
    traced = set(traced_objects(task))
    for k, seg in enumerate(task.segments, start=1):
        label = f"segment {k}" + (f" {seg.name!r}" if seg.name else "")
        pause = seg.thresholds.pause
        cat = seg.category
        if is_tightly_coupled(cat):
            specs.append(
                Spec(
                    f"{label}: relative pose within {_mm(pause)} while both hands move unpushed",
                    f"always(({_in(k)} and {_active('L')} and {_active('R')} and "
                    f"push_L_N < 0.5 and push_R_N < 0.5) implies e_rel < {pause:g})",
                    "category",
                    k,
                )
            )
        if cat is Category.SYM:
            specs.append(
                Spec(
                    f"{label}: one hand paused, both paused",
                    f"always({_in(k)} implies "
                    f"(({_paused('L')}) implies ({_paused('R')})) and "
                    f"(({_paused('R')}) implies ({_paused('L')})))",
                    "category",
                    k,
                )
            )
        leader = leader_of(cat)
        if leader is not None:
            lead, follow = leader.letter, leader.other.letter
            specs.append(
                Spec(
                    f"{label}: a paused follower ({leader.other.value}) pauses its leader",
                    f"always(({_in(k)}) implies (({_paused(follow)}) implies ({_paused(lead)})))",
                    "category",
                    k,
                    leader.other,
                )
            )
        if not is_tightly_coupled(cat):
            for hand in (Hand.LEFT, Hand.RIGHT):
                if not seg.hand(hand).acts:
                    continue
                h = hand.letter
                specs.append(
                    Spec(
                        f"{label}: {hand.value} hand reaches its goal within {_mm(pause)}",
                        f"eventually({_in(k, h)} and phi_{h} > {_GOAL_PHASE:g} "
                        f"and e_a_{h} < {pause:g})",
                        "category",
                        k,
                        hand,
                    )
                )
        for hand in (Hand.LEFT, Hand.RIGHT):
            held = seg.hold.of(hand)
            if held is None or held not in traced:
                continue
            h = hand.letter
            specs.append(
                Spec(
                    f"{label}: {hand.value} hand holds {held!r}",
                    f"always(({_in(k, h)} and mode_{h} > 0.5) implies "
                    f"{quote_name(f'{held}_grasp_{h}')} > 0.5)",
                    "category",
                    k,
                    hand,
                )
            )
    for obj in task.objects:
        if obj.name in traced:
            specs.append(
                Spec(
                    f"object {obj.name!r}: internal force below {obj.max_force:g} N",
                    f"always({quote_name(f'{obj.name}_f_int')} < {obj.max_force:g})",
                    "category",
                )
            )
    return tuple(specs)


def task_specs(task: Task) -> tuple[Spec, ...]:
    """The specs the task file states (``specs:``), source ``task``."""
    return tuple(Spec(s.name, s.formula, "task") for s in task.specs)


def parse_specs(specs: Sequence[Spec], task: Task) -> None:
    """Parse every spec against the signals of ``task``'s runs; raises
    :class:`~sim.stl.SpecError` (code ``spec``) naming the first that does not parse,
    with the column and a caret, before anything runs."""
    names = signal_names(task)
    for spec in specs:
        try:
            parse_spec(spec.formula, names)
        except SpecError as exc:
            raise SpecError(f"spec {spec.name!r}: {exc}") from None


def check_spec(spec: Spec, t: np.ndarray, signals: Mapping[str, np.ndarray]) -> SpecVerdict:
    """``spec`` evaluated on the samples ``t`` [s] of ``signals``."""
    formula = parse_spec(spec.formula, tuple(signals))
    rho = float(robustness(formula, t, signals)) if len(t) else math.inf
    satisfied = bool(rho >= 0)
    when = None if satisfied or not len(t) else first_violation(formula, t, signals)
    return SpecVerdict(spec, rho, satisfied, None if when is None else round(float(when), 6))


def _signals(result: SimResult) -> dict[str, np.ndarray]:
    """The run's signals by name (columns of :meth:`SimResult.csv_rows`, plus aliases)."""
    rows = result.csv_rows()
    header = result.csv_header()
    signals = {name: rows[:, i] for i, name in enumerate(header)}
    for name in header[len(TRACE_COLUMNS) :]:
        signals.setdefault(_alias(name), signals[name])
    return signals


def violated(verdicts: Sequence[SpecVerdict]) -> tuple[str, ...]:
    """The names of the violated specs among ``verdicts``, in order (experiment columns)."""
    return tuple(v.spec.name for v in verdicts if not v.satisfied)


def check_specs(result: SimResult, specs: Sequence[Spec]) -> tuple[SpecVerdict, ...]:
    """Every spec of ``specs`` checked on ``result``'s trace, in order."""
    if not specs:
        return ()
    signals = _signals(result)
    t = signals["t"]
    return tuple(check_spec(s, t, signals) for s in specs)
