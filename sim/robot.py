"""The TALOS MuJoCo model: compiled from the URDF of ``example-robot-data`` with ``MjSpec``.

What the builder does, and why:

* **Meshes** are resolved from the installed package (``package://example-robot-data/...``
  becomes ``<share>/example-robot-data/...``, see :func:`controller.robot_model.package_share_dir`).
* **Only the 14 arm joints move.** Every other joint (legs, torso, head, both grippers) is
  deleted, which welds its child body to its parent at the URDF zero configuration, the
  same values Pinocchio locks (:mod:`controller.robot_model`). The URDF root ``base_link``
  has no free joint, so the base is fixed at the world origin: world frame = base_link.
  Static bodies are not fused, so every URDF link keeps its name (the TCP sites live in the
  gripper bodies, pushes act on ``arm_<hand>_7_link``).
* **Joint friction**: the URDF's ``friction`` (1 Nm Coulomb, imported as ``frictionloss``) is
  removed: it would leave a dead band of several millimetres under the task-space
  impedance, and TALOS's own torque control compensates joint friction. The URDF's viscous
  ``damping`` (1 Nms/rad) is kept; MuJoCo integrates it implicitly (``implicitfast``).
* **Actuators**: one ``motor`` per arm joint (gear 1, torque [Nm]), in arm-joint order, with
  ``ctrlrange`` = +-``torque_limits`` [Nm] (default: :data:`controller.gains.TORQUE_LIMITS`,
  the limits the controller clips to; see there why they exceed the URDF efforts).
* **Contacts**: the robot collides with the world (e.g. a table added later) and with itself,
  except for body pairs whose coarse collision meshes already touch or overlap at the
  nominal posture, or at the zero posture within the upper body (found at build time by
  :func:`_overlapping_body_pairs`, listed in ``SimRobot.excluded_pairs``: shoulder vs torso,
  forearm vs wrist link). Hands against thighs (touching at the zero posture with the arms
  hanging) stay enabled so a pushed hand cannot pass through a leg. Parent and child bodies
  never collide (MuJoCo's default).
* **Options**: ``implicitfast`` integrator, 1 ms timestep, gravity -9.81 m/s^2 in z.
* **Sites**: ``tcp_left`` and ``tcp_right`` at the TCP of :mod:`controller.robot_model`.
* A keyframe ``nominal`` holds :data:`controller.robot_model.NOMINAL_ARM_Q`.

Examples
--------
>>> robot = load_robot()
>>> robot.model.nu, robot.model.nv, robot.model.opt.timestep
(14, 14, 0.001)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import mujoco
import numpy as np

from controller.gains import TORQUE_LIMITS
from controller.robot_model import (
    ARM_JOINT_NAMES,
    HANDS,
    NOMINAL_ARM_Q,
    TCP_OFFSET_IN_GRIPPER,
    TCP_ROTATION_IN_GRIPPER,
    RobotModelError,
    gripper_link,
    package_share_dir,
    talos_urdf_path,
    tcp_frame_name,
    wrist_link,
)
from spatial_graph.vocabulary import Hand

__all__ = ["SimRobot", "build_spec", "load_robot", "TIMESTEP_S"]

TIMESTEP_S = 0.001
"""Physics and control period [s] (1 kHz)."""

_PACKAGE_PREFIX = "package://"


@dataclass(frozen=True, eq=False)
class SimRobot:
    """A compiled TALOS model and the index maps the loop needs.

    All per-joint arrays are in arm-joint order (:data:`ARM_JOINT_NAMES`): ``qpos_index[i]``
    and ``qvel_index[i]`` locate joint ``i`` in ``MjData.qpos`` / ``qvel``, ``actuator_index[i]``
    its motor. ``dof_order_is_arm_order`` is true when these maps are the identity (then the
    loop uses views instead of gathers). Per-hand tuples are ``(left, right)``.
    The ``model`` is shared by everyone who calls :func:`load_robot` in this process: do not
    mutate it; make a ``MjData`` per simulation.
    """

    model: mujoco.MjModel
    joint_names: tuple[str, ...]
    qpos_index: np.ndarray = field(repr=False)
    qvel_index: np.ndarray = field(repr=False)
    actuator_index: np.ndarray = field(repr=False)
    tcp_site_ids: tuple[int, int]
    wrist_body_ids: tuple[int, int]
    torque_limits: np.ndarray = field(repr=False)
    nominal_qpos: np.ndarray = field(repr=False)
    excluded_pairs: tuple[tuple[str, str], ...]
    dof_order_is_arm_order: bool

    def tcp_site_id(self, hand: Hand) -> int:
        """MuJoCo site id of ``hand``'s TCP."""
        return self.tcp_site_ids[HANDS.index(hand)]

    def wrist_body_id(self, hand: Hand) -> int:
        """MuJoCo body id of ``hand``'s wrist (``arm_<hand>_7_link``)."""
        return self.wrist_body_ids[HANDS.index(hand)]

    def make_data(self, arm_q: Sequence[float] | np.ndarray | None = None) -> mujoco.MjData:
        """Fresh ``MjData`` at arm configuration ``arm_q`` [rad] (default nominal), at rest,
        with kinematics computed (``mj_forward``)."""
        data = mujoco.MjData(self.model)
        q = self.nominal_qpos if arm_q is None else np.asarray(arm_q, dtype=float)
        if q.shape != (len(self.joint_names),):
            raise RobotModelError(f"expected {len(self.joint_names)} arm angles, got {q.shape}")
        data.qpos[self.qpos_index] = q
        mujoco.mj_forward(self.model, data)
        return data


def _resolve_mesh_paths(spec: mujoco.MjSpec) -> None:
    share = package_share_dir()
    for mesh in spec.meshes:
        if mesh.file.startswith(_PACKAGE_PREFIX):
            path = share / mesh.file[len(_PACKAGE_PREFIX) :]
            if not path.is_file():
                raise RobotModelError(f"mesh {mesh.file!r} not found at {path}")
            mesh.file = str(path)


def build_spec(torque_limits: Sequence[float] | None = None) -> mujoco.MjSpec:
    """The editable ``MjSpec`` of TALOS with fixed base, legs, torso, head and grippers,
    motors, TCP sites and options set (no contact exclusions yet; :func:`load_robot` adds
    them). ``torque_limits`` [Nm] per arm joint (arm-joint order) bound each motor."""
    limits = np.asarray(TORQUE_LIMITS if torque_limits is None else torque_limits, dtype=float)
    if limits.shape != (len(ARM_JOINT_NAMES),) or not np.all(np.isfinite(limits) & (limits > 0)):
        raise RobotModelError(f"torque limits must be 14 positive numbers, got {limits}")
    spec = mujoco.MjSpec.from_file(str(talos_urdf_path()))
    spec.compiler.fusestatic = False
    spec.compiler.discardvisual = True
    _resolve_mesh_paths(spec)
    spec.option.timestep = TIMESTEP_S
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.gravity = [0.0, 0.0, -9.81]
    for joint in list(spec.joints):
        if joint.name not in ARM_JOINT_NAMES:
            spec.delete(joint)
    for name in ARM_JOINT_NAMES:
        joint = spec.joint(name)
        if joint is None:
            raise RobotModelError(f"URDF lacks joint {name!r}")
        joint.frictionloss = 0.0
    for name, limit in zip(ARM_JOINT_NAMES, limits, strict=True):
        # the URDF effort arrives as the joint's actuator force range, which MuJoCo applies to
        # the sum of the joint's actuator forces on top of the motor's ctrlrange: keep the two
        # equal so the motors deliver exactly what the controller clips to
        joint = spec.joint(name)
        joint.actfrclimited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.actfrcrange = [-float(limit), float(limit)]
        spec.add_actuator(
            name=f"motor_{name}",
            target=name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            gear=[1.0, 0, 0, 0, 0, 0],
            ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
            ctrlrange=[-float(limit), float(limit)],
        )
    for hand in HANDS:
        body = spec.body(gripper_link(hand))
        if body is None:
            raise RobotModelError(f"URDF lacks link {gripper_link(hand)!r}")
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, np.array(TCP_ROTATION_IN_GRIPPER[hand]).reshape(9))
        body.add_site(
            name=tcp_frame_name(hand),
            pos=list(TCP_OFFSET_IN_GRIPPER),
            quat=quat.tolist(),
            size=[0.01, 0.01, 0.01],
        )
    return spec


def _overlapping_body_pairs(
    model: mujoco.MjModel, configurations: Sequence[np.ndarray]
) -> set[tuple[str, str]]:
    """Body-name pairs in contact (penetration or touching) at any given full ``qpos``."""
    data = mujoco.MjData(model)
    pairs: set[tuple[str, str]] = set()
    for qpos in configurations:
        data.qpos[:] = qpos
        mujoco.mj_forward(model, data)
        for contact in data.contact[: data.ncon]:
            names = sorted(
                mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, model.geom_bodyid[g])
                for g in contact.geom
            )
            pairs.add((names[0], names[1]))
    return pairs


@lru_cache(maxsize=4)
def _load_robot_cached(limits: tuple[float, ...]) -> SimRobot:
    spec = build_spec(limits)
    model = spec.compile()
    qpos_index = np.array([model.jnt_qposadr[model.joint(n).id] for n in ARM_JOINT_NAMES])
    qvel_index = np.array([model.jnt_dofadr[model.joint(n).id] for n in ARM_JOINT_NAMES])
    zero = np.zeros(model.nq)
    nominal = np.zeros(model.nq)
    nominal[qpos_index] = NOMINAL_ARM_Q
    # at the zero posture the hanging hands touch the thighs: that contact stays enabled
    at_zero = {
        pair
        for pair in _overlapping_body_pairs(model, [zero])
        if not any(name.startswith("leg_") for name in pair)
    }
    excluded = sorted(at_zero | _overlapping_body_pairs(model, [nominal]))
    for first, second in excluded:
        spec.add_exclude(bodyname1=first, bodyname2=second)
    spec.add_key(name="nominal", qpos=nominal.tolist())
    model = spec.compile()
    actuator_index = np.array([model.actuator(f"motor_{n}").id for n in ARM_JOINT_NAMES])
    identity = np.arange(len(ARM_JOINT_NAMES))
    for arr in (qpos_index, qvel_index, actuator_index):
        arr.setflags(write=False)
    limits_arr = np.array(limits)
    limits_arr.setflags(write=False)
    nominal_arm = np.array(NOMINAL_ARM_Q)
    nominal_arm.setflags(write=False)
    return SimRobot(
        model=model,
        joint_names=ARM_JOINT_NAMES,
        qpos_index=qpos_index,
        qvel_index=qvel_index,
        actuator_index=actuator_index,
        tcp_site_ids=(model.site(tcp_frame_name(Hand.LEFT)).id, model.site("tcp_right").id),
        wrist_body_ids=(
            model.body(wrist_link(Hand.LEFT)).id,
            model.body(wrist_link(Hand.RIGHT)).id,
        ),
        torque_limits=limits_arr,
        nominal_qpos=nominal_arm,
        excluded_pairs=tuple(excluded),
        dof_order_is_arm_order=bool(
            model.nq == model.nv == len(identity)
            and np.array_equal(qpos_index, identity)
            and np.array_equal(qvel_index, identity)
            and np.array_equal(actuator_index, identity)
        ),
    )


def load_robot(torque_limits: Sequence[float] | None = None) -> SimRobot:
    """The compiled TALOS model with its index maps, built once per process and per
    ``torque_limits`` [Nm] (default :data:`controller.gains.TORQUE_LIMITS`)."""
    limits = TORQUE_LIMITS if torque_limits is None else torque_limits
    return _load_robot_cached(tuple(float(v) for v in limits))
