"""One verification report for any net, whatever its size: the verdict of every check,
the method that gave it, and what is known when the state space is too large.

:func:`verify_net` chooses per net:

- a net that is exactly a fusion of our category templates (a task net, or its PNML
  export) goes to :func:`~petrinet_bim.soundness.check_soundness`, which explores it
  explicitly or, for a long one, decides it compositionally;
- any other net is explored explicitly up to ``max_states`` markings. When the state
  space is complete every check is decided. When the net is unbounded or the cap is hit,
  the checks keep every verdict the explored part proves (see
  :mod:`petrinet_bim.analysis`), and the ``reduced`` method
  (:mod:`petrinet_bim.stubborn`) decides ``deadlock_free`` and ``safe`` where they are
  still open (each search within a tenth of the cap); a net found 1-safe that way is
  also bounded.

The report always exists: ``states`` is the exact count or ``None``, with
``states_lower_bound`` (markings known reachable) and ``reason`` saying why.

Examples
--------
>>> from petrinet_bim.net import PetriNet, Place, Transition
>>> n = 10  # ten independent steps: 1024 markings
>>> places = tuple(Place(f"{x}{i}") for i in range(n) for x in "ab")
>>> steps = tuple(Transition(f"t{i}", ((f"a{i}", 1),), ((f"b{i}", 1),)) for i in range(n))
>>> net = PetriNet("steps", places, steps, tuple((f"a{i}", 1) for i in range(n)))
>>> full = verify_net(net)
>>> full.states, full.method, full.verdict("deadlock_free")
(1024, 'explicit', False)
>>> capped = verify_net(net, max_states=100)
>>> capped.states, capped.states_lower_bound, capped.method, capped.verdict("safe")
(None, 100, 'reduced', True)
>>> capped.methods["safe"], capped.methods["deadlock_free"]
('reduced', 'reduced')
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from petrinet_bim.analysis import CHECKS, CheckResult, check_all, check_sound, verdict
from petrinet_bim.limits import EXPLICIT_LIMIT
from petrinet_bim.net import PetriNet
from petrinet_bim.reachability import DEFAULT_MAX_STATES, explore
from petrinet_bim.soundness import check_soundness, decompose
from petrinet_bim.stubborn import ReducedVerdict, reduced_deadlock, reduced_safe
from petrinet_bim.workflow import check_workflow_net

__all__ = ["NetReport", "verify_net", "REDUCED_SHARE"]

#: Each reduced search may explore ``max_states // REDUCED_SHARE`` markings (at least
#: 1000): on the concurrent nets it is for, it needs far fewer; where it would need more,
#: it is unlikely to finish, and the report should not wait for it.
REDUCED_SHARE = 10


@dataclass(frozen=True)
class NetReport:
    """Verdicts of every check of :data:`~petrinet_bim.analysis.CHECKS` with the method
    that gave each (``"explicit"``, ``"reduced"``, ``"compositional"``; ``None`` for a
    verdict that is ``None``).

    ``method`` is ``"compositional"`` or ``"explicit"`` for a complete answer and
    ``"reduced"`` when some verdict needed the reduced method. ``states`` and ``edges``
    are exact counts or ``None``; ``states_lower_bound`` counts the markings known to be
    reachable when the exploration stopped early, ``reason`` says why it stopped.
    ``reduced_states`` is the number of markings the reduced searches explored.
    ``workflow`` is the structural :func:`~petrinet_bim.workflow.check_workflow_net`
    (informational: it does not count as a failed check).
    """

    net: str
    method: str
    checks: tuple[CheckResult, ...]
    methods: dict[str, str | None] = field(hash=False)
    states: int | None
    edges: int | None
    seconds: float
    states_lower_bound: int | None = None
    reason: str | None = None
    reduced_states: int | None = None
    warnings: tuple[str, ...] = ()
    workflow: CheckResult | None = None

    def verdict(self, name: str) -> bool | None:
        """The verdict of check ``name`` (:func:`~petrinet_bim.analysis.verdict`)."""
        return verdict(self.checks, name)

    @property
    def failed(self) -> list[CheckResult]:
        """The checks that fail."""
        return [c for c in self.checks if c.holds is False]

    @property
    def undecided(self) -> list[CheckResult]:
        """The checks that apply but were not decided (see
        :attr:`~petrinet_bim.analysis.CheckResult.undecided`)."""
        return [c for c in self.checks if c.undecided]

    @property
    def decided_any(self) -> bool:
        """Some check got a verdict (true or false)."""
        return any(c.holds is not None for c in self.checks)

    def to_json(self) -> dict[str, object]:
        """The object ``bimanual net --json`` prints, less ``file``."""
        return {
            "states": self.states,
            "states_lower_bound": self.states_lower_bound,
            "edges": self.edges,
            "method": self.method,
            "methods": dict(self.methods),
            "seconds": self.seconds,
            "reason": self.reason,
            "reduced_states": self.reduced_states,
            "checks": {c.name: c.holds for c in self.checks},
            "undecided": [c.name for c in self.undecided],
            "workflow_net": None if self.workflow is None else self.workflow.holds,
            "details": {
                c.name: c.detail
                for c in (*self.checks, *([self.workflow] if self.workflow else []))
                if c.holds is not True and c.detail
            },
            "counterexamples": {
                c.name: ce for c in self.checks if (ce := c.counterexample()) is not None
            },
            "warnings": list(self.warnings),
        }


def _methods(checks: tuple[CheckResult, ...], method: str) -> dict[str, str | None]:
    return {c.name: (method if c.holds is not None else None) for c in checks}


def _from_reduced(r: ReducedVerdict) -> CheckResult:
    return CheckResult(r.name, r.holds, r.detail, r.marking, r.sequence)


def verify_net(
    net: PetriNet,
    *,
    max_states: int = DEFAULT_MAX_STATES,
    explicit_limit: int = EXPLICIT_LIMIT,
    reduced: bool = True,
    warnings: tuple[str, ...] = (),
) -> NetReport:
    """Every check of ``net`` (see the module docstring); never raises for a large or
    unbounded net. ``reduced=False`` leaves open verdicts open."""
    t0 = time.perf_counter()
    warnings = tuple(warnings)
    workflow = check_workflow_net(net)
    if decompose(net) is not None:
        rep = check_soundness(net, explicit_limit=explicit_limit, max_states=max_states)
        return NetReport(
            rep.net,
            rep.method,
            rep.checks,
            _methods(rep.checks, rep.method),
            rep.states,
            rep.edges,
            time.perf_counter() - t0,
            warnings=warnings,
            workflow=workflow,
        )
    space = explore(net, max_states=max_states, partial=True)
    checks = tuple(check_all(space))
    if space.complete:
        return NetReport(
            net.name,
            "explicit",
            checks,
            _methods(checks, "explicit"),
            len(space),
            space.edge_count,
            time.perf_counter() - t0,
            warnings=warnings,
            workflow=workflow,
        )
    if space.truncated and space.cap is not None and space.cap < max_states:
        reason = (
            f"memory cap: markings of {len(net.places)} places, explored up to "
            f"{space.cap} of the {max_states} asked for"
        )
    elif space.truncated:
        reason = f"state cap: more than {max_states} reachable markings"
    else:
        reason = "unbounded: a marking strictly covers an earlier one on its firing sequence"
    methods = _methods(checks, "explicit")
    by_name = {c.name: c for c in checks}
    reduced_states = None
    if reduced:
        reduced_states = 0
        for name, search in (("deadlock_free", reduced_deadlock), ("safe", reduced_safe)):
            if by_name[name].holds is None:
                r = search(net, max_states=max(1000, max_states // REDUCED_SHARE))
                reduced_states += r.states
                if r.holds is not None:
                    by_name[name] = _from_reduced(r)
                    methods[name] = "reduced"
        if by_name["safe"].holds is True and by_name["bounded"].holds is None:
            by_name["bounded"] = CheckResult("bounded", True, "1-safe (reduced search)")
            methods["bounded"] = "reduced"
        ordered = [by_name[c] for c in CHECKS if c != "sound"]
        by_name["sound"] = check_sound(net, ordered)
        methods["sound"] = "explicit" if by_name["sound"].holds is not None else None
    checks = tuple(by_name[c] for c in CHECKS)
    used_reduced = "reduced" in methods.values()
    return NetReport(
        net.name,
        "reduced" if used_reduced else "explicit",
        checks,
        methods,
        None,
        None,
        time.perf_counter() - t0,
        states_lower_bound=len(space),
        reason=reason,
        reduced_states=reduced_states,
        warnings=warnings,
        workflow=workflow,
    )
