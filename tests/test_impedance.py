"""The impedance law: unit properties and short closed-loop runs on the simulated TALOS."""

from __future__ import annotations

import numpy as np
import pytest

from controller.gains import ImpedanceGains
from controller.impedance import ImpedanceController, impedance_torques
from controller.robot_model import HANDS, load_arm_model
from sim.perturbation import Impulse, Perturbation
from sim.robot_loop import ArmLoop
from spatial_graph.errors import ConfigurationError
from spatial_graph.vocabulary import Hand

NOMINAL_ARM_Q = load_arm_model().nominal_q
LIMITS = load_arm_model().torque_limits
SIZES = (7, 7)


def _pinocchio_inputs(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    arm = load_arm_model()
    jac = np.stack([arm.jacobian(q, h) for h in HANDS])
    poses = np.stack(arm.tcp_poses(q))
    return jac, poses, arm.gravity(q)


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
        gains, posture, LIMITS, SIZES, jac, poses[:, :3, 3], poses[:, :3, :3],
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
    gains = ImpedanceGains()
    q = NOMINAL_ARM_Q
    jac, poses, gravity = _pinocchio_inputs(q)
    target = poses.copy()
    target[:, :3, 3] += 0.2
    out = impedance_torques(
        gains, q, np.ones(14), SIZES, jac, poses[:, :3, 3], poses[:, :3, :3],
        target[:, :3, 3], target[:, :3, :3], q, np.zeros(14), gravity,
    )  # fmt: skip
    assert out.saturated
    assert np.abs(out.tau_unclipped).max() > 1.0
    assert np.abs(out.tau).max() == pytest.approx(1.0)


@pytest.mark.parametrize("sizes", [(6, 8), (7, 7), (8, 7)])
def test_null_space_torque_is_invisible_for_any_arm_size(sizes: tuple[int, int]) -> None:
    """Arms of other sizes than 7 use the pseudo-inverse projector: the posture torque still
    leaves the task wrench unchanged (J^+T tau_null = 0 per arm)."""
    n_l, n_r = sizes
    n = n_l + n_r
    rng = np.random.default_rng(3)
    jac = np.zeros((2, 6, n))
    jac[0, :, :n_l] = rng.normal(size=(6, n_l))
    jac[1, :, n_l:] = rng.normal(size=(6, n_r))
    p = np.zeros((2, 3))
    r = np.tile(np.eye(3), (2, 1, 1))
    q = rng.normal(size=n)
    out = impedance_torques(
        ImpedanceGains(), q + 0.3, np.full(n, 1e3), sizes, jac, p, r, p, r, q, np.zeros(n),
        np.zeros(n),
    )  # fmt: skip
    null_tau = out.tau_unclipped
    assert np.abs(out.wrench).max() == 0.0
    for block, cols in ((jac[0][:, :n_l], slice(0, n_l)), (jac[1][:, n_l:], slice(n_l, n))):
        if block.shape[1] > 6:
            assert np.abs(null_tau[cols]).max() > 1e-3  # a redundant arm gets a posture torque
        assert np.abs(np.linalg.pinv(block.T) @ null_tau[cols]).max() < 1e-6


def test_bad_posture_limits_and_scale_are_rejected() -> None:
    with pytest.raises(ConfigurationError, match="posture"):
        ImpedanceController(ImpedanceGains(), np.zeros(3), LIMITS, SIZES)
    with pytest.raises(ConfigurationError, match="torque limits"):
        ImpedanceController(ImpedanceGains(), NOMINAL_ARM_Q, np.zeros(14), SIZES)
    ctrl = ImpedanceController(ImpedanceGains(), NOMINAL_ARM_Q, LIMITS, SIZES)
    with pytest.raises(ConfigurationError):
        ctrl.set_hand_stiffness_scale(-1.0, 1.0)


def _run(loop: ArmLoop, seconds: float) -> np.ndarray:
    """Hold the initial poses; returns the max TCP displacement per hand [m]."""
    left, right = loop.initial_targets()
    start = np.stack([left[:3, 3], right[:3, 3]])
    worst = np.zeros(2)
    for _ in range(int(seconds * 1000)):
        state = loop.step(left, right)
        assert np.all(np.isfinite(state.q))
        worst = np.maximum(worst, np.linalg.norm(state.tcp_position - start, axis=1))
    return worst


def test_holds_pose_unperturbed_below_a_millimetre() -> None:
    worst = _run(ArmLoop(seed=3), 1.0)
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
    gains = load_arm_model().profile.impedance_gains()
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
    left, right = loop.initial_targets()
    start = (left if hand is Hand.LEFT else right)[:3, 3].copy()
    for _ in range(1000):
        state = loop.step(left, right)
    assert loop.warnings() == {}
    # 0.4 s after the push the hand is back within 5 mm of where it was held
    assert np.linalg.norm(state.tcp_position[HANDS.index(hand)] - start) < 0.005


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
