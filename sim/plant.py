"""MuJoCo as a :class:`controller.plant.Plant`: the simulated robot the controller drives.

One control period is :meth:`MujocoPlant.sense` (``mj_step1``: kinematics, Jacobians and
``qfrc_bias`` of the current state, plus seeded measurement noise), :meth:`MujocoPlant.apply`
(motor torques) and :meth:`MujocoPlant.step` (the pushes active now, then ``mj_step2``:
actuation, constraint forces and integration).

Measurement noise (Gaussian: TCP positions [m], joint velocities [rad/s]) is drawn in blocks
of :data:`NOISE_BLOCK` steps from the run's generator, so a run is a function of its seed.
Kinematics come from MuJoCo's own computation of the current state (``site_xpos``,
``site_xmat``, ``mj_jacSite``, ``qfrc_bias``): recomputing them with Pinocchio would double
the work. Where the model's joint order is the arm-joint order (TALOS, G1) the state's
arrays are views of ``MjData``; otherwise (PR2 lists its right arm first) they are gathered.

:meth:`MujocoPlant.health` is the divergence check of a run: non-finite state, a MuJoCo
warning, or a state outside physical bounds (joint speeds, a TCP far from the robot).

The plant implements the optional capabilities of the protocol as well: held objects
(:meth:`MujocoPlant.hold` and :meth:`~MujocoPlant.release` drive the
:class:`sim.objects.ObjectTracker` of :meth:`MujocoPlant.track_objects`, whose loads are
measured after each physics step; :meth:`MujocoPlant.dropped` tells the loop of an object
that fell) and the likely cause of a stall (:meth:`MujocoPlant.explain_stall`: contacts,
joint limits, reach, from :mod:`sim.diagnose`). A contact partner is named from MuJoCo's
contacts (:meth:`MujocoPlant.contacts_of`): a scene's box by its name (``table``,
``shelf``), the floor, the other arm, the robot's own body; an object a hand holds that
touches a box counts as that hand's contact.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from controller.loop import Drop, GraspMiss, HoldEvent
from controller.payload import Payload
from controller.plant import SensedState
from controller.robot_model import HANDS
from sim.diagnose import stall_cause
from sim.objects import ObjectTracker
from sim.perturbation import Impulse, Perturbation, apply_perturbations
from sim.robot import SimRobot
from sim.scene import ObjectScene
from spatial_graph.errors import ConfigurationError
from spatial_graph.model import Task

__all__ = ["NOISE_BLOCK", "LoopNoise", "MujocoPlant", "PHYSICAL_BOUNDS"]

NOISE_BLOCK = 1024


@dataclass(frozen=True)
class LoopNoise:
    """Seeded noise of a run: ``initial_q_noise_rad`` [rad] std of the initial arm angles,
    ``position_noise_m`` [m] std of measured TCP positions, ``velocity_noise_rad_s``
    [rad/s] std of measured joint velocities."""

    initial_q_noise_rad: float = 0.002
    position_noise_m: float = 2e-5
    velocity_noise_rad_s: float = 1e-3

    def __post_init__(self) -> None:
        for name in ("initial_q_noise_rad", "position_noise_m", "velocity_noise_rad_s"):
            value = float(getattr(self, name))
            if not (np.isfinite(value) and value >= 0):
                raise ConfigurationError(f"{name} must be finite and >= 0, got {value}")
            object.__setattr__(self, name, value)


PHYSICAL_BOUNDS = {"joint_speed_rad_s": 50.0, "tcp_distance_m": 5.0}
"""A state beyond these is not physical for an arm: the norm of the scene's speeds (every
degree of freedom of MuJoCo's state: both arms' joints, and a free object's linear and
angular speed) above 50 (rad/s for a joint),
or the TCPs (their positions' norm, both hands together) more than 5 m from the task
frame's origin."""


class MujocoPlant:
    """The simulated robot of one run (see module docs).

    ``q0`` [rad] is the initial arm configuration (at rest), ``rng`` the run's generator
    (its noise blocks are drawn from it), ``state`` the buffers to fill (default: fresh);
    ``perturbations`` act on the wrist bodies. :attr:`objects` is the tracker of held
    objects (``None`` until :meth:`track_objects`).
    """

    def __init__(
        self,
        robot: SimRobot,
        q0: np.ndarray,
        rng: np.random.Generator,
        noise: LoopNoise,
        perturbations: Sequence[Perturbation | Impulse] = (),
        state: SensedState | None = None,
    ) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = robot.make_data(q0)
        self.noise = noise
        self.perturbations = tuple(perturbations)
        self._rng = rng
        n = robot.nq
        self.state = SensedState.zeros(n) if state is None else state
        m, d = self.model, self.data
        sites = robot.tcp_site_ids
        self._sites = sites
        self._site_slice = sites[1] == sites[0] + 1
        if self._site_slice:
            self._xpos = d.site_xpos[sites[0] : sites[0] + 2]
            self._xmat = d.site_xmat[sites[0] : sites[0] + 2].reshape(2, 3, 3)
            self.state.tcp_rotation = self._xmat
        self._identity = robot.dof_order_is_arm_order
        if self._identity:
            self.state.q = d.qpos
            self.state.bias = d.qfrc_bias
        self._qvel_index = np.asarray(robot.qvel_index)
        self._qpos_index = np.asarray(robot.qpos_index)
        self._act_index = np.asarray(robot.actuator_index)
        jac = self.state.jacobian
        self._jacp = (jac[0, :3], jac[1, :3])
        self._jacr = (jac[0, 3:], jac[1, 3:])
        if not self._identity:
            self._jac_full = np.zeros((2, 6, m.nv))
        self._noise_k = NOISE_BLOCK
        self._pos_noise = np.zeros((NOISE_BLOCK, 2, 3))
        self._vel_noise = np.zeros((NOISE_BLOCK, m.nv))
        # one view per row, made once (the blocks are refilled in place)
        self._pos_rows = tuple(self._pos_noise)
        self._vel_rows = tuple(self._vel_noise)
        self._qvel_noisy = np.zeros(m.nv)
        self._wrists = robot.wrist_body_ids
        # views into MjData (valid for its lifetime: an attribute access makes a new one)
        self._ctrl = d.ctrl
        self._xfrc = d.xfrc_applied
        self._qvel = d.qvel
        self._qpos = d.qpos
        self._bias = d.qfrc_bias
        self._speed_bound_sq = PHYSICAL_BOUNDS["joint_speed_rad_s"] ** 2
        self._reach_bound_sq = PHYSICAL_BOUNDS["tcp_distance_m"] ** 2
        # a numpy view of MjData's warning counters (one per mjtWarning)
        self._warning_counts = d.warning.number
        self._site_list = list(sites)
        self.objects: ObjectTracker | None = None

    def track_objects(
        self, task: Task, scene: ObjectScene, payload: Payload | None
    ) -> ObjectTracker:
        """Track the objects of ``task`` on ``scene`` (this plant's robot is the scene's),
        keeping the controller's ``payload`` in step with the grasps; returns the tracker
        (also :attr:`objects`)."""
        self.objects = ObjectTracker(task, scene, self.model, self.data, payload)
        return self.objects

    @property
    def time(self) -> float:
        """Simulated time [s] of the next :meth:`sense`."""
        return float(self.data.time)

    def tcp_poses(self) -> np.ndarray:
        """(2, 4, 4) noise-free TCP poses of the current kinematics (left, right)."""
        out = np.tile(np.eye(4), (2, 1, 1))
        for k, site in enumerate(self._sites):
            out[k, :3, :3] = self.data.site_xmat[site].reshape(3, 3)
            out[k, :3, 3] = self.data.site_xpos[site]
        return out

    def _refill_noise(self) -> None:
        self._rng.standard_normal(out=self._pos_noise)
        self._pos_noise *= self.noise.position_noise_m
        self._rng.standard_normal(out=self._vel_noise)
        self._vel_noise *= self.noise.velocity_noise_rad_s
        self._noise_k = 0

    def sense(self) -> SensedState:
        """``mj_step1`` and the measured state (module docs)."""
        m, d, s = self.model, self.data, self.state
        mujoco.mj_step1(m, d)
        if self._noise_k == NOISE_BLOCK:
            self._refill_noise()
        k = self._noise_k
        self._noise_k = k + 1
        if self._site_slice:
            np.add(self._xpos, self._pos_rows[k], s.tcp_position)
        else:
            a, b = self._sites
            np.add(d.site_xpos[[a, b]], self._pos_rows[k], s.tcp_position)
            s.tcp_rotation[0] = d.site_xmat[a].reshape(3, 3)
            s.tcp_rotation[1] = d.site_xmat[b].reshape(3, 3)
        if self._identity:
            np.add(self._qvel, self._vel_rows[k], s.qvel)
            mujoco.mj_jacSite(m, d, self._jacp[0], self._jacr[0], self._sites[0])
            mujoco.mj_jacSite(m, d, self._jacp[1], self._jacr[1], self._sites[1])
        else:
            np.add(self._qvel, self._vel_rows[k], self._qvel_noisy)
            self._qvel_noisy.take(self._qvel_index, out=s.qvel)
            self._qpos.take(self._qpos_index, out=s.q)
            self._bias.take(self._qvel_index, out=s.bias)
            full = self._jac_full
            for h in (0, 1):
                mujoco.mj_jacSite(m, d, full[h, :3], full[h, 3:], self._sites[h])
            full.take(self._qvel_index, axis=2, out=s.jacobian)
        s.time = d.time
        if self.objects is not None:
            self.objects.grasp_wrenches(s.grasp_wrench)
        return s

    def apply(self, tau: np.ndarray) -> None:
        """Motor torques [Nm] in arm-joint order."""
        if self._identity:
            np.copyto(self._ctrl, tau)
        else:
            self._ctrl[self._act_index] = tau

    def step(self) -> None:
        """The pushes active now, then ``mj_step2``, then the objects' row of this step."""
        d = self.data
        t = d.time
        if self.perturbations:
            apply_perturbations(self._xfrc, self._wrists, self.perturbations, t)
        mujoco.mj_step2(self.model, d)
        objects = self.objects
        if objects is not None:
            objects.after_physics(t)

    def hold(self, event: HoldEvent) -> GraspMiss | None:
        """Weld ``event.object`` to the hand (:meth:`sim.objects.ObjectTracker.hold`), or
        the miss of a hand that is not at it; a plant without tracked objects ignores it."""
        if self.objects is not None:
            return self.objects.hold(event)
        return None

    def dropped(self) -> Drop | None:
        """The first held object that fell (:meth:`sim.objects.ObjectTracker.dropped`)."""
        objects = self.objects
        return None if objects is None else objects.drop

    def release(self, event: HoldEvent) -> None:
        """Release the weld of ``event`` (:meth:`sim.objects.ObjectTracker.release`)."""
        if self.objects is not None:
            self.objects.release(event)

    def explain_stall(self, hand_index: int, targets: np.ndarray) -> str | None:
        """The likely cause of a stall of ``hand_index`` (:func:`sim.diagnose.stall_cause`:
        a contact, a joint at its limit, a target out of reach, or the other hand)."""
        return stall_cause(self, hand_index, targets)

    def warnings(self) -> dict[str, int]:
        """MuJoCo warning counts that are non-zero (name -> count); empty when healthy."""
        counts = self._warning_counts
        if not counts.any():
            return {}
        return {mujoco.mjtWarning(i).name: int(n) for i, n in enumerate(counts) if n}

    def health(self) -> str | None:
        """``None`` while the state is warning-free and within :data:`PHYSICAL_BOUNDS`;
        otherwise what is wrong, in one sentence. Cheap (a few microseconds): a run calls it
        every few steps. A non-finite state shows as a MuJoCo warning or fails the bounds
        (NaN compares false), and the controller catches a non-finite measurement itself."""
        if self._warning_counts.any():
            names = ", ".join(f"{k} x{v}" for k, v in self.warnings().items())
            return f"MuJoCo warned ({names}): the physics left its valid range"
        qvel = self._qvel
        speed_sq = float(np.dot(qvel, qvel))
        if not speed_sq <= self._speed_bound_sq:
            return self._speed_finding(speed_sq)
        # the positions may be a strided view (the controller's pose buffers): flatten a copy
        tcp = self.state.tcp_position.reshape(6)
        if not float(np.dot(tcp, tcp)) <= self._reach_bound_sq:
            far = float(np.linalg.norm(self.state.tcp_position, axis=1).max())
            return f"a TCP is {far:.1f} m from the task frame's origin"
        return None

    def _speed_finding(self, speed_sq: float) -> str:
        """The sentence of a state whose joint speeds' norm is above the bound: what is
        measured (the norm over every degree of freedom of the scene: both arms and any
        free object, so a flung object counts) and the fastest one, named, with its
        speed, so that a single joint under the bound does not read as the cause."""
        qvel = np.asarray(self._qvel)
        bound = PHYSICAL_BOUNDS["joint_speed_rad_s"]
        if not np.all(np.isfinite(qvel)):
            return (
                f"the joint speeds are not finite (bound {bound:.0f} rad/s on their norm): "
                "the physics left its valid range"
            )
        k = int(np.argmax(np.abs(qvel)))
        joint = int(self.model.dof_jntid[k])
        name = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_JOINT, joint) or f"dof {k}"
        unit = "rad/s"
        if self.model.jnt_type[joint] == mujoco.mjtJoint.mjJNT_FREE:
            body = self.model.jnt_bodyid[joint]
            name = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, body) or name
            name = f"the free body {name}"
            if k - int(self.model.jnt_dofadr[joint]) < 3:
                unit = "m/s"
        return (
            f"the speeds of the scene's {len(qvel)} degrees of freedom have a norm of "
            f"{math.sqrt(speed_sq):.0f} (bound {bound:.0f} on that norm: rad/s for a joint, "
            f"m/s for a free body's motion); the fastest is {name} at "
            f"{abs(float(qvel[k])):.0f} {unit}"
        )

    def contacts_of(self, hand_index: int) -> list[str]:
        """What touches ``hand``'s arm now (other than the arm itself), each in words: a
        scene box by its name (``the table``), ``the floor``, ``the right arm (LINK)``,
        ``the robot's body (LINK)``."""
        own = self.robot.arm_body_ids[hand_index]
        other_arm = self.robot.arm_body_ids[1 - hand_index]
        m, d = self.model, self.data
        names = {} if self.objects is None else self.objects.scene.geom_names
        out: list[str] = []
        for c in d.contact[: d.ncon]:
            g1, g2 = int(c.geom[0]), int(c.geom[1])
            b1, b2 = int(m.geom_bodyid[g1]), int(m.geom_bodyid[g2])
            if (b1 in own) == (b2 in own):
                continue
            geom, body = (g2, b2) if b1 in own else (g1, b1)
            if geom in names:
                what = f"the {names[geom]}"
            elif body in other_arm:
                what = f"the {HANDS[1 - hand_index].value} arm ({self.robot.body_name(body)})"
            else:
                what = f"the robot's body ({self.robot.body_name(body)})"
            if what not in out:
                out.append(what)
        return out

    def held_contacts_of(self, hand_index: int) -> list[tuple[str, str]]:
        """``(object, partner)`` for each object ``hand`` holds that touches a scene box
        or the floor now."""
        objects = self.objects
        if objects is None:
            return []
        return [
            (name, partner)
            for name in objects.held_by(hand_index)
            for partner in objects.touching(name)
            if not partner.startswith("object:")
        ]
