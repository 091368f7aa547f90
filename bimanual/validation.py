"""``bimanual.validate``: every check a task gets before anything moves.

In order, each only once the previous ones found nothing: the schema, numeric, unit and
spatial rules (Tables II and III, held objects), the temporal soundness of the composed
Petri net, and, when a robot is named (the ``robot`` argument, else the task file's
``robot:`` key), the kinematic feasibility along the nominal plan (codes ``unreachable``,
``too-fast``, ``collision``; with a scene or objects also the arms and held objects against
the scene's boxes, ``object`` for a resting object out of reach and ``force`` for held
weight and squeeze beyond the torque limits: :mod:`controller.feasibility_scene`). The
result is a :class:`Validation` whose :meth:`~Validation.to_json` is one element of
``bimanual validate --json``.

Examples
--------
>>> from spatial_graph.bundled import bundled_task_path
>>> check = validate(bundled_task_path("roll-dough"))
>>> check.valid, check.robot, len(check.task.segments)
(True, None, 4)
>>> check.validated.net.final
(('s3.L4', 1), ('s3.R4', 1))
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from spatial_graph.errors import (
    ArgumentTypeError,
    ErrorCode,
    Problem,
    TaskError,
    TaskInvalid,
    TaskUnreadable,
)

if TYPE_CHECKING:
    from controller.feasibility import FeasibilityReport
    from controller.profile import RobotProfile
    from petrinet_bim.validation import ValidatedTask
    from spatial_graph.model import Task

__all__ = ["TaskInfeasible", "Validation", "validate"]


class TaskInfeasible(TaskInvalid):
    """A logically valid task that the robot cannot do; ``problems`` are the feasibility
    problems (codes ``unreachable``, ``too-fast``, ``collision``, and for a task with a scene
    or objects ``object`` and ``force``, each with its time)."""


@dataclass(frozen=True)
class Validation:
    """The verdict on one task.

    ``file`` is the path as given (``None`` for a task given as a value), ``task`` the task
    when it could be built, ``problems`` every problem found, ``unreadable`` whether the
    file could not be read at all, ``robot`` the profile name whose kinematics were
    checked (``None``: not checked) and ``profile`` that profile.
    """

    file: str | None
    task: Task | None
    problems: tuple[Problem, ...]
    unreadable: bool = False
    robot: str | None = None
    profile: RobotProfile | None = field(default=None, repr=False, compare=False)
    _validated: ValidatedTask | None = field(default=None, repr=False, compare=False)

    @property
    def valid(self) -> bool:
        """True when the task was built and no problem was found."""
        return self.task is not None and not self.problems and not self.unreadable

    @property
    def sound(self) -> bool:
        """True when the spatial and temporal checks passed (feasibility problems, if any,
        say that the robot cannot do a task that is itself consistent)."""
        return self._validated is not None

    @property
    def validated(self) -> ValidatedTask:
        """The task as the proof object the scheduler takes; raises
        :class:`TaskInfeasible` when only the robot cannot do it and
        :class:`~spatial_graph.errors.TaskInvalid` for any other problem."""
        if self._validated is not None and not self.problems:
            return self._validated
        if self._validated is not None:
            raise TaskInfeasible(self.problems)
        raise TaskInvalid(self.problems)

    def describe(self) -> list[str]:
        """One line per problem, as ``bimanual validate`` prints them on stderr."""
        return [p.describe(self.file) for p in self.problems]

    def to_json(self) -> dict[str, object]:
        """One element of ``bimanual validate --json``."""
        return {
            "file": self.file,
            "valid": self.valid,
            "robot": self.robot,
            "errors": [p.to_json() for p in self.problems],
        }


def _logic(task: Task) -> tuple[tuple[Problem, ...], ValidatedTask | None]:
    """Spatial and temporal problems of a built task, and its proof object when clean."""
    from petrinet_bim.validation import validate_task

    try:
        validated = validate_task(task)
    except TaskInvalid as exc:
        return exc.problems, None
    except TaskError as exc:
        return (exc.as_problem(),), None
    problems = spec_problems(task)
    return (problems, None) if problems else ((), validated)


def spec_problems(task: Task) -> tuple[Problem, ...]:
    """The task file's ``specs:`` that do not parse against the signals of its runs (code
    ``spec``, the column and a caret in the message), and names used twice."""
    if not task.specs:
        return ()
    from sim.specs import signal_names
    from sim.stl import SpecError, parse_spec

    names = signal_names(task)
    problems: list[Problem] = []
    seen: set[str] = set()
    for spec in task.specs:
        if spec.name in seen:
            problems.append(
                Problem(ErrorCode.SPEC, f"spec {spec.name!r}: the name is used twice in specs:")
            )
        seen.add(spec.name)
        try:
            parse_spec(spec.formula, names)
        except SpecError as exc:
            problems.append(Problem(ErrorCode.SPEC, f"spec {spec.name!r}: {exc}"))
    return tuple(problems)


def validate(
    task_or_path: Task | ValidatedTask | Validation | str | Path,
    robot: str | Path | RobotProfile | None = None,
    *,
    feasibility: bool = True,
) -> Validation:
    """Check a task file (or a task value) as ``bimanual validate`` does (module docs).

    ``robot`` names the robot whose kinematics are checked; without it the task file's
    ``robot:`` key is used, and without either kinematics are not checked (``robot`` of
    the result is ``None``). Given a :class:`Validation`, only the kinematics are checked
    again (on ``robot``). ``feasibility=False`` skips the kinematic check even when a
    robot is named. Raises :class:`~spatial_graph.errors.RobotError` when the named
    profile cannot be read; problems of the task are returned, never raised.
    """
    from petrinet_bim.validation import ValidatedTask
    from spatial_graph.loader import analyse_file
    from spatial_graph.model import Task

    file: str | None = None
    if isinstance(task_or_path, Validation):  # the logic is known: (re)check the kinematics
        file, task = task_or_path.file, task_or_path.task
        validated = task_or_path._validated
        if validated is None:
            return task_or_path
        problems = ()
    elif isinstance(task_or_path, ValidatedTask):
        task: Task | None = task_or_path.task
        problems: tuple[Problem, ...] = ()
        validated: ValidatedTask | None = task_or_path
    elif isinstance(task_or_path, Task):
        task = task_or_path
        problems, validated = _logic(task)
    elif isinstance(task_or_path, str | Path):
        file = str(task_or_path)
        try:
            analysis = analyse_file(task_or_path)
        except TaskUnreadable as exc:
            return Validation(file, None, (Problem(ErrorCode.SCHEMA, exc.message),), True)
        task, problems, validated = analysis.task, analysis.problems, None
        if task is not None and not problems:
            problems, validated = _logic(task)
    else:
        raise ArgumentTypeError(
            f"validate takes a task file path, a Task, a ValidatedTask or a Validation, "
            f"got {type(task_or_path).__name__}"
        )
    named = robot is not None or (task is not None and bool(task.robot))
    if task is None or problems or not named or not feasibility:
        return Validation(file, task, problems, _validated=validated)
    from bimanual.profiles import choose_robot

    profile = choose_robot(robot, task, file)
    report = feasibility_report(task, profile)
    return Validation(file, task, report.problems, False, profile.name, profile, validated)


def feasibility_report(task: Task, profile: RobotProfile) -> FeasibilityReport:
    """The kinematic feasibility check of ``task`` on ``profile`` (no simulator needed)."""
    from controller.feasibility import check_feasibility

    return check_feasibility(task, profile)
