"""Shared by the per-robot modules: the category specs of every bundled task hold in an
unperturbed run (one module per robot, so that the suite's workers share them out)."""

from __future__ import annotations

from bimanual import simulate
from spatial_graph.bundled import bundled_task_names, bundled_task_path


def broken_category_specs(robot: str) -> list[tuple[str, str, float, float | None]]:
    """(task, spec, robustness, first violation) of every category spec that fails in an
    unperturbed seed-0 run of a bundled task on ``robot``; also fails runs that do not
    complete."""
    broken = []
    for name in bundled_task_names():
        run = simulate(bundled_task_path(name), robot=robot, feasibility=False)
        assert run.outcome == "completed", (robot, name, run.cause)
        assert run.specs, (robot, name)
        broken += [
            (name, v.spec.name, v.robustness, v.first_violation_s)
            for v in run.specs
            if not v.satisfied
        ]
    return broken
