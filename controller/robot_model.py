"""Pinocchio model of a profile's robot reduced to its two arms, with one TCP per hand.

Built from a :class:`~controller.profile.RobotProfile` (default ``talos``):

* **Arm-joint order**: the profile's left arm, then its right arm. Every vector (q, qdot,
  tau) and every Jacobian column of this module uses it; joints are mapped by name, never
  by position (a model may order its joints differently, PR2 lists its right arm first).
* **Fixed joints**: every joint that is not an arm joint (base, legs, torso, head,
  grippers) is locked at the model's neutral configuration, as in the MuJoCo scene.
* **World frame** = the profile's workspace frame (task coordinates): the base is placed
  at the inverse of ``workspace`` and gravity turned with it. For ``talos`` this is
  ``base_link``.
* **TCP frames** ``tcp_left`` / ``tcp_right`` where the profile puts them; **wrist frames**
  at the wrist links where pushes act.
* The arms must not share a joint: each TCP moves only with its own arm's joints (checked
  when the model is built), which the impedance law's per-arm null space relies on.

Examples
--------
>>> arm = load_arm_model()
>>> arm.nq, arm.arm_sizes
(14, (7, 7))
>>> pose = arm.tcp_pose(arm.nominal_q, Hand.LEFT)
>>> [round(float(v), 3) for v in pose[:3, 3]]
[0.4, 0.22, 0.1]
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import pinocchio as pin

from controller.model_source import RobotDescription, read_description
from controller.profile import RobotProfile, resolve_profile
from spatial_graph.errors import ConfigurationError, RobotError
from spatial_graph.vocabulary import Hand

__all__ = [
    "HANDS",
    "ArmModel",
    "build_reduced_model",
    "inverse_kinematics",
    "load_arm_model",
    "tcp_frame_name",
]

HANDS: tuple[Hand, Hand] = (Hand.LEFT, Hand.RIGHT)
"""Hand order of every stacked per-hand array (index 0 left, 1 right)."""


def tcp_frame_name(hand: Hand) -> str:
    """Name of the TCP frame (Pinocchio frame and MuJoCo site)."""
    return f"tcp_{hand.value}"


@dataclass(frozen=True, eq=False)
class ArmModel:
    """Pinocchio model of the two arms, TCP frames and a work ``data``.

    ``model`` and ``data`` are Pinocchio objects; the methods reuse ``data``, so an
    ``ArmModel`` is not thread-safe (load one per thread or process). Configurations are
    vectors in arm-joint order. Limits come from the model, overridden by the profile:
    ``q_lower`` / ``q_upper`` [rad], ``velocity_limits`` [rad/s], ``torque_limits`` [Nm].
    """

    profile: RobotProfile
    model: pin.Model
    data: pin.Data
    joint_names: tuple[str, ...]
    arm_sizes: tuple[int, int]
    tcp_frame_ids: tuple[int, int]
    wrist_frame_ids: tuple[int, int]
    wrist_links: tuple[str, str]
    q_lower: np.ndarray = field(repr=False)
    q_upper: np.ndarray = field(repr=False)
    velocity_limits: np.ndarray = field(repr=False)
    torque_limits: np.ndarray = field(repr=False)
    nominal_q: np.ndarray = field(repr=False)
    #: Pinocchio index of each arm joint (arm-joint order); ``None`` when the identity
    pin_index: np.ndarray | None = field(repr=False, default=None)

    @property
    def nq(self) -> int:
        """Number of arm joints."""
        return len(self.joint_names)

    def arm_slice(self, hand: Hand) -> slice:
        """Columns of ``hand``'s arm in arm-joint order."""
        n_left = self.arm_sizes[0]
        return slice(0, n_left) if hand is Hand.LEFT else slice(n_left, self.nq)

    def index_of(self, joint_name: str) -> int:
        """Position of ``joint_name`` in arm-joint order; lists the valid names if unknown."""
        try:
            return self.joint_names.index(joint_name)
        except ValueError:
            raise ConfigurationError(
                f"unknown arm joint {joint_name!r}; available: {list(self.joint_names)}"
            ) from None

    def arm_q(self, q: Sequence[float] | np.ndarray) -> np.ndarray:
        """``q`` as a float array of arm angles, its shape checked."""
        arr = np.asarray(q, dtype=float)
        if arr.shape != (self.nq,):
            raise ConfigurationError(
                f"expected a configuration of shape ({self.nq},), got {arr.shape}"
            )
        return arr

    def _check_q(self, q: Sequence[float] | np.ndarray) -> np.ndarray:
        """``q`` (arm-joint order) in Pinocchio's order."""
        arr = self.arm_q(q)
        if self.pin_index is None:
            return arr
        out = np.empty(self.nq)
        out[self.pin_index] = arr
        return out

    def _columns(self, jac: np.ndarray) -> np.ndarray:
        return jac if self.pin_index is None else jac[:, self.pin_index]

    def forward(self, q: Sequence[float] | np.ndarray) -> None:
        """Forward kinematics of ``q`` into ``data`` (joints and every frame)."""
        pin.framesForwardKinematics(self.model, self.data, self._check_q(q))

    def tcp_pose(self, q: Sequence[float] | np.ndarray, hand: Hand) -> np.ndarray:
        """4x4 pose of ``hand``'s TCP in the task frame for arm configuration ``q`` [rad]."""
        arr = self._check_q(q)
        fid = self.tcp_frame_ids[HANDS.index(hand)]
        pin.forwardKinematics(self.model, self.data, arr)
        return pin.updateFramePlacement(self.model, self.data, fid).homogeneous.copy()

    def tcp_poses(self, q: Sequence[float] | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """4x4 TCP poses (left, right) in the task frame."""
        arr = self._check_q(q)
        pin.forwardKinematics(self.model, self.data, arr)
        return tuple(  # type: ignore[return-value]
            pin.updateFramePlacement(self.model, self.data, fid).homogeneous.copy()
            for fid in self.tcp_frame_ids
        )

    def frame_pose(self, q: Sequence[float] | np.ndarray, frame_name: str) -> np.ndarray:
        """4x4 pose in the task frame of any frame of the reduced model (a link, a TCP)."""
        arr = self._check_q(q)
        if not self.model.existFrame(frame_name):
            raise ConfigurationError(f"unknown frame {frame_name!r}")
        fid = self.model.getFrameId(frame_name)
        pin.forwardKinematics(self.model, self.data, arr)
        return pin.updateFramePlacement(self.model, self.data, fid).homogeneous.copy()

    def jacobian(self, q: Sequence[float] | np.ndarray, hand: Hand) -> np.ndarray:
        """6 x nq world-aligned TCP Jacobian: rows (v [m/s], omega [rad/s]) of the TCP point
        in task-frame axes, columns in arm-joint order."""
        arr = self._check_q(q)
        fid = self.tcp_frame_ids[HANDS.index(hand)]
        jac = pin.computeFrameJacobian(
            self.model, self.data, arr, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        return self._columns(jac).copy()

    def gravity(self, q: Sequence[float] | np.ndarray) -> np.ndarray:
        """Gravity torques [Nm] (arm-joint order) that hold configuration ``q``."""
        arr = self._check_q(q)
        tau = pin.computeGeneralizedGravity(self.model, self.data, arr)
        return tau.copy() if self.pin_index is None else tau[self.pin_index].copy()


def build_reduced_model(
    profile: RobotProfile, desc: RobotDescription, with_geometry: bool = False
) -> tuple[pin.Model, pin.GeometryModel | None]:
    """The model (and collision geometry) with every non-arm joint locked at neutral,
    expressed in the workspace frame."""
    try:
        if desc.format == "urdf":
            full = pin.buildModelFromXML(desc.text)
        else:
            full = pin.buildModelFromMJCF(str(profile.model_path))
    except (RuntimeError, ValueError) as exc:
        raise RobotError(
            f"robot {profile.name!r}: Pinocchio cannot read the model ({exc})"
        ) from None
    geom = None
    if with_geometry:
        dirs = [str(d) for d in profile.package_dirs]
        try:
            if desc.format == "urdf":
                geom = pin.buildGeomFromUrdfString(
                    full, desc.text, pin.GeometryType.COLLISION, package_dirs=dirs
                )
            else:
                geom = pin.buildGeomFromMJCF(
                    full, str(profile.model_path), pin.GeometryType.COLLISION
                )
        except (RuntimeError, ValueError) as exc:
            raise RobotError(
                f"robot {profile.name!r}: Pinocchio cannot load the collision meshes ({exc})"
            ) from None
    arm = set(profile.arm_joints)
    missing = [n for n in profile.arm_joints if not full.existJointName(n)]
    if missing:
        raise RobotError(f"robot {profile.name!r}: Pinocchio finds no joint {missing}")
    lock = [
        full.getJointId(name)
        for name in full.names[1:]
        if name not in arm and full.joints[full.getJointId(name)].nq > 0
    ]
    q_ref = pin.neutral(full)
    if geom is not None:
        reduced, geom = pin.buildReducedModel(full, geom, lock, q_ref)
    else:
        reduced = pin.buildReducedModel(full, lock, q_ref)
    # the workspace frame becomes the world: T_task_base = inv(T_base_task)
    t_base_task = pin.SE3(profile.workspace.matrix())
    if not t_base_task.isIdentity():
        t_task_base = t_base_task.inverse()
        for j in range(1, reduced.njoints):
            if reduced.parents[j] == 0:
                reduced.jointPlacements[j] = t_task_base * reduced.jointPlacements[j]
        for frame in reduced.frames:
            if frame.parentJoint == 0:
                frame.placement = t_task_base * frame.placement
        if geom is not None:
            for obj in geom.geometryObjects:
                if obj.parentJoint == 0:
                    obj.placement = t_task_base * obj.placement
        reduced.gravity.linear = t_task_base.rotation @ np.array([0.0, 0.0, -9.81])
    return reduced, geom


def _check_arm_chains(profile: RobotProfile, model: pin.Model, tcp_joint: dict[Hand, int]) -> None:
    for hand in HANDS:
        own = set(profile.arm(hand))
        other = set(profile.arm(hand.other))
        support = {model.names[j] for j in model.supports[tcp_joint[hand]][1:]}
        shared = sorted(support & other)
        if shared:
            raise RobotError(
                f"robot {profile.name!r}: the {hand.value} TCP moves with {hand.other.value} "
                f"arm joints {shared}: the arms must not share joints"
            )
        absent = sorted(own - support)
        if absent:
            raise RobotError(
                f"robot {profile.name!r}: the {hand.value} arm joints {absent} do not move "
                f"the {hand.value} TCP link {profile.tcp[hand.value].link!r}"
            )


def _limits(profile: RobotProfile, model: pin.Model, order: np.ndarray | None):
    def arm_order(values: np.ndarray) -> np.ndarray:
        arr = np.array(values, dtype=float)
        return arr if order is None else arr[order]

    names = profile.arm_joints
    lower = arm_order(model.lowerPositionLimit)
    upper = arm_order(model.upperPositionLimit)
    velocity = arm_order(model.velocityLimit)
    torque = arm_order(model.effortLimit)
    for i, name in enumerate(names):
        velocity[i] = profile.limits.velocity.get(name, velocity[i])
        torque[i] = profile.limits.torque.get(name, torque[i])
    for what, arr, key in (("velocity", velocity, "velocity"), ("torque", torque, "torque")):
        bad = [n for n, v in zip(names, arr, strict=True) if not (np.isfinite(v) and v > 0)]
        if bad:
            raise RobotError(
                f"robot {profile.name!r}: the model gives no {what} limit for {bad}; "
                f"set them under limits.{key} in the profile"
            )
    for arr in (lower, upper, velocity, torque):
        arr.setflags(write=False)
    return lower, upper, velocity, torque


@lru_cache(maxsize=8)
def _load(profile: RobotProfile) -> ArmModel:
    desc = read_description(profile)
    reduced, _ = build_reduced_model(profile, desc)
    pin_names = list(reduced.names[1:])
    names = profile.arm_joints
    if len(pin_names) != len(names) or any(
        reduced.joints[j].nq != 1 for j in range(1, reduced.njoints)
    ):
        raise RobotError(
            f"robot {profile.name!r}: the reduced model has joints {pin_names}, "
            f"expected one angle per arm joint {list(names)}"
        )
    order = np.array([reduced.joints[reduced.getJointId(n)].idx_q for n in names])
    pin_index = None if np.array_equal(order, np.arange(len(names))) else order
    tcp_ids, wrist_ids, wrist_links, tcp_joint = [], [], [], {}
    for hand in HANDS:
        spec = profile.tcp[hand.value]
        if not reduced.existFrame(spec.link):
            raise RobotError(
                f"robot {profile.name!r}: tcp.{hand.value}.link {spec.link!r} is not a link "
                "of the model"
            )
        link_id = reduced.getFrameId(spec.link)
        link = reduced.frames[link_id]
        placement = link.placement * pin.SE3(profile.tcp_placement(hand))
        frame = pin.Frame(
            tcp_frame_name(hand), link.parentJoint, link_id, placement, pin.FrameType.OP_FRAME
        )
        tcp_ids.append(reduced.addFrame(frame))
        tcp_joint[hand] = link.parentJoint
        wrist = desc.wrist_link(profile, hand.value)
        if not reduced.existFrame(wrist):
            raise RobotError(f"robot {profile.name!r}: wrist link {wrist!r} is not in the model")
        wrist_ids.append(reduced.getFrameId(wrist))
        wrist_links.append(wrist)
    _check_arm_chains(profile, reduced, tcp_joint)
    lower, upper, velocity, torque = _limits(profile, reduced, pin_index)
    nominal = profile.nominal_q
    outside = [
        f"{n} {v:.3f} not in [{lo:.3f}, {hi:.3f}]"
        for n, v, lo, hi in zip(names, nominal, lower, upper, strict=True)
        if not lo - 1e-9 <= v <= hi + 1e-9
    ]
    if outside:
        raise RobotError(
            f"robot {profile.name!r}: nominal posture outside the joint limits: {outside}"
        )
    nominal.setflags(write=False)
    return ArmModel(
        profile=profile,
        model=reduced,
        data=reduced.createData(),
        joint_names=names,
        arm_sizes=profile.arm_sizes,
        tcp_frame_ids=(tcp_ids[0], tcp_ids[1]),
        wrist_frame_ids=(wrist_ids[0], wrist_ids[1]),
        wrist_links=(wrist_links[0], wrist_links[1]),
        q_lower=lower,
        q_upper=upper,
        velocity_limits=velocity,
        torque_limits=torque,
        nominal_q=nominal,
        pin_index=pin_index,
    )


def load_arm_model(robot: RobotProfile | str | None = None) -> ArmModel:
    """The arm model of ``robot`` (a profile, a bundled name or a profile path; default
    ``talos``), built once per profile and process."""
    return _load(resolve_profile(robot))


def _rotation_error(desired: np.ndarray, actual: np.ndarray) -> np.ndarray:
    """Rotation vector [rad] (world axes) that turns ``actual`` into ``desired``."""
    return pin.log3(desired @ actual.T)


def inverse_kinematics(
    arm: ArmModel,
    targets: Mapping[Hand, np.ndarray],
    seed: Sequence[float] | np.ndarray,
    *,
    iterations: int = 2000,
    tolerance: float = 1e-14,
    damping: float = 1e-6,
    posture_gain: float = 0.1,
) -> np.ndarray:
    """Arm configuration [rad] whose TCPs reach the 4x4 ``targets`` in the task frame.

    Damped least squares on the stacked 12 x nq task (both hands), starting from ``seed``,
    with a null-space pull (``posture_gain`` per iteration) back towards ``seed`` so that the
    redundancy (one degree per arm) is resolved near the seed; steps are clipped to the joint
    limits. Raises :class:`~spatial_graph.errors.RobotError` when the residual does not fall below
    ``tolerance`` (squared norm of position [m] and rotation [rad] error).
    """
    preferred = np.clip(arm.arm_q(seed).copy(), arm.q_lower, arm.q_upper)
    q = preferred.copy()
    goal = [np.asarray(targets[h], dtype=float) for h in HANDS]
    residual = np.inf
    for _ in range(iterations):
        err = np.zeros(12)
        jac = np.zeros((12, arm.nq))
        poses = arm.tcp_poses(q)
        for k, hand in enumerate(HANDS):
            err[6 * k : 6 * k + 3] = goal[k][:3, 3] - poses[k][:3, 3]
            err[6 * k + 3 : 6 * k + 6] = _rotation_error(goal[k][:3, :3], poses[k][:3, :3])
            jac[6 * k : 6 * k + 6] = arm.jacobian(q, hand)
        residual = float(err @ err)
        if residual < tolerance:
            return q
        pinv = jac.T @ np.linalg.inv(jac @ jac.T + damping * np.eye(12))
        # the posture pull stops near convergence so that the task error can vanish
        pull = posture_gain * (preferred - q) if residual > 1e-8 else np.zeros(arm.nq)
        step = pinv @ err + pull - pinv @ (jac @ pull)
        q = np.clip(q + step, arm.q_lower, arm.q_upper)
    raise RobotError(
        f"inverse kinematics did not converge (squared residual {residual:.3g} after "
        f"{iterations} iterations)"
    )
