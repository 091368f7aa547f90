"""The controller runs without MuJoCo: the Pinocchio plant (controller.pinocchio_plant) is
driven through the same interface by hand, and ``controller`` never imports ``mujoco``."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from controller.pinocchio_plant import PinocchioPlant
from controller.plant import Plant
from controller.robot_model import load_arm_model
from controller.task_controller import TaskController
from petrinet_bim.validation import validate_task
from spatial_graph.bundled import load_bundled
from spatial_graph.errors import ConfigurationError, DivergenceError


def _arm_settings(arm):  # type: ignore[no-untyped-def]
    """The controller settings that come from the arm model."""
    return dict(
        gains=arm.profile.impedance_gains(),
        torque_limits=arm.torque_limits,
        posture=arm.nominal_q,
        arm_sizes=arm.arm_sizes,
    )


def test_a_task_completes_on_a_plant_without_mujoco() -> None:
    validated = validate_task(load_bundled("uni-r"))
    arm = load_arm_model("talos")
    plant = PinocchioPlant(arm)
    assert isinstance(plant, Plant)
    start = plant.sense()
    targets = np.tile(np.eye(4), (2, 1, 1))
    targets[:, :3, :3] = start.tcp_rotation
    targets[:, :3, 3] = start.tcp_position
    ctrl = TaskController(validated, initial_targets=targets, **_arm_settings(arm))
    worst = 0.0
    for _ in range(int(1000 * (validated.task.duration + 0.5))):
        out = ctrl.update(plant.sense())
        plant.apply(out.tau)
        plant.step()
        worst = max(worst, *ctrl.errors)
        if ctrl.done:
            break
    assert ctrl.done
    # the right hand reached its last demonstrated waypoint
    goal = validated.task.segments[-1].right.waypoints[-1].pose.matrix()[:3, 3]
    assert np.linalg.norm(plant.sense().tcp_position[1] - goal) < 0.005
    assert worst < 0.02


def test_a_non_finite_measurement_is_a_divergence() -> None:
    validated = validate_task(load_bundled("uni-r"))
    arm = load_arm_model("talos")
    plant = PinocchioPlant(arm)
    s = plant.sense()
    ctrl = TaskController(
        validated, initial_targets=np.tile(np.eye(4), (2, 1, 1)), **_arm_settings(arm)
    )
    s.tcp_position[0, 0] = np.nan
    with pytest.raises(DivergenceError, match="non-finite"):
        ctrl.update(s)


def test_bad_settings_are_configuration_errors() -> None:
    validated = validate_task(load_bundled("uni-r"))
    arm = load_arm_model("talos")
    kwargs = _arm_settings(arm)
    with pytest.raises(ConfigurationError, match="dt"):
        TaskController(validated, dt=0.0, **kwargs)  # type: ignore[arg-type]
    with pytest.raises(ConfigurationError, match="ValidatedTask"):
        TaskController(load_bundled("uni-r"), **kwargs)  # type: ignore[arg-type]
    ctrl = TaskController(validated, **kwargs)  # type: ignore[arg-type]
    with pytest.raises(ConfigurationError, match="finite"):
        ctrl.hold(np.full((2, 4, 4), np.nan))


def test_controller_never_imports_mujoco() -> None:
    code = (
        "import sys, pkgutil, importlib, controller\n"
        "for m in pkgutil.iter_modules(controller.__path__):\n"
        "    importlib.import_module('controller.' + m.name)\n"
        "print('mujoco' in sys.modules)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "False"


def test_a_plant_filling_the_controllers_buffers_gives_the_same_run() -> None:
    """A plant that writes into :attr:`TaskController.sensed` (its TCP positions are the
    motion buffers' measured rows, ``q`` and ``qvel`` the impedance law's) and one that
    keeps buffers of its own drive the controller to bitwise the same torques and poses."""
    validated = validate_task(load_bundled("uni-r"))
    arm = load_arm_model("talos")
    ctrls, plants = [], []
    for shared in (True, False):
        ctrl = TaskController(
            validated, initial_targets=np.tile(np.eye(4), (2, 1, 1)), **_arm_settings(arm)
        )
        plant = PinocchioPlant(arm, state=ctrl.sensed if shared else None)
        ctrl.hold(plant.tcp_poses())
        ctrls.append(ctrl)
        plants.append(plant)
    assert plants[0].state.tcp_position is ctrls[0].sensed.tcp_position
    assert np.shares_memory(ctrls[0].sensed.tcp_position, ctrls[0].buffers.measured)
    assert not np.shares_memory(plants[1].state.tcp_position, ctrls[1].buffers.measured)
    for _ in range(1500):
        taus = []
        for ctrl, plant in zip(ctrls, plants, strict=True):
            out = ctrl.update(plant.sense())
            taus.append(out.tau.copy())
            plant.apply(out.tau)
            plant.step()
        assert np.array_equal(taus[0], taus[1])
        assert np.array_equal(ctrls[0].buffers.poses, ctrls[1].buffers.poses)
        assert ctrls[0].errors == ctrls[1].errors
    assert ctrls[0].phases[1] > 0.1
