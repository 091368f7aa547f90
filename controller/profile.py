"""Robot profiles: a two-armed robot as data (model source, arms, TCPs, posture, limits, gains).

A profile plays the role MoveIt's SRDF plays for a URDF: the model file says what the robot
*is* (kinematics, limits, meshes); the profile says how the toolkit *uses* it: which joints
form each hand's arm (shoulder to wrist, the rest of the robot is welded at its zero
configuration), where each tool centre point (TCP) sits on which link, the nominal arm
posture, where task coordinates live (the **workspace frame**, given in the robot's base
frame), limit overrides and impedance gains. It is a validated, frozen, picklable value;
every cache in :mod:`controller` and :mod:`sim` is keyed by it.

Conventions every consumer shares:

* **Arm-joint order**: the left arm's joints as listed, then the right arm's. Every vector
  of arm angles, velocities and torques and every Jacobian column uses this order; joints
  are mapped by name, never by position in a model.
* **Task frame = workspace frame**: the controller's Pinocchio model and the MuJoCo scene
  are both expressed in it, so task poses are used as they are. For ``talos`` it is
  ``base_link`` itself.
* **TCP frame**: ``tcp.<hand>`` places it in ``link`` (position [m], and ``rpy`` [rad, XYZ
  extrinsic] or a ``rotation`` matrix); identity orientation in the task frame should be
  the robot's natural "hand pointing forward" pose, as the bundled tasks assume.
* **Wrist body**: where pushes act; by default the child link of the arm's last joint.

Examples
--------
>>> p = load_profile("talos")
>>> p.name, len(p.arm_joints), p.arms["left"][0]
('talos', 14, 'arm_left_1_joint')
>>> load_profile("tallos")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
spatial_graph.errors.RobotError: unknown robot 'tallos'; bundled: ...
"""

from __future__ import annotations

import importlib.metadata
import math
import sysconfig
from functools import lru_cache
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from controller.defaults import DEFAULT_ROBOT
from controller.gains import GainsError, ImpedanceGains, check_impedance_gain
from spatial_graph.errors import RobotError
from spatial_graph.files import InputRefused, read_bounded_text
from spatial_graph.vocabulary import Hand

__all__ = [
    "GAIN_KEYS",
    "ExperimentSettings",
    "GainSettings",
    "LimitOverrides",
    "MAX_PROFILE_BYTES",
    "ModelSource",
    "RobotProfile",
    "TcpSpec",
    "Workspace",
    "bundled_profile_names",
    "bundled_profile_path",
    "load_profile",
    "resolve_profile",
]

_BUNDLED_DIR = Path(__file__).resolve().parent / "robots"
#: Largest robot profile read [bytes] (the bundled ones are under 4 KB); the file must be a
#: regular file, and the limit is enforced while reading.
MAX_PROFILE_BYTES = 1024 * 1024

_Vec3 = Annotated[tuple[float, float, float], Field(description="x, y, z")]


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class ModelSource(_Frozen):
    """Where the robot model comes from: ``urdf`` or ``mjcf`` path, relative to the
    installed Python distribution ``package`` (its data folder, as ``package://`` URIs
    resolve) or, without a package, to the profile file."""

    package: str | None = None
    urdf: str | None = None
    mjcf: str | None = None

    @model_validator(mode="after")
    def _one_format(self) -> ModelSource:
        if (self.urdf is None) == (self.mjcf is None):
            raise ValueError("model needs exactly one of 'urdf' or 'mjcf'")
        return self

    @property
    def relative_path(self) -> str:
        """The model path as written."""
        return self.urdf if self.urdf is not None else str(self.mjcf)


class TcpSpec(_Frozen):
    """A TCP: ``position`` [m] and orientation (``rpy`` [rad] or ``rotation``) in ``link``."""

    link: str
    position: _Vec3 = (0.0, 0.0, 0.0)
    rpy: _Vec3 | None = None
    rotation: tuple[_Vec3, _Vec3, _Vec3] | None = None

    @model_validator(mode="after")
    def _orientation(self) -> TcpSpec:
        if self.rpy is not None and self.rotation is not None:
            raise ValueError("give 'rpy' or 'rotation', not both")
        if self.rotation is not None:
            r = np.array(self.rotation)
            if not np.allclose(r @ r.T, np.eye(3), atol=1e-9) or np.linalg.det(r) < 0:
                raise ValueError("rotation must be orthonormal with determinant +1")
        return self

    def matrix(self) -> np.ndarray:
        """4x4 placement of the TCP in its link."""
        out = np.eye(4)
        out[:3, 3] = self.position
        if self.rotation is not None:
            out[:3, :3] = np.array(self.rotation)
        elif self.rpy is not None:
            out[:3, :3] = _rpy_matrix(self.rpy)
        return out


class Workspace(_Frozen):
    """The task frame in the robot's base frame (``position`` [m], ``rpy`` [rad])."""

    position: _Vec3 = (0.0, 0.0, 0.0)
    rpy: _Vec3 = (0.0, 0.0, 0.0)

    def matrix(self) -> np.ndarray:
        """4x4 pose of the task frame in the base frame (``T_base_task``)."""
        out = np.eye(4)
        out[:3, :3] = _rpy_matrix(self.rpy)
        out[:3, 3] = self.position
        return out


class LimitOverrides(_Frozen):
    """Per-joint overrides of the model's limits: ``torque`` [Nm], ``velocity`` [rad/s]."""

    torque: dict[str, float] = Field(default_factory=dict)
    velocity: dict[str, float] = Field(default_factory=dict)

    @field_validator("torque", "velocity")
    @classmethod
    def _positive(cls, value: dict[str, float]) -> dict[str, float]:
        bad = {k: v for k, v in value.items() if not (math.isfinite(v) and v > 0)}
        if bad:
            raise ValueError(f"limits must be finite and > 0, got {bad}")
        return value


#: The keys of a profile's ``gains`` and the :class:`~controller.gains.ImpedanceGains`
#: field each one sets; defaults, units and checks are those of ``ImpedanceGains``.
GAIN_KEYS: dict[str, str] = {
    "stiffness": "translational_stiffness",
    "damping": "translational_damping",
    "rot_stiffness": "rotational_stiffness",
    "rot_damping": "rotational_damping",
    "nullspace_stiffness": "nullspace_stiffness",
    "nullspace_damping": "nullspace_damping",
}
_DEFAULT_GAINS = ImpedanceGains()


class GainSettings(_Frozen):
    """The profile's ``gains``: :class:`~controller.gains.ImpedanceGains` under the profile's
    key names (:data:`GAIN_KEYS`), with its defaults and its checks (finite, within the
    plausible range of :data:`controller.gains.GAIN_RANGES`), so a profile with a bad or
    absurd gain (zero, 1e300) is refused when it is loaded, with a line naming the key."""

    stiffness: float = _DEFAULT_GAINS.translational_stiffness
    damping: float = _DEFAULT_GAINS.translational_damping
    rot_stiffness: float = _DEFAULT_GAINS.rotational_stiffness
    rot_damping: float = _DEFAULT_GAINS.rotational_damping
    nullspace_stiffness: float = _DEFAULT_GAINS.nullspace_stiffness
    nullspace_damping: float = _DEFAULT_GAINS.nullspace_damping

    @field_validator("*")
    @classmethod
    def _gain(cls, value: float, info: ValidationInfo) -> float:
        key = str(info.field_name)
        try:
            return check_impedance_gain(GAIN_KEYS[key], value, key)
        except GainsError as exc:
            raise ValueError(exc.message) from None

    def impedance_gains(self) -> ImpedanceGains:
        """These gains as :class:`ImpedanceGains`."""
        return ImpedanceGains(**{name: getattr(self, key) for key, name in GAIN_KEYS.items()})


class ExperimentSettings(_Frozen):
    """Experiment parameters the robot's arms can bear: ``push_N`` [N], the push of the
    reference experiment and the sequencing baselines (100 N, the paper's, by default)."""

    push_N: float = Field(default=100.0, gt=0, le=1000)


class RobotProfile(_Frozen):
    """A validated, frozen robot profile (module docs). ``source_dir`` is the folder
    relative paths resolve against (the profile file's folder)."""

    name: str = Field(min_length=1)
    model: ModelSource
    arms: dict[Literal["left", "right"], tuple[str, ...]]
    tcp: dict[Literal["left", "right"], TcpSpec]
    nominal: dict[Literal["left", "right"], tuple[float, ...]]
    workspace: Workspace = Workspace()
    wrist: dict[Literal["left", "right"], str] | None = None
    srdf: str | None = None
    limits: LimitOverrides = LimitOverrides()
    gains: GainSettings = GainSettings()
    experiments: ExperimentSettings = ExperimentSettings()
    balance_inertia: bool = False
    description: str = ""
    source_dir: str = ""

    @model_validator(mode="after")
    def _consistent(self) -> RobotProfile:
        for key in ("arms", "tcp", "nominal"):
            if set(getattr(self, key)) != {"left", "right"}:
                raise ValueError(f"{key} needs both 'left' and 'right'")
        for hand in ("left", "right"):
            joints = self.arms[hand]
            if len(joints) < 6:
                raise ValueError(f"arms.{hand} needs at least 6 joints, got {len(joints)}")
            if len(self.nominal[hand]) != len(joints):
                raise ValueError(
                    f"nominal.{hand} has {len(self.nominal[hand])} angles for {len(joints)} joints"
                )
            if not all(math.isfinite(v) for v in self.nominal[hand]):
                raise ValueError(f"nominal.{hand} must be finite angles [rad]")
        names = self.arms["left"] + self.arms["right"]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"joints listed twice in arms: {dup}")
        unknown = sorted(set(self.limits.torque) | set(self.limits.velocity) - set(names))
        unknown = [n for n in unknown if n not in names]
        if unknown:
            raise ValueError(f"limits name joints that are not arm joints: {unknown}")
        return self

    def __hash__(self) -> int:
        # frozen, but with dict fields: hash the canonical dump (caches key on profiles)
        return hash(self.model_dump_json())

    # --- derived values -------------------------------------------------------------
    @property
    def arm_joints(self) -> tuple[str, ...]:
        """All arm joints in arm-joint order (left, then right)."""
        return self.arms["left"] + self.arms["right"]

    def arm(self, hand: Hand) -> tuple[str, ...]:
        """The joints of ``hand``'s arm, shoulder to wrist."""
        return self.arms[hand.value]

    @property
    def arm_sizes(self) -> tuple[int, int]:
        """Joints per arm (left, right)."""
        return (len(self.arms["left"]), len(self.arms["right"]))

    @property
    def nominal_q(self) -> np.ndarray:
        """Nominal arm posture [rad] in arm-joint order (a fresh array)."""
        return np.array(self.nominal["left"] + self.nominal["right"], dtype=float)

    def tcp_placement(self, hand: Hand) -> np.ndarray:
        """4x4 TCP placement in its link."""
        return self.tcp[hand.value].matrix()

    def impedance_gains(self) -> ImpedanceGains:
        """The profile's gains as :class:`ImpedanceGains`."""
        return self.gains.impedance_gains()

    def resolve(self, relative: str, package: str | None) -> Path:
        """An absolute path for a path of this profile (package data or profile folder)."""
        if package is not None:
            return package_share(package, relative) / package / relative
        path = Path(relative)
        return path if path.is_absolute() else Path(self.source_dir or ".") / path

    @property
    def model_path(self) -> Path:
        """Absolute path of the URDF or MJCF file (not checked for existence)."""
        return self.resolve(self.model.relative_path, self.model.package)

    @property
    def srdf_path(self) -> Path | None:
        """Absolute SRDF path (same package as the model) or ``None``."""
        if self.srdf is None:
            return None
        return self.resolve(self.srdf, self.model.package)

    @property
    def package_dirs(self) -> tuple[Path, ...]:
        """Folders that ``package://NAME/...`` URIs of the model resolve in."""
        if self.model.package is None:
            return (self.model_path.parent,)
        return (package_share(self.model.package, self.model.relative_path),)


def _rpy_matrix(rpy: tuple[float, float, float]) -> np.ndarray:
    """Rotation of roll-pitch-yaw angles [rad] (XYZ extrinsic: ``Rz(y) Ry(p) Rx(r)``)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


@lru_cache(maxsize=16)
def package_share(package: str, relative: str) -> Path:
    """The folder that holds the installed data of the distribution ``package``: the one
    where ``package://PACKAGE/...`` URIs resolve, so ``share / package / relative`` is the
    file. Looked up through the distribution's file list, then the interpreter's
    ``cmeel.prefix/share`` (where ``example-robot-data`` installs); never a machine path."""
    rel = f"{package}/{relative}"
    candidates: list[Path] = []
    try:
        dist = importlib.metadata.distribution(package)
    except importlib.metadata.PackageNotFoundError:
        dist = None
    if dist is not None:
        for entry in dist.files or ():
            if str(entry).endswith(rel):
                found = Path(str(dist.locate_file(entry)))
                candidates.append(found.parents[len(Path(rel).parts) - 1])
                break
    candidates.append(Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share")
    for share in candidates:
        if (share / rel).exists():
            return share
    raise RobotError(
        f"cannot find {rel} of the installed package {package!r} "
        f"(looked in {[str(c) for c in candidates]}); install {package}"
    )


def bundled_profile_names() -> tuple[str, ...]:
    """Names of the bundled profiles, sorted."""
    return tuple(sorted(p.stem for p in _BUNDLED_DIR.glob("*.yaml")))


def bundled_profile_path(name: str) -> Path:
    """Path of the bundled profile ``name``."""
    path = _BUNDLED_DIR / f"{name}.yaml"
    if not path.is_file():
        raise RobotError(
            f"unknown robot {name!r}; bundled: {', '.join(bundled_profile_names())} "
            "(or give a profile .yaml path)"
        )
    return path


def _format_validation(exc: ValidationError) -> str:
    parts = []
    for err in exc.errors():
        loc = ".".join(str(x) for x in err["loc"]) or "profile"
        parts.append(f"{loc}: {str(err['msg']).removeprefix('Value error, ')}")
    return "; ".join(parts)


@lru_cache(maxsize=32)
def _load_file(path: Path) -> RobotProfile:
    try:
        text = read_bounded_text(path, MAX_PROFILE_BYTES, "robot profile")
    except InputRefused as exc:
        raise RobotError(exc.message) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise RobotError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise RobotError(f"{path}: a profile is a mapping of keys, got {type(data).__name__}")
    data = dict(data)
    data.pop("source_dir", None)
    try:
        return RobotProfile(**data, source_dir=str(path.parent))
    except ValidationError as exc:
        raise RobotError(f"{path}: {_format_validation(exc)}") from None
    except TypeError as exc:
        raise RobotError(f"{path}: {exc}") from None


def load_profile(name_or_path: str | Path) -> RobotProfile:
    """A bundled profile by name (``talos``, ``g1``, ``pr2``) or a profile YAML file."""
    text = str(name_or_path)
    if text.endswith((".yaml", ".yml")) or "/" in text or Path(text).is_file():
        path = Path(text).expanduser().resolve()
        if not path.exists():
            raise RobotError(f"robot profile {text} not found")
        return _load_file(path)
    return _load_file(bundled_profile_path(text))


def resolve_profile(robot: str | Path | RobotProfile | None) -> RobotProfile:
    """``robot`` as a profile: a profile as is, a name or path loaded, ``None`` the default
    (:data:`DEFAULT_ROBOT`)."""
    if isinstance(robot, RobotProfile):
        return robot
    return load_profile(DEFAULT_ROBOT if robot is None else robot)
