"""Headless rendering of a run, and the fall-back to plots where OpenGL is missing."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pytest

import sim.render as render
from petrinet_bim.validation import validate_task
from sim.commands import simulate as simulate_command
from sim.perturbation import Perturbation
from sim.runner import FRAME_EVERY_STEPS, simulate
from spatial_graph.bundled import bundled_task_path, load_bundled
from spatial_graph.vocabulary import Hand

PUSH = Perturbation(Hand.RIGHT, 0.5, 1.0, (0.0, 0.0, -100.0))


@pytest.fixture(scope="module")
def pushed_run():  # type: ignore[no-untyped-def]
    return simulate(validate_task(load_bundled("uni-r")), [PUSH], seed=0)


def test_postures_are_kept_at_25_hz(pushed_run) -> None:  # type: ignore[no-untyped-def]
    r = pushed_run
    assert r.frame_q.shape == (len(r.frame_t), 14)
    np.testing.assert_allclose(np.diff(r.frame_t), FRAME_EVERY_STEPS * 1e-3, atol=1e-9)
    assert len(r.frame_t) == -(-len(r.t) // FRAME_EVERY_STEPS)


@pytest.mark.skipif(render.rendering_unavailable() is not None, reason="no offscreen OpenGL")
def test_frames_show_the_robot_and_the_push_arrow(pushed_run, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    frames = render.render_frames(pushed_run, width=160, height=120)
    assert len(frames) == len(pushed_run.frame_t)
    assert frames[0].shape == (120, 160, 3) and frames[0].mean() > 1.0  # not a black image

    def red(frame: np.ndarray) -> int:
        f = frame.astype(int)
        r, g, b = f[..., 0], f[..., 1], f[..., 2]
        return int(((r > 60) & (r > 2 * g) & (r > 2 * b)).sum())

    during = int(np.searchsorted(pushed_run.frame_t, 0.75))
    assert red(frames[during]) > red(frames[0]) + 5  # the arrow is drawn while pushing
    gif = render.write_gif(frames[:5], tmp_path / "run.gif", fps=25)
    assert gif.read_bytes()[:6] == b"GIF89a"


def test_without_opengl_simulate_warns_and_writes_the_plots(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(render, "rendering_unavailable", lambda: "no GL here")
    args = argparse.Namespace(
        file=str(bundled_task_path("uni-r")),
        perturb=[],
        seed=0,
        out=str(tmp_path / "out"),
        json=False,
        video=str(tmp_path / "run.gif"),
        robot=None,
        no_feasibility=False,
    )
    assert simulate_command.run(args) == 0
    assert "no GL here" in capsys.readouterr().err
    assert not (tmp_path / "run.gif").exists()
    assert (tmp_path / "out" / "positions.png").stat().st_size > 0
