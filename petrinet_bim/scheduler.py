"""The token-game scheduler: executes a validated task net once per control step.

A :class:`Scheduler` holds the marking of the verified task net of a
:class:`~petrinet_bim.validation.ValidatedTask` and, each control step, fires the
transitions whose guards hold for the hands' errors and phases. It is generic: the
behaviour of each category (independent hands, the unspecified hand passing, joint start,
joint pause and goal synchronisation, leader-only pauses, the leader switch, loosely sync
modes) lives in the templates' arcs and guards (:mod:`petrinet_bim.templates`), not here.

One step, :meth:`Scheduler.step` ``(t, e_left, e_right, phi_left, phi_right)``:

- inputs: the step time ``t`` [s] (for the event log), each hand's translational error
  ``e`` [m] against its target of the last control step, and its trajectory phase ``phi``
  in [0, 1] within the segment it was in after the previous step (0 for a hand that has
  just entered a segment);
- rule: repeatedly fire the first transition (in net order) that is enabled, whose guard
  holds and that has not fired yet in this step, until there is none. So a step never
  stops in the middle of a cascade (finish, then start of the next segment), and it always
  terminates: **each transition fires at most once per step**, which also bounds a
  ``switch_to_L`` / ``switch_to_R`` ping-pong (impossible anyway for ``margin >= 0``);
- a hand whose token moves into a later segment during the cascade reads phase 0 for the
  rest of the step: the phase the caller passed belongs to the segment just left, and a
  fresh trajectory starts at phase 0 (otherwise ``phi = 1`` would also finish the next
  segment in the same step). Its error is read unchanged;
- output: a :class:`~petrinet_bim.modes.StepResult` computed from the marking after the
  cascade. Per hand: the 0-based segment of the place holding its token (a token on the
  fused place ``s{k+1}.h1`` is READY in segment ``k+1``; a hand done with the last segment
  is COMPLETED in the last segment), its mode (a hand on the WAITING place of a loosely
  end-sync segment reports COMPLETED), and ``advances`` (True exactly when ACTIVE). The
  leader is the hand named by the marked ``lead_L`` / ``lead_R`` place of a leader-switch
  ``sym`` segment, ``None`` elsewhere.

Phase bookkeeping is the caller's: integrate ``phi += dt / duration`` while ``advances``,
clip at 1, and restart at 0 when a hand's ``segment`` changes. :func:`run_trace` does
exactly that over a synthetic error trace (for tests and experiments).

Cost: the net is compiled once (:mod:`petrinet_bim.compiled`); a step looks only at the
transitions with an input place in the current marking (a handful, whatever the task's
length), evaluates compiled guard closures and returns cached status objects; when nothing
fires it returns the previous result unchanged. See ``benchmarks/scheduler.py``.

Examples
--------
>>> from petrinet_bim.compose import SegmentKind, compose_kinds
>>> from spatial_graph.vocabulary import Category
>>> s = Scheduler._unverified(compose_kinds([SegmentKind(Category.SYM)]), durations=(1.0,))
>>> r = s.step(0.0, 0.0, 0.0, 0.0, 0.0)
>>> r.fired, r.left.mode.value, r.leader.value
(('s0.start',), 'active', 'left')
>>> r = s.step(0.001, 0.05, 0.0, 0.0, 0.0)  # left perturbed: both pause
>>> r.fired, r.left.mode.value, r.right.mode.value, r.right.advances
(('s0.pause_L',), 'paused', 'paused', False)
>>> s.step(0.002, 0.005, 0.0, 0.0, 0.0).fired  # below resume: joint resume
('s0.resume',)
>>> r = s.step(0.003, 0.0, 0.0, 1.0, 1.0)  # goal synchronisation
>>> r.fired, r.done, r.left.segment, r.left.mode.value
(('s0.finish_lead_L',), True, 0, 'completed')
>>> s.event_log().events[1].e_left
0.05
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from petrinet_bim.compiled import CompiledNet, MarkingError, SchedulerError, compile_net
from petrinet_bim.eventlog import Event, EventLog
from petrinet_bim.modes import HandStatus, StepResult
from petrinet_bim.net import Marking, PetriNet
from petrinet_bim.validation import ValidatedTask
from spatial_graph.errors import ConfigurationError
from spatial_graph.vocabulary import Hand

__all__ = ["Scheduler", "NotValidated", "TraceStep", "run_trace"]


class NotValidated(SchedulerError, TypeError):
    """A scheduler was asked to run something that is not a :class:`ValidatedTask`."""


class Scheduler:
    """Token game over the compiled net of a :class:`ValidatedTask` (see module docstring)."""

    __slots__ = (
        "_c",
        "_durations",
        "_marked",
        "_cands",
        "_enabled",
        "_result",
        "_log",
        "_steps",
        "_pre",
        "_post",
        "_guards",
        "_resets",
        "_final",
    )

    def __init__(self, validated: ValidatedTask) -> None:
        if not isinstance(validated, ValidatedTask):
            raise NotValidated(
                "Scheduler needs a ValidatedTask from petrinet_bim.validation.validate_task, "
                f"got {type(validated).__name__}"
            )
        durations = tuple(float(s.duration) for s in validated.task.segments)
        self._setup(compile_net(validated.net), durations)

    @classmethod
    def _unverified(cls, net: PetriNet, durations: Sequence[float]) -> Scheduler:
        """A scheduler over a net that did not go through validation.

        Private: for benchmarks on long synthetic nets and for doctests. Nothing that
        drives a robot may use it; the public constructor takes a :class:`ValidatedTask`.
        """
        self = cls.__new__(cls)
        compiled = compile_net(net)
        n = 1 + max((p.segment or 0) for p in net.places)
        if len(durations) != n:
            raise ConfigurationError(
                f"net {net.name!r} has {n} segments, got {len(durations)} durations"
            )
        self._setup(compiled, tuple(float(d) for d in durations))
        return self

    def _setup(self, compiled: CompiledNet, durations: tuple[float, ...]) -> None:
        self._c = compiled
        self._durations = durations
        self._pre = compiled.pre
        self._post = compiled.post
        self._guards = compiled.guards
        self._resets = compiled.resets
        self._final = compiled.final
        self.reset()

    def reset(self) -> None:
        """Back to the initial marking with an empty event log."""
        self._marked = set(self._c.initial)
        self._set_candidates(self._c.candidates(self._marked))
        self._log: list[tuple[int, float, int, float, float, float, float]] = []
        self._steps = 0
        self._result = self._status(())

    # -- queries -----------------------------------------------------------------------

    @property
    def compiled(self) -> CompiledNet:
        """The index tables of the net."""
        return self._c

    @property
    def net(self) -> PetriNet:
        """The verified task net."""
        return self._c.net

    @property
    def durations(self) -> tuple[float, ...]:
        """Nominal duration [s] of each segment, for phase integration."""
        return self._durations

    @property
    def marking(self) -> Marking:
        """The current marking."""
        return self._c.marking_of(self._marked)

    @property
    def marked(self) -> frozenset[int]:
        """Indices of the marked places (hashable; cheap to compare)."""
        return frozenset(self._marked)

    @property
    def status(self) -> StepResult:
        """The result of the last step (before the first: the initial marking, nothing fired)."""
        return self._result

    @property
    def done(self) -> bool:
        """Whether the final marking is reached."""
        return self._marked == self._final

    def event_log(self) -> EventLog:
        """Every transition fired since the start (or the last :meth:`reset`)."""
        ts = self._c.transitions
        return EventLog(
            self._c.net.name,
            tuple(
                Event(k, t, ts[ti].name, ts[ti].kind, ts[ti].segment, el, er, pl, pr)
                for k, t, ti, el, er, pl, pr in self._log
            ),
        )

    # -- the step ----------------------------------------------------------------------

    def _set_candidates(self, cands: tuple[int, ...]) -> None:
        """The candidates of the current marking and, in net order, the guards of those
        enabled by it (what a step that fires nothing evaluates)."""
        self._cands = cands
        pre, marked, guards = self._pre, self._marked, self._guards
        self._enabled = tuple(guards[ti] for ti in cands if pre[ti] <= marked)

    def step(
        self, t: float, e_left: float, e_right: float, phi_left: float, phi_right: float
    ) -> StepResult:
        """Fire every transition whose guard holds until none is enabled; see module docs.

        ``t`` [s] is the control step's time, ``e_*`` [m] the hands' translational errors
        against their targets of the last step, ``phi_*`` in [0, 1] their phases.
        """
        env = [e_left, e_right, phi_left, phi_right]
        # most steps fire nothing: then the enabled transitions' guards (pure functions of
        # the inputs) are all the cascade below would evaluate
        for g in self._enabled:
            if g is None or g(env):
                return self._cascade(t, env)
        self._steps += 1
        return self._result

    def _cascade(self, t: float, env: list[float]) -> StepResult:
        """The step of :meth:`step` where at least one transition fires."""
        marked = self._marked
        pre = self._pre
        guards = self._guards
        fired: list[int] = []
        cands = self._cands
        while True:
            for ti in cands:
                if pre[ti] <= marked and ti not in fired:
                    g = guards[ti]
                    if g is None or g(env):
                        break
            else:
                break
            self._log.append((self._steps, t, ti, env[0], env[1], env[2], env[3]))
            fired.append(ti)
            marked -= pre[ti]
            post = self._post[ti]
            if post & marked:
                raise MarkingError(
                    f"{self._c.transitions[ti].name} marks a place twice",
                    self._c.marking_of(marked | post),
                    self._c.transitions[ti].name,
                )
            marked |= post
            for i in self._resets[ti]:
                env[i] = 0.0
            cands = self._c.candidates(marked)
        self._steps += 1
        if fired:
            self._set_candidates(cands)
            result = self._result = self._status(tuple(fired))
            # Later quiet steps return the same marking's status with nothing fired.
            self._result = self._status(())
            return result
        return self._result

    def _status(self, fired: tuple[int, ...]) -> StepResult:
        c = self._c
        hands: list[HandStatus | None] = [None, None]
        leader: Hand | None = None
        tokens = 0
        for p in self._marked:
            s = c.slot[p]
            if s < 2:
                hands[s] = c.status[p]
                tokens += 1
            elif s == 2:
                leader = c.lead[p]
        left, right = hands
        if left is None or right is None or tokens != 2:
            name = c.transitions[fired[-1]].name if fired else "(initial)"
            raise MarkingError(
                f"not one token per hand after {name}", c.marking_of(self._marked), name
            )
        return StepResult(
            left,
            right,
            leader,
            tuple(c.transitions[i].name for i in fired),
            self._marked == self._final,
        )


@dataclass(frozen=True)
class TraceStep:
    """One step of :func:`run_trace`: inputs (time [s], errors [m], phases), the result and
    the marking after the step."""

    t: float
    e_left: float
    e_right: float
    phi_left: float
    phi_right: float
    result: StepResult
    marking: Marking


def run_trace(
    scheduler: Scheduler,
    errors: Iterable[tuple[float, float]],
    dt: float = 0.001,
    *,
    stop_when_done: bool = True,
) -> tuple[TraceStep, ...]:
    """Step ``scheduler`` over an error trace ``(e_left, e_right)`` per step, integrating phases.

    Step ``i`` runs at ``t = i * dt`` [s]. After each step a hand's phase restarts at 0 when
    its segment changed, then grows by ``dt / duration`` of its segment while ``advances``
    (clipped at 1). Stops at the end of ``errors`` or, with ``stop_when_done``, once the
    final marking is reached. The scheduler continues from its current marking with phases
    0 (call :meth:`Scheduler.reset` first for a fresh run).

    >>> from itertools import repeat
    >>> from petrinet_bim.compose import SegmentKind, compose_kinds
    >>> from spatial_graph.vocabulary import Category
    >>> net = compose_kinds([SegmentKind(Category.UNI_L), SegmentKind(Category.UNCOORD_BI)])
    >>> trace = run_trace(Scheduler._unverified(net, (0.01, 0.02)), repeat((0.0, 0.0)))
    >>> len(trace), trace[-1].result.done
    (31, True)
    """
    if not dt > 0:
        raise ConfigurationError(f"dt must be > 0, got {dt}")
    durations = scheduler.durations
    phi = [0.0, 0.0]
    status = scheduler.status
    seg = [status.left.segment, status.right.segment]
    out: list[TraceStep] = []
    for i, (e_left, e_right) in enumerate(errors):
        t = i * dt
        result = scheduler.step(t, e_left, e_right, phi[0], phi[1])
        out.append(TraceStep(t, e_left, e_right, phi[0], phi[1], result, scheduler.marking))
        for h, st in enumerate((result.left, result.right)):
            if st.segment != seg[h]:
                seg[h] = st.segment
                phi[h] = 0.0
            if st.advances:
                p = phi[h] + dt / durations[st.segment]
                phi[h] = 1.0 if p > 1.0 - 1e-9 else p
        if stop_when_done and result.done:
            break
    return tuple(out)
