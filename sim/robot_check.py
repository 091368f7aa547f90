"""``bimanual robot check``: what to run on a new robot profile before using it.

Each check is one :class:`CheckResult` (a line of the command's output):

1. ``profile``: the YAML file is a valid profile;
2. ``pinocchio``: the model loads in Pinocchio, the arm joints form two chains that share
   no joint, the TCP and wrist links exist, limits are known;
3. ``mujoco``: the same model compiles in MuJoCo (meshes found, motors added);
4. ``kinematics``: both TCP poses agree between Pinocchio and MuJoCo at the nominal posture
   and three random postures within the joint limits (to 1e-6 m and 1e-6 rad);
5. ``gravity``: the torques that hold the arms at rest agree between the two (to 1e-6 Nm
   per Nm of gravity torque);
6. ``nominal posture``: the two arms do not touch each other there;
7. ``hold still``: under the impedance controller the nominal posture holds for 1 s with
   no MuJoCo warning and both TCPs within 1 mm of where they started.

A check that cannot run because an earlier one failed is reported as skipped (failed).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from controller.profile import RobotProfile, load_profile
from spatial_graph.errors import BimanualError

__all__ = ["CheckResult", "check_robot"]


@dataclass(frozen=True)
class CheckResult:
    """One check: its ``name``, whether it passed, and a sentence with the numbers."""

    name: str
    ok: bool
    detail: str


def _rotation_angle(a: np.ndarray, b: np.ndarray) -> float:
    c = (np.trace(a.T @ b) - 1.0) / 2.0
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


def check_robot(name_or_path: str) -> list[CheckResult]:
    """Run the checks of the module docstring on a profile (a path or a bundled name)."""
    out: list[CheckResult] = []
    names = ("pinocchio", "mujoco", "kinematics", "gravity", "nominal posture", "hold still")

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
    except BimanualError as exc:
        out.append(CheckResult("pinocchio", False, exc.message))
        return skip_rest(1)
    out.append(
        CheckResult(
            "pinocchio",
            True,
            f"arms {arm.arm_sizes[0]}+{arm.arm_sizes[1]} joints, TCPs on "
            f"{profile.tcp['left'].link} / {profile.tcp['right'].link}, pushes on "
            f"{arm.wrist_links[0]} / {arm.wrist_links[1]}",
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
    del HANDS
    return out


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
