"""``bimanual robot check``: what to run on a new robot profile before using it.

Each check is one :class:`CheckResult` (a line of the command's output):

1. ``profile``: the YAML file is a valid profile;
2. ``pinocchio``: the model loads in Pinocchio, the arm joints form two chains that share
   no joint, the TCP and wrist links exist, limits are known, and the profile's SRDF (if
   it names one) exists and parses, as the feasibility check will read it;
3. ``mujoco``: the same model compiles in MuJoCo (meshes found, motors added);
4. ``kinematics``: both TCP poses agree between Pinocchio and MuJoCo at the nominal posture
   and three random postures within the joint limits (to 1e-6 m and 1e-6 rad);
5. ``gravity``: the torques that hold the arms at rest agree between the two (to 1e-6 Nm
   per Nm of gravity torque);
6. ``nominal posture``: the two arms do not touch each other there;
7. ``hold still``: under the impedance controller the nominal posture holds for 1 s with
   no MuJoCo warning and both TCPs within 1 mm of where they started;
8. ``two-hand grasp``: both hands hold a box of 1 kg between them for 2 s (a generated
   task: the hands at the nominal posture's TCPs, one ``sym`` segment holding the box, which
   starts in the hands: no ``at``), the run completes without a slip or a drop and the
   internal force stays below :data:`GRASP_TEST_BOUND_N`. A robot can hold still and still
   crush what it holds (stiff or badly tuned hands fight each other through the object);
   this is the check that says so. Its peak and mean internal force are in the line and
   in :attr:`CheckResult.values`.

A check that cannot run because an earlier one failed is reported as skipped (failed).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from controller.profile import RobotProfile, load_profile
from spatial_graph.errors import BimanualError, RobotError

__all__ = [
    "GRASP_TEST_BOUND_N",
    "GRASP_TEST_MASS_KG",
    "GRASP_TEST_SECONDS",
    "CheckResult",
    "check_robot",
    "grasp_test_task",
]

GRASP_TEST_MASS_KG = 1.0
"""Mass [kg] of the box the two-hand grasp test holds."""
GRASP_TEST_SECONDS = 2.0
"""How long [s] the two-hand grasp test holds the box."""
GRASP_TEST_BOUND_N = 15.0
"""Largest internal force [N] the two-hand grasp test allows on its box. The bundled robots
peak at 4.9 N (TALOS), 1.6 N (G1) and 0.8 N (PR2); 15 N is three times the largest of them
and half the smallest ``max_force`` of the bundled objects (30 N): a robot above it would
make a bundled object slip under the first push."""


@dataclass(frozen=True)
class CheckResult:
    """One check: its ``name``, whether it passed, a sentence with the numbers, and the
    numbers a program may want (``values``: name to number, e.g. the grasp test's
    ``internal_force_max_N``)."""

    name: str
    ok: bool
    detail: str
    values: dict[str, float] = field(default_factory=dict, compare=False)


def _rotation_angle(a: np.ndarray, b: np.ndarray) -> float:
    c = (np.trace(a.T @ b) - 1.0) / 2.0
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


def check_robot(name_or_path: str) -> list[CheckResult]:
    """Run the checks of the module docstring on a profile (a path or a bundled name)."""
    out: list[CheckResult] = []
    names = (
        "pinocchio",
        "mujoco",
        "kinematics",
        "gravity",
        "nominal posture",
        "hold still",
        "two-hand grasp",
    )

    def skip_rest(after: int) -> list[CheckResult]:
        return out + [
            CheckResult(n, False, "skipped: an earlier check failed") for n in names[after:]
        ]

    try:
        profile = load_profile(name_or_path)
    except BimanualError as exc:
        out.append(CheckResult("profile", False, exc.message))
        return skip_rest(0)
    out.append(CheckResult("profile", True, f"{profile.name}: {sum(profile.arm_sizes)} arm joints"))
    from controller.robot_model import HANDS, load_arm_model

    try:
        arm = load_arm_model(profile)
        srdf = _srdf_pairs(profile)
    except BimanualError as exc:
        out.append(CheckResult("pinocchio", False, exc.message))
        return skip_rest(1)
    out.append(
        CheckResult(
            "pinocchio",
            True,
            f"arms {arm.arm_sizes[0]}+{arm.arm_sizes[1]} joints, TCPs on "
            f"{profile.tcp['left'].link} / {profile.tcp['right'].link}, pushes on "
            f"{arm.wrist_links[0]} / {arm.wrist_links[1]}"
            + ("" if srdf is None else f", SRDF disables {srdf} collision pairs"),
        )
    )
    from sim.robot import load_robot

    try:
        robot = load_robot(profile)
    except BimanualError as exc:
        out.append(CheckResult("mujoco", False, exc.message))
        return skip_rest(2)
    except ValueError as exc:  # MuJoCo's own compile errors
        out.append(CheckResult("mujoco", False, f"MuJoCo cannot compile the model: {exc}"))
        return skip_rest(2)
    out.append(
        CheckResult(
            "mujoco",
            True,
            f"{robot.model.nbody} bodies, {robot.model.nu} motors, "
            f"{len(robot.excluded_pairs)} body pairs excluded from self-contact",
        )
    )
    out.append(_kinematics(profile, arm, robot))
    out.append(_gravity(arm, robot))
    out.append(_nominal_contacts(robot))
    out.append(_hold_still(profile))
    out.append(_grasp_test(profile))
    del HANDS
    return out


def _srdf_pairs(profile: RobotProfile) -> int | None:
    """How many collision pairs the profile's SRDF disables (``None`` without one): the
    file is read and parsed as the feasibility check reads it, so a missing or broken
    SRDF fails here and not later in ``validate`` or ``simulate``."""
    from controller.feasibility import srdf_disabled_pairs

    if profile.srdf is None:
        return None
    try:
        return len(srdf_disabled_pairs(profile))
    except BimanualError as exc:
        raise RobotError(f"srdf: {profile.srdf} cannot be read: {exc.message}") from None


def _postures(arm, count: int = 3) -> list[np.ndarray]:
    rng = np.random.default_rng(0)
    lo = np.maximum(arm.q_lower, -np.pi)
    hi = np.minimum(arm.q_upper, np.pi)
    return [arm.nominal_q.copy()] + [rng.uniform(lo, hi) for _ in range(count)]


def _kinematics(profile: RobotProfile, arm, robot) -> CheckResult:
    worst_p, worst_r = 0.0, 0.0
    for q in _postures(arm):
        data = robot.make_data(q)
        poses = arm.tcp_poses(q)
        for k, site in enumerate(robot.tcp_site_ids):
            p = data.site_xpos[site]
            r = data.site_xmat[site].reshape(3, 3)
            worst_p = max(worst_p, float(np.linalg.norm(p - poses[k][:3, 3])))
            worst_r = max(worst_r, _rotation_angle(r, poses[k][:3, :3]))
    ok = worst_p < 1e-6 and worst_r < 1e-6
    return CheckResult(
        "kinematics",
        ok,
        f"TCP poses agree to {worst_p:.1e} m and {worst_r:.1e} rad over 4 postures"
        + ("" if ok else ": the MuJoCo and Pinocchio models differ (limit 1e-6)"),
    )


def _gravity(arm, robot) -> CheckResult:
    worst = 0.0
    scale = 1.0
    for q in _postures(arm):
        data = robot.make_data(q)
        mj = np.asarray(data.qfrc_bias)[np.asarray(robot.qvel_index)]
        pn = arm.gravity(q)
        worst = max(worst, float(np.abs(mj - pn).max()))
        scale = max(scale, float(np.abs(pn).max()))
    ok = worst < 1e-6 * scale
    return CheckResult(
        "gravity",
        ok,
        f"holding torques agree to {worst:.1e} Nm (largest {scale:.1f} Nm)"
        + ("" if ok else ": masses or inertias differ between the models"),
    )


def _nominal_contacts(robot) -> CheckResult:
    left, right = robot.arm_body_ids
    names_l = {robot.body_name(b) for b in left}
    names_r = {robot.body_name(b) for b in right}
    crossing = [
        (a, b)
        for a, b in robot.excluded_pairs
        if (a in names_l and b in names_r) or (a in names_r and b in names_l)
    ]
    if crossing:
        return CheckResult(
            "nominal posture",
            False,
            f"the arms touch each other at the nominal posture: {crossing}; choose another",
        )
    return CheckResult(
        "nominal posture",
        True,
        f"the arms do not touch; {len(robot.excluded_pairs)} pairs touching there are "
        "excluded from self-contact",
    )


def _hold_still(profile: RobotProfile) -> CheckResult:
    from sim.plant import LoopNoise
    from sim.robot_loop import ArmLoop

    try:
        loop = ArmLoop(seed=0, robot=profile, noise=LoopNoise(0.0, 0.0, 0.0))
        left, right = loop.initial_targets()
        start = np.stack([left[:3, 3], right[:3, 3]])
        drift = 0.0
        for _ in range(1000):
            state = loop.step(left, right)
            drift = max(drift, float(np.linalg.norm(state.tcp_position - start, axis=1).max()))
        warnings = loop.warnings()
    except (BimanualError, mujoco.FatalError) as exc:
        return CheckResult("hold still", False, str(exc))
    finite = bool(np.all(np.isfinite(loop.data.qpos)))
    ok = finite and not warnings and drift < 1e-3
    why = []
    if warnings:
        why.append(f"MuJoCo warnings {warnings}")
    if not finite:
        why.append("the state became non-finite")
    if drift >= 1e-3:
        why.append("the TCPs drift: lower the gains or check the torque limits")
    return CheckResult(
        "hold still",
        ok,
        f"1 s at the nominal posture, TCP drift {1e3 * drift:.3f} mm"
        + ("" if ok else "; " + "; ".join(why)),
    )


def grasp_test_task(profile: RobotProfile):  # type: ignore[no-untyped-def]
    """The task of the two-hand grasp test on ``profile`` (module docs): both hands stay at
    the nominal posture's TCP poses for :data:`GRASP_TEST_SECONDS` in one ``sym`` segment
    holding a box of :data:`GRASP_TEST_MASS_KG` whose grip axis spans the two TCPs."""
    from controller.robot_model import load_arm_model
    from spatial_graph.model import (
        HandSpec,
        HeldObject,
        Hold,
        ObjectShape,
        Pose,
        Segment,
        Task,
        Waypoint,
    )
    from spatial_graph.vocabulary import Category, Grounding, SpatialType

    arm = load_arm_model(profile)
    left, right = arm.tcp_poses(arm.nominal_q)
    gap = float(np.linalg.norm(left[:3, 3] - right[:3, 3]))
    box = HeldObject(
        "box",
        ObjectShape.BOX,
        (0.04, 0.04, gap / 2.0),
        GRASP_TEST_MASS_KG,
        4.0 * GRASP_TEST_BOUND_N,
    )
    start = (Pose.from_matrix(left), Pose.from_matrix(right))

    def spec(pose: Pose) -> HandSpec:
        rel = SpatialType.RELATIVE
        return HandSpec(rel, rel, (Waypoint(GRASP_TEST_SECONDS, pose),))

    segment = Segment(
        "hold the box",
        Category.SYM,
        GRASP_TEST_SECONDS,
        spec(start[0]),
        spec(start[1]),
        grounding=Grounding.SHARED,
        hold=Hold("box", "box"),
    )
    return Task(f"grasp-test-{profile.name}", start[0], start[1], (segment,), objects=(box,))


def _grasp_test(profile: RobotProfile) -> CheckResult:
    from petrinet_bim.validation import validate_task
    from sim.runner import simulate

    name = "two-hand grasp"
    try:
        result = simulate(validate_task(grasp_test_task(profile)), robot=profile)
    except (BimanualError, mujoco.FatalError) as exc:
        return CheckResult(name, False, str(exc))
    trace = next(o for o in result.objects if o.obj.name == "box")
    summary = trace.summary()
    peak = float(summary["internal_force_max_N"])  # type: ignore[arg-type]
    mean = float(summary["internal_force_mean_N"])  # type: ignore[arg-type]
    values = {
        "internal_force_max_N": peak,
        "internal_force_mean_N": mean,
        "bound_N": GRASP_TEST_BOUND_N,
    }
    why = []
    if result.outcome != "completed":
        why.append(f"the run ended {result.outcome}")
    if trace.slipped or trace.dropped:
        why.append("the box " + ("dropped" if trace.dropped else "slipped"))
    if not peak < GRASP_TEST_BOUND_N:
        why.append(
            f"the hands crush what they hold ({peak:.1f} N against the {GRASP_TEST_BOUND_N:g} N "
            "bound): lower the gains or check the wrists' masses and torque limits"
        )
    detail = (
        f"{GRASP_TEST_MASS_KG:g} kg box held in both hands for {GRASP_TEST_SECONDS:g} s, "
        f"internal force peak {peak:.2f} N, mean {mean:.2f} N (bound {GRASP_TEST_BOUND_N:g} N)"
    )
    ok = not why
    return CheckResult(name, ok, detail + ("" if ok else "; " + "; ".join(why)), values)
