"""The impedance law: unit properties and short closed-loop runs on the simulated TALOS."""

from __future__ import annotations

import numpy as np
import pytest

from controller.gains import ImpedanceGains
from controller.impedance import ImpedanceController, impedance_torques
from controller.robot_model import HANDS, NOMINAL_ARM_Q, RobotModelError, load_arm_model
from sim.perturbation import Impulse, Perturbation
from sim.robot_loop import ArmLoop
from spatial_graph.vocabulary import Hand


def _pinocchio_inputs(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    arm = load_arm_model()
    jac = np.stack([arm.jacobian(q, h) for h in HANDS])
    poses = np.stack(arm.tcp_poses(q))
    return jac, poses, arm.gravity(q)


def test_zero_error_and_velocity_give_zero_task_wrench() -> None:
    q = NOMINAL_ARM_Q + 0.05
    jac, poses, gravity = _pinocchio_inputs(q)
    zero = np.zeros(14)
    out = impedance_torques(
        ImpedanceGains(), q, jac, poses[:, :3, 3], poses[:, :3, :3],
        poses[:, :3, 3], poses[:, :3, :3], q, zero, gravity,
    )  # fmt: skip
    assert np.abs(out.wrench).max() < 1e-9
    assert np.allclose(out.tau, gravity, atol=1e-9)  # posture = q: no null-space torque


def test_wrench_is_stiffness_times_error_and_null_torque_is_invisible() -> None:
    gains = ImpedanceGains()
    q = NOMINAL_ARM_Q + 0.05
    jac, poses, _ = _pinocchio_inputs(q)
    target = poses.copy()
    target[:, :3, 3] += (0.001, -0.002, 0.003)
    angle = 0.01
    rz = np.array(
        [[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]]
    )
    target[0, :3, :3] = rz @ poses[0, :3, :3]
    posture = q + 0.2  # far posture: a large null-space torque
    zero = np.zeros(14)
    out = impedance_torques(
        gains, posture, jac, poses[:, :3, 3], poses[:, :3, :3],
        target[:, :3, 3], target[:, :3, :3], q, zero, zero,
    )  # fmt: skip
    k = gains.translational_stiffness
    assert np.allclose(out.wrench[:, :3], k * np.array([0.001, -0.002, 0.003]))
    assert np.allclose(out.wrench[0, 3:], [0, 0, gains.rotational_stiffness * np.sin(angle)])
    # the null-space part produces no task wrench: J M^-1-free check, J (tau - J^T w) in null
    task_tau = out.wrench.reshape(12) @ jac.reshape(12, 14)
    null_tau = out.tau_unclipped - task_tau
    assert np.abs(null_tau).max() > 0.1
    for k_arm in range(2):
        block = jac[k_arm][:, 7 * k_arm : 7 * k_arm + 7]
        # null torque lies in the span of the null vector: orthogonal to the task rows' pinv
        proj = np.linalg.pinv(block.T) @ null_tau[7 * k_arm : 7 * k_arm + 7]
        assert np.abs(proj).max() < 1e-9


def test_torques_are_clipped_to_the_limits() -> None:
    gains = ImpedanceGains(torque_limits=(1.0,) * 14)
    q = NOMINAL_ARM_Q
    jac, poses, gravity = _pinocchio_inputs(q)
    target = poses.copy()
    target[:, :3, 3] += 0.2
    out = impedance_torques(
        gains, q, jac, poses[:, :3, 3], poses[:, :3, :3],
        target[:, :3, 3], target[:, :3, :3], q, np.zeros(14), gravity,
    )  # fmt: skip
    assert out.saturated
    assert np.abs(out.tau).max() == pytest.approx(1.0)


def test_bad_posture_and_scale_are_rejected() -> None:
    with pytest.raises(RobotModelError):
        ImpedanceController(ImpedanceGains(), np.zeros(3))
    ctrl = ImpedanceController(ImpedanceGains(), NOMINAL_ARM_Q)
    with pytest.raises(RobotModelError):
        ctrl.set_hand_stiffness_scale(-1.0, 1.0)


def _run(loop: ArmLoop, seconds: float) -> tuple[np.ndarray, float]:
    """Hold the initial poses; returns the max TCP displacement per hand [m], max |tau|/limit."""
    left, right = loop.initial_targets()
    start = np.stack([left[:3, 3], right[:3, 3]])
    worst = np.zeros(2)
    torque_ratio = 0.0
    for _ in range(int(seconds * 1000)):
        state = loop.step(left, right)
        assert np.all(np.isfinite(state.q))
        worst = np.maximum(worst, np.linalg.norm(state.tcp_position - start, axis=1))
        torque_ratio = max(
            torque_ratio, float(np.max(np.abs(state.control.tau) / loop.robot.torque_limits))
        )
    return worst, torque_ratio


def test_holds_pose_unperturbed_below_a_millimetre() -> None:
    worst, _ = _run(ArmLoop(seed=3), 1.0)
    assert worst.max() < 1e-3
    assert worst.max() > 0.0  # noise makes the run non-trivial


def test_same_seed_same_run_other_seed_other_run() -> None:
    def final(seed: int) -> np.ndarray:
        loop = ArmLoop(seed=seed)
        _run(loop, 0.05)
        return loop.data.qpos.copy()

    assert np.array_equal(final(1), final(1))
    assert not np.array_equal(final(1), final(2))


def test_small_push_displacement_matches_stiffness() -> None:
    gains = ImpedanceGains()
    push = 20.0
    loop = ArmLoop(seed=0, perturbations=[Perturbation(Hand.LEFT, 0.0, 2.0, (0.0, 0.0, -push))])
    left, right = loop.initial_targets()
    for _ in range(1500):
        state = loop.step(left, right)
    displacement = left[2, 3] - state.tcp_position[0, 2]
    assert displacement == pytest.approx(push / gains.translational_stiffness, rel=0.15)


@pytest.mark.parametrize("hand", [Hand.LEFT, Hand.RIGHT])
@pytest.mark.parametrize(
    "push",
    [
        lambda h: Perturbation(h, 0.1, 0.6, (0.0, 0.0, -100.0)),
        lambda h: Perturbation(h, 0.1, 0.6, (0.0, 300.0, 0.0)),
        lambda h: Impulse(h, 0.1, (0.0, 0.0, -3.0), duration=0.01),
    ],
    ids=["100N", "300N", "impulse"],
)
def test_stable_under_pushes(hand: Hand, push) -> None:  # type: ignore[no-untyped-def]
    loop = ArmLoop(seed=0, perturbations=[push(hand)])
    _, torque_ratio = _run(loop, 0.8)
    assert loop.warnings() == {}
    assert torque_ratio <= 1.0 + 1e-12


def test_100n_wrist_push_yields_centimetres_and_returns_without_reaching_a_limit() -> None:
    """The reference experiment's push (100 N in -z on the left wrist body) on the held
    nominal posture: displaced by a few centimetres (ARMAR-6: 38-50 mm), back within 2 mm
    0.5 s after release, and no arm joint at its limit, no contact, no torque clipped."""
    loop = ArmLoop(seed=0, perturbations=[Perturbation(Hand.LEFT, 0.1, 0.6, (0.0, 0.0, -100.0))])
    left, right = loop.initial_targets()
    lower, upper = loop.model.jnt_range[:, 0], loop.model.jnt_range[:, 1]
    margin = np.inf
    pushed = released = 0.0
    for _ in range(1100):
        state = loop.step(left, right)
        margin = min(margin, float(np.min(np.minimum(state.q - lower, upper - state.q))))
        assert loop.data.ncon == 0
        assert not state.control.saturated
        if abs(state.time - 0.599) < 5e-4:
            pushed = float(np.linalg.norm(state.tcp_position[0] - left[:3, 3]))
    released = float(np.linalg.norm(state.tcp_position[0] - left[:3, 3]))
    assert 0.020 < pushed < 0.080
    assert released < 0.002
    assert margin > 0.05
    assert loop.warnings() == {}
