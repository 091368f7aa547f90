"""Smoke test of the MuJoCo model of a profile (in the manner of mujoco_menagerie's test)."""

from __future__ import annotations

import mujoco
import numpy as np

from sim.robot import TIMESTEP_S, load_robot
from spatial_graph.vocabulary import Hand


def test_model_compiles_with_arm_joints_only() -> None:
    robot = load_robot()
    m = robot.model
    assert m.nq == m.nv == m.nu == 14
    assert m.opt.timestep == TIMESTEP_S
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    names = tuple(m.joint(i).name for i in range(m.njnt))
    assert set(names) == set(robot.profile.arm_joints)
    assert robot.dof_order_is_arm_order
    assert np.all(m.dof_frictionloss == 0.0)
    assert np.allclose(m.actuator_ctrlrange[:, 1], robot.torque_limits)
    # the URDF efforts must not survive as joint actuator force ranges (they would cap the
    # motors below the controller's limits)
    assert np.allclose(m.jnt_actfrcrange[:, 1], robot.torque_limits)
    assert np.allclose(m.jnt_actfrcrange[:, 0], -robot.torque_limits)


def test_load_robot_is_cached_per_profile() -> None:
    assert load_robot() is load_robot("talos")


def test_self_contact_exclusions_are_the_pairs_touching_at_rest() -> None:
    robot = load_robot()
    # shoulders against the torso, forearms against the wrists; hands against legs stay on
    assert set(robot.excluded_pairs) == {
        ("arm_left_1_link", "torso_2_link"),
        ("arm_left_5_link", "arm_left_7_link"),
        ("arm_right_1_link", "torso_2_link"),
        ("arm_right_5_link", "arm_right_7_link"),
    }


def test_nominal_pose_has_no_contacts_and_tcps_in_front() -> None:
    robot = load_robot()
    data = robot.make_data()
    assert data.ncon == 0
    for hand, y in ((Hand.LEFT, 0.22), (Hand.RIGHT, -0.22)):
        pos = data.site_xpos[robot.tcp_site_id(hand)]
        assert np.allclose(pos, (0.4, y, 0.1), atol=1e-6)
        assert np.allclose(
            data.site_xmat[robot.tcp_site_id(hand)].reshape(3, 3), np.eye(3), atol=1e-6
        )


def test_steps_one_second_under_noise_without_warnings() -> None:
    robot = load_robot()
    m = robot.model
    data = robot.make_data()
    rng = np.random.default_rng(0)
    for _ in range(int(1.0 / m.opt.timestep)):
        mujoco.mj_step1(m, data)
        data.ctrl[:] = data.qfrc_bias + rng.normal(0.0, 1.0, m.nu)
        mujoco.mj_step2(m, data)
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
    assert [w.number for w in data.warning] == [0] * len(data.warning)
