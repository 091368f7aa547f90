"""Draw ``docs/figures/grasp-frames.png``: the grasp convention of held objects.

Run from the repository root, inside the venv::

    python docs/figures/grasp_frames.py

Four panels: a box, a cylinder and a sphere, each with its frame axes (x red, y green,
z blue), the default grasp points of two hands (L at -z, R at +z) and of one hand (the
origin); and a flat tray whose file gives grasp offsets, turning the grip from its thin
z axis to its short edges along y. Every point drawn is computed by
:func:`spatial_graph.objects.grasp_offset`, so the picture shows what the code does
(``tests/test_objects_docs.py`` draws it on every run).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from spatial_graph.model import GraspOffsets, HeldObject, ObjectShape, Pose  # noqa: E402
from spatial_graph.objects import grasp_offset  # noqa: E402
from spatial_graph.vocabulary import Hand  # noqa: E402

HERE = Path(__file__).resolve().parent
OUTPUT = HERE / "grasp-frames.png"

#: The objects drawn, each with its panel title.
OBJECTS: tuple[tuple[str, HeldObject], ...] = (
    ("box [0.06, 0.04, 0.1]", HeldObject("box", ObjectShape.BOX, (0.06, 0.04, 0.1), 1, 20)),
    (
        "cylinder [0.03, 0.1]",
        HeldObject("cylinder", ObjectShape.CYLINDER, (0.03, 0.1), 1, 20),
    ),
    ("sphere [0.07]", HeldObject("sphere", ObjectShape.SPHERE, (0.07,), 1, 20)),
    (
        "tray [0.15, 0.25, 0.01], grasp offsets given",
        HeldObject(
            "tray",
            ObjectShape.BOX,
            (0.15, 0.25, 0.01),
            0.5,
            30,
            grasp=GraspOffsets(Pose((0.0, 0.25, 0.0)), Pose((0.0, -0.25, 0.0))),
        ),
    ),
)


def grasp_points(obj: HeldObject) -> dict[str, tuple[float, float, float]]:
    """The points drawn for ``obj`` in its own frame: ``L`` and ``R`` (held in two hands)
    and, where the file gives no offsets, ``one hand`` (held in either hand alone; a given
    offset holds for one hand as for two)."""
    points = {
        "L": grasp_offset(obj, Hand.LEFT, True).position,
        "R": grasp_offset(obj, Hand.RIGHT, True).position,
    }
    if obj.grasp.left is None and obj.grasp.right is None:
        points["one hand"] = grasp_offset(obj, Hand.LEFT, False).position
    return points


def _surface(ax: plt.Axes, obj: HeldObject) -> None:
    """The object's outline: a wire box, a cylinder's rims and sides, a sphere's mesh."""
    style = {"color": "0.55", "linewidth": 0.8}
    if obj.shape is ObjectShape.BOX:
        hx, hy, hz = obj.size
        corners = np.array(
            [[sx * hx, sy * hy, sz * hz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
        )
        for i in range(8):
            for j in range(i + 1, 8):
                if np.count_nonzero(corners[i] != corners[j]) == 1:
                    ax.plot(*zip(corners[i], corners[j], strict=True), **style)
    elif obj.shape is ObjectShape.CYLINDER:
        r, h = obj.size
        a = np.linspace(0.0, 2 * np.pi, 60)
        for z in (-h, h):
            ax.plot(r * np.cos(a), r * np.sin(a), np.full_like(a, z), **style)
        for angle in np.linspace(0.0, 2 * np.pi, 8, endpoint=False):
            x, y = r * np.cos(angle), r * np.sin(angle)
            ax.plot([x, x], [y, y], [-h, h], **style)
    else:
        r = obj.size[0]
        a = np.linspace(0.0, 2 * np.pi, 60)
        for k in np.linspace(-0.8, 0.8, 5):
            ring = r * np.sqrt(1 - k * k)
            ax.plot(ring * np.cos(a), ring * np.sin(a), np.full_like(a, k * r), **style)
        for angle in np.linspace(0.0, np.pi, 4, endpoint=False):
            ax.plot(
                r * np.cos(a) * np.cos(angle), r * np.cos(a) * np.sin(angle), r * np.sin(a), **style
            )


def _panel(ax: plt.Axes, title: str, obj: HeldObject) -> None:
    _surface(ax, obj)
    extent = max(0.1, max(obj.size)) * 1.25
    for axis, colour in zip(np.eye(3), ("tab:red", "tab:green", "tab:blue"), strict=True):
        ax.quiver(
            0, 0, 0, *(axis * 0.6 * extent), color=colour, linewidth=1.6, arrow_length_ratio=0.15
        )
    looks = {"L": ("o", "tab:orange"), "R": ("o", "tab:purple"), "one hand": ("*", "black")}
    for name, (x, y, z) in grasp_points(obj).items():
        marker, colour = looks[name]
        ax.scatter([x], [y], [z], marker=marker, s=70, color=colour, depthshade=False)
        ax.text(x, y, z + 0.08 * extent, name, fontsize=8)
    ax.set_xlim(-extent, extent)
    ax.set_ylim(-extent, extent)
    ax.set_zlim(-extent, extent)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.tick_params(labelsize=6)
    ax.view_init(elev=22, azim=-58)
    ax.set_title(title, fontsize=9)


def draw(path: Path = OUTPUT) -> Path:
    """Draw the figure to ``path`` (a PNG) and return it."""
    fig = plt.figure(figsize=(11, 3.4))
    for k, (title, obj) in enumerate(OBJECTS, start=1):
        _panel(fig.add_subplot(1, len(OBJECTS), k, projection="3d"), title, obj)
    fig.suptitle(
        "Grasp points in the object's frame (x red, y green, z blue): two hands at L and R, "
        "one hand at the star",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
    return path


if __name__ == "__main__":
    print(draw(Path(sys.argv[1]) if len(sys.argv) > 1 else OUTPUT))
