"""The files of a run: summary, trace, event log and plots, a video and a Rerun recording.

A run's files are one **set**: :func:`write_outputs` writes every one of them into a fresh
hidden folder next to the output folder and moves that folder into place by renames, so a
reader of the folder sees the earlier run's complete set or the new run's, never a mix
(``summary.json`` of seed 1 beside the ``trace.csv`` of seed 0). Files in the folder that
are not run files (a video, notes of one's own) stay where they are. Where the folder
itself cannot be renamed (a mount point, a parent folder that is not writable) the files
are replaced in place with the set's ``summary.json`` removed first and written last: a
folder without ``summary.json`` then holds no complete run.

:func:`check_writable` is the check a command makes before a run, so that an output path
that cannot be written fails in a second, not after minutes of simulation.

Video and recording draw the robot the run used (a profile of one's own included) on the
task's scene where it has one.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from controller.profile import RobotProfile
    from sim.robot import SimRobot
    from sim.runner import SimResult
    from spatial_graph.model import Task

__all__ = [
    "RUN_FILES",
    "check_writable",
    "run_robot",
    "write_outputs",
    "write_replay",
    "write_video",
]

#: The names :func:`write_outputs` writes: the set of one run (the object files only for a
#: run with objects). An earlier run's file of these names is replaced or removed with it.
RUN_FILES: tuple[str, ...] = (
    "summary.json",
    "trace.csv",
    "events.csv",
    "events.json",
    "positions.png",
    "computed.png",
    "errors.png",
    "object-events.csv",
    "object-events.json",
    "internal-force.png",
    "objects.png",
)
_STAGE_SUFFIX = ".partial"
_EARLIER_SUFFIX = ".earlier"


def run_robot(task: Task, profile: RobotProfile) -> SimRobot:
    """The compiled robot a run of ``task`` on ``profile`` used: its scene model where the
    task has a table or objects, else the plain robot."""
    from sim.robot import load_robot
    from sim.scene import has_scene, load_scene

    return load_scene(task, profile).robot if has_scene(task) else load_robot(profile)


def check_writable(path: str | Path, what: str, *, folder: bool = False) -> None:
    """Raise an ``OSError`` naming ``what`` and ``path`` unless a file (``folder=False``)
    or a run's folder (``folder=True``) can be written at ``path`` now: its folder exists
    and takes a new file (tried with a temporary file, so permissions, read-only file
    systems and ACLs all count), and ``path`` is not a folder where a file is asked (or a
    file where a folder is). Called before a run; writes nothing that stays."""
    target = Path(path)
    if folder:
        if target.exists() and not target.is_dir():
            raise NotADirectoryError(f"{what} {target} exists and is not a directory")
        probe = target if target.is_dir() else target.absolute().parent
        while not probe.exists():  # a folder to be created: its first existing parent
            probe = probe.parent
    else:
        if target.is_dir():
            raise IsADirectoryError(f"{what} {target} is a directory; give a file name")
        probe = target.absolute().parent
        if not probe.is_dir():
            raise FileNotFoundError(f"{what} {target}: the folder {probe} does not exist")
    try:
        fd, tmp = tempfile.mkstemp(dir=probe, prefix=".bimanual-probe-")
    except OSError as exc:
        message = f"{what} {target}: cannot write in {probe}: {exc.strerror}"
        raise type(exc)(message) from None
    os.close(fd)
    os.unlink(tmp)


def write_outputs(result: SimResult, out: str | Path) -> list[Path]:
    """Write the summary, trace, event log and plots of ``result`` into the folder
    ``out`` (created if needed); a run with objects also gets its object events, its
    internal-force plot and ``objects.png`` (per object: internal force, ``max_force``,
    ``squeeze``, grasp spans, events, how it ended). Returns the paths written.

    The files are one set (module docs): an interruption at any point leaves ``out`` with
    the earlier run's set or this one's, never a mix."""
    from spatial_graph.files import output_folder

    out = Path(out)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(f"output path {out} exists and is not a directory")
    parent = out.absolute().parent
    parent.mkdir(parents=True, exist_ok=True)
    try:
        stage = Path(tempfile.mkdtemp(dir=parent, prefix=f".{out.name}.", suffix=_STAGE_SUFFIX))
    except OSError:  # the parent takes no new folder: replace in place, summary last
        return _write_in_place(result, output_folder(out))
    try:
        names = [p.name for p in _write_set(result, stage)]
        if not _swap_into_place(stage, out):
            shutil.rmtree(stage, ignore_errors=True)
            return _write_in_place(result, out)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    return [out / name for name in names]


def _write_set(result: SimResult, out: Path) -> list[Path]:
    """Every file of ``result``'s set in ``out``, ``summary.json`` last."""
    from bimanual.plots import computed_figure, errors_figure, positions_figure
    from spatial_graph.files import write_csv, write_figure, write_json, write_text

    events = result.events
    written = [
        write_csv(out / "trace.csv", result.csv_header(), result.csv_rows()),
        write_text(out / "events.csv", events.to_csv()),
        write_text(out / "events.json", events.to_json()),
        write_figure(out / "positions.png", positions_figure(result)),
        write_figure(out / "computed.png", computed_figure(result)),
        write_figure(out / "errors.png", errors_figure(result)),
        *(_object_outputs(result, out) if result.objects else []),
    ]
    return [write_json(out / "summary.json", result.summary()), *written]


def _swap_into_place(stage: Path, out: Path) -> bool:
    """Move the complete set in ``stage`` to ``out``: one rename where ``out`` is absent or
    empty; else ``out`` is renamed aside, ``stage`` renamed to ``out``, the files of
    ``out`` that are not run files moved back and the earlier set removed. ``False``
    (nothing moved) where ``out`` cannot be renamed."""
    if not out.exists() and not out.is_symlink():
        os.rename(stage, out)
        return True
    if not any(out.iterdir()):
        try:
            os.rename(stage, out)  # onto an empty folder: atomic on POSIX
            return True
        except OSError:
            pass
    if out.is_symlink():  # renaming the link would leave its target's files behind
        return False
    try:
        earlier = Path(
            tempfile.mkdtemp(dir=stage.parent, prefix=f".{out.name}.", suffix=_EARLIER_SUFFIX)
        )
    except OSError:
        return False
    try:
        os.rename(out, earlier / out.name)
    except OSError:  # a mount point, a folder in use elsewhere
        earlier.rmdir()
        return False
    os.rename(stage, out)
    for entry in (earlier / out.name).iterdir():
        if entry.name not in RUN_FILES:
            os.rename(entry, out / entry.name)
    shutil.rmtree(earlier, ignore_errors=True)
    return True


def _write_in_place(result: SimResult, out: Path) -> list[Path]:
    """The fallback of :func:`write_outputs`: the earlier set's ``summary.json`` removed
    first, its other files replaced (or removed where this run has none of that name),
    ``summary.json`` written last."""
    (out / "summary.json").unlink(missing_ok=True)
    stage = out / f".run{_STAGE_SUFFIX}"
    shutil.rmtree(stage, ignore_errors=True)
    stage.mkdir()
    try:
        summary, *rest = _write_set(result, stage)
        names = {p.name for p in rest}
        for name in RUN_FILES:
            if name != "summary.json" and name not in names:
                (out / name).unlink(missing_ok=True)
        for p in rest:
            os.replace(p, out / p.name)
        os.replace(summary, out / summary.name)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    return [out / "summary.json", *(out / p.name for p in rest)]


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
