"""The objects documentation: the grasp-frame picture is drawn from the code's convention."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

from spatial_graph.model import ObjectShape

FIGURES = Path(__file__).resolve().parents[1] / "docs" / "figures"


def _script() -> ModuleType:
    spec = importlib.util.spec_from_file_location("grasp_frames", FIGURES / "grasp_frames.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_grasp_frames_picture_draws_and_is_committed(tmp_path: Path) -> None:
    script = _script()
    out = script.draw(tmp_path / "grasp-frames.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20_000
    assert (FIGURES / "grasp-frames.png").is_file()


def test_the_picture_shows_the_default_and_a_given_grasp() -> None:
    script = _script()
    points = {
        obj.shape if obj.grasp.left is None else "tray": script.grasp_points(obj)
        for _, obj in script.OBJECTS
    }
    assert points[ObjectShape.CYLINDER] == {
        "L": (0.0, 0.0, -0.1),
        "R": (0.0, 0.0, 0.1),
        "one hand": (0.0, 0.0, 0.0),
    }
    assert points[ObjectShape.SPHERE]["R"] == (0.0, 0.0, 0.07)
    assert points["tray"] == {"L": (0.0, 0.25, 0.0), "R": (0.0, -0.25, 0.0)}
