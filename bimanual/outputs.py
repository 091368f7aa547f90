"""The files of a run: summary, trace, event log and plots, a video and a Rerun recording.

Every file is written atomically. Video and recording draw the robot the run used (a
profile of one's own included) on the task's scene where it has one.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from controller.profile import RobotProfile
    from sim.robot import SimRobot
    from sim.runner import SimResult
    from spatial_graph.model import Task

__all__ = ["run_robot", "write_outputs", "write_replay", "write_video"]


def run_robot(task: Task, profile: RobotProfile) -> SimRobot:
    """The compiled robot a run of ``task`` on ``profile`` used: its scene model where the
    task has a table or objects, else the plain robot."""
    from sim.robot import load_robot
    from sim.scene import has_scene, load_scene

    return load_scene(task, profile).robot if has_scene(task) else load_robot(profile)


def write_outputs(result: SimResult, out: str | Path) -> list[Path]:
    """Write the summary, trace, event log and plots of ``result`` into the folder
    ``out`` (created if needed); a run with objects also gets its object events, its
    internal-force plot and ``objects.png`` (per object: internal force, ``max_force``,
    ``squeeze``, grasp spans, events, how it ended). Returns the paths written."""
    from bimanual.plots import computed_figure, errors_figure, positions_figure
    from spatial_graph.files import (
        output_folder,
        write_csv,
        write_figure,
        write_json,
        write_text,
    )

    out = output_folder(out)

    events = result.events
    return [
        write_json(out / "summary.json", result.summary()),
        write_csv(out / "trace.csv", result.csv_header(), result.csv_rows()),
        write_text(out / "events.csv", events.to_csv()),
        write_text(out / "events.json", events.to_json()),
        write_figure(out / "positions.png", positions_figure(result)),
        write_figure(out / "computed.png", computed_figure(result)),
        write_figure(out / "errors.png", errors_figure(result)),
        *(_object_outputs(result, out) if result.objects else []),
    ]


def _object_outputs(result: SimResult, out: Path) -> list[Path]:
    from bimanual.plots import internal_force_figure, objects_figure
    from spatial_graph.files import write_figure, write_json, write_text

    lines = ["t,kind,object,hand,value"]
    for e in result.object_events:
        lines.append(f"{e.t:.4f},{e.kind},{e.object},{e.hand or ''},{e.value:.4f}")
    return [
        write_text(out / "object-events.csv", "\n".join(lines) + "\n"),
        write_json(out / "object-events.json", [e.to_json() for e in result.object_events]),
        write_figure(out / "internal-force.png", internal_force_figure(result)),
        write_figure(out / "objects.png", objects_figure(result)),
    ]


def write_video(
    result: SimResult,
    path: Path,
    task: Task,
    profile: RobotProfile,
    *,
    every: int = 2,
    size: tuple[int, int] | None = None,
) -> Path:
    """Render ``result`` to an animated GIF at ``path`` (every ``every``-th stored posture,
    frames of ``size`` pixels, captions naming ``task``'s segments). Raises
    :class:`sim.render.RenderUnavailable` where no offscreen renderer is available."""
    from sim.render import DEFAULT_SIZE, RenderSettings, render_frames, write_gif
    from sim.runner import FRAME_EVERY_STEPS

    settings = RenderSettings(size=size or DEFAULT_SIZE)
    frames = render_frames(
        result, task, robot=run_robot(task, profile), settings=settings, every=every
    )
    return write_gif(frames, path, fps=1000.0 / (FRAME_EVERY_STEPS * every))


def write_replay(result: SimResult, path: Path, task: Task, profile: RobotProfile) -> Path:
    """Write the Rerun recording of ``result`` to ``path``; raises
    :class:`sim.replay.ReplayUnavailable` where the ``rerun-sdk`` package (the ``replay``
    extra) is not installed."""
    from sim.replay import write_recording

    return write_recording(result, path, task, robot=run_robot(task, profile))
