"""Headless rendering of a simulated run: frames of TALOS with the pushes drawn as arrows.

MuJoCo's offscreen renderer needs an OpenGL backend without a display: EGL (set by
:mod:`sim.cli` as ``MUJOCO_GL=egl`` unless you chose one) or OSMesa. Where none works,
:func:`rendering_unavailable` says why and the commands fall back to plots only.

A run keeps its arm postures at 25 Hz (:attr:`sim.runner.SimResult.frame_q`), so frames
are rendered afterwards from the stored postures: the 1 kHz loop never waits for OpenGL.

Examples
--------
>>> reason = rendering_unavailable()
>>> reason is None or isinstance(reason, str)
True
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

from sim.perturbation import Impulse, Perturbation
from sim.robot import load_robot
from sim.runner import SimResult

__all__ = [
    "RenderUnavailable",
    "rendering_unavailable",
    "render_frames",
    "write_gif",
    "write_frame_png",
    "ARROW_M_PER_N",
]

#: Length of a push arrow per newton of force [m/N] (100 N: 0.2 m).
ARROW_M_PER_N = 0.002
_CAMERA = {"lookat": (0.2, 0.0, 0.1), "distance": 1.6, "azimuth": 150.0, "elevation": -20.0}


class RenderUnavailable(RuntimeError):
    """No offscreen OpenGL context could be made (the reason is the message)."""


@lru_cache(maxsize=1)
def rendering_unavailable() -> str | None:
    """``None`` when an offscreen renderer can be made here, else the reason."""
    try:
        renderer = mujoco.Renderer(load_robot().model, 32, 32)
    except Exception as exc:  # the backends raise assorted errors (ImportError, GLError...)
        return f"{type(exc).__name__}: {exc}"
    renderer.close()
    return None


def _camera() -> mujoco.MjvCamera:
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = _CAMERA["lookat"]
    cam.distance = _CAMERA["distance"]
    cam.azimuth = _CAMERA["azimuth"]
    cam.elevation = _CAMERA["elevation"]
    return cam


def _add_arrow(scene: mujoco.MjvScene, start: np.ndarray, force: Sequence[float]) -> None:
    """A red arrow ending at ``start`` and pointing along ``force`` (the push's direction)."""
    if scene.ngeom >= scene.maxgeom:
        return
    f = np.asarray(force, dtype=float)
    tail = start - ARROW_M_PER_N * f
    geom = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(
        geom,
        mujoco.mjtGeom.mjGEOM_ARROW,
        np.zeros(3),
        np.zeros(3),
        np.eye(3).ravel(),
        np.array([0.9, 0.1, 0.1, 1.0], dtype=np.float32),
    )
    mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_ARROW, 0.012, tail, start)
    scene.ngeom += 1


def _active(pushes: Sequence[Perturbation | Impulse], t: float) -> list[Perturbation | Impulse]:
    return [p for p in pushes if p.active(t)]


def render_frames(
    result: SimResult, width: int = 480, height: int = 360, every: int = 1
) -> list[np.ndarray]:
    """RGB frames (height, width, 3) of every ``every``-th stored posture of ``result``,
    with an arrow at each pushed wrist while its push acts. Raises
    :class:`RenderUnavailable` when no offscreen OpenGL context can be made."""
    reason = rendering_unavailable()
    if reason is not None:
        raise RenderUnavailable(reason)
    robot = load_robot(result.robot)
    data = robot.make_data()
    renderer = mujoco.Renderer(robot.model, height, width)
    cam = _camera()
    frames = []
    try:
        for t, q in zip(result.frame_t[::every], result.frame_q[::every], strict=True):
            data.qpos[robot.qpos_index] = q
            mujoco.mj_forward(robot.model, data)
            renderer.update_scene(data, camera=cam)
            for p in _active(result.perturbations, float(t)):
                wrist = data.xpos[robot.wrist_body_id(p.hand)].copy()
                _add_arrow(renderer.scene, wrist, p.force)
            frames.append(renderer.render().copy())
    finally:
        renderer.close()
    return frames


def write_gif(frames: Sequence[np.ndarray], path: Path, fps: float) -> Path:
    """An animated GIF of ``frames`` at ``fps``, written atomically."""
    from PIL import Image

    from petrinet_bim.pnml import write_atomic

    if not frames:
        raise ValueError("no frames to write")
    images = [Image.fromarray(f) for f in frames]
    buf = io.BytesIO()
    images[0].save(
        buf,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=int(round(1000 / fps)),
        loop=0,
    )
    write_atomic(path, buf.getvalue())
    return path


def write_frame_png(frame: np.ndarray, path: Path) -> Path:
    """One frame as a PNG, written atomically."""
    from PIL import Image

    from petrinet_bim.pnml import write_atomic

    buf = io.BytesIO()
    Image.fromarray(frame).save(buf, format="PNG")
    write_atomic(path, buf.getvalue())
    return path
