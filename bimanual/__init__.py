"""bimanual: category-based bimanual manipulation, from a task file to a simulated robot.

The Python API. Every command of the ``bimanual`` command line is a thin shell over these
names, so a result from Python equals the command's ``--json`` output for the same inputs.

>>> import bimanual
>>> check = bimanual.validate(bimanual.bundled_task("roll-dough"))
>>> check.valid, check.to_json()["errors"]
(True, [])
>>> bimanual.verify(check).holds
True

Names are loaded on first use, so ``import bimanual`` (and the command line's ``--help``)
stays light: validating, verifying nets and inferring never load the simulator.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

#: public name -> (module, attribute)
_EXPORTS: dict[str, tuple[str, str]] = {
    # tasks
    "load_task": ("spatial_graph.loader", "load_task"),
    "Task": ("spatial_graph.model", "Task"),
    "Hand": ("spatial_graph.vocabulary", "Hand"),
    "Category": ("spatial_graph.vocabulary", "Category"),
    # validation
    "validate": ("bimanual.validation", "validate"),
    "Validation": ("bimanual.validation", "Validation"),
    "TaskInfeasible": ("bimanual.validation", "TaskInfeasible"),
    # nets
    "verify": ("bimanual.nets", "verify"),
    "NetVerdict": ("bimanual.nets", "NetVerdict"),
    "NetRefused": ("bimanual.nets", "NetRefused"),
    "load_net": ("bimanual.nets", "load_net"),
    "read_properties": ("bimanual.nets", "read_properties"),
    "PropertyVerdict": ("bimanual.nets", "PropertyVerdict"),
    "UnsupportedProperty": ("bimanual.nets", "UnsupportedProperty"),
    "PropertyError": ("petrinet_bim.properties.syntax", "PropertyError"),
    # simulation
    "simulate": ("bimanual.simulation", "simulate"),
    "Perturbation": ("sim.perturbation", "Perturbation"),
    "Impulse": ("sim.perturbation", "Impulse"),
    "SimConfig": ("sim.runner", "SimConfig"),
    "SimResult": ("sim.runner", "SimResult"),
    "write_outputs": ("bimanual.outputs", "write_outputs"),
    # falsification
    "falsify": ("bimanual.falsification", "falsify"),
    "FalsificationResult": ("bimanual.falsification", "FalsificationResult"),
    # inference
    "infer": ("bimanual.inference", "infer"),
    "InferredTask": ("bimanual.inference", "InferredTask"),
    # robots
    "robots": ("bimanual.profiles", "robots"),
    "choose_robot": ("bimanual.profiles", "choose_robot"),
    "check_robot": ("bimanual.profiles", "check_robot"),
    "load_profile": ("controller.profile", "load_profile"),
    "RobotProfile": ("controller.profile", "RobotProfile"),
    "DEFAULT_ROBOT": ("controller.defaults", "DEFAULT_ROBOT"),
    # experiments and studies
    "experiment": ("bimanual.studies", "experiment"),
    "sweep": ("bimanual.studies", "sweep"),
    "ExperimentInfeasible": ("bimanual.studies", "ExperimentInfeasible"),
    # errors
    "BimanualError": ("spatial_graph.errors", "BimanualError"),
    "TaskError": ("spatial_graph.errors", "TaskError"),
    "TaskInvalid": ("spatial_graph.errors", "TaskInvalid"),
    "TaskUnreadable": ("spatial_graph.errors", "TaskUnreadable"),
    "RobotError": ("spatial_graph.errors", "RobotError"),
    "ConfigurationError": ("spatial_graph.errors", "ConfigurationError"),
    "ErrorCode": ("spatial_graph.errors", "ErrorCode"),
    "Problem": ("spatial_graph.errors", "Problem"),
}

__all__ = [
    "BimanualError",
    "Category",
    "ConfigurationError",
    "DEFAULT_ROBOT",
    "ErrorCode",
    "ExperimentInfeasible",
    "FalsificationResult",
    "Hand",
    "Impulse",
    "InferredTask",
    "NetRefused",
    "NetVerdict",
    "Perturbation",
    "Problem",
    "PropertyError",
    "PropertyVerdict",
    "RobotError",
    "RobotProfile",
    "SimConfig",
    "SimResult",
    "Task",
    "TaskError",
    "TaskInfeasible",
    "TaskInvalid",
    "TaskUnreadable",
    "UnsupportedProperty",
    "Validation",
    "bundled_task",
    "bundled_tasks",
    "check_robot",
    "choose_robot",
    "experiment",
    "falsify",
    "infer",
    "load_net",
    "load_profile",
    "load_task",
    "read_properties",
    "robots",
    "simulate",
    "sweep",
    "validate",
    "verify",
    "write_outputs",
]

if TYPE_CHECKING:  # for type checkers and editors; at run time names load lazily
    from bimanual.falsification import FalsificationResult, falsify
    from bimanual.inference import InferredTask, infer
    from bimanual.nets import (
        NetRefused,
        NetVerdict,
        PropertyVerdict,
        UnsupportedProperty,
        load_net,
        read_properties,
        verify,
    )
    from bimanual.outputs import write_outputs
    from bimanual.profiles import check_robot, choose_robot, robots
    from bimanual.simulation import simulate
    from bimanual.studies import ExperimentInfeasible, experiment, sweep
    from bimanual.validation import TaskInfeasible, Validation, validate
    from controller.defaults import DEFAULT_ROBOT
    from controller.profile import RobotProfile, load_profile
    from petrinet_bim.properties.syntax import PropertyError
    from sim.perturbation import Impulse, Perturbation
    from sim.runner import SimConfig, SimResult
    from spatial_graph.errors import (
        BimanualError,
        ConfigurationError,
        ErrorCode,
        Problem,
        RobotError,
        TaskError,
        TaskInvalid,
        TaskUnreadable,
    )
    from spatial_graph.loader import load_task
    from spatial_graph.model import Task
    from spatial_graph.vocabulary import Category, Hand


def __getattr__(name: str) -> Any:
    try:
        module, attr = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module 'bimanual' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), attr)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])


def bundled_task(name: str) -> Path:
    """The path of a bundled task file (``roll-dough``, ``sym-leader-switch``...; see
    :func:`bundled_tasks`)."""
    from spatial_graph.bundled import bundled_task_path

    return bundled_task_path(name)


def bundled_tasks() -> tuple[str, ...]:
    """The names of the bundled task files."""
    from spatial_graph.bundled import bundled_task_names

    return tuple(bundled_task_names())
