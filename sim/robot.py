"""A profile's robot in MuJoCo: compiled from its URDF or MJCF with ``MjSpec``.

What the builder does, and why (the same for every profile):

* **Meshes** are resolved from the installed package (``package://NAME/...`` becomes
  ``<share>/NAME/...``, see :func:`controller.profile.package_share`).
* **Only the arm joints move.** Every other joint (a floating base, legs, torso, head,
  grippers) is deleted, which welds its child body to its parent at the zero configuration,
  the same values Pinocchio locks (:mod:`controller.robot_model`). The root is fixed.
  Static bodies are not fused, so every link keeps its name (the TCP sites live in the TCP
  links' bodies, pushes act on the wrist links).
* **Task frame = world**: the robot's root body is placed at the inverse of the profile's
  ``workspace`` pose, and gravity turned with it, so task poses are world poses.
* **Joint friction** (``frictionloss``) of the arm joints is removed: it would leave a dead
  band of millimetres under task-space impedance (a real torque-controlled arm compensates
  it). Viscous ``damping`` is kept; MuJoCo integrates it implicitly (``implicitfast``).
* **Actuators**: one ``motor`` per arm joint (gear 1, torque [Nm]), in arm-joint order,
  with ``ctrlrange`` = +-torque limits of the arm model (the model's efforts, overridden by
  the profile's ``limits.torque``); the joints' actuator force ranges are set to the same
  values, because a URDF effort arrives as ``actfrcrange`` and would silently cap the motor.
* **Contacts**: the robot collides with the world and with itself, except for body pairs
  whose collision meshes already touch at the nominal posture, or at the zero posture
  between two bodies of the upper body (the arms and the links they hang from); those are
  listed in ``SimRobot.excluded_pairs``. Hands against legs (TALOS's hanging hands touch its
  thighs at zero) stay enabled. Parent and child bodies never collide (MuJoCo's default).
* **Options**: ``implicitfast`` integrator, 1 ms timestep, gravity 9.81 m/s^2 down.
* **Sites**: ``tcp_left`` and ``tcp_right`` at the profile's TCPs.
* A keyframe ``nominal`` holds the profile's nominal arm posture.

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

from controller.model_source import read_description
from controller.profile import RobotProfile, resolve_profile
from controller.robot_model import HANDS, ArmModel, load_arm_model, tcp_frame_name
from spatial_graph.errors import ConfigurationError, RobotError
from spatial_graph.vocabulary import Hand

__all__ = ["SimRobot", "build_spec", "compile_spec", "index_maps", "load_robot", "TIMESTEP_S"]

TIMESTEP_S = 0.001
"""Physics and control period [s] (1 kHz)."""

_PACKAGE_PREFIX = "package://"


@dataclass(frozen=True, eq=False)
class SimRobot:
    """A compiled robot model and the index maps the loop needs.

    All per-joint arrays are in arm-joint order: ``qpos_index[i]`` and ``qvel_index[i]``
    locate joint ``i`` in ``MjData.qpos`` / ``qvel``, ``actuator_index[i]`` its motor.
    ``dof_order_is_arm_order`` is true when these maps are the identity (then the loop uses
    views instead of gathers). Per-hand tuples are ``(left, right)``. The ``model`` is
    shared by everyone who calls :func:`load_robot` for this profile in this process: do not
    mutate it; make a ``MjData`` per simulation.
    """

    profile: RobotProfile
    arm: ArmModel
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
    arm_body_ids: tuple[frozenset[int], frozenset[int]] = field(
        repr=False, default=(frozenset(), frozenset())
    )

    @property
    def name(self) -> str:
        """The profile's name."""
        return self.profile.name

    @property
    def nq(self) -> int:
        """Number of arm joints."""
        return len(self.joint_names)

    def tcp_site_id(self, hand: Hand) -> int:
        """MuJoCo site id of ``hand``'s TCP."""
        return self.tcp_site_ids[HANDS.index(hand)]

    def wrist_body_id(self, hand: Hand) -> int:
        """MuJoCo body id of ``hand``'s wrist link (where pushes act)."""
        return self.wrist_body_ids[HANDS.index(hand)]

    def make_data(self, arm_q: Sequence[float] | np.ndarray | None = None) -> mujoco.MjData:
        """Fresh ``MjData`` at arm configuration ``arm_q`` [rad] (default nominal), at rest,
        with kinematics computed (``mj_forward``)."""
        data = mujoco.MjData(self.model)
        q = self.nominal_qpos if arm_q is None else np.asarray(arm_q, dtype=float)
        if q.shape != (len(self.joint_names),):
            raise ConfigurationError(f"expected {len(self.joint_names)} arm angles, got {q.shape}")
        data.qpos[self.qpos_index] = q
        mujoco.mj_forward(self.model, data)
        return data

    def body_name(self, body_id: int) -> str:
        """Name of a body (``world`` for 0)."""
        return mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, body_id) or f"body{body_id}"


def _resolve_mesh_paths(spec: mujoco.MjSpec, profile: RobotProfile) -> None:
    shares = profile.package_dirs
    for mesh in spec.meshes:
        if not mesh.file.startswith(_PACKAGE_PREFIX):
            continue
        rest = mesh.file[len(_PACKAGE_PREFIX) :]
        for share in shares:
            path = share / rest
            if path.is_file():
                mesh.file = str(path)
                break
        else:
            raise RobotError(f"robot {profile.name!r}: mesh {mesh.file!r} not found in {shares}")


def _quat_of(matrix: np.ndarray) -> list[float]:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(matrix[:3, :3]).reshape(9))
    return quat.tolist()


def build_spec(robot: RobotProfile | str | None = None) -> mujoco.MjSpec:
    """The editable ``MjSpec`` of the profile's robot with only the arm joints, motors, TCP
    sites and options set (no contact exclusions yet; :func:`load_robot` adds them)."""
    profile = resolve_profile(robot)
    arm = load_arm_model(profile)
    desc = read_description(profile)
    try:
        if desc.format == "urdf":
            spec = mujoco.MjSpec.from_string(desc.text)
        else:
            spec = mujoco.MjSpec.from_file(str(profile.model_path))
    except (ValueError, RuntimeError) as exc:
        raise RobotError(f"robot {profile.name!r}: MuJoCo cannot read the model ({exc})") from None
    spec.compiler.fusestatic = False
    spec.compiler.discardvisual = True
    if profile.balance_inertia:
        spec.compiler.balanceinertia = True
    _resolve_mesh_paths(spec, profile)
    spec.option.timestep = TIMESTEP_S
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    t_base_task = profile.workspace.matrix()
    t_task_base = np.linalg.inv(t_base_task)
    spec.option.gravity = (t_task_base[:3, :3] @ np.array([0.0, 0.0, -9.81])).tolist()
    names = profile.arm_joints
    for joint in list(spec.joints):
        if joint.name not in names:
            spec.delete(joint)
    # URDF mimic joints (PR2's gripper fingers) arrive as joint equalities: drop those
    # that name a deleted joint
    for eq in list(spec.equalities):
        named = {eq.name1, eq.name2 or eq.name1}
        if eq.type == mujoco.mjtEq.mjEQ_JOINT and not named <= set(names):
            spec.delete(eq)
    if not np.allclose(t_base_task, np.eye(4)):
        for body in spec.worldbody.bodies:
            placement = np.eye(4)
            placement[:3, 3] = body.pos
            q = np.array(body.quat, dtype=float)
            rot = np.zeros(9)
            mujoco.mju_quat2Mat(rot, q / np.linalg.norm(q))
            placement[:3, :3] = rot.reshape(3, 3)
            new = t_task_base @ placement
            body.pos = new[:3, 3].tolist()
            body.quat = _quat_of(new)
    for name, limit in zip(names, arm.torque_limits, strict=True):
        joint = spec.joint(name)
        if joint is None:
            raise RobotError(f"robot {profile.name!r}: MuJoCo finds no joint {name!r}")
        joint.frictionloss = 0.0
        # the URDF effort arrives as the joint's actuator force range, which MuJoCo applies
        # to the sum of the joint's actuator forces on top of the motor's ctrlrange: keep
        # the two equal so the motors deliver exactly what the controller clips to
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
        tcp = profile.tcp[hand.value]
        body = spec.body(tcp.link)
        if body is None:
            raise RobotError(f"robot {profile.name!r}: MuJoCo finds no TCP link {tcp.link!r}")
        placement = tcp.matrix()
        body.add_site(
            name=tcp_frame_name(hand),
            pos=placement[:3, 3].tolist(),
            quat=_quat_of(placement),
            size=[0.01, 0.01, 0.01],
        )
    return spec


def _contact_pairs(model: mujoco.MjModel, qpos: np.ndarray) -> set[tuple[str, str]]:
    """Body-name pairs in contact (penetration or touching) at the full ``qpos``."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    pairs: set[tuple[str, str]] = set()
    for contact in data.contact[: data.ncon]:
        names = sorted(
            mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, model.geom_bodyid[g]) or ""
            for g in contact.geom
        )
        pairs.add((names[0], names[1]))
    return pairs


def _upper_body(model: mujoco.MjModel, arm_joints: Sequence[str]) -> set[str]:
    """Bodies of the arms (their subtrees) and every body they hang from."""
    bodies: set[int] = set()
    for name in arm_joints:
        bodies.add(int(model.jnt_bodyid[model.joint(name).id]))
    subtree = set(bodies)
    for b in range(model.nbody):
        a = b
        while a > 0:
            if a in bodies:
                subtree.add(b)
                break
            a = int(model.body_parentid[a])
    ancestors = set()
    for b in bodies:
        a = int(model.body_parentid[b])
        while a > 0:
            ancestors.add(a)
            a = int(model.body_parentid[a])
    return {model.body(b).name for b in subtree | ancestors}


def _arm_bodies(model: mujoco.MjModel, arm_joints: Sequence[str]) -> frozenset[int]:
    """Ids of the bodies moved by the given joints (the arm's subtree)."""
    first = int(model.jnt_bodyid[model.joint(arm_joints[0]).id])
    out = set()
    for b in range(model.nbody):
        a = b
        while a > 0:
            if a == first:
                out.add(b)
                break
            a = int(model.body_parentid[a])
    return frozenset(out)


def compile_spec(spec: mujoco.MjSpec, profile: RobotProfile, what: str = "model") -> mujoco.MjModel:
    """``spec`` compiled; a MuJoCo compile error becomes a :class:`RobotError`."""
    try:
        return spec.compile()
    except ValueError as exc:
        raise RobotError(
            f"robot {profile.name!r}: MuJoCo cannot compile the {what} ({exc})"
        ) from None


def index_maps(model: mujoco.MjModel, names: Sequence[str]) -> tuple[np.ndarray, ...]:
    """Read-only (qpos, qvel, actuator) indices of the arm joints ``names`` in ``model``."""
    maps = (
        np.array([model.jnt_qposadr[model.joint(n).id] for n in names]),
        np.array([model.jnt_dofadr[model.joint(n).id] for n in names]),
        np.array([model.actuator(f"motor_{n}").id for n in names]),
    )
    for arr in maps:
        arr.setflags(write=False)
    return maps


@lru_cache(maxsize=8)
def _load_robot_cached(profile: RobotProfile) -> SimRobot:
    arm = load_arm_model(profile)
    spec = build_spec(profile)
    model = compile_spec(spec, profile)
    names = profile.arm_joints
    qpos_index, qvel_index, _ = index_maps(model, names)
    zero = np.zeros(model.nq)
    nominal = np.zeros(model.nq)
    nominal[qpos_index] = arm.nominal_q
    upper = _upper_body(model, names)
    at_zero = {pair for pair in _contact_pairs(model, zero) if set(pair) <= upper}
    excluded = sorted(at_zero | _contact_pairs(model, nominal))
    for first, second in excluded:
        spec.add_exclude(bodyname1=first, bodyname2=second)
    spec.add_key(name="nominal", qpos=nominal.tolist())
    model = compile_spec(spec, profile)
    qpos_index, qvel_index, actuator_index = index_maps(model, names)
    identity = np.arange(len(names))
    return SimRobot(
        profile=profile,
        arm=arm,
        model=model,
        joint_names=names,
        qpos_index=qpos_index,
        qvel_index=qvel_index,
        actuator_index=actuator_index,
        tcp_site_ids=(
            model.site(tcp_frame_name(Hand.LEFT)).id,
            model.site(tcp_frame_name(Hand.RIGHT)).id,
        ),
        wrist_body_ids=(model.body(arm.wrist_links[0]).id, model.body(arm.wrist_links[1]).id),
        torque_limits=arm.torque_limits,
        nominal_qpos=arm.nominal_q,
        excluded_pairs=tuple(excluded),
        dof_order_is_arm_order=bool(
            model.nq == model.nv == len(identity)
            and np.array_equal(qpos_index, identity)
            and np.array_equal(qvel_index, identity)
            and np.array_equal(actuator_index, identity)
        ),
        arm_body_ids=(
            _arm_bodies(model, profile.arms["left"]),
            _arm_bodies(model, profile.arms["right"]),
        ),
    )


def load_robot(robot: RobotProfile | str | None = None) -> SimRobot:
    """The compiled model of ``robot`` (a profile, a bundled name or a profile path; default
    ``talos``) with its index maps, built once per profile and process."""
    return _load_robot_cached(resolve_profile(robot))
