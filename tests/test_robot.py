"""Smoke test of the TALOS MuJoCo model (in the manner of mujoco_menagerie's model test)."""

from __future__ import annotations

import mujoco
import numpy as np

from controller.robot_model import ARM_JOINT_NAMES, NOMINAL_ARM_Q, NOMINAL_TCP_POSITIONS
from sim.robot import TIMESTEP_S, load_robot
from spatial_graph.vocabulary import Hand


def test_model_compiles_with_arm_joints_only() -> None:
    robot = load_robot()
    m = robot.model
    assert m.nq == m.nv == m.nu == 14
    assert m.opt.timestep == TIMESTEP_S
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    names = tuple(m.joint(i).name for i in range(m.njnt))
    assert set(names) == set(ARM_JOINT_NAMES)
    assert robot.dof_order_is_arm_order
    assert np.all(m.dof_frictionloss == 0.0)
    assert np.allclose(m.actuator_ctrlrange[:, 1], robot.torque_limits)
    # the URDF efforts must not survive as joint actuator force ranges (they would cap the
    # motors below the controller's limits)
    assert np.allclose(m.jnt_actfrcrange[:, 1], robot.torque_limits)
    assert np.allclose(m.jnt_actfrcrange[:, 0], -robot.torque_limits)


def test_load_robot_is_cached() -> None:
    assert load_robot() is load_robot()


def test_nominal_pose_has_no_contacts_and_tcps_in_front() -> None:
    robot = load_robot()
    data = robot.make_data()
    assert data.ncon == 0
    for hand in (Hand.LEFT, Hand.RIGHT):
        pos = data.site_xpos[robot.tcp_site_id(hand)]
        assert np.allclose(pos, NOMINAL_TCP_POSITIONS[hand], atol=1e-6)
        assert np.allclose(
            data.site_xmat[robot.tcp_site_id(hand)].reshape(3, 3), np.eye(3), atol=1e-6
        )


def test_steps_one_second_under_noise_without_warnings() -> None:
    robot = load_robot()
    m = robot.model
    data = robot.make_data(NOMINAL_ARM_Q)
    rng = np.random.default_rng(0)
    for _ in range(int(1.0 / m.opt.timestep)):
        mujoco.mj_step1(m, data)
        data.ctrl[:] = data.qfrc_bias + rng.normal(0.0, 1.0, m.nu)
        mujoco.mj_step2(m, data)
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
    assert [w.number for w in data.warning] == [0] * len(data.warning)
