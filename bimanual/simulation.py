"""``bimanual.simulate``: a validated task run on a simulated robot.

The robot is the ``robot`` argument, else the one the validation checked, else the task
file's ``robot:`` key, else the default (:func:`bimanual.profiles.choose_robot`). Unless
``feasibility=False``, a task the robot cannot do is refused with
:class:`~bimanual.validation.TaskInfeasible` before anything moves, as the command line
refuses it. The result is a :class:`sim.runner.SimResult`.

Examples
--------
>>> from spatial_graph.bundled import bundled_task_path
>>> run = simulate(bundled_task_path("uni-r"), seed=0)
>>> run.outcome, run.robot
('completed', 'talos')
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from bimanual.validation import TaskInfeasible, Validation, validate
from spatial_graph.errors import TaskUnreadable

if TYPE_CHECKING:
    from controller.profile import RobotProfile
    from petrinet_bim.validation import ValidatedTask
    from sim.perturbation import Impulse, Perturbation
    from sim.runner import SimConfig, SimResult
    from sim.specs import Spec
    from spatial_graph.model import Task

__all__ = ["as_specs", "prepare", "simulate"]


def prepare(
    task: Validation | ValidatedTask | Task | str | Path,
    robot: str | Path | RobotProfile | None = None,
    *,
    feasibility: bool = True,
) -> Validation:
    """The validation a run starts from: the logic checked, the robot chosen and its
    kinematics checked on it. Raises :class:`~spatial_graph.errors.TaskInvalid` for an
    invalid task, :class:`~spatial_graph.errors.TaskUnreadable` for a file that cannot
    be read and, unless ``feasibility=False``, :class:`TaskInfeasible` when the robot
    cannot do it (with ``feasibility=False`` the problems stay in the result as
    warnings)."""
    from bimanual.profiles import choose_robot

    v = task if isinstance(task, Validation) else validate(task, feasibility=False)
    if v.unreadable:
        raise TaskUnreadable(v.problems[0].message)
    if not v.sound:
        v.validated  # noqa: B018 - raises TaskInvalid with every problem
    chosen = robot if robot is not None else v.profile
    profile = choose_robot(chosen, v.task, v.file)
    if v.profile != profile:
        v = validate(v, profile)
    if v.problems and feasibility:
        raise TaskInfeasible(v.problems)
    return v


def simulate(
    task: Validation | ValidatedTask | Task | str | Path,
    perturbations: Sequence[Perturbation | Impulse] = (),
    robot: str | Path | RobotProfile | None = None,
    seed: int = 0,
    *,
    feasibility: bool = True,
    config: SimConfig | None = None,
    progress: Callable[[float], None] | None = None,
    specs: Sequence[str | Spec] = (),
    category_specs: bool = True,
) -> SimResult:
    """Run ``task`` (a validation, a validated task, a task or a task file) on the
    simulated robot with ``perturbations`` (pushes on the wrists) and ``seed`` (initial
    posture and sensor noise); see the module docs for the robot and the feasibility
    gate. ``config`` sets gains, motion parameters, noise and the stall time;
    ``progress`` is called about every 100 ms of simulated time with that time [s].

    The result's ``specs`` are the verdicts of the category specs (unless
    ``category_specs=False``), the task file's ``specs:`` and ``specs`` (formulas, named
    by their text, or :class:`sim.specs.Spec` values), as ``simulate --spec`` checks
    them; a formula that does not parse raises :class:`sim.stl.SpecError` before the run."""
    from sim.runner import simulate as run_on_mujoco

    v = prepare(task, robot, feasibility=feasibility)
    return run_on_mujoco(
        v._validated,  # type: ignore[arg-type]
        perturbations,
        seed=seed,
        config=config,
        progress=progress,
        robot=v.profile,
        specs=as_specs(specs),
        category_specs=category_specs,
    )


def as_specs(specs: Sequence[str | Spec]) -> tuple[Spec, ...]:
    """``specs`` as :class:`sim.specs.Spec` values: a formula text becomes a spec named by
    its text, source ``cli``."""
    from sim.specs import Spec
    from spatial_graph.errors import ArgumentTypeError

    if isinstance(specs, str):
        raise ArgumentTypeError("specs is a list of formulas; wrap a single one: [formula]")
    out = []
    for s in specs:
        if isinstance(s, Spec):
            out.append(s)
        elif isinstance(s, str):
            out.append(Spec(s.strip(), s, "cli"))
        else:
            raise ArgumentTypeError(
                f"a spec is a formula text or a sim.specs.Spec, got {type(s).__name__}"
            )
    return tuple(out)
