"""The columns of a run's trace (``trace.csv``), in order: one module with no heavy imports,
so that the spec checks of ``bimanual validate`` know a run's signals without MuJoCo.

Examples
--------
>>> TRACE_COLUMNS[:4]
('t', 'desired_L_x', 'desired_L_y', 'desired_L_z')
>>> object_columns("rolling-pin")[-3:]
('rolling-pin_m_int', 'rolling-pin_grasp_L', 'rolling-pin_grasp_R')
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from spatial_graph.model import Task

__all__ = ["OBJECT_FIELDS", "TRACE_COLUMNS", "has_scene", "object_columns", "traced_objects"]

#: The columns every run has (units in docs/cli.md), objects' columns follow.
TRACE_COLUMNS: tuple[str, ...] = (
    "t",
    *(
        f"{what}_{h}_{a}"
        for h in "LR"
        for what in ("desired", "computed", "measured")
        for a in "xyz"
    ),
    "e_a_L",
    "e_a_R",
    "e_rel",
    "e_L",
    "e_R",
    "phi_L",
    "phi_R",
    "segment_L",
    "segment_R",
    "mode_L",
    "mode_R",
    "leader",
    "e_rot_L_deg",
    "e_rot_R_deg",
    "e_rel_rot_deg",
    "push_L_N",
    "push_R_N",
)

#: Per traced object its columns, each prefixed with ``<name>_`` in the trace.
OBJECT_FIELDS: tuple[str, ...] = (
    "x",
    "y",
    "z",
    "qw",
    "qx",
    "qy",
    "qz",
    "f_net_x",
    "f_net_y",
    "f_net_z",
    "m_net_x",
    "m_net_y",
    "m_net_z",
    "f_int",
    "m_int",
    "grasp_L",
    "grasp_R",
)


def object_columns(name: str) -> tuple[str, ...]:
    """The trace columns of the object called ``name``."""
    return tuple(f"{name}_{f}" for f in OBJECT_FIELDS)


def has_scene(task: Task) -> bool:
    """True when ``task`` declares objects or fixed boxes (a table, shelves): it then runs
    on a scene model."""
    return bool(task.objects) or (task.scene is not None and bool(task.scene.fixed_boxes()))


def traced_objects(task: Task) -> tuple[str, ...]:
    """The objects whose columns a run of ``task`` has: every declared one on a scene."""
    return tuple(o.name for o in task.objects) if has_scene(task) else ()
