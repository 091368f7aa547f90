"""Shared by the per-robot modules: the category specs of every bundled task hold in an
unperturbed run (one module per robot, so that the suite's workers share them out)."""

from __future__ import annotations

from bimanual import simulate
from spatial_graph.bundled import bundled_task_names, bundled_task_path

#: (robot, bundled task) pairs outside that robot's workspace, and why: a task's poses are
#: for one robot's workspace (TALOS's), and these are not feasible on the other robot. The
#: tests that run every bundled task on every robot skip them, and a test checks that they
#: are still infeasible (so that an entry cannot outlive its reason).
ROBOT_EXCEPTIONS: dict[tuple[str, str], str] = {
    ("g1", "tray-table-to-shelf"): "the shelf (TCPs at x = 0.54 m) is beyond g1's reach",
    ("g1", "jar-lid"): "the lid on the jar (TCP at z = 0.21 m) is beyond g1's reach",
    ("pr2", "jar-lid"): "pr2's right arm cannot turn the lid at the jar's top (out of reach)",
}


def tasks_for(robot: str) -> list[str]:
    """The bundled tasks that ``robot`` is expected to run (all but its
    :data:`ROBOT_EXCEPTIONS`)."""
    return [n for n in bundled_task_names() if (robot, n) not in ROBOT_EXCEPTIONS]


def broken_category_specs(robot: str) -> list[tuple[str, str, float, float | None]]:
    """(task, spec, robustness, first violation) of every category spec that fails in an
    unperturbed seed-0 run of a bundled task on ``robot`` (but its
    :data:`ROBOT_EXCEPTIONS`); also fails runs that do not complete."""
    broken = []
    for name in tasks_for(robot):
        run = simulate(bundled_task_path(name), robot=robot, feasibility=False)
        assert run.outcome == "completed", (robot, name, run.cause)
        assert run.specs, (robot, name)
        broken += [
            (name, v.spec.name, v.robustness, v.first_violation_s)
            for v in run.specs
            if not v.satisfied
        ]
    return broken
