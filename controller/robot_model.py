"""Pinocchio model of TALOS reduced to its two 7-DoF arms, with one tool centre point per hand.

This module is the single source of the robot conventions that the controller and the
simulation share (``sim.robot`` builds the MuJoCo model from the same constants):

* **Arm-joint order** (:data:`ARM_JOINT_NAMES`): ``arm_left_1_joint`` .. ``arm_left_7_joint``,
  then ``arm_right_1_joint`` .. ``arm_right_7_joint``. Every 14-vector (q, qdot, tau) and
  every Jacobian column in this package uses this order. Joints are mapped by name, never by
  position (Pinocchio and MuJoCo order the full TALOS differently).
* **Fixed joints**: base, legs, torso, head and both grippers are locked at 0 rad (the URDF's
  zero configuration), in Pinocchio and in MuJoCo alike.
* **World frame** = TALOS ``base_link`` (x forward, y left, z up, metres), as in task files.
* **Tool centre point (TCP)**: :data:`TCP_OFFSET_IN_GRIPPER` [m] from the origin of
  ``gripper_<hand>_base_link`` along the gripper's approach axis (its -z), between the
  finger bases and the fingertips. The TCP frame is rotated against the gripper frame by
  :data:`TCP_ROTATION_IN_GRIPPER` so that its axes are: x = approach direction (out of the
  palm, along the fingers), y = closing direction of the gripper (from the single finger
  towards the finger pair), z = x cross y. Hence the **identity orientation in base_link is
  "hand pointing forward, gripper closing sideways"**: the pose the hand takes when the
  elbow of the hanging arm is bent by 90 degrees, the natural pose for the task workspace
  (hands 0.35-0.5 m in front of the base). Both hands use the same convention.
* **Wrist body** (:data:`WRIST_LINK`): ``arm_<hand>_7_link``, the last moving link; external
  pushes act there (at its centre of mass in MuJoCo).
* **Nominal posture** (:data:`NOMINAL_ARM_Q` [rad]): elbows bent, TCPs at
  :data:`NOMINAL_TCP_POSITIONS` with identity orientation; found with
  :func:`inverse_kinematics` (the test re-derives it) and used as initial configuration and
  as null-space posture.

Examples
--------
>>> arm = load_arm_model()
>>> arm.nq
14
>>> pose = arm.tcp_pose(NOMINAL_ARM_Q, Hand.LEFT)
>>> [round(float(v), 3) for v in pose[:3, 3]]
[0.4, 0.22, 0.1]
"""

from __future__ import annotations

import importlib.metadata
import sysconfig
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio as pin

from spatial_graph.errors import ErrorCode, TaskError
from spatial_graph.vocabulary import Hand

__all__ = [
    "ARM_JOINT_NAMES",
    "HANDS",
    "NOMINAL_ARM_Q",
    "NOMINAL_IK_SEED",
    "NOMINAL_TCP_POSITIONS",
    "TCP_OFFSET_IN_GRIPPER",
    "TCP_ROTATION_IN_GRIPPER",
    "URDF_RELATIVE_PATH",
    "ArmModel",
    "RobotModelError",
    "arm_joint_names",
    "gripper_link",
    "inverse_kinematics",
    "load_arm_model",
    "nominal_tcp_targets",
    "package_share_dir",
    "talos_urdf_path",
    "tcp_frame_name",
    "wrist_link",
]

HANDS: tuple[Hand, Hand] = (Hand.LEFT, Hand.RIGHT)
"""Hand order of every stacked per-hand array (index 0 left, 1 right)."""

URDF_RELATIVE_PATH = "example-robot-data/robots/talos_data/robots/talos_reduced.urdf"
"""The URDF below the package's ``share`` folder (``package://`` URIs resolve there too)."""


def arm_joint_names(hand: Hand) -> tuple[str, ...]:
    """The 7 arm joints of ``hand``, shoulder to wrist."""
    return tuple(f"arm_{hand.value}_{i}_joint" for i in range(1, 8))


ARM_JOINT_NAMES: tuple[str, ...] = arm_joint_names(Hand.LEFT) + arm_joint_names(Hand.RIGHT)
"""The 14 actuated joints in the toolkit's arm-joint order (left 1..7, right 1..7)."""

TCP_OFFSET_IN_GRIPPER: tuple[float, float, float] = (0.0, 0.0, -0.10)
"""TCP position [m] in the ``gripper_<hand>_base_link`` frame (0.10 m along the approach)."""

TCP_ROTATION_IN_GRIPPER: Mapping[Hand, tuple[tuple[float, float, float], ...]] = {
    # columns: TCP x = gripper -z (approach), TCP y = gripper y, TCP z = gripper x
    Hand.LEFT: ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (-1.0, 0.0, 0.0)),
    # the URDF's right gripper frame is the left one turned by pi about x: y and z flip
    Hand.RIGHT: ((0.0, 0.0, -1.0), (0.0, -1.0, 0.0), (-1.0, 0.0, 0.0)),
}
"""Rotation of the TCP frame in the ``gripper_<hand>_base_link`` frame, per hand."""

NOMINAL_TCP_POSITIONS: Mapping[Hand, tuple[float, float, float]] = {
    Hand.LEFT: (0.4, 0.22, 0.1),
    Hand.RIGHT: (0.4, -0.22, 0.1),
}
"""TCP positions [m] in base_link of the nominal posture (orientation: identity)."""

# Found by ``inverse_kinematics(load_arm_model(), nominal_tcp_targets(), NOMINAL_IK_SEED)``; the
# test ``test_nominal_posture_reaches_targets`` re-derives and checks it.
_LEFT_IK_SEED = (-0.6, 0.8, 0.0, -2.1, 0.0, 0.0, 0.0)
_MIRROR_SIGNS = (-1.0, -1.0, -1.0, 1.0, -1.0, -1.0, 1.0)
NOMINAL_IK_SEED: tuple[float, ...] = _LEFT_IK_SEED + tuple(
    s * v for s, v in zip(_MIRROR_SIGNS, _LEFT_IK_SEED, strict=True)
)
"""Seed and preferred posture [rad] of the nominal IK (the right arm mirrors the left: the
signs of joints 1, 2, 3, 5, 6 flip). Chosen among a grid of seeds for the largest distance
of the solution to the joint limits (0.40 rad, the elbow): a posture close to a limit (an
earlier one had the shoulder abduction 0.11 rad from its stop) lets a 100 N push drive the
arm into the stop and the impedance loses its stiffness there."""


def nominal_tcp_targets() -> dict[Hand, np.ndarray]:
    """4x4 TCP targets of the nominal posture: :data:`NOMINAL_TCP_POSITIONS`, identity."""
    targets = {}
    for hand in HANDS:
        pose = np.eye(4)
        pose[:3, 3] = NOMINAL_TCP_POSITIONS[hand]
        targets[hand] = pose
    return targets


# fmt: off
NOMINAL_ARM_Q: np.ndarray = np.array(
    [
        0.030714522465551414,
        0.44271972206728577,
        -0.7223779414914863,
        -1.9557258180761068,
        0.2541515106625694,
        0.765476458742396,
        0.10667759438698123,
        -0.030714522467452585,
        -0.4427197220652707,
        0.722377941491151,
        -1.9557258180753443,
        -0.2541515106743376,
        -0.7654764587408415,
        0.10667759437850072,
    ]
)
# fmt: on
NOMINAL_ARM_Q.setflags(write=False)
"""Nominal arm configuration [rad] in arm-joint order (elbows bent, hands in front)."""


def gripper_link(hand: Hand) -> str:
    """Name of the URDF link the TCP is attached to."""
    return f"gripper_{hand.value}_base_link"


def wrist_link(hand: Hand) -> str:
    """Name of the wrist link (last moving arm link) where pushes are applied."""
    return f"arm_{hand.value}_7_link"


def tcp_frame_name(hand: Hand) -> str:
    """Name of the TCP frame (Pinocchio frame and MuJoCo site)."""
    return f"tcp_{hand.value}"


class RobotModelError(TaskError):
    """The robot description cannot be found or does not have the expected joints."""

    def __init__(self, message: str) -> None:
        super().__init__(ErrorCode.SCHEMA, message)


def package_share_dir() -> Path:
    """The ``share`` folder of the installed ``example-robot-data`` (data-only package).

    Looked up through the distribution's file list, falling back to the interpreter's
    ``purelib`` folder; never a machine path.
    """
    candidates: list[Path] = []
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        dist = None
    if dist is not None:
        for entry in dist.files or ():
            if str(entry).endswith(URDF_RELATIVE_PATH):
                urdf = Path(str(dist.locate_file(entry)))
                candidates.append(urdf.parents[len(Path(URDF_RELATIVE_PATH).parts) - 1])
                break
    candidates.append(Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share")
    for share in candidates:
        if (share / URDF_RELATIVE_PATH).is_file():
            return share
    raise RobotModelError(
        f"cannot find {URDF_RELATIVE_PATH} of the package example-robot-data "
        f"(looked in {[str(c) for c in candidates]}); install example-robot-data"
    )


def talos_urdf_path() -> Path:
    """Path of TALOS's ``talos_reduced.urdf`` inside the installed package."""
    return package_share_dir() / URDF_RELATIVE_PATH


def _tcp_placement_in_gripper(hand: Hand) -> pin.SE3:
    return pin.SE3(np.array(TCP_ROTATION_IN_GRIPPER[hand]), np.array(TCP_OFFSET_IN_GRIPPER))


@dataclass(frozen=True, eq=False)
class ArmModel:
    """Pinocchio model of the two arms (14 joints), TCP frames and a work ``data``.

    ``model`` and ``data`` are Pinocchio objects; the methods below reuse ``data`` so an
    ``ArmModel`` is not thread-safe (load one per thread or process). Configurations are
    14-vectors in arm-joint order (:data:`ARM_JOINT_NAMES`).
    """

    model: pin.Model
    data: pin.Data
    joint_names: tuple[str, ...]
    tcp_frame_ids: tuple[int, int]
    wrist_frame_ids: tuple[int, int]
    q_lower: np.ndarray = field(repr=False)
    q_upper: np.ndarray = field(repr=False)

    @property
    def nq(self) -> int:
        """Number of arm joints (14)."""
        return int(self.model.nq)

    def index_of(self, joint_name: str) -> int:
        """Position of ``joint_name`` in arm-joint order; lists the valid names if unknown."""
        try:
            return self.joint_names.index(joint_name)
        except ValueError:
            raise RobotModelError(
                f"unknown arm joint {joint_name!r}; available: {list(self.joint_names)}"
            ) from None

    def _check_q(self, q: Sequence[float] | np.ndarray) -> np.ndarray:
        arr = np.asarray(q, dtype=float)
        if arr.shape != (self.nq,):
            raise RobotModelError(
                f"expected a configuration of shape ({self.nq},), got {arr.shape}"
            )
        return arr

    def tcp_pose(self, q: Sequence[float] | np.ndarray, hand: Hand) -> np.ndarray:
        """4x4 pose of ``hand``'s TCP in base_link for arm configuration ``q`` [rad]."""
        arr = self._check_q(q)
        fid = self.tcp_frame_ids[HANDS.index(hand)]
        pin.forwardKinematics(self.model, self.data, arr)
        return pin.updateFramePlacement(self.model, self.data, fid).homogeneous.copy()

    def tcp_poses(self, q: Sequence[float] | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """4x4 TCP poses (left, right) in base_link."""
        arr = self._check_q(q)
        pin.forwardKinematics(self.model, self.data, arr)
        return tuple(  # type: ignore[return-value]
            pin.updateFramePlacement(self.model, self.data, fid).homogeneous.copy()
            for fid in self.tcp_frame_ids
        )

    def frame_pose(self, q: Sequence[float] | np.ndarray, frame_name: str) -> np.ndarray:
        """4x4 pose in base_link of any frame of the reduced model (a URDF link, a TCP)."""
        arr = self._check_q(q)
        if not self.model.existFrame(frame_name):
            raise RobotModelError(f"unknown frame {frame_name!r}")
        fid = self.model.getFrameId(frame_name)
        pin.forwardKinematics(self.model, self.data, arr)
        return pin.updateFramePlacement(self.model, self.data, fid).homogeneous.copy()

    def jacobian(self, q: Sequence[float] | np.ndarray, hand: Hand) -> np.ndarray:
        """6x14 world-aligned TCP Jacobian: rows (v_x, v_y, v_z [m/s], w_x, w_y, w_z [rad/s])
        of the TCP point in base_link axes, columns in arm-joint order."""
        arr = self._check_q(q)
        fid = self.tcp_frame_ids[HANDS.index(hand)]
        return pin.computeFrameJacobian(
            self.model, self.data, arr, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        ).copy()

    def gravity(self, q: Sequence[float] | np.ndarray) -> np.ndarray:
        """Gravity torques [Nm] (14, arm-joint order) that hold configuration ``q``."""
        arr = self._check_q(q)
        return pin.computeGeneralizedGravity(self.model, self.data, arr).copy()


@lru_cache(maxsize=1)
def load_arm_model() -> ArmModel:
    """The arm model, built once per process from the installed URDF."""
    full = pin.buildModelFromUrdf(str(talos_urdf_path()))
    missing = [n for n in ARM_JOINT_NAMES if not full.existJointName(n)]
    if missing:
        raise RobotModelError(f"URDF lacks the arm joints {missing}")
    lock = [
        full.getJointId(name)
        for name in full.names[1:]
        if name not in ARM_JOINT_NAMES and full.joints[full.getJointId(name)].nq > 0
    ]
    reduced = pin.buildReducedModel(full, lock, pin.neutral(full))
    names = tuple(reduced.names[1:])
    if names != ARM_JOINT_NAMES:
        raise RobotModelError(f"reduced model joint order {names} differs from {ARM_JOINT_NAMES}")
    tcp_ids = []
    wrist_ids = []
    for hand in HANDS:
        gripper = reduced.frames[reduced.getFrameId(gripper_link(hand))]
        placement = gripper.placement * _tcp_placement_in_gripper(hand)
        frame = pin.Frame(
            tcp_frame_name(hand),
            gripper.parentJoint,
            reduced.getFrameId(gripper_link(hand)),
            placement,
            pin.FrameType.OP_FRAME,
        )
        tcp_ids.append(reduced.addFrame(frame))
        wrist_ids.append(reduced.getFrameId(wrist_link(hand)))
    return ArmModel(
        model=reduced,
        data=reduced.createData(),
        joint_names=names,
        tcp_frame_ids=(tcp_ids[0], tcp_ids[1]),
        wrist_frame_ids=(wrist_ids[0], wrist_ids[1]),
        q_lower=np.array(reduced.lowerPositionLimit),
        q_upper=np.array(reduced.upperPositionLimit),
    )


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
    """Arm configuration [rad] whose TCPs reach the 4x4 ``targets`` in base_link.

    Damped least squares on the stacked 12x14 task (both hands), starting from ``seed``,
    with a null-space pull (``posture_gain`` per iteration) back towards ``seed`` so that the
    redundancy (one degree per arm) is resolved near the seed; steps are clipped to the joint
    limits. Raises :class:`RobotModelError` when the residual does not fall below
    ``tolerance`` (squared norm of position [m] and rotation [rad] error).
    """
    preferred = np.clip(arm._check_q(seed).copy(), arm.q_lower, arm.q_upper)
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
    raise RobotModelError(
        f"inverse kinematics did not converge (squared residual {residual:.3g} after "
        f"{iterations} iterations)"
    )
