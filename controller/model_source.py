"""Reading a profile's robot description once, for Pinocchio here and MuJoCo in ``sim``.

Both consumers must see the same robot, so the text they compile comes from one place:

* URDF ``continuous`` arm joints (PR2's forearm and wrist rolls) become ``revolute`` with a
  range of +-2 pi [rad]: Pinocchio would otherwise give them two configuration variables
  (cos, sin), which breaks the one-angle-per-joint convention of every arm vector.
* The file is read within :data:`MAX_MODEL_BYTES` and only when it is a regular file
  (:func:`spatial_graph.files.read_bounded`): a profile naming ``/dev/zero`` or a FIFO as
  its model, or a model of gigabytes, is a one-line :class:`RobotError`, never an
  exhausted memory.
* The joint tree (parent link, child link, type per joint) is read from the XML, so the
  wrist link of an arm (the child of its last joint) and the links adjacent to each other
  are known without a simulator.

Examples
--------
>>> from controller.profile import load_profile
>>> desc = read_description(load_profile("talos"))
>>> desc.child_link["arm_left_7_joint"]
'arm_left_7_link'
"""

from __future__ import annotations

import difflib
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache

from controller.profile import RobotProfile
from spatial_graph.errors import RobotError
from spatial_graph.files import InputRefused, read_bounded_text

__all__ = ["MAX_MODEL_BYTES", "RobotDescription", "read_description", "read_srdf_text"]

#: Largest robot model (URDF or MJCF text, meshes not included: they are read by the
#: simulator) or SRDF file read [bytes]: the bundled models are under 140 KB.
MAX_MODEL_BYTES = 64 * 1024 * 1024

_CONTINUOUS_RANGE = 2.0 * math.pi


@dataclass(frozen=True)
class RobotDescription:
    """The profile's model text (``format`` ``urdf`` or ``mjcf``) and its joint tree:
    ``child_link`` / ``parent_link`` per joint name, ``joint_type`` per joint name."""

    format: str
    text: str
    child_link: dict[str, str]
    parent_link: dict[str, str]
    joint_type: dict[str, str]

    def wrist_link(self, profile: RobotProfile, hand: str) -> str:
        """The link pushes act on: ``profile.wrist`` or the child of the arm's last joint."""
        if profile.wrist is not None:
            return profile.wrist[hand]  # type: ignore[index]
        return self.child_link[profile.arms[hand][-1]]  # type: ignore[index]


def _read_text(profile: RobotProfile) -> str:
    """The model text, read within :data:`MAX_MODEL_BYTES`; a :class:`RobotError` naming
    the profile, the file and the limit otherwise."""
    try:
        return read_bounded_text(profile.model_path, MAX_MODEL_BYTES, "robot model")
    except InputRefused as exc:
        raise RobotError(f"robot {profile.name!r}: {exc.message}") from None


def read_srdf_text(profile: RobotProfile) -> str | None:
    """The text of the profile's SRDF (``None`` without one), read as the model is:
    within :data:`MAX_MODEL_BYTES`, a regular file only, else a one-line
    :class:`RobotError`."""
    path = profile.srdf_path
    if path is None:
        return None
    try:
        return read_bounded_text(path, MAX_MODEL_BYTES, "robot SRDF")
    except InputRefused as exc:
        raise RobotError(f"robot {profile.name!r}: {exc.message}") from None


def _parse(profile: RobotProfile, text: str) -> ET.Element:
    """The model's XML root; a clear error naming the file when it is not XML."""
    try:
        return ET.fromstring(text)
    except ET.ParseError as exc:
        raise RobotError(
            f"robot {profile.name!r}: {profile.model_path} is not XML ({exc})"
        ) from None


def _urdf(profile: RobotProfile, text: str) -> RobotDescription:
    root = _parse(profile, text)
    if root.tag != "robot":
        raise RobotError(f"robot {profile.name!r}: {profile.model_path} is not a URDF <robot>")
    arm = set(profile.arm_joints)
    child, parent, kind = {}, {}, {}
    for joint in root.iter("joint"):
        name = joint.get("name", "")
        c, p = joint.find("child"), joint.find("parent")
        if c is None or p is None:
            continue  # transmissions and gazebo tags reuse the tag name
        child[name] = c.get("link", "")
        parent[name] = p.get("link", "")
        kind[name] = joint.get("type", "")
        if name in arm and kind[name] == "continuous":
            joint.set("type", "revolute")
            limit = joint.find("limit")
            if limit is None:
                limit = ET.SubElement(joint, "limit", effort="0", velocity="0")
            limit.set("lower", f"{-_CONTINUOUS_RANGE!r}")
            limit.set("upper", f"{_CONTINUOUS_RANGE!r}")
            kind[name] = "revolute"
    _check_arms(profile, kind)
    return RobotDescription("urdf", ET.tostring(root, encoding="unicode"), child, parent, kind)


def _mjcf(profile: RobotProfile, text: str) -> RobotDescription:
    root = _parse(profile, text)
    child, parent, kind = {}, {}, {}

    def walk(body: ET.Element, parent_name: str) -> None:
        name = body.get("name", "")
        for joint in body.findall("joint"):
            jname = joint.get("name", "")
            child[jname] = name
            parent[jname] = parent_name
            kind[jname] = joint.get("type", "hinge")
        for sub in body.findall("body"):
            walk(sub, name)

    for world in root.iter("worldbody"):
        for body in world.findall("body"):
            walk(body, "world")
    _check_arms(profile, kind)
    return RobotDescription("mjcf", text, child, parent, kind)


def _check_arms(profile: RobotProfile, kind: dict[str, str]) -> None:
    missing = [n for n in profile.arm_joints if n not in kind]
    if missing:
        movable = sorted(n for n, k in kind.items() if k not in ("fixed", "floating", "free"))
        hints = []
        for name in missing:
            close = difflib.get_close_matches(name, movable, n=1)
            hints.append(f"{name!r} (did you mean {close[0]!r}?)" if close else repr(name))
        raise RobotError(
            f"robot {profile.name!r}: the model has no joint {', '.join(hints)}; "
            f"its movable joints: {', '.join(movable)}"
        )
    bad = [n for n in profile.arm_joints if kind[n] in ("fixed", "floating", "free", "planar")]
    if bad:
        raise RobotError(f"robot {profile.name!r}: arm joints must move one axis, got {bad}")


@lru_cache(maxsize=8)
def read_description(profile: RobotProfile) -> RobotDescription:
    """The model text and joint tree of ``profile`` (read once per profile and process)."""
    text = _read_text(profile)
    return _urdf(profile, text) if profile.model.urdf is not None else _mjcf(profile, text)
