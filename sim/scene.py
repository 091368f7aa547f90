"""The MuJoCo scene of a task with fixed boxes and objects: the robot plus what stands around it.

:func:`load_scene` compiles, once per (robot, scene, objects), the profile's robot
(:func:`sim.robot.build_spec`, with the same contact exclusions as :func:`sim.robot.load_robot`)
and adds:

* a **floor**: a plane just below the robot's lowest geometry, so a dropped object lands;
* every **fixed box** of the scene (:meth:`spatial_graph.model.Scene.fixed_boxes`: the
  table, then the named ``boxes``): a static box geom named as the box (the table's geom
  and body are ``table``; another box's body is ``box:NAME``), its centre and half-extents
  from the task file, world axes; boxes collide with the robot and with the objects;
* one **free body per object** (``object:NAME``): a box, cylinder (axis = local z) or
  sphere of the declared size and mass. Objects collide with the boxes and the floor, not
  with the robot (a grasp is modelled by its weld, and the object's volume would otherwise
  intersect the fingers that hold it). Two objects collide with each other only when
  **both have a resting pose** (``at``): a task that places its objects in the scene
  plans around them (a lid rests on its jar), while an object without ``at`` appears in
  the hands and its task's demonstration does not plan around the objects it put down
  (the bundled roll-dough rolls its pin where the bowl was put aside). The rule is in the
  collision bits (:func:`object_collision_bits`); it adds no contact to a task with at
  most one resting object, so such tasks keep their numbers. An object with a resting
  pose starts there, under gravity, and rests on what is below it (a box, the floor or
  another resting object) until a hand takes it. An object without one is parked out of
  the way until its first grasp (behind the robot, weightless: ``gravcomp`` 1), so it
  costs no contacts;
* one **weld** (MuJoCo ``equality``, inactive) per (object, hand) pair the task's holds
  name, between the hand's TCP link and the object, with :data:`GRASP_SOLREF`. The
  relative pose of a weld is set when its grasp is made (:mod:`sim.objects`), so every run
  gets its own copy of the model (:meth:`ObjectScene.fresh_robot`).

An object-free task never comes here: it runs on :func:`sim.robot.load_robot`'s model as
it is (no table, no objects, no welds).

Examples
--------
>>> from spatial_graph.bundled import load_bundled
>>> scene = load_scene(load_bundled("roll-dough-objects"))
>>> sorted(scene.object_names), sorted(scene.weld_ids)
(['bowl', 'rolling-pin'], [('bowl', 0), ('rolling-pin', 0), ('rolling-pin', 1)])
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field, replace
from functools import lru_cache

import mujoco
import numpy as np

from controller.profile import RobotProfile, resolve_profile
from controller.robot_model import HANDS
from sim.columns import has_scene
from sim.robot import SimRobot, build_spec, compile_spec, index_maps, load_robot
from spatial_graph.model import TABLE_NAME, HeldObject, ObjectShape, Scene, SceneBox, Task

__all__ = [
    "BOX_PREFIX",
    "FLOOR_NAME",
    "GRASP_SOLREF",
    "OBJECT_PREFIX",
    "PARK_POSITION",
    "ObjectScene",
    "has_scene",
    "load_scene",
    "object_collision_bits",
]

GRASP_SOLREF = (0.01, 1.0)
"""``solref`` (time constant [s], damping ratio) of a grasp weld: soft enough to be stable at
the 1 ms step (the time constant is ten steps), stiff enough that a held object follows its
hand within a fraction of a millimetre under its weight."""

OBJECT_PREFIX = "object:"
#: The name of the floor's geom (a contact partner is named by it).
FLOOR_NAME = "floor"
#: Body name prefix of a fixed box other than the table (its geom is named as the box).
BOX_PREFIX = "box:"
#: Where objects wait before their first grasp [m]: 2 m behind the robot, 0.5 m apart.
PARK_POSITION = (-2.0, 0.0, 0.0)
_PARK_SPACING_M = 0.5
# collision bits (two geoms touch when contype of one & conaffinity of the other is not 0):
# the robot's geoms are contype 1 / conaffinity 1 (MuJoCo's default)
_WORLD_CONTYPE, _WORLD_CONAFFINITY = 2, 5  # boxes and floor: touch the robot and objects
_OBJECT_CONTYPE, _OBJECT_CONAFFINITY = 4, 0  # objects: the boxes and the floor
_RESTING_BIT = 8  # objects with a resting pose also touch each other through this bit
_FLOOR_CLEARANCE_M = 0.01


@dataclass(frozen=True, eq=False)
class ObjectScene:
    """A compiled scene and its index maps.

    ``robot`` is the robot on the scene's model (same arm joints and index maps as the bare
    robot); ``objects`` the declared objects in task order; ``body_ids`` / ``qpos_adr`` /
    ``dof_adr`` per object name its body, free-joint ``qpos`` address (7 numbers: position,
    quaternion w x y z) and ``qvel`` address (6: linear world, angular local);
    ``weld_ids[(name, hand_index)]`` the equality id of that grasp; ``tcp_body_ids`` the
    (left, right) TCP link bodies the welds attach to; ``park`` per object its parking
    position [m]; ``floor_z`` [m] the floor height; ``boxes`` the fixed boxes
    (:meth:`~spatial_graph.model.Scene.fixed_boxes`); ``geom_names`` the scene's own geoms
    by id (every box, the floor, every object geom ``object:NAME``), to name contacts.
    """

    robot: SimRobot
    objects: tuple[HeldObject, ...]
    body_ids: dict[str, int] = field(repr=False)
    qpos_adr: dict[str, int] = field(repr=False)
    dof_adr: dict[str, int] = field(repr=False)
    weld_ids: dict[tuple[str, int], int] = field(repr=False)
    tcp_body_ids: tuple[int, int]
    park: dict[str, tuple[float, float, float]] = field(repr=False)
    floor_z: float
    boxes: tuple[SceneBox, ...] = ()
    geom_names: dict[int, str] = field(default_factory=dict, repr=False)

    @property
    def object_geoms(self) -> dict[int, str]:
        """Per object geom id the object's name."""
        n = len(OBJECT_PREFIX)
        return {g: s[n:] for g, s in self.geom_names.items() if s.startswith(OBJECT_PREFIX)}

    @property
    def object_names(self) -> tuple[str, ...]:
        """The objects' names, in task order."""
        return tuple(o.name for o in self.objects)

    def fresh_robot(self) -> SimRobot:
        """The scene's robot on a private copy of the model (one per run: grasps write the
        welds' relative poses and the objects' ``gravcomp`` into it)."""
        return replace(self.robot, model=copy.deepcopy(self.robot.model))


def _floor_height(robot: SimRobot) -> float:
    data = robot.make_data()
    low = data.geom_xpos[:, 2] - robot.model.geom_rbound
    return float(np.floor((low.min() - _FLOOR_CLEARANCE_M) * 100.0) / 100.0)


def object_collision_bits(obj: HeldObject) -> tuple[int, int]:
    """``(contype, conaffinity)`` of ``obj``'s geom: every object touches the boxes and the
    floor (contype bit 4 against their conaffinity 5) and never the robot (no bit 1); an
    object with a resting pose (``at``) also carries and accepts bit 8, so two resting
    objects touch each other and a resting object does not touch one without ``at`` (module
    docs: why)."""
    if obj.at is None:
        return _OBJECT_CONTYPE, _OBJECT_CONAFFINITY
    return _OBJECT_CONTYPE | _RESTING_BIT, _OBJECT_CONAFFINITY | _RESTING_BIT


def _add_object(spec: mujoco.MjSpec, obj: HeldObject, park: tuple[float, float, float]) -> None:
    if obj.at is None:  # parked, weightless, until its first grasp
        body = spec.worldbody.add_body(name=OBJECT_PREFIX + obj.name, pos=list(park), gravcomp=1.0)
    else:  # at rest where the task puts it, under gravity
        body = spec.worldbody.add_body(
            name=OBJECT_PREFIX + obj.name, pos=list(obj.at.position), quat=list(obj.at.quat)
        )
    body.add_freejoint(name=OBJECT_PREFIX + obj.name)
    kind = {
        ObjectShape.BOX: mujoco.mjtGeom.mjGEOM_BOX,
        ObjectShape.CYLINDER: mujoco.mjtGeom.mjGEOM_CYLINDER,
        ObjectShape.SPHERE: mujoco.mjtGeom.mjGEOM_SPHERE,
    }[obj.shape]
    size = [*obj.size, 0.0, 0.0][:3]
    contype, conaffinity = object_collision_bits(obj)
    body.add_geom(
        name=OBJECT_PREFIX + obj.name,
        type=kind,
        size=size,
        mass=float(obj.mass),
        contype=contype,
        conaffinity=conaffinity,
        rgba=[0.8, 0.6, 0.3, 1.0],
    )


def _held_pairs(task: Task) -> list[tuple[str, int]]:
    pairs: list[tuple[str, int]] = []
    for seg in task.segments:
        for k, hand in enumerate(HANDS):
            name = seg.hold.of(hand)
            if name is not None and (name, k) not in pairs:
                pairs.append((name, k))
    return pairs


@lru_cache(maxsize=16)
def _load_scene_cached(
    profile: RobotProfile,
    scene: Scene | None,
    objects: tuple[HeldObject, ...],
    pairs: tuple[tuple[str, int], ...],
) -> ObjectScene:
    bare = load_robot(profile)
    spec = build_spec(profile)
    for first, second in bare.excluded_pairs:
        spec.add_exclude(bodyname1=first, bodyname2=second)
    spec.option.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    floor_z = _floor_height(bare)
    spec.worldbody.add_geom(
        name=FLOOR_NAME,
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[5.0, 5.0, 0.05],
        pos=[0.0, 0.0, floor_z],
        contype=_WORLD_CONTYPE,
        conaffinity=_WORLD_CONAFFINITY,
    )
    boxes = () if scene is None else scene.fixed_boxes()
    for box in boxes:
        table = box.name == TABLE_NAME
        body = spec.worldbody.add_body(
            name=box.name if table else BOX_PREFIX + box.name, pos=list(box.position)
        )
        body.add_geom(
            name=box.name,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=list(box.size),
            contype=_WORLD_CONTYPE,
            conaffinity=_WORLD_CONAFFINITY,
            rgba=[0.55, 0.4, 0.25, 1.0] if table else [0.45, 0.45, 0.5, 1.0],
        )
    park: dict[str, tuple[float, float, float]] = {}
    for i, obj in enumerate(objects):
        x, y, _ = PARK_POSITION
        park[obj.name] = (x, y + _PARK_SPACING_M * i, floor_z + 1.0)
        _add_object(spec, obj, park[obj.name])
    tcp_links = tuple(profile.tcp[hand.value].link for hand in HANDS)
    for name, k in pairs:
        spec.add_equality(
            name=f"grasp:{name}:{HANDS[k].value}",
            type=mujoco.mjtEq.mjEQ_WELD,
            objtype=mujoco.mjtObj.mjOBJ_BODY,
            name1=tcp_links[k],
            name2=OBJECT_PREFIX + name,
            active=False,
            solref=list(GRASP_SOLREF),
        )
    model = compile_spec(spec, profile, "scene")
    qpos_index, qvel_index, actuator_index = index_maps(model, profile.arm_joints)
    robot = replace(
        bare,
        model=model,
        qpos_index=qpos_index,
        qvel_index=qvel_index,
        actuator_index=actuator_index,
        tcp_site_ids=tuple(model.site(s).id for s in ("tcp_left", "tcp_right")),  # type: ignore[arg-type]
        wrist_body_ids=tuple(model.body(bare.body_name(b)).id for b in bare.wrist_body_ids),  # type: ignore[arg-type]
        dof_order_is_arm_order=False,
        arm_body_ids=tuple(
            frozenset(model.body(bare.body_name(b)).id for b in ids) for ids in bare.arm_body_ids
        ),  # type: ignore[arg-type]
    )
    body_ids, qpos_adr, dof_adr = {}, {}, {}
    for obj in objects:
        body = model.body(OBJECT_PREFIX + obj.name).id
        joint = model.joint(OBJECT_PREFIX + obj.name).id
        body_ids[obj.name] = body
        qpos_adr[obj.name] = int(model.jnt_qposadr[joint])
        dof_adr[obj.name] = int(model.jnt_dofadr[joint])
    weld_ids = {(name, k): model.equality(f"grasp:{name}:{HANDS[k].value}").id for name, k in pairs}
    own = [FLOOR_NAME, *(b.name for b in boxes), *(OBJECT_PREFIX + o.name for o in objects)]
    geom_names = {model.geom(g).id: g for g in own}
    return ObjectScene(
        robot=robot,
        objects=objects,
        body_ids=body_ids,
        qpos_adr=qpos_adr,
        dof_adr=dof_adr,
        weld_ids=weld_ids,
        tcp_body_ids=(model.body(tcp_links[0]).id, model.body(tcp_links[1]).id),
        park=park,
        floor_z=floor_z,
        boxes=boxes,
        geom_names=geom_names,
    )


def load_scene(task: Task, robot: RobotProfile | str | None = None) -> ObjectScene:
    """The compiled scene of ``task`` on ``robot`` (default ``talos``), built once per
    (profile, scene, objects, grasps) and process (module docs)."""
    profile = resolve_profile(robot)
    return _load_scene_cached(profile, task.scene, tuple(task.objects), tuple(_held_pairs(task)))
