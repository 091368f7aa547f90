"""Pinocchio and MuJoCo agree on the arm kinematics and gravity (joints mapped by name)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from controller.robot_model import (
    HANDS,
    NOMINAL_ARM_Q,
    NOMINAL_IK_SEED,
    RobotModelError,
    inverse_kinematics,
    load_arm_model,
    nominal_tcp_targets,
)
from sim.robot import load_robot


def _random_configurations(n: int) -> np.ndarray:
    arm = load_arm_model()
    rng = np.random.default_rng(1)
    return rng.uniform(arm.q_lower, arm.q_upper, size=(n, arm.nq))


def _mujoco_state(q_arm: np.ndarray) -> tuple[load_robot, mujoco.MjData]:
    robot = load_robot()
    data = mujoco.MjData(robot.model)
    # map by name: Pinocchio's arm order -> MuJoCo qpos addresses
    arm = load_arm_model()
    for i, name in enumerate(arm.joint_names):
        data.qpos[robot.model.joint(name).qposadr[0]] = q_arm[i]
    mujoco.mj_forward(robot.model, data)
    return robot, data


@pytest.mark.parametrize("q", list(_random_configurations(10)))
def test_fk_and_gravity_agree(q: np.ndarray) -> None:
    arm = load_arm_model()
    robot, data = _mujoco_state(q)
    for hand in HANDS:
        pose = arm.tcp_pose(q, hand)
        site = robot.tcp_site_id(hand)
        assert np.allclose(pose[:3, 3], data.site_xpos[site], atol=1e-6)
        assert np.allclose(pose[:3, :3], data.site_xmat[site].reshape(3, 3), atol=1e-6)
        wrist = arm.frame_pose(q, f"arm_{hand.value}_7_link")
        assert np.allclose(wrist[:3, 3], data.xpos[robot.wrist_body_id(hand)], atol=1e-6)
    # at rest qfrc_bias is the gravity torque
    gravity_mj = np.array([data.qfrc_bias[robot.model.joint(n).dofadr[0]] for n in arm.joint_names])
    assert np.allclose(arm.gravity(q), gravity_mj, atol=1e-6)


@pytest.mark.parametrize("q", list(_random_configurations(3)))
def test_jacobians_agree(q: np.ndarray) -> None:
    arm = load_arm_model()
    robot, data = _mujoco_state(q)
    for hand in HANDS:
        jacp = np.zeros((3, robot.model.nv))
        jacr = np.zeros((3, robot.model.nv))
        mujoco.mj_jacSite(robot.model, data, jacp, jacr, robot.tcp_site_id(hand))
        cols = [robot.model.joint(n).dofadr[0] for n in arm.joint_names]
        jac = arm.jacobian(q, hand)
        assert np.allclose(jac[:3], jacp[:, cols], atol=1e-6)
        assert np.allclose(jac[3:], jacr[:, cols], atol=1e-6)


def test_nominal_posture_reaches_targets() -> None:
    arm = load_arm_model()
    targets = nominal_tcp_targets()
    for hand in HANDS:
        assert np.allclose(arm.tcp_pose(NOMINAL_ARM_Q, hand), targets[hand], atol=1e-6)
    again = inverse_kinematics(arm, targets, NOMINAL_IK_SEED)
    assert np.allclose(again, NOMINAL_ARM_Q, atol=1e-5)
    assert np.all(NOMINAL_ARM_Q > arm.q_lower + 0.3) and np.all(NOMINAL_ARM_Q < arm.q_upper - 0.3)


def test_errors_name_the_problem() -> None:
    arm = load_arm_model()
    with pytest.raises(RobotModelError, match="available"):
        arm.index_of("knee")
    with pytest.raises(RobotModelError, match="shape"):
        arm.gravity(np.zeros(3))
    far = {h: np.eye(4) for h in HANDS}
    far[HANDS[0]][:3, 3] = (3.0, 0.0, 0.0)
    with pytest.raises(RobotModelError, match="converge"):
        inverse_kinematics(arm, far, NOMINAL_ARM_Q, iterations=20)
