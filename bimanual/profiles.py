"""Robots of the Python API: which profile a task runs on, the bundled profiles, and the
check of a profile of one's own.

The robot of a task is, in this order: the ``robot`` the caller names (a bundled name, a
profile file or a :class:`~controller.profile.RobotProfile`), the task file's ``robot:``
key (a relative profile path there is relative to the task file), and
:data:`~controller.defaults.DEFAULT_ROBOT`. The command line follows the same rule, because
it calls :func:`choose_robot`.

Examples
--------
>>> [r.name for r in robots()]
['g1', 'pr2', 'talos']
>>> choose_robot(None).name
'talos'
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from controller.defaults import DEFAULT_ROBOT

if TYPE_CHECKING:
    from controller.profile import RobotProfile
    from sim.robot_check import CheckResult
    from spatial_graph.model import Task

__all__ = [
    "DEFAULT_ROBOT",
    "RobotCheck",
    "RobotInfo",
    "check_robot",
    "choose_robot",
    "robots",
]


def choose_robot(
    robot: str | Path | RobotProfile | None,
    task: Task | None = None,
    task_path: str | Path | None = None,
) -> RobotProfile:
    """The profile a task runs on (module docs). Raises
    :class:`~spatial_graph.errors.RobotError` for an unknown or broken profile."""
    from controller.profile import RobotProfile, load_profile

    if isinstance(robot, RobotProfile):
        return robot
    if robot is not None and str(robot):
        return load_profile(robot)
    named = task.robot if task is not None else None
    if named:
        if (named.endswith((".yaml", ".yml")) or "/" in named) and task_path is not None:
            path = Path(named)
            if not path.is_absolute():
                named = str(Path(task_path).resolve().parent / path)
        return load_profile(named)
    return load_profile(DEFAULT_ROBOT)


@dataclass(frozen=True)
class RobotInfo:
    """One bundled profile as ``robot list`` shows it: ``name``, the model file relative to
    its package, the number of arm joints per hand, the workspace frame, the push [N] its
    experiments use, and a description."""

    profile: RobotProfile

    @property
    def name(self) -> str:
        """The profile's name (what ``--robot`` takes)."""
        return self.profile.name

    def to_json(self) -> dict[str, object]:
        """One element of ``bimanual robot list --json``."""
        p = self.profile
        return {
            "name": p.name,
            "model": p.model.relative_path,
            "arm_joints": {"left": len(p.arms["left"]), "right": len(p.arms["right"])},
            "workspace": {"position": list(p.workspace.position), "rpy": list(p.workspace.rpy)},
            "push_N": p.experiments.push_N,
            "description": p.description,
        }


def robots() -> tuple[RobotInfo, ...]:
    """The bundled robot profiles, sorted by name."""
    from controller.profile import bundled_profile_names, load_profile

    return tuple(RobotInfo(load_profile(name)) for name in bundled_profile_names())


@dataclass(frozen=True)
class RobotCheck:
    """The checks of a robot profile (model compiles in MuJoCo and Pinocchio, kinematics
    and gravity agree, nominal posture collision-free and still): ``results`` in order."""

    profile: str
    results: tuple[CheckResult, ...]

    @property
    def ok(self) -> bool:
        """Every check passed."""
        return all(r.ok for r in self.results)

    def to_json(self) -> list[dict[str, object]]:
        """What ``bimanual robot check --json`` prints: per check its name, verdict and
        detail, and the numbers it measured (the grasp test's internal forces)."""
        return [
            {"check": r.name, "ok": r.ok, "detail": r.detail, **(r.values or {})}
            for r in self.results
        ]


def check_robot(profile: str | Path) -> RobotCheck:
    """Check a profile of one's own (a YAML path or a bundled name) in MuJoCo and
    Pinocchio; a profile that cannot be read is a failed first check, not an exception."""
    from sim.robot_check import check_robot as run_checks

    return RobotCheck(str(profile), tuple(run_checks(str(profile))))
