"""Typed errors of the toolkit: every problem carries a stable code and its location.

:class:`BimanualError` is the root of every error the toolkit raises on purpose; each one
carries ``code`` (an :class:`ErrorCode`) and ``message``, so a caller that catches
``BimanualError`` never sees a traceback from bad input. The tree (subclasses also keep the
builtin base callers may catch, in brackets):

* :class:`TaskError` (a task file): :class:`TaskInvalid`, :class:`TaskUnreadable`,
  :class:`UnknownBundledTask` [KeyError], :class:`UnknownCategory` [ValueError],
  ``controller.trajectory.TrajectoryError``, ``controller.motion.MotionError``;
* :class:`RobotError` (a robot profile or model);
* :class:`ConfigurationError` [ValueError] (a setting or argument out of range):
  :class:`ArgumentTypeError` [TypeError] (an argument of the wrong type),
  :class:`UnknownKey` [KeyError] (a name that is not among the valid ones),
  ``controller.gains.GainsError``, ``bimanual.experiments.study.StudyError``,
  ``bimanual.experiments.extras.MissingExtraError``;
* :class:`DivergenceError` (a run that left the physical bounds);
* ``spatial_graph.files.OutputError`` [ValueError] (an output that cannot be written as
  asked, such as NaN in JSON);
* ``petrinet_bim.net.NetError`` [ValueError] (a structurally broken net);
* ``petrinet_bim.pnml.PnmlError`` [ValueError] (a PNML file):  ``PnmlRefused``,
  ``PnmlUnsupported``;
* ``petrinet_bim.reachability.ExplorationError`` (state-space exploration):
  ``StateSpaceTooLarge``, ``UnboundedNet``;
* ``petrinet_bim.compiled.SchedulerError`` (the token game): ``CompileError``
  [also ``NetError``], ``MarkingError``, ``petrinet_bim.eventlog.ReplayError``,
  ``petrinet_bim.eventlog.EventLogUnreadable`` [ValueError],
  ``petrinet_bim.scheduler.NotValidated`` [TypeError];
* ``petrinet_bim.analysis.CheckFailed`` [AssertionError] (a check used as an assertion);
* ``petrinet_bim.draw.DrawError`` [ValueError] (a net drawing that cannot be made);
* ``sim.render.RenderUnavailable`` and ``sim.replay.ReplayUnavailable`` [RuntimeError]
  (an optional capability missing here);
* ``bimanual.experiments.parallel.JobError`` [RuntimeError] (a job of a parallel run raised).

Examples
--------
>>> p = Problem(ErrorCode.CONTRADICTION, "trajectory global, goal unspecified", 3, "roll",
...             Hand.LEFT)
>>> p.describe("task.yaml")
"task.yaml: segment 3 'roll': hand left: [contradiction] trajectory global, goal unspecified"
>>> err = TaskInvalid([p])
>>> isinstance(err, BimanualError), err.code.value, err.segment
(True, 'contradiction', 3)
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from spatial_graph.vocabulary import Hand

__all__ = [
    "ArgumentTypeError",
    "BimanualError",
    "ConfigurationError",
    "DivergenceError",
    "ErrorCode",
    "Problem",
    "RobotError",
    "TaskError",
    "TaskInvalid",
    "TaskUnreadable",
    "UnknownBundledTask",
    "UnknownCategory",
    "UnknownKey",
    "caret_line",
]


class ErrorCode(str, Enum):
    """Stable problem codes; ``docs/errors.md`` explains each with an example line."""

    SCHEMA = "schema"
    NUMERIC = "numeric"
    CONTRADICTION = "contradiction"
    UNDERSPECIFIED = "underspecified"
    CATEGORY_MISMATCH = "category-mismatch"
    NO_ACTION = "no-action"
    GROUNDING = "grounding"
    SYNC = "sync"
    UNITS = "units"
    OBJECT = "object"
    FORCE = "force"
    THRESHOLD = "threshold"
    WAYPOINTS = "waypoints"
    TEMPORAL = "temporal"
    UNREACHABLE = "unreachable"
    TOO_FAST = "too-fast"
    COLLISION = "collision"
    # codes of errors that are not problems of a task file
    ROBOT = "robot"
    CONFIG = "config"
    DIVERGED = "diverged"
    OUTPUT = "output"
    NET = "net"
    EXPLORATION = "exploration"
    SCHEDULER = "scheduler"
    CHECK = "check"
    DRAW = "draw"
    UNAVAILABLE = "unavailable"
    JOB = "job"
    PROPERTY = "property"
    SPEC = "spec"
    # codes of a PNML file that cannot be read (``PnmlError.code``; the CLI prints the value)
    PNML_SYNTAX = "syntax"
    PNML_MARKING = "marking"
    PNML_INSCRIPTION = "inscription"
    PNML_ARC = "arc"
    PNML_STRUCTURE = "structure"
    PNML_CAPACITY = "capacity"
    PNML_REFUSED = "refused"
    PNML_UNSUPPORTED = "unsupported"


@dataclass(frozen=True)
class Problem:
    """One problem found in a task: code, 1-based segment index and name, hand, sentence."""

    code: ErrorCode
    message: str
    segment: int | None = None
    segment_name: str | None = None
    hand: Hand | None = None
    time: float | None = None
    """Seconds from task start where a feasibility problem happens (``None`` otherwise)."""

    def to_json(self) -> dict[str, object]:
        """The ``validate --json`` shape of one problem."""
        return {
            "segment": self.segment,
            "hand": self.hand.value if self.hand is not None else None,
            "code": self.code.value,
            "message": self.message,
            "time": None if self.time is None else round(self.time, 4),
        }

    def describe(self, file: str | None = None) -> str:
        """One human-readable line naming file, segment, hand and code."""
        parts = []
        if file is not None:
            parts.append(file)
        if self.segment is not None:
            name = f" {self.segment_name!r}" if self.segment_name else ""
            parts.append(f"segment {self.segment}{name}")
        if self.hand is not None:
            parts.append(f"hand {self.hand.value}")
        if self.time is not None:
            parts.append(f"t = {self.time:.2f} s")
        where = ": ".join(parts)
        prefix = f"{where}: " if where else ""
        return f"{prefix}[{self.code.value}] {self.message}"


def caret_line(text: str, column: int) -> str:
    """The line of ``text`` holding the 1-based ``column``, indented, with a caret under
    that column: how the parsers of formulas (properties, specs) point at an error.

    >>> print(caret_line("always(e_rell < 1)", 8))
      always(e_rell < 1)
             ^
    """
    start = text.rfind("\n", 0, column - 1) + 1
    end = text.find("\n", start)
    line = text[start : end if end >= 0 else len(text)]
    return f"  {line}\n  {' ' * (column - 1 - start)}^"


class BimanualError(Exception):
    """Root of every error the toolkit raises on purpose; ``code`` (an :class:`ErrorCode`)
    and ``message`` say what went wrong. Children: :class:`TaskError` (a task file),
    :class:`RobotError` (a robot profile or model), :class:`ConfigurationError` (a setting
    given to the controller or the simulation), :class:`DivergenceError` (a run whose state
    left the physical bounds), and the errors of the other layers listed in the module
    docstring.

    A subclass that mixes in a builtin exception (``class NetError(BimanualError,
    ValueError)``) calls ``BimanualError.__init__(self, code, message)``; the builtin then
    gets ``message`` as its only argument, so ``str(exc)`` is the message."""

    def __init__(self, code: ErrorCode, message: str) -> None:
        super().__init__(message)
        self.code = code
        self.message = message


class RobotError(BimanualError):
    """A robot profile or model that cannot be used (missing file, unknown joint...)."""

    def __init__(self, message: str) -> None:
        super().__init__(ErrorCode.ROBOT, message)


class ConfigurationError(BimanualError, ValueError):
    """A controller or simulation setting out of range (gains, noise, shapes of inputs), or
    an argument of the API out of range; also a ``ValueError``."""

    def __init__(self, message: str) -> None:
        BimanualError.__init__(self, ErrorCode.CONFIG, message)


class ArgumentTypeError(ConfigurationError, TypeError):
    """An argument of the API of the wrong type (code ``config``; also a ``TypeError``)."""


class UnknownKey(ConfigurationError, KeyError):
    """A name or key asked for that is not among the valid ones (code ``config``; also a
    ``KeyError``, whose ``str()`` would quote the message: this one returns it as is)."""

    def __str__(self) -> str:
        return self.message


class DivergenceError(BimanualError):
    """A simulation whose state became non-finite or left its physical bounds."""

    def __init__(self, message: str, time: float | None = None) -> None:
        super().__init__(ErrorCode.DIVERGED, message)
        self.time = time


class TaskError(BimanualError):
    """An error in a task; carries ``code``, ``segment`` and ``hand``."""

    def __init__(
        self,
        code: ErrorCode,
        message: str,
        segment: int | None = None,
        hand: Hand | None = None,
        segment_name: str | None = None,
    ) -> None:
        super().__init__(code, message)
        self.segment = segment
        self.hand = hand
        self.segment_name = segment_name

    def as_problem(self) -> Problem:
        """This error as a :class:`Problem`."""
        return Problem(self.code, self.message, self.segment, self.segment_name, self.hand)


class TaskInvalid(TaskError):
    """A task with one or more problems; ``problems`` lists all of them."""

    def __init__(self, problems: tuple[Problem, ...] | list[Problem]) -> None:
        problems = tuple(problems)
        if not problems:  # a misuse of this class by the toolkit itself, never by input
            raise ValueError("TaskInvalid needs at least one problem")
        first = problems[0]
        super().__init__(first.code, first.message, first.segment, first.hand, first.segment_name)
        self.problems = problems

    def __str__(self) -> str:
        return "\n".join(p.describe() for p in self.problems)


class TaskUnreadable(TaskError):
    """A file that cannot be read at all (missing, a directory, too large): exit code 2."""

    def __init__(self, message: str) -> None:
        super().__init__(ErrorCode.SCHEMA, message)


class UnknownBundledTask(TaskError, KeyError):
    """A bundled task name that is not one (code ``schema``; also a ``KeyError``, whose
    ``str()`` would quote the message: this one returns it as is)."""

    def __init__(self, message: str) -> None:
        TaskError.__init__(self, ErrorCode.SCHEMA, message)

    def __str__(self) -> str:
        return self.message


class UnknownCategory(TaskError, ValueError):
    """A category name that is not one (code ``schema``; also a ``ValueError``)."""

    def __init__(self, message: str) -> None:
        TaskError.__init__(self, ErrorCode.SCHEMA, message)
