"""Pinocchio and MuJoCo agree on the arm kinematics and gravity of a profile (joints mapped
by name), whatever order the profile lists its arms in."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from controller.profile import load_profile
from controller.robot_model import HANDS, inverse_kinematics, load_arm_model
from sim.robot import load_robot
from spatial_graph.errors import ConfigurationError, RobotError
from spatial_graph.vocabulary import Hand


def _swapped_talos():
    """TALOS with the hands' roles swapped: arm-joint order is no longer the model's."""
    p = load_profile("talos")
    data = p.model_dump()
    for key in ("arms", "tcp", "nominal"):
        data[key] = {"left": data[key]["right"], "right": data[key]["left"]}
    data["name"] = "talos-swapped"
    return type(p)(**data)


PROFILES = {"talos": load_profile("talos"), "swapped": _swapped_talos()}


def _random_configurations(profile, n: int) -> list[np.ndarray]:
    arm = load_arm_model(profile)
    rng = np.random.default_rng(1)
    return list(rng.uniform(arm.q_lower, arm.q_upper, size=(n, arm.nq)))


@pytest.mark.parametrize("name", sorted(PROFILES))
def test_fk_jacobians_and_gravity_agree(name: str) -> None:
    profile = PROFILES[name]
    arm = load_arm_model(profile)
    robot = load_robot(profile)
    for q in _random_configurations(profile, 4):
        data = robot.make_data(q)
        for k, hand in enumerate(HANDS):
            pose = arm.tcp_pose(q, hand)
            site = robot.tcp_site_id(hand)
            assert np.allclose(pose[:3, 3], data.site_xpos[site], atol=1e-6)
            assert np.allclose(pose[:3, :3], data.site_xmat[site].reshape(3, 3), atol=1e-6)
            wrist = arm.frame_pose(q, arm.wrist_links[k])
            assert np.allclose(wrist[:3, 3], data.xpos[robot.wrist_body_id(hand)], atol=1e-6)
            jacp = np.zeros((3, robot.model.nv))
            jacr = np.zeros((3, robot.model.nv))
            mujoco.mj_jacSite(robot.model, data, jacp, jacr, site)
            cols = np.asarray(robot.qvel_index)
            jac = arm.jacobian(q, hand)
            assert np.allclose(jac[:3], jacp[:, cols], atol=1e-6)
            assert np.allclose(jac[3:], jacr[:, cols], atol=1e-6)
        gravity_mj = np.asarray(data.qfrc_bias)[np.asarray(robot.qvel_index)]
        assert np.allclose(arm.gravity(q), gravity_mj, atol=1e-6)


def test_swapped_profile_maps_joints_by_name() -> None:
    arm = load_arm_model(PROFILES["swapped"])
    talos = load_arm_model("talos")
    assert arm.pin_index is not None and talos.pin_index is None
    assert arm.joint_names[:7] == talos.joint_names[7:]
    q = talos.nominal_q
    swapped_q = np.concatenate([q[7:], q[:7]])
    assert np.allclose(arm.tcp_pose(swapped_q, Hand.LEFT), talos.tcp_pose(q, Hand.RIGHT))
    assert not load_robot(PROFILES["swapped"]).dof_order_is_arm_order


def test_nominal_posture_reaches_its_targets_and_keeps_off_the_limits() -> None:
    arm = load_arm_model("talos")
    q = arm.nominal_q
    for hand, y in ((Hand.LEFT, 0.22), (Hand.RIGHT, -0.22)):
        pose = arm.tcp_pose(q, hand)
        assert np.allclose(pose[:3, 3], (0.4, y, 0.1), atol=1e-6)
        assert np.allclose(pose[:3, :3], np.eye(3), atol=1e-6)
    targets = {h: arm.tcp_pose(q, h) for h in HANDS}
    seed = np.array([-0.6, 0.8, 0.0, -2.1, 0.0, 0.0, 0.0, 0.6, -0.8, 0.0, -2.1, 0.0, 0.0, 0.0])
    assert np.allclose(inverse_kinematics(arm, targets, seed), q, atol=1e-5)
    assert np.all(q > arm.q_lower + 0.3) and np.all(q < arm.q_upper - 0.3)


def test_limits_come_from_the_model_with_the_profiles_overrides() -> None:
    arm = load_arm_model("talos")
    # the URDF's velocity limits, the profile's torque limits (stronger than the URDF efforts)
    assert arm.velocity_limits[0] == pytest.approx(2.7)
    assert list(arm.torque_limits[:7]) == [120.0, 120.0, 60.0, 60.0, 20.0, 20.0, 20.0]


def test_workspace_frame_moves_the_task_frame() -> None:
    p = load_profile("talos")
    shifted = type(p)(
        **{
            **p.model_dump(),
            "name": "talos-shifted",
            "workspace": {"position": [0.1, 0.0, 0.2], "rpy": [0.0, 0.0, 0.3]},
        }
    )
    arm0, arm1 = load_arm_model(p), load_arm_model(shifted)
    ws = shifted.workspace.matrix()
    q = arm0.nominal_q
    # a pose in the base frame is inv(ws) times it in the task frame
    assert np.allclose(arm1.tcp_pose(q, Hand.LEFT), np.linalg.inv(ws) @ arm0.tcp_pose(q, Hand.LEFT))
    assert np.allclose(arm1.gravity(q), arm0.gravity(q), atol=1e-9)  # gravity turns with it
    robot = load_robot(shifted)
    data = robot.make_data(q)
    assert np.allclose(
        data.site_xpos[robot.tcp_site_id(Hand.LEFT)], arm1.tcp_pose(q, Hand.LEFT)[:3, 3], atol=1e-6
    )
    assert np.allclose(np.asarray(data.qfrc_bias), arm1.gravity(q), atol=1e-6)


def test_errors_name_the_problem() -> None:
    arm = load_arm_model()
    with pytest.raises(ConfigurationError, match="available"):
        arm.index_of("knee")
    with pytest.raises(ConfigurationError, match="shape"):
        arm.gravity(np.zeros(3))
    far = {h: np.eye(4) for h in HANDS}
    far[HANDS[0]][:3, 3] = (3.0, 0.0, 0.0)
    with pytest.raises(RobotError, match="converge"):
        inverse_kinematics(arm, far, arm.nominal_q, iterations=20)
