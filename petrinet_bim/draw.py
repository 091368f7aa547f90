"""Drawings of a net: DOT text laid out per hand and segment, and a PNG that needs no
system binary.

:func:`to_dot` puts each segment in a cluster with one sub-cluster per hand (left above
right), transitions of the segment between them and leader-role places in the middle;
places of foreign nets (no segment) stay at top level. :func:`draw_png` renders with
Graphviz ``dot`` only when :func:`shutil.which` finds it (``engine="auto"``), and otherwise
with matplotlib over networkx on an Agg canvas (no display, no pyplot state), placing
places on a grid: one column block per segment, a row per hand, paused places off the row.
Files are written atomically (temporary file and rename).

Examples
--------
>>> from petrinet_bim.compose import SegmentKind, compose_kinds
>>> from spatial_graph.vocabulary import Category
>>> net = compose_kinds([SegmentKind(Category.UNI_L), SegmentKind(Category.SYM)])
>>> dot = to_dot(net)
>>> dot.splitlines()[0], "subgraph cluster_s1_L" in dot
('digraph "task" {', True)
>>> import tempfile, pathlib
>>> out = pathlib.Path(tempfile.mkdtemp()) / "net.png"
>>> draw_png(net, out, engine="matplotlib") == out
True
>>> out.read_bytes()[:4] == b"\\x89PNG"
True
"""

from __future__ import annotations

import io
import os
import shutil
import subprocess
from pathlib import Path

import networkx as nx
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from petrinet_bim.net import PetriNet, Place, Role
from petrinet_bim.pnml import write_atomic
from spatial_graph.vocabulary import Hand

__all__ = ["to_dot", "write_dot", "draw_png", "layout"]

_ROLE_X = {Role.READY: 0.0, Role.ACTIVE: 1.0, Role.PAUSED: 1.0, Role.WAITING: 2.0}
_ROLE_X[Role.COMPLETED] = 3.0
_HAND_Y = {Hand.LEFT: 1.0, Hand.RIGHT: -1.0}
_SEG_W = 3.0  # width of one segment's column block [drawing units]


def _q(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _seg_of_transition(net: PetriNet) -> dict[str, int | None]:
    return {t.name: t.segment for t in net.transitions}


def to_dot(net: PetriNet) -> str:
    """DOT text of ``net``: places as circles (with their tokens), transitions as boxes
    labelled with name and guard, clusters per segment and hand."""
    initial = dict(net.initial)
    lines = [f"digraph {_q(net.name)} {{", "  rankdir=LR;", "  node [fontsize=10];"]

    def place_line(p: Place, indent: str) -> str:
        tokens = initial.get(p.name, 0)
        label = p.name + (
            "\\n" + "\u25cf" * tokens if 0 < tokens <= 3 else f"\\n{tokens}" if tokens else ""
        )
        return f"{indent}{_q(p.name)} [shape=circle, label={_q(label)}];"

    def trans_line(name: str, guard: str, indent: str) -> str:
        label = name if guard == "true" else f"{name}\\n[{guard}]"
        return (
            f"{indent}{_q(name)} [shape=box, style=filled, fillcolor=lightgrey, label={_q(label)}];"
        )

    segments = sorted(
        {p.segment for p in net.places if p.segment is not None}
        | {t.segment for t in net.transitions if t.segment is not None}
    )
    for k in segments:
        cats = {t.category.value for t in net.transitions if t.segment == k and t.category}
        label = f"segment {k + 1}" + (f": {', '.join(sorted(cats))}" if cats else "")
        lines.append(f"  subgraph cluster_s{k} {{")
        lines.append(f"    label={_q(label)};")
        for h in (Hand.LEFT, Hand.RIGHT):
            ps = [
                p for p in net.places if p.segment == k and p.hand is h and p.role is not Role.LEAD
            ]
            if ps:
                lines.append(f"    subgraph cluster_s{k}_{h.letter} {{")
                lines.append(f"      label={_q(h.value)}; style=dashed;")
                lines.extend(place_line(p, "      ") for p in ps)
                lines.append("    }")
        rest = [p for p in net.places if p.segment == k and (p.hand is None or p.role is Role.LEAD)]
        lines.extend(place_line(p, "    ") for p in rest)
        lines.extend(
            trans_line(t.name, str(t.guard), "    ") for t in net.transitions if t.segment == k
        )
        lines.append("  }")
    lines.extend(place_line(p, "  ") for p in net.places if p.segment is None)
    lines.extend(
        trans_line(t.name, str(t.guard), "  ") for t in net.transitions if t.segment is None
    )
    for t in net.transitions:
        for p, w in t.pre:
            lines.append(f"  {_q(p)} -> {_q(t.name)}" + (f" [label={w}];" if w != 1 else ";"))
        for p, w in t.post:
            lines.append(f"  {_q(t.name)} -> {_q(p)}" + (f" [label={w}];" if w != 1 else ";"))
    lines.append("}")
    return "\n".join(lines) + "\n"


def write_dot(net: PetriNet, path: str | os.PathLike[str]) -> Path:
    """Write :func:`to_dot` of ``net`` to ``path`` atomically; returns the path."""
    write_atomic(path, to_dot(net))
    return Path(path)


def layout(net: PetriNet) -> dict[str, tuple[float, float]]:
    """Drawing positions of places and transitions: segment blocks left to right, the
    left hand's row above the right hand's, paused places off their row, leader-role and
    bookkeeping places in the middle; foreign places on a line below. Transitions sit at
    the mean of their places, nudged so that parallel transitions do not overlap."""
    pos: dict[str, tuple[float, float]] = {}
    foreign = 0
    for p in net.places:
        if p.segment is None:
            pos[p.name] = (foreign * 1.0, -3.0)
            foreign += 1
            continue
        x0 = p.segment * _SEG_W
        if p.hand is not None and p.role in _ROLE_X:
            y = _HAND_Y[p.hand]
            if p.role is Role.PAUSED:
                y *= 1.8
            pos[p.name] = (x0 + _ROLE_X[p.role], y)
        else:
            dy = 0.25 if p.hand is Hand.LEFT else -0.25 if p.hand is Hand.RIGHT else 0.0
            pos[p.name] = (x0 + 1.5, dy)
    seen: dict[tuple[float, float], int] = {}
    for t in net.transitions:
        pts = [pos[p] for p, _ in (*t.pre, *t.post)]
        if pts:
            x = sum(a for a, _ in pts) / len(pts)
            y = sum(b for _, b in pts) / len(pts)
        else:
            x, y = (len(seen) * 1.0, -4.0)
        key = (round(x, 2), round(y, 2))
        n = seen.get(key, 0)
        seen[key] = n + 1
        pos[t.name] = (x + 0.5 + 0.25 * n, y + 0.35 * n)
    return pos


def _png_matplotlib(net: PetriNet) -> bytes:
    g = nx.DiGraph()
    g.add_nodes_from(p.name for p in net.places)
    g.add_nodes_from(t.name for t in net.transitions)
    for t in net.transitions:
        g.add_edges_from((p, t.name) for p, _ in t.pre)
        g.add_edges_from((t.name, p) for p, _ in t.post)
    pos = layout(net)
    xs = [x for x, _ in pos.values()] or [0.0]
    width = min(60.0, max(6.0, (max(xs) - min(xs)) * 0.9 + 2))
    fig = Figure(figsize=(width, 6.0))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.set_axis_off()
    ax.set_title(net.name)
    marked = dict(net.initial)
    places = [p.name for p in net.places]
    nx.draw_networkx_nodes(
        g,
        pos,
        nodelist=places,
        node_shape="o",
        ax=ax,
        node_size=420,
        node_color=["#fdd835" if marked.get(p) else "#ffffff" for p in places],
        edgecolors="black",
    )
    nx.draw_networkx_nodes(
        g,
        pos,
        nodelist=[t.name for t in net.transitions],
        node_shape="s",
        ax=ax,
        node_size=180,
        node_color="#616161",
    )
    nx.draw_networkx_edges(g, pos, ax=ax, arrowsize=8, width=0.6, node_size=420)
    nx.draw_networkx_labels(
        g, pos, labels={p: p.split(".", 1)[-1] for p in places}, font_size=6, ax=ax
    )
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, bbox_inches="tight")
    return buf.getvalue()


def _png_dot(net: PetriNet, exe: str) -> bytes | None:
    try:
        run = subprocess.run(
            [exe, "-Tpng"], input=to_dot(net).encode(), capture_output=True, timeout=60, check=False
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return run.stdout if run.returncode == 0 and run.stdout.startswith(b"\x89PNG") else None


def draw_png(net: PetriNet, path: str | os.PathLike[str], *, engine: str = "auto") -> Path:
    """Write a PNG drawing of ``net`` to ``path`` atomically; returns the path.

    ``engine`` is ``"auto"`` (Graphviz ``dot`` when on the ``PATH``, else matplotlib),
    ``"dot"`` (fails with ``RuntimeError`` without it) or ``"matplotlib"``.
    """
    if engine not in ("auto", "dot", "matplotlib"):
        raise ValueError(f"unknown engine {engine!r}; choose auto, dot or matplotlib")
    data = None
    if engine in ("auto", "dot"):
        exe = shutil.which("dot")
        if exe is not None:
            data = _png_dot(net, exe)
        if data is None and engine == "dot":
            raise RuntimeError("Graphviz dot is not available or failed")
    if data is None:
        data = _png_matplotlib(net)
    write_atomic(path, data)
    return Path(path)
