"""The controller runs without MuJoCo: a plant of our own (Pinocchio forward dynamics) is
driven through the same interface, and ``controller`` never imports ``mujoco``."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

from controller.plant import Plant, SensedState
from controller.robot_model import HANDS, load_arm_model
from controller.task_controller import TaskController
from petrinet_bim.validation import validate_task
from spatial_graph.bundled import load_bundled
from spatial_graph.errors import ConfigurationError, DivergenceError


class PinocchioPlant:
    """A rigid-body plant on Pinocchio (semi-implicit Euler, joint damping 1 Nms/rad): what
    a user without MuJoCo, or with a real robot, would write."""

    def __init__(self, q0: np.ndarray, dt: float = 0.001) -> None:
        self.arm = load_arm_model("talos")
        self.model = self.arm.model
        self.data = self.model.createData()
        self.q = np.array(q0, dtype=float)
        self.v = np.zeros_like(self.q)
        self.tau = np.zeros_like(self.q)
        self.dt = dt
        self._time = 0.0
        self.state = SensedState.zeros(len(self.q))

    @property
    def time(self) -> float:
        return self._time

    def sense(self) -> SensedState:
        s = self.state
        s.time = self._time
        s.q[:] = self.q
        s.qvel[:] = self.v
        for k, hand in enumerate(HANDS):
            pose = self.arm.tcp_pose(self.q, hand)
            s.tcp_position[k] = pose[:3, 3]
            s.tcp_rotation[k] = pose[:3, :3]
            s.jacobian[k] = self.arm.jacobian(self.q, hand)
        s.bias[:] = pin.rnea(self.model, self.data, self.q, self.v, np.zeros_like(self.q))
        return s

    def apply(self, tau: np.ndarray) -> None:
        self.tau[:] = tau

    def step(self) -> None:
        a = pin.aba(self.model, self.data, self.q, self.v, self.tau - 1.0 * self.v)
        self.v += self.dt * a
        self.q += self.dt * self.v
        self._time += self.dt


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
    plant = PinocchioPlant(arm.nominal_q)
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
    plant = PinocchioPlant(arm.nominal_q)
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
