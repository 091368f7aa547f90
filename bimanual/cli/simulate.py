"""``bimanual simulate FILE [--robot R] [--no-feasibility] [--perturb HAND,T0,T1,FX,FY,FZ]...
[--spec FORMULA]... [--seed N] [--out DIR] [--json] [--video OUT.gif]``.

Validates FILE, checks that the robot can do it (kinematic feasibility; an infeasible task is
refused with the same lines as ``validate --robot``, unless ``--no-feasibility``), runs it
on the simulated robot (:func:`bimanual.simulate`) with the given pushes on the wrists,
and prints a summary whose first line is the outcome (``--json``: the summary object with
``outcome`` and ``cause``).
With ``--out`` it also writes ``summary.json``, ``trace.csv`` (one row per 1 ms control
step), ``events.csv`` / ``events.json`` (the scheduler's event log) and the plots
``positions.png`` (Fig. 8 style), ``computed.png`` (Fig. 10 style) and ``errors.png``; a
task with objects also gets ``object-events.csv`` / ``object-events.json`` (grasps made
and released, slips, drops), ``internal-force.png`` and ``objects.png`` (per object its
internal force against ``max_force`` and ``squeeze``, grasp spans, events).
``--video`` renders the run headless (:func:`bimanual.outputs.write_video`), pushes drawn
as arrows; where no offscreen OpenGL exists it warns and writes the plots only. ``--size
WxH`` sets the frame size (default 640x480). ``--rerun OUT.rrd`` writes a Rerun recording
of the run (:mod:`sim.replay`; needs the ``replay`` extra), opened with ``rerun OUT.rrd``.

``--spec FORMULA`` (repeatable) adds a Signal Temporal Logic specification over the
trace's columns to those checked on every run (the category specs and the task file's
``specs:``, :mod:`sim.specs`); the summary lists each with its robustness and first
violation, and ``errors.png`` marks the violations.

Exit codes: 0 the run completed and every spec holds, 1 the file is invalid or infeasible,
the run stalled, diverged or dropped an object (a dropped object never exits 0), or a spec
is violated (even in a completed run), 2
unreadable file or usage error (a bad ``--perturb``, ``--seed`` or ``--spec``, a task
longer than the simulation's maximum, an ``--out``, ``--video`` or ``--rerun`` path that
cannot be written: checked before the run).

``--out`` writes the run's files as one set (:func:`bimanual.outputs.write_outputs`): a
run killed while writing leaves the folder with the earlier run's files or this one's,
never a mix.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from bimanual.cli._common import output_dir, print_json, print_problems, progress_bar
from bimanual.cli._robot import add_robot_arguments, print_infeasible

if TYPE_CHECKING:
    from controller.profile import RobotProfile
    from sim.perturbation import Perturbation
    from sim.runner import SimResult
    from spatial_graph.model import Task

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``simulate`` sub-command."""
    parser = subparsers.add_parser(
        "simulate",
        help="run a task on a simulated robot (TALOS by default)",
        description="Validate a task file, check that the robot can do it, and execute it "
        "in MuJoCo, optionally pushing the wrists.",
    )
    parser.add_argument("file", metavar="FILE", help="task file (.yaml, .yml, .json)")
    parser.add_argument(
        "--perturb",
        action="append",
        default=[],
        metavar="HAND,T0,T1,FX,FY,FZ",
        help="push a wrist: HAND is left or right, force (FX, FY, FZ) [N] in world axes "
        "(x forward, y left, z up) for T0 <= t < T1 [s]; repeatable",
    )
    parser.add_argument(
        "--spec",
        action="append",
        default=[],
        metavar="FORMULA",
        help="also check this STL specification over the trace's columns on the run, e.g. "
        "'always[1.5:3.5](e_rel < 0.002)'; repeatable (docs/specs.md)",
    )
    parser.add_argument(
        "--seed", type=_seed, default=0, help="seed of noise and initial state (integer >= 0)"
    )
    add_robot_arguments(parser)
    parser.add_argument("--out", metavar="DIR", help="write trace, event log and plots here")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument(
        "--video",
        metavar="OUT.gif",
        help="also render the run headless (EGL/OSMesa) as an animated GIF; skipped with a "
        "warning where no offscreen OpenGL is available",
    )
    parser.add_argument(
        "--size", metavar="WxH", type=_size, default=None, help="video frame size (default 640x480)"
    )
    parser.add_argument(
        "--rerun",
        metavar="OUT.rrd",
        help="also write a Rerun recording of the run (open it with: rerun OUT.rrd); "
        "needs the replay extra (pip install 'bimanual[replay]')",
    )
    parser.set_defaults(func=run)


def _seed(text: str) -> int:
    """``--seed``: an integer in [0, 2^63)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text!r}") from None
    if not 0 <= value < 2**63:
        raise argparse.ArgumentTypeError(f"must be an integer in [0, 2^63), got {text}")
    return value


def _size(text: str) -> tuple[int, int]:
    """``--size WxH`` of the video frames (checked by :func:`sim.render.parse_size`)."""
    from sim.render import parse_size

    try:
        return parse_size(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _print_summary(r: SimResult) -> None:
    s = r.summary()
    if r.outcome == "completed":
        print(
            f"{s['task']} on {r.robot}: completed at t = {r.completion_time_s:.3f} s "
            f"({s['simulated_seconds']:.3f} s simulated, {s['wall_seconds']:.1f} s wall), "
            f"seed {s['seed']}"
        )
    else:
        print(
            f"{s['task']} on {r.robot}: {r.outcome.upper()} after "
            f"{s['simulated_seconds']:.3f} s simulated, seed {s['seed']}: {r.cause}"
        )
    if not len(r.t):
        return

    def line(label: str, e: dict) -> str:  # type: ignore[type-arg]
        mean, max_ = e["mean_rotation_error_deg"], e["max_rotation_error_deg"]
        return (
            f"  {label:<22} mean {e['mean_error_mm']:7.2f} mm {mean:6.2f} deg"
            f"   max {e['max_error_mm']:7.2f} mm {max_:6.2f} deg"
        )

    for hand, e in s["hands"].items():
        print(line(f"e_a,{hand}", e))
    coupled = s["relative_coupled"]
    if coupled is not None:
        segs = ", ".join(str(k) for k in coupled["segments"])
        print(line(f"e_rel, coupled ({segs})", coupled))
    print(line("e_rel, whole run", s["relative"]))
    fired = [
        e
        for e in s["events"]
        if e["transition"].split(".", 1)[-1].startswith(("pause", "resume", "switch"))
    ]
    print(f"  {len(s['events'])} transitions fired, {len(fired)} of them pause/resume/switch")
    for name, o in s["objects"].items():
        slipped = ", slipped" if o["slipped"] and o["ended"] != "dropped" else ""
        on = f" on the {o['rests_on']}" if o["rests_on"] and o["ended"] != "held" else ""
        print(
            f"  {name}: internal force max {o['internal_force_max_N']:.1f} N, "
            f"mean {o['internal_force_mean_N']:.1f} N, {o['ended']}{on} "
            f"({1e3 * o['distance_m']:.0f} mm from where the task put it){slipped}"
        )
    if r.specs:
        broken = sum(not v.satisfied for v in r.specs)
        verdict = "all hold" if not broken else f"{broken} VIOLATED"
        print(f"  specs: {len(r.specs)} checked, {verdict}")
        for v in r.specs:
            print(f"    {v.describe()}")


def run(args: argparse.Namespace) -> int:
    """Simulate FILE; exit code as in the module docstring."""
    from bimanual.simulation import as_specs, prepare, simulate
    from bimanual.validation import validate
    from sim.perturbation import parse_perturbation
    from spatial_graph.errors import TaskError

    try:
        perturbations = [parse_perturbation(p) for p in args.perturb]
    except TaskError as exc:  # a malformed --perturb is a usage error
        print(f"bimanual simulate: error: --perturb: {exc}", file=sys.stderr)
        return 2
    if args.video and Path(args.video).suffix.lower() != ".gif":
        print(
            f"bimanual simulate: error: --video {args.video}: the video is an animated GIF; "
            "give a .gif path",
            file=sys.stderr,
        )
        return 2
    if args.rerun:
        from sim.replay import replay_unavailable

        reason = replay_unavailable()
        if reason is not None:  # refused before the run, not after it
            print(f"bimanual simulate: error: --rerun: {reason}", file=sys.stderr)
            return 2
    refused = _unwritable_outputs(args)
    if refused is not None:  # before the run: a path that cannot be written costs a second
        print(f"bimanual simulate: error: {refused}", file=sys.stderr)
        return 2
    logic = validate(args.file, feasibility=False)
    if logic.unreadable:
        print(f"bimanual: error: {logic.problems[0].describe()}", file=sys.stderr)
        return 2
    if not logic.sound:
        print_problems(logic.problems, args.file)
        return 1
    checked = prepare(logic, args.robot, feasibility=False)
    profile = checked.profile
    assert profile is not None and checked.task is not None  # prepare chose and checked them
    print_infeasible(checked.problems, args.file, profile.name, args.no_feasibility)
    if checked.problems and not args.no_feasibility:
        return 1
    task = checked.task
    _warn_late_pushes(perturbations, task.duration)
    out = output_dir(args.out) if args.out else None
    from sim.stl import SpecError

    try:  # every formula is parsed before the run starts: one that does not is usage
        with progress_bar(task.duration, task.name) as update:
            result = simulate(
                checked,
                perturbations,
                seed=args.seed,
                feasibility=False,
                progress=update,
                specs=as_specs(getattr(args, "spec", None) or []),
            )
    except SpecError as exc:
        print(f"bimanual simulate: error: --spec: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print_json(result.summary())
    else:
        _print_summary(result)
    _write_files(args, result, task, profile, out)
    return 0 if result.completed and result.specs_satisfied else 1


def _unwritable_outputs(args: argparse.Namespace) -> str | None:
    """Why ``--out``, ``--video`` or ``--rerun`` cannot be written (one line naming the
    option and the path), or ``None``: checked before the run
    (:func:`bimanual.outputs.check_writable`). A ``--video`` or ``--rerun`` inside the
    ``--out`` folder is checked against that folder, which the run creates."""
    from bimanual.outputs import check_writable

    out = Path(args.out).absolute() if args.out else None
    try:
        if out is not None:
            check_writable(out, "--out", folder=True)
        for flag, path in (("--video", args.video), ("--rerun", args.rerun)):
            if not path:
                continue
            target = Path(path).absolute()
            if out is not None and target.parent == out and not out.exists():
                check_writable(out, flag, folder=True)
            else:
                check_writable(target, flag)
    except OSError as exc:
        return str(exc)
    return None


def _write_files(
    args: argparse.Namespace,
    result: SimResult,
    task: Task,
    profile: RobotProfile,
    out: Path | None,
) -> None:
    """``--out``, ``--video`` and ``--rerun``: the files of the run, each where asked."""
    from bimanual.outputs import write_outputs, write_replay, write_video

    say = (lambda text: None) if args.json else print
    if out is not None:
        paths = write_outputs(result, out)
        say(f"  wrote {len(paths)} files to {out}/")
    if args.video:
        from sim.render import RenderUnavailable

        try:
            video = write_video(result, Path(args.video), task, profile, size=args.size)
        except RenderUnavailable as exc:
            print(
                f"bimanual: warning: no video, offscreen rendering unavailable ({exc}); "
                "the plots are written as usual",
                file=sys.stderr,
            )
        else:
            say(f"  wrote {video}")
    if args.rerun:
        from sim.replay import ReplayUnavailable

        try:
            replay = write_replay(result, Path(args.rerun), task, profile)
        except ReplayUnavailable as exc:
            print(f"bimanual: warning: no replay written: {exc}", file=sys.stderr)
        else:
            say(f"  wrote {replay}; open it with: rerun {replay}")


def _warn_late_pushes(perturbations: list[Perturbation], duration: float) -> None:
    """Warn about a push that starts after the task's nominal end: it acts only if the run
    is still going then (a pause or a push made it longer), usually never."""
    for p in perturbations:
        if p.t0 >= duration:
            print(
                f"bimanual simulate: warning: the push on the {p.hand.value} wrist starts at "
                f"t = {p.t0:g} s, after the task's nominal end ({duration:g} s): it acts only "
                "if the run is still going then",
                file=sys.stderr,
            )
