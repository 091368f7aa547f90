"""Hands that protect what they hold: the internal-force law (controller.cooperative), the
relative target from the grasp as made (controller.task_controller), and that object-free
runs keep every number they had before the law existed."""

from __future__ import annotations

import hashlib
from dataclasses import replace

import numpy as np
import pytest

from bimanual.experiments.objects import strategy_task
from controller.cooperative import (
    InternalForceGains,
    InternalForceLaw,
    grasp_axis,
    internal_force,
)
from controller.motion import MotionGenerator
from controller.pinocchio_plant import PinocchioPlant
from controller.robot_model import load_arm_model
from controller.task_controller import TaskController, coupled_holds
from petrinet_bim.validation import validate_task, validate_task_ignoring_objects
from sim.perturbation import Perturbation
from sim.runner import TaskLoop, simulate
from spatial_graph.bundled import load_bundled
from spatial_graph.errors import ConfigurationError
from spatial_graph.model import HeldObject, Hold, ObjectShape
from spatial_graph.vocabulary import Hand

PUSH = np.array([30.0, 60.0, -80.0]) * (100.0 / np.linalg.norm([30.0, 60.0, -80.0]))


def _rigid_pair(
    law: InternalForceLaw | None, push: np.ndarray, squeeze: float = 2.0, noise_n: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Internal force and the law's ``u`` [N] per 1 ms period of two point-mass hands (3
    kg, impedance 2500 N/m, 170 Ns/m to fixed targets 0.4 m apart) holding a 0.8 kg object
    through stiff, critically damped welds (2e4 N/m), with ``push`` [N] on the left hand for
    t in [0.2, 0.7) s; ``law`` closes the loop one period late, as on the robot, on wrenches
    read with Gaussian noise of ``noise_n`` [N] per component."""
    rng = np.random.default_rng(0)
    m_h, m_o, k, d, k_w = 3.0, 0.8, 2500.0, 170.0, 2e4
    c_w = 2.0 * np.sqrt(k_w * m_o)
    x = np.array([[0.0, 0.2, 0.0], [0.0, -0.2, 0.0]])
    target, rest = x.copy(), x.copy()
    v, xo, vo = np.zeros((2, 3)), np.zeros(3), np.zeros(3)
    w, u = np.zeros((2, 6)), np.zeros(3)
    out, us = [], []
    for n in range(800):
        if law is not None:
            sensed = w + rng.normal(0.0, noise_n, w.shape) if noise_n else w
            u = law.update(sensed, x, squeeze).copy()
        f_push = push if 200 <= n < 700 else np.zeros(3)
        for _ in range(10):  # 0.1 ms substeps, semi-implicit Euler
            weld = k_w * (x - xo - rest) + c_w * (v - vo)
            f = k * (target - x) - d * v - weld
            f[0] += f_push + u
            f[1] -= u
            v += f / m_h * 1e-4
            x += v * 1e-4
            vo += weld.sum(axis=0) / m_o * 1e-4
            xo += vo * 1e-4
        w[:, :3] = k_w * (x - xo - rest) + c_w * (v - vo)
        out.append(internal_force(w))
        us.append(u)
    return np.array(out), np.array(us)


def test_a_push_on_one_hand_of_a_rigid_pair_loads_the_object_with_half_of_it() -> None:
    """The statics the law is there for: without it the unpushed hand resists half the
    push through the object."""
    f, _ = _rigid_pair(None, PUSH)
    # F / 2, less the share the welds' give leaves to the hands' own springs:
    # 50 N * k_w / (k_w + K) = 44.4 N
    assert np.linalg.norm(f[650]) == pytest.approx(50.0 * 2e4 / (2e4 + 2500.0), rel=0.01)


def test_the_law_keeps_the_squeeze_under_a_push_on_one_hand() -> None:
    law = InternalForceLaw(InternalForceGains(), 6, 0.001)
    f, u = _rigid_pair(law, PUSH)
    squeeze = np.array([0.0, -2.0, 0.0])  # 2 N along the axis from left (y > 0) to right
    error = np.linalg.norm(f - squeeze, axis=1)
    assert error[150] < 0.05  # before the push
    assert np.linalg.norm(f, axis=1).max() < 25.0  # its first milliseconds, and its end
    assert error[300:700].max() < 0.5  # from 100 ms into the push
    assert error[-1] < 0.5  # 100 ms after it
    # the pushed hand resists its own push: u = f_sq - F / 2 takes its half off the object
    assert np.linalg.norm(u[650] + 0.5 * PUSH - squeeze) < 2.5


def test_the_law_holds_the_squeeze_through_sensor_noise() -> None:
    """0.5 N of noise on every wrench component (a wrist F/T sensor's order): the law
    averages it out instead of passing it on."""
    law = InternalForceLaw(InternalForceGains(), 6, 0.001)
    f, u = _rigid_pair(law, PUSH, noise_n=0.5)
    error = np.linalg.norm(f - np.array([0.0, -2.0, 0.0]), axis=1)
    assert error[300:700].mean() < 0.4 and error[300:700].max() < 1.0
    assert np.linalg.norm(f, axis=1).max() < 25.0
    assert np.std(u[400:700], axis=0).max() < 0.5


def test_the_law_saturates_and_resets() -> None:
    law = InternalForceLaw(InternalForceGains(limit_n=10.0), 14, 0.001)
    w = np.zeros((2, 6))
    w[0, 0], w[1, 0] = 500.0, -500.0
    p = np.array([[0.4, 0.2, 0.0], [0.4, -0.2, 0.0]])
    for _ in range(100):
        u = law.update(w, p, 2.0)
    assert np.linalg.norm(u) == pytest.approx(10.0)
    jac = np.zeros((2, 6, 14))
    jac[0, :, :6] = np.eye(6)
    jac[1, :, 7:13] = np.eye(6)
    tau = law.torques(jac)
    assert tau[:3] == pytest.approx(u) and tau[7:10] == pytest.approx(-u)
    law.reset()
    assert not law.u.any() and not law.error.any()
    with pytest.raises(ConfigurationError, match="dt"):
        InternalForceLaw(InternalForceGains(), 14, 0.0)
    assert grasp_axis(np.zeros((2, 3))).tolist() == [0.0, 0.0, 0.0]


def test_only_coupled_two_handed_holds_are_protected() -> None:
    dough = load_bundled("roll-dough-objects")
    names = [None if o is None else o.name for o in coupled_holds(dough, MotionGenerator(dough))]
    assert names == [None, None, "rolling-pin", None]  # not the bowl in one hand
    a = strategy_task(dough, "A")  # uncoord_bi holding the pin: the hands are not coupled
    assert all(o is None for o in coupled_holds(a, MotionGenerator(a)))
    b = strategy_task(dough, "B")  # all sym: the pin's segment only
    assert [o is not None for o in coupled_holds(b, MotionGenerator(b))] == [
        False,
        False,
        True,
        False,
    ]
    for name in ("sym-leader-switch", "sym-shared", "asym-r-dom", "roll-dough"):
        task = load_bundled(name)  # object-free
        assert all(o is None for o in coupled_holds(task, MotionGenerator(task)))


def _controller_torques(task_name: str, wrench: np.ndarray | None, steps: int) -> np.ndarray:
    """Torques of ``steps`` periods of ``task_name`` on the Pinocchio plant, the sensed
    grasp wrenches replaced by ``wrench`` (a sensor reading something) when given."""
    validated = validate_task(load_bundled(task_name))
    arm = load_arm_model("talos")
    plant = PinocchioPlant(arm)
    ctrl = TaskController(
        validated,
        gains=arm.profile.impedance_gains(),
        torque_limits=arm.torque_limits,
        posture=arm.nominal_q,
        arm_sizes=arm.arm_sizes,
        initial_targets=plant.tcp_poses(),
    )
    taus = []
    for _ in range(steps):
        state = plant.sense()
        if wrench is not None:
            state.grasp_wrench[...] = wrench
        out = ctrl.update(state)
        assert ctrl.hold_object is None and not ctrl.force_active
        taus.append(out.tau.copy())
        plant.apply(out.tau)
        plant.step()
    return np.array(taus)


def test_the_law_is_inactive_without_a_two_handed_hold() -> None:
    """An object-free coupled task: whatever the wrist sensors read, the torques are the
    same (the law's path is never taken)."""
    wrench = np.array([[5.0, -3.0, 1.0, 0.1, 0.0, 0.2], [-4.0, 2.0, 0.5, 0.0, 0.1, 0.0]])
    quiet = _controller_torques("sym-leader-switch", None, 300)
    loud = _controller_torques("sym-leader-switch", wrench, 300)
    assert np.array_equal(quiet, loud)


def _pin_task(category_strategy: str | None = None):  # type: ignore[no-untyped-def]
    """sym-leader-switch holding a 0.8 kg pin (max 40 N) in both hands, 2.5 s."""
    base = load_bundled("sym-leader-switch")
    pin = HeldObject("pin", ObjectShape.CYLINDER, (0.025, 0.2), 0.8, 40.0)
    seg = base.segments[0]
    seg = replace(
        seg,
        duration=2.5,
        hold=Hold("pin", "pin"),
        # the first waypoint (t = 2.5 s) only
        left=replace(seg.left, waypoints=seg.left.waypoints[:1]),
        right=replace(seg.right, waypoints=seg.right.waypoints[:1]),
    )
    task = replace(base, name="pin-hold", segments=(seg,), objects=(pin,))
    if category_strategy is None:
        return validate_task(task)
    return validate_task_ignoring_objects(strategy_task(task, category_strategy))


@pytest.mark.slow
def test_a_pushed_two_hand_hold_keeps_the_pin() -> None:
    """2.5 s of sym holding a pin, 100 N on the right wrist for 1 s: no slip, the peak
    internal force below max_force and the mean near the squeeze; the same hold with
    uncoordinated hands, or with the law's gains at zero, lets it slip."""
    push = (Perturbation(Hand.RIGHT, 0.8, 1.8, tuple(float(v) for v in PUSH)),)
    loop = TaskLoop(_pin_task(), push, seed=0)
    rel_at_grasp = None
    while loop.step():
        if rel_at_grasp is None and loop.controller.hold_object is not None:
            m = loop.controller.buffers.measured
            rel_at_grasp = np.linalg.inv(m[0]) @ m[1]
    result = loop.result()
    pin = result.objects[0]
    assert result.outcome == "completed"
    assert not pin.slipped and not pin.dropped
    f = pin.column("f_int")
    assert f.max() < 40.0
    assert f[pin.two_handed].mean() < 4.0  # the 2 N squeeze, pushes included
    # the pair tracked the relative pose the grasp made, not the demonstrated one
    assert rel_at_grasp is not None
    assert np.allclose(loop.controller.grasp_relative, rel_at_grasp)
    loose = simulate(_pin_task("A"), push, seed=0)
    assert loose.objects[0].slipped
    off = TaskLoop(_pin_task(), push, seed=0)  # the grasp's relative target, no force law
    off.controller.force_law = InternalForceLaw(InternalForceGains(0.0, 0.0, 0.0), 14, 0.001)
    off.run()
    assert off.result().objects[0].slipped


def _digest(name: str, until_s: float | None = None) -> str:
    """A digest of one run's trace (seed 1, a push on the left wrist over [1, 2) s)."""
    push = (Perturbation(Hand.LEFT, 1.0, 2.0, (0.0, 30.0, -80.0)),)
    r = simulate(validate_task(load_bundled(name)), push, seed=1)
    n = len(r.t) if until_s is None else int(np.searchsorted(r.t, until_s))
    h = hashlib.sha256()
    for a in (r.t, r.measured, r.computed, r.desired, r.e_sched, r.mode, r.leader):
        h.update(np.ascontiguousarray(a[:n]).tobytes())
    return h.hexdigest()[:16]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "until_s", "digest"),
    [
        # recorded from the controller before the internal-force law existed
        ("sym-leader-switch", None, "0f0b0e30e361e660"),
        ("sym-shared", None, "d955b6e2a44108be"),
        # one-handed hold of the bowl, up to just before the pin's two-handed hold
        ("roll-dough-objects", 5.9, "450c25ff202d2bb3"),
    ],
)
def test_runs_without_a_two_handed_hold_keep_their_numbers(
    name: str, until_s: float | None, digest: str
) -> None:
    assert _digest(name, until_s) == digest
