"""``bimanual robot list`` and ``bimanual robot check PROFILE.yaml|NAME``.

``list`` prints the bundled profiles (name, arm joints, workspace frame, description).
``check`` is what a user runs on a new robot (:func:`bimanual.check_robot`): the model
compiles in MuJoCo and in Pinocchio, forward kinematics and gravity agree between them, the
nominal posture is collision-free and holds still for 1 s under the impedance controller
with no MuJoCo warning, and both hands hold a 1 kg box for 2 s with an internal force below
the bound (:data:`sim.robot_check.GRASP_TEST_BOUND_N`; the JSON row adds
``internal_force_max_N``, ``internal_force_mean_N`` and ``bound_N``). One line per check;
exit 0 when all pass, 1 when one fails, 2 when the profile cannot be read.
"""

from __future__ import annotations

import argparse
import sys

from bimanual.cli._common import print_json

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``robot`` sub-command."""
    parser = subparsers.add_parser(
        "robot",
        help="list the bundled robot profiles or check a profile of your own",
        description="Robot profiles: `robot list` shows the bundled ones, `robot check "
        "PROFILE.yaml` checks a profile of your own (model, kinematics, gravity, posture, "
        "a two-hand grasp).",
    )
    sub = parser.add_subparsers(dest="robot_command", required=True)
    lst = sub.add_parser("list", help="list the bundled profiles")
    lst.add_argument("--json", action="store_true", help="print the list as JSON")
    chk = sub.add_parser("check", help="check a profile (a .yaml file or a bundled name)")
    chk.add_argument("profile", metavar="PROFILE", help="profile .yaml file or bundled name")
    chk.add_argument("--json", action="store_true", help="print the checks as JSON")
    parser.set_defaults(func=run)


def _list(as_json: bool) -> int:
    from bimanual.profiles import robots

    rows = [r.to_json() for r in robots()]
    if as_json:
        print_json(rows)
        return 0
    for r in rows:
        arms = r["arm_joints"]
        print(
            f"{r['name']:8} {arms['left']}+{arms['right']} arm joints  "  # type: ignore[index]
            f"push {r['push_N']:g} N  {r['description']}"
        )
    return 0


def run(args: argparse.Namespace) -> int:
    """``robot list`` / ``robot check``."""
    if args.robot_command == "list":
        return _list(args.json)
    from bimanual.profiles import check_robot

    check = check_robot(args.profile)
    if args.json:
        print_json(check.to_json())
    else:
        for r in check.to_json():
            print(f"{'pass' if r['ok'] else 'FAIL'}  {r['check']}: {r['detail']}")
    first = check.results[0] if check.results else None
    if first is not None and first.name == "profile" and not first.ok:
        # the profile itself cannot be read: a usage-level error, as --robot is for the
        # other commands (exit 2, with its line on stderr)
        print(f"bimanual: error: [robot] {first.detail}", file=sys.stderr)
        return 2
    return 0 if check.ok else 1
