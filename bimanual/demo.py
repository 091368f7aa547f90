"""The demo (``bimanual demo [--out DIR] [--robot R] [--no-feasibility]``): the whole chain on
the bundled rolling-dough task, as :func:`demo`.

1. validates every bundled task (schema, spatial, temporal, and kinematic feasibility on the
   robot, TALOS by default) and draws the rolling-dough spatial graph (paper Fig. 6);
2. verifies the rolling-dough task net (every soundness check, with the method used) and
   draws it;
3. simulates the task with its objects (``roll-dough-objects``: a table, the bowl the left
   hand pushes aside, the 0.8 kg rolling pin) on the robot with one push up on the left
   wrist (the profile's push, 100 N on TALOS) while both hands hold the rolling pin
   (``sym``, leader-switch grounding, the left hand leading): the held pin makes the pair
   one body (the follower tracks the leader's target through the grasp's relative pose and
   the force law keeps the pin's squeeze), so the push moves both hands together by about
   half of what it would move one hand alone (about 20 mm each on TALOS), under the 30 mm
   pause threshold, and the rolling goes on; the report's event log and its explanation,
   written from the run's own events, say who was pushed, whether any hand paused and why
   not, whether the leader switched and why not, and it shows the internal force on the
   pin and whether it survived the push (no slip, no drop);
4. simulates the same motion without the objects (``roll-dough``) with one push down on
   the right wrist, the follower (the profile's push, 100 N on TALOS), in the same ``sym``
   segment: with no pin joining the hands the pushed follower yields alone, its error
   passes the leader's by the switch margin, so the right hand becomes the leader, its
   pause stops both hands and they resume; its files go into the subfolder
   ``leader-switch/``. A held pin makes this impossible: a push on the follower moves the
   leader with it, so the follower cannot deviate from the leader by the margin without
   the grasp slipping (the report says so with the held-pin run's numbers);
5. writes ``report.md`` with the numbers, the event logs and the plots of both runs into
   DIR (default ``bimanual-demo``), plus a rendered animation of the robot in each run
   where offscreen OpenGL works (EGL or OSMesa; otherwise the report says why and keeps
   the plots), a Rerun recording ``replay.rrd`` of the held-pin run where the ``replay``
   extra is installed (open it with ``rerun``), and prints where it is.

Exit code 0 when everything validated, verified and both runs completed, 1 otherwise (a
demo task infeasible on the robot included, unless ``--no-feasibility``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from sim.perturbation import Perturbation
from spatial_graph.vocabulary import Grounding, Hand

if TYPE_CHECKING:
    import numpy as np

    from bimanual.validation import Validation
    from petrinet_bim.eventlog import Event
    from petrinet_bim.soundness import SoundnessReport
    from sim.objects import ObjectTrace
    from sim.robot import SimRobot
    from sim.runner import SimResult
    from spatial_graph.model import Task

__all__ = [
    "DEMO_PUSH",
    "DEMO_SWITCH_FOLDER",
    "DEMO_SWITCH_PUSH",
    "DEMO_SWITCH_TASK",
    "DEMO_TASK",
    "DemoResult",
    "demo",
    "demo_push",
    "demo_switch_push",
]

DEMO_TASK = "roll-dough-objects"
#: The demo's push: 100 N up (+z) on the left wrist, the leading hand, for t in [8, 9.5) s,
#: in the rolling (``sym``) segment, while both hands hold the pin. The pin makes the pair
#: one body: on TALOS both hands yield about 20 mm (left 20.1, right 19.9 mm), half the
#: 40 mm the same push moves one free hand, under the 30 mm pause threshold, so no hand
#: pauses, no leader switch fires (the errors differ by at most 1 mm) and the pin's
#: internal force peaks at 9.7 N (squeeze 2 N, max_force 40 N); G1 at 50 N and PR2 at
#: 40 N behave the same. A pause there takes about 150 N on TALOS, and which hand's error
#: crosses first is then noise, so the demo shows the pause in its second run instead.
DEMO_PUSH = Perturbation(Hand.LEFT, 8.0, 9.5, (0.0, 0.0, 100.0))


#: The task of the demo's second run, the leader switch: the same motion as
#: :data:`DEMO_TASK` without the table, the bowl and the rolling pin.
DEMO_SWITCH_TASK = "roll-dough"
#: The second run's push: 100 N down (-z) on the right wrist, the follower, for t in
#: [8, 9.5) s, in the ``sym`` segment (the paper's Sec. V-B direction). With no pin between
#: the hands the pushed follower's error passes the leader's by the switch margin: on TALOS
#: ``switch_to_R`` fires at 8.077 s, ``pause_R`` pauses both hands at 8.129 s and they
#: resume at 9.630 s (G1 at 50 N and PR2 at 40 N give the same sequence).
DEMO_SWITCH_PUSH = Perturbation(Hand.RIGHT, 8.0, 9.5, (0.0, 0.0, -100.0))
#: The subfolder of the demo folder the second run writes into.
DEMO_SWITCH_FOLDER = "leader-switch"


def _scaled(p: Perturbation, push_n: float) -> Perturbation:
    scale = float(push_n) / math.sqrt(sum(f * f for f in p.force))
    return Perturbation(p.hand, p.t0, p.t1, tuple(scale * f for f in p.force))


def demo_push(push_n: float) -> Perturbation:
    """:data:`DEMO_PUSH` with the robot's push magnitude [N] (same hand, window and
    direction)."""
    return _scaled(DEMO_PUSH, push_n)


def demo_switch_push(push_n: float) -> Perturbation:
    """:data:`DEMO_SWITCH_PUSH` with the robot's push magnitude [N] (same hand, window and
    direction)."""
    return _scaled(DEMO_SWITCH_PUSH, push_n)


def _table(header: Sequence[str], rows: Sequence[Sequence[str]], empty: str) -> list[str]:
    """A Markdown table, or the sentence ``empty`` when it would have no rows (a header over
    nothing is never printed)."""
    if not rows:
        return [empty]
    return [
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
        *("| " + " | ".join(row) + " |" for row in rows),
    ]


def _validation_section(results: list[Validation]) -> list[str]:
    rows = []
    for r in results:
        n = len(r.task.segments) if r.task is not None else 0
        verdict = "valid" if r.valid else "; ".join(p.describe() for p in r.problems)
        rows.append([f"`{Path(str(r.file)).stem}`", str(n), verdict])
    return [
        "## 1. Validation of the bundled tasks",
        "",
        *_table(("task", "segments", "verdict"), rows, "No bundled task was found."),
        "",
        "Spatial graph of the rolling-dough task (paper Fig. 6):",
        "",
        "![spatial graph](spatial_graph.png)",
        "",
    ]


def _net_section(report: SoundnessReport) -> list[str]:
    states = (
        "not enumerated"
        if report.states is None
        else f"{report.states} states, {report.edges} edges"
    )
    rows = [[c.name, str(c.holds)] for c in report.checks]
    legend = (
        "The task net, read left to right: one band per segment; the left hand's places in "
        "the upper lane, the right hand's in the lower one, joint transitions and the leader "
        "places between them; the tokens are the initial marking."
    )
    return [
        "## 2. Verification of the composed Petri net",
        "",
        f"Method: {report.method}; {states}; {report.seconds * 1e3:.1f} ms.",
        "",
        *_table(("check", "holds"), rows, "The verifier reported no checks."),
        "",
        legend,
        "",
        "![task net](petri_net.png)",
        "",
    ]


def _fmt_time(t: float | None) -> str:
    return "never" if t is None else f"{t:.3f} s"


_AXES = ("x", "y", "z")


def _describe_push(p: Perturbation) -> str:
    """``"100 N up (+z) on the left wrist"``: magnitude, direction (world axes), hand."""
    f = p.force
    size = math.sqrt(sum(c * c for c in f))
    nonzero = [i for i, c in enumerate(f) if c != 0.0]
    if len(nonzero) == 1:
        i = nonzero[0]
        sign = "+" if f[i] > 0 else "-"
        word = {"+z": "up ", "-z": "down "}.get(f"{sign}{_AXES[i]}", "")
        direction = f"{word}({sign}{_AXES[i]})"
    else:
        direction = "along (" + ", ".join(f"{c:g}" for c in f) + ") N"
    return f"{size:g} N {direction} on the {p.hand.value} wrist"


_LETTER = {"L": "left", "R": "right"}


def _leader_name(code: int) -> str | None:
    return {0: "left", 1: "right"}.get(int(code))


def _row(result: SimResult, t: float) -> int:
    """The trace row at time ``t`` [s] (the first at or after it, clipped to the run)."""
    import numpy as np

    return min(int(np.searchsorted(result.t, t - 1e-9)), len(result.t) - 1)


def _pause_line(result: SimResult, e: Event, pause: float, paused: int) -> str:
    """The report's line about the pause transition ``e``: whose error passed ``pause``
    [m] and which hands it stopped (the trace's modes right after it)."""
    who = _LETTER.get(e.kind[-1], "?")
    i = _row(result, e.t)
    stopped = [h for h in (0, 1) if result.mode[i, h] == paused]
    names = " and ".join(_LETTER["LR"[h]] for h in stopped) or "no"
    what = "both hands" if len(stopped) == 2 else f"the {names} hand"
    e_who, e_other = (e.e_left, e.e_right) if who == "left" else (e.e_right, e.e_left)
    line = (
        f"- t = {e.t:.3f} s: the {who} hand's error reached {1e3 * e_who:.1f} mm, above the "
        f"pause threshold of {1e3 * pause:.0f} mm, and `{e.transition}` paused {what}"
    )
    if len(stopped) == 2:
        other = "right" if who == "left" else "left"
        line += f": the {other} hand stopped with it although its own error was "
        line += f"{1e3 * e_other:.1f} mm"
    return line + "."


def _held_in_both(
    result: SimResult, left: str | None, right: str | None, window: np.ndarray
) -> ObjectTrace | None:
    """The trace of the object both hands hold (``left`` and ``right``, the segment's
    ``hold``) where it is in both grasps during ``window`` (a row mask), else ``None``."""
    if left is None or left != right:
        return None
    return next(
        (o for o in result.objects if o.obj.name == left and (o.two_handed & window).any()),
        None,
    )


def _mechanism_lines(result: SimResult, task: Task, p: Perturbation) -> list[str]:
    """What the reader sees, from the run's own events and trace: which hand was pushed in
    which segment, which pause stopped which hands and when, the resume, each leader switch
    and who leads afterwards (or why no switch fired, or why nothing paused)."""
    import numpy as np

    from petrinet_bim.modes import Mode
    from sim.runner import MODE_CODES

    paused = MODE_CODES[Mode.PAUSED]
    i0 = _row(result, p.t0)
    hand = 0 if p.hand is Hand.LEFT else 1
    k = int(result.segment[i0, hand])
    seg = task.segments[k]
    th = seg.thresholds
    grounding = f", {seg.grounding.value} grounding" if seg.grounding is not None else ""
    lead0 = _leader_name(result.leader[i0])
    leads = f"; the {lead0} hand leads when it starts" if lead0 else ""
    lines = [
        f"What the run shows: the push acts on the {p.hand.value} wrist for t in "
        f"[{p.t0:g}, {p.t1:g}) s, in segment {k + 1} `{seg.name}` "
        f"(`{seg.category.value}`{grounding}){leads}.",
        "",
    ]
    window = (result.t >= p.t0) & (result.t < p.t1)
    in_seg = (result.segment[:, 0] == k) & (result.segment[:, 1] == k)
    logged = [e for e in result.events.events if e.segment == k]
    pauses = [e for e in logged if e.kind.startswith("pause")]
    held = _held_in_both(result, seg.hold.left, seg.hold.right, window)
    if not pauses:
        peak = 1e3 * float(result.e_sched[window].max()) if window.any() else 0.0
        lines.append(
            f"- No hand paused: the largest error the scheduler read during the push, "
            f"{peak:.1f} mm, stayed under the pause threshold of {1e3 * th.pause:.0f} mm."
        )
        if held is not None and window.any():
            e_l, e_r = (1e3 * float(v) for v in result.e_abs[window].max(axis=0))
            lines.append(
                f"- The held {held.obj.name} makes the pair one body: the follower tracks "
                "the leader's target through the grasp's relative pose and the force law "
                "keeps the object's squeeze, so the push moved both hands together (left up "
                f"to {e_l:.1f} mm, right up to {e_r:.1f} mm off their paths), the pair sharing "
                "it rather than the pushed hand taking it alone, and the motion went on."
            )
    for e in logged:  # in the order they fired
        if e.kind.startswith("pause"):
            lines.append(_pause_line(result, e, th.pause, paused))
        elif e.kind.startswith("resume"):
            lines.append(
                f"- t = {e.t:.3f} s: both errors were below the resume threshold of "
                f"{1e3 * th.resume:.0f} mm (left {1e3 * e.e_left:.2f} mm, right "
                f"{1e3 * e.e_right:.2f} mm) and `{e.transition}` resumed the motion."
            )
        elif e.kind.startswith("switch"):
            new = _LETTER.get(e.kind[-1], "?")
            old = "right" if new == "left" else "left"
            e_new, e_old = (e.e_left, e.e_right) if new == "left" else (e.e_right, e.e_left)
            lines.append(
                f"- t = {e.t:.3f} s: `{e.transition}`: the {new} hand's error "
                f"({1e3 * e_new:.1f} mm) exceeded the {old} hand's ({1e3 * e_old:.1f} mm) by "
                f"more than the margin of {1e3 * th.margin:.0f} mm, so the {new} hand leads "
                f"from then on."
            )
    both = in_seg & (result.mode[:, 0] == paused) & (result.mode[:, 1] == paused)
    if both.any():
        rows = np.flatnonzero(both)
        held = len(rows) * float(np.median(np.diff(result.t)))
        lines.append(
            f"- Both hands were paused between t = {result.t[rows[0]]:.3f} s and "
            f"{result.t[rows[-1]]:.3f} s ({held:.2f} s in all)."
        )
    switches = [e for e in logged if e.kind.startswith("switch")]
    if in_seg.any():
        lead_end = _leader_name(result.leader[np.flatnonzero(in_seg)[-1]])
        if switches and lead_end:
            lines.append(f"- At the end of the segment the {lead_end} hand leads.")
    if not switches and seg.grounding is Grounding.LEADER_SWITCH:
        lead = lead0 or "left"
        follower = 1 if lead == "left" else 0
        fmax = (
            1e3 * float(result.e_sched[window & in_seg, follower].max())
            if (window & in_seg).any()
            else 0.0
        )
        gap = (
            1e3
            * float(
                (
                    result.e_sched[window & in_seg, follower]
                    - result.e_sched[window & in_seg, 1 - follower]
                ).max()
            )
            if (window & in_seg).any()
            else 0.0
        )
        pushed = ", the pushed hand," if lead == p.hand.value else ""
        follows = (
            f"following the leader's target through the grasp's relative pose (the held "
            f"{held.obj.name} joins the hands)"
            if held is not None
            else "following the leader's measured pose"
        )
        lines.append(
            f"- No leader switch fired: a switch needs the follower's error to exceed the "
            f"leader's by the margin of {1e3 * th.margin:.0f} mm. The {lead} hand{pushed} "
            f"led; the {_LETTER['LR'[follower]]} hand, {follows}, had an error of at most "
            f"{fmax:.1f} mm during the push, at most {max(gap, 0.0):.1f} mm more than the "
            "leader's."
        )
    return [*lines, ""]


def _simulation_section(
    result: SimResult,
    task: Task,
    p: Perturbation,
    heading: str | None = None,
    prefix: str = "",
    intro: Sequence[str] = (),
    after_events: Sequence[str] = (),
) -> list[str]:
    """The report's section on the run ``result`` of ``task`` under the push ``p``, headed
    ``heading`` (default ``## 3. Simulation on ROBOT``) and the lines ``intro``, with the
    lines ``after_events`` after the explanation of the events, its plots linked under
    ``prefix`` (a folder of the report's, ending in ``/``, or empty)."""
    s = result.summary()
    hands = s["hands"]
    rel = s["relative"]
    outcome = "" if result.completed else f" Outcome: **{result.outcome}**: {result.cause}."
    k = int(result.segment[_row(result, p.t0), 0 if p.hand is Hand.LEFT else 1])
    errors = [
        ["e_a,L", f"{hands['left']['mean_error_mm']:.2f}", f"{hands['left']['max_error_mm']:.2f}"],
        [
            "e_a,R",
            f"{hands['right']['mean_error_mm']:.2f}",
            f"{hands['right']['max_error_mm']:.2f}",
        ],
        ["e_rel (whole run)", f"{rel['mean_error_mm']:.2f}", f"{rel['max_error_mm']:.2f}"],
    ]
    coupled = result.coupled_mask
    if coupled.any():
        e = 1e3 * result.e_rel[coupled]
        errors.append(["e_rel (sym segment)", f"{e.mean():.2f}", f"{e.max():.2f}"])
    events = [
        [f"{e.t:.3f}", f"`{e.transition}`", f"{1e3 * e.e_left:.1f}", f"{1e3 * e.e_right:.1f}"]
        for e in result.events.events
        if e.kind.startswith(("pause", "resume", "switch"))
    ]
    no_events = (
        "No pause, resume or leader-switch transition fired in this run: no hand's error "
        "passed its pause threshold."
    )
    return [
        heading or f"## 3. Simulation on {result.robot}",
        "",
        *intro,
        f"Push: {_describe_push(p)} for t in [{p.t0:g}, {p.t1:g}) s, during the "
        f"`{result.segment_categories[k]}` segment `{result.segment_names[k]}`.",
        "",
        f"Completed: {result.completed} at t = {_fmt_time(result.completion_time_s)}{outcome} "
        f"(nominal duration {task.duration:.2f} s); simulated "
        f"{s['simulated_seconds']:.2f} s in {s['wall_seconds']:.1f} s wall; MuJoCo warnings: "
        f"{result.warnings}.",
        "",
        *_table(("error [mm]", "mean", "max"), errors, "No errors were recorded."),
        "",
        "Event log (pause, resume and leader-switch transitions; every transition is in "
        "`events.csv`):",
        "",
        *_table(("t [s]", "transition", "e_L [mm]", "e_R [mm]"), events, no_events),
        "",
        *_mechanism_lines(result, task, p),
        *after_events,
        *_specs_lines(result),
        "Actual vs desired positions (Fig. 8 style; red: push, grey: paused):",
        "",
        f"![positions]({prefix}positions.png)",
        "",
        "Actual vs computed targets (Fig. 10 style):",
        "",
        f"![computed]({prefix}computed.png)",
        "",
        "Errors against the pause and resume thresholds (dashed; red: push):",
        "",
        f"![errors]({prefix}errors.png)",
        "",
        *_objects_lines(result, p, prefix),
    ]


def _specs_lines(result: SimResult) -> list[str]:
    """The specifications checked on the run: each with its robustness and first
    violation (the category specs generated from the segments, and any others)."""
    from sim.specs import robustness_text

    rows = []
    for v in result.specs:
        rho = v.robustness
        rows.append(
            [
                v.spec.name,
                f"`{v.spec.formula}`",
                robustness_text(rho, 4),
                "holds" if v.satisfied else f"**violated** at t = {v.first_violation_s} s",
            ]
        )
    broken = sum(not v.satisfied for v in result.specs)
    verdict = (
        "every one holds"
        if not broken
        else f"**{broken} violated** (the run would exit 1 even though it completed)"
    )
    return [
        f"Specifications checked on the run ({len(result.specs)}; {verdict}). Robustness is "
        "by how much a spec holds (>= 0) or fails, in the unit of its signal:",
        "",
        *_table(("spec", "formula", "robustness", "verdict"), rows, "No spec was checked."),
        "",
    ]


def _objects_lines(result: SimResult, p: Perturbation, prefix: str = "") -> list[str]:
    """The held objects: internal force, slips, drops, and the internal-force plot."""
    if not result.objects:
        return []
    rows = []
    for o in result.objects:
        s = o.summary()
        rows.append(
            [
                o.obj.name,
                f"{o.obj.max_force:g}",
                f"{s['internal_force_max_N']:.1f}",
                f"{s['internal_force_mean_N']:.1f}",
                str(o.slipped),
                str(o.dropped),
            ]
        )
    header = ("object", "max_force [N]", "internal force max [N]", "mean [N]", "slipped", "dropped")
    lines = [
        "Held objects (internal force: the part of the two grasps' forces that cancels "
        "between the hands, squeezing, stretching or shearing the object):",
        "",
        *_table(header, rows, "No object was held."),
    ]
    pin = next((o for o in result.objects if o.two_handed.any()), None)
    if pin is not None:
        window = (result.t >= p.t0) & (result.t < p.t1)
        f_int = pin.column("f_int")[window]
        peak = float(f_int.max()) if window.any() else 0.0
        mean = float(f_int.mean()) if window.any() else 0.0
        survived = "survived" if not (pin.slipped or pin.dropped) else "did not survive"
        lines += [
            "",
            f"The {pin.obj.name} {survived} the push (internal force during the push: peak "
            f"{peak:.1f} N, mean {mean:.1f} N, against its max_force of "
            f"{pin.obj.max_force:g} N; its squeeze, the internal force the hands keep on it, "
            f"is {pin.obj.squeeze:g} N).",
        ]
    for e in result.object_events:
        if e.kind in ("object-slipped", "object-dropped"):
            hand = f" ({e.hand} hand)" if e.hand else ""
            lines.append(f"- t = {e.t:.3f} s: {e.kind}{hand}, {e.object}")
    return [*lines, "", f"![internal force]({prefix}internal-force.png)", ""]


def _robot_frames(
    result: SimResult,
    out: Path,
    task: Task,
    p: Perturbation,
    robot: SimRobot | None = None,
    heading: str = "## 4. The robot",
    prefix: str = "",
) -> list[str]:
    """Render the run into the folder ``out`` (``robot.gif``, and ``robot.png`` in the
    middle of the push ``p``) where offscreen OpenGL works; the report's lines about it
    either way, headed ``heading``, the pictures linked under ``prefix``."""
    from sim.render import RenderUnavailable, render_frames, write_frame_png, write_gif
    from sim.runner import FRAME_EVERY_STEPS

    every = 3
    try:
        frames = render_frames(result, task, robot=robot, every=every)
    except RenderUnavailable as exc:
        return [heading, "", f"Not rendered here: no offscreen OpenGL ({exc}).", ""]
    write_gif(frames, out / "robot.gif", fps=1000.0 / (FRAME_EVERY_STEPS * every))
    t_mid = 0.5 * (p.t0 + p.t1)
    times = result.frame_t[::every]
    write_frame_png(frames[int(abs(times - t_mid).argmin())], out / "robot.png")
    return [
        heading,
        "",
        f"The robot at t = {t_mid:g} s, in the middle of the push: the push drawn as a red "
        "arrow, each hand's target as a small sphere (left blue, right magenta) on its "
        "demonstrated path, the caption giving time, segment, category and each hand's mode "
        f"([the whole run]({prefix}robot.gif)):",
        "",
        f"![robot]({prefix}robot.png)",
        "",
    ]


def _replay(
    result: SimResult, out: Path, task: Task, robot: SimRobot, say: Callable[[str], None]
) -> list[str]:
    """Write ``replay.rrd`` where the replay extra is installed; the report's lines about
    it either way."""
    from sim.replay import replay_unavailable, write_recording

    reason = replay_unavailable()
    if reason is not None:
        return ["## 5. Replay", "", f"No replay written: {reason}.", ""]
    path = write_recording(result, out / "replay.rrd", task, robot=robot)
    say(f"    replay written to {path}; open it with: rerun {path}")
    return [
        "## 5. Replay",
        "",
        "[`replay.rrd`](replay.rrd) is a Rerun recording of the run: the robot's links, the "
        "TCP paths (desired, computed, measured), the push, each hand's mode and phase, the "
        "fired transitions and markings, and the errors, on one timeline. Open it with "
        "`rerun replay.rrd` (the viewer comes with `pip install rerun-sdk`) and scrub the "
        "run.",
        "",
    ]


def _coupling_lines(
    held: SimResult, p: Perturbation, margin: float, free: SimResult, q: Perturbation
) -> list[str]:
    """Why the leader switch is shown without the pin, from the held-pin run ``held`` under
    its push ``p`` (the pushed hand leads there) and the pin-free run ``free`` under its
    push ``q`` (how far the push moves one hand alone)."""
    window = (held.t >= p.t0) & (held.t < p.t1)
    pin = next((o for o in held.objects if o.two_handed.any()), None)
    if not window.any() or pin is None:
        return []
    pushed = 0 if p.hand is Hand.LEFT else 1
    other = 1 - pushed
    e_pushed = 1e3 * float(held.e_abs[window, pushed].max())
    e_carried = 1e3 * float(held.e_abs[window, other].max())
    gap = 1e3 * float((held.e_sched[window, other] - held.e_sched[window, pushed]).max())
    f_int = float(pin.column("f_int")[window].max())
    a, b = _LETTER["LR"[pushed]], _LETTER["LR"[other]]
    kept = "held" if not (pin.slipped or pin.dropped) else "did not hold"
    side = "under" if gap < 1e3 * margin else "not under"
    free_window = (free.t >= q.t0) & (free.t < q.t1)
    alone = ""
    if free_window.any():
        h = 0 if q.hand is Hand.LEFT else 1
        e_alone = 1e3 * float(free.e_abs[free_window, h].max())
        alone = (
            f" Without the pin the push moves the pushed hand alone: below, the {q.hand.value} "
            f"hand goes up to {e_alone:.1f} mm off its path."
        )
    return [
        "Why this run has no pin: the held pin makes the two hands one body. In the held-pin "
        f"run above, the push moved the {a} hand up to {e_pushed:.1f} mm off its path and the "
        f"{pin.obj.name} moved the {b} hand with it, {e_carried:.1f} mm off its own path, so "
        f"the {b} hand's error exceeded the {a} hand's by at most {max(gap, 0.0):.1f} mm, "
        f"{side} the switch margin of {1e3 * margin:.0f} mm, while the pin's internal force "
        f"peaked at {f_int:.1f} N during the push, against its max_force of "
        f"{pin.obj.max_force:g} N (the grasp {kept}).{alone} The coupling works both ways: a "
        "push on the follower moves the leader with it through the pin, so the follower "
        "cannot deviate from the leader by the margin without the grasp slipping first. The "
        f"switch is therefore shown on `{DEMO_SWITCH_TASK}`, the same motion with no "
        "objects, where only the scheduler couples the hands.",
        "",
    ]


def _leader_lines(result: SimResult, task: Task, p: Perturbation) -> list[str]:
    """Who leads after the second run's switch and why, or, when no switch fired, that
    none did, with the numbers."""
    k = int(result.segment[_row(result, p.t0), 0 if p.hand is Hand.LEFT else 1])
    th = task.segments[k].thresholds
    logged = [e for e in result.events.events if e.segment == k]
    switches = [e for e in logged if e.kind.startswith("switch")]
    pushed = p.hand.value
    if switches:
        e = switches[0]
        new = _LETTER.get(e.kind[-1], "?")
        old = "right" if new == "left" else "left"
        e_new, e_old = (e.e_left, e.e_right) if new == "left" else (e.e_right, e.e_left)
        why = (
            f"the pushed {pushed} hand, the follower when the push began, "
            if new == pushed
            else f"the {new} hand "
        )
        line = (
            f"Who leads: after `{e.transition}` at t = {e.t:.3f} s the {new} hand leads, "
            f"because {why}had an error of {1e3 * e_new:.1f} mm, larger than the leader's "
            f"{1e3 * e_old:.1f} mm by more than the margin of {1e3 * th.margin:.0f} mm; "
            f"the {old} hand follows the {new} hand's measured pose from then on"
        )
        later = [x for x in logged if x.t > e.t and x.kind.startswith("pause")]
        if later:
            x = later[0]
            e_old_then = x.e_left if old == "left" else x.e_right
            line += (
                f" (measured against the new leader, its error was {1e3 * e_old_then:.1f} mm "
                f"when `{x.transition}` paused both hands)"
            )
        return [line + ".", ""]
    lead = _leader_name(result.leader[_row(result, p.t0)]) or "left"
    leader = 0 if lead == "left" else 1
    window = (result.t >= p.t0) & (result.t < p.t1)
    gap = (
        1e3 * float((result.e_sched[window, 1 - leader] - result.e_sched[window, leader]).max())
        if window.any()
        else 0.0
    )
    e_f = 1e3 * float(result.e_sched[window, 1 - leader].max()) if window.any() else 0.0
    return [
        f"No leader switch fired on {result.robot} in this run: the {lead} hand led "
        f"throughout; the pushed {pushed} hand's error peaked at {e_f:.1f} mm during the "
        f"push and exceeded the leader's by at most {gap:.1f} mm, not by the margin of "
        f"{1e3 * th.margin:.0f} mm a switch needs.",
        "",
    ]


def _switch_section(
    held: SimResult,
    held_push: Perturbation,
    result: SimResult,
    task: Task,
    p: Perturbation,
    out: Path,
    robot: SimRobot | None = None,
) -> list[str]:
    """The report's section on the second run (``result`` of ``task`` under the push on
    the follower ``p``, its files in ``out``), with why it runs without the pin, from the
    held-pin run ``held`` under ``held_push``."""
    prefix = f"{DEMO_SWITCH_FOLDER}/"
    i0 = _row(result, p.t0)
    k = int(result.segment[i0, 0 if p.hand is Hand.LEFT else 1])
    margin = task.segments[k].thresholds.margin
    lead0 = _leader_name(result.leader[i0])
    role = (
        f"the follower (the {lead0} hand leads when the push starts)"
        if lead0 and lead0 != p.hand.value
        else "the leader"
        if lead0
        else "one hand"
    )
    intro = [
        f"The second run, in [`{DEMO_SWITCH_FOLDER}/`]({prefix}summary.json): "
        f"`{DEMO_SWITCH_TASK}` on {result.robot}, the same motion without the table, bowl "
        f"and pin, with a push on the {p.hand.value} hand, {role}, to show a leader switch "
        "alongside the pause of both hands.",
        "",
        *_coupling_lines(held, held_push, margin, result, p),
    ]
    lines = _simulation_section(
        result,
        task,
        p,
        heading=f"## 6. A leader switch on {result.robot}: a push on the follower, no pin",
        prefix=prefix,
        intro=intro,
        after_events=_leader_lines(result, task, p),
    )
    return [
        *lines,
        *_robot_frames(
            result, out, task, p, robot, heading="### The robot in the second run", prefix=prefix
        ),
    ]


def _run_line(result: SimResult) -> str:
    """The line printed after a run: completion, each hand's largest error, and the pause,
    resume and leader-switch transitions with their times."""
    s = result.summary()
    hands = s["hands"]
    fired = ", ".join(
        f"{e.kind} {e.t:.3f} s"
        for e in result.events.events
        if e.kind.startswith(("pause", "resume", "switch"))
    )
    return (
        f"    completed: {result.completed} at t = {_fmt_time(result.completion_time_s)}; "
        f"e_a,L max {hands['left']['max_error_mm']:.1f} mm, "
        f"e_a,R max {hands['right']['max_error_mm']:.1f} mm; "
        f"{fired or 'no pause, resume or switch'}"
    )


@dataclass(frozen=True)
class DemoResult:
    """What the demo did: the ``report`` path, whether everything validated, verified and
    both runs completed with every spec holding (``ok``), the validations of the bundled
    tasks, the net report, the held-pin run (``run``) and the leader-switch run
    (``switch_run``)."""

    report: Path
    ok: bool
    validations: tuple[Validation, ...]
    net: SoundnessReport
    run: SimResult
    switch_run: SimResult


def demo(
    out: str | Path = "bimanual-demo",
    *,
    robot: str | Path | None = None,
    feasibility: bool = True,
    say: Callable[[str], None] = lambda _: None,
    progress: Callable[[float], None] | None = None,
) -> DemoResult:
    """Run the demo into the folder ``out`` (module docs) on ``robot`` (default: the
    default robot); ``say`` receives one line per step, ``progress`` the simulated time.
    Raises :class:`~bimanual.validation.TaskInfeasible` (or
    :class:`~spatial_graph.errors.TaskInvalid`) when the demo task cannot run there,
    unless ``feasibility=False``."""
    from bimanual.outputs import run_robot, write_outputs
    from bimanual.profiles import choose_robot
    from bimanual.simulation import prepare, simulate
    from bimanual.validation import validate
    from petrinet_bim.compose import task_net
    from petrinet_bim.draw import draw_net
    from petrinet_bim.soundness import check_soundness
    from spatial_graph.bundled import bundled_task_names, bundled_task_path
    from spatial_graph.draw import draw_spatial_graph
    from spatial_graph.files import output_folder, write_text

    folder = output_folder(out)
    profile = choose_robot(robot)
    say(f"1/4 validating the bundled tasks, feasibility on {profile.name}")
    results = [validate(bundled_task_path(name), profile) for name in bundled_task_names()]
    for r in results:
        verdict = "valid" if r.valid else "not feasible" if r.sound else "INVALID"
        say(f"    {Path(str(r.file)).stem:<24} {verdict}")
    checked = next(r for r in results if Path(str(r.file)).stem == DEMO_TASK)
    checked = prepare(checked, profile, feasibility=feasibility)
    task = checked.task
    assert task is not None  # prepare raises for an invalid task
    draw_spatial_graph(task, folder / "spatial_graph.png")

    say(f"2/4 verifying the Petri net of {DEMO_TASK}")
    net = task_net(task)
    report = check_soundness(net)
    for c in report.checks:
        say(f"    {c.name:<22} {c.holds}")
    draw_net(net, folder / "petri_net.png", segment_names=[g.name for g in task.segments])

    push = demo_push(profile.experiments.push_N)
    say(f"3/4 simulating {DEMO_TASK} on {profile.name} with {_describe_push(push)}")
    result = simulate(checked, [push], seed=0, feasibility=False, progress=progress)
    write_outputs(result, folder)
    sim_robot = run_robot(task, profile)
    robot_lines = [
        *_robot_frames(result, folder, task, push, sim_robot),
        *_replay(result, folder, task, sim_robot, say),
    ]
    say(_run_line(result))

    switch_push = demo_switch_push(profile.experiments.push_N)
    say(
        f"4/4 simulating {DEMO_SWITCH_TASK} (no pin) on {profile.name} with "
        f"{_describe_push(switch_push)} (the follower)"
    )
    checked_switch = next(r for r in results if Path(str(r.file)).stem == DEMO_SWITCH_TASK)
    checked_switch = prepare(checked_switch, profile, feasibility=feasibility)
    switch_task = checked_switch.task
    assert switch_task is not None  # prepare raises for an invalid task
    switch_run = simulate(
        checked_switch, [switch_push], seed=0, feasibility=False, progress=progress
    )
    sub = folder / DEMO_SWITCH_FOLDER
    write_outputs(switch_run, sub)
    switch_lines = _switch_section(
        result, push, switch_run, switch_task, switch_push, sub, run_robot(switch_task, profile)
    )
    say(_run_line(switch_run))
    lines = [
        f"# bimanual demo: {DEMO_TASK}",
        "",
        "The rolling-dough sequence of the paper (Sec. III-C): `uni_l`, `uncoord_bi`, `sym`, "
        "`uncoord_bi`, with a table, the bowl and the rolling pin, pushed on the leading hand "
        "while both hands hold the pin (sections 3 to 5); then the same motion without the "
        f"objects (`{DEMO_SWITCH_TASK}`), pushed on the following hand, for the leader "
        "switch (section 6). Regenerate with `bimanual demo`.",
        "",
        *_validation_section(results),
        *_net_section(report),
        *_simulation_section(result, task, push),
        *robot_lines,
        *switch_lines,
    ]
    path = write_text(folder / "report.md", "\n".join(lines))
    logic_ok = all(r.sound for r in results)
    feasible = (checked.valid and checked_switch.valid) or not feasibility
    runs_ok = all(r.completed and r.specs_satisfied for r in (result, switch_run))
    ok = logic_ok and report.sound and runs_ok and feasible
    return DemoResult(path, ok, tuple(results), report, result, switch_run)
