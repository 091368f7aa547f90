"""The task's spatial graph (paper Fig. 6) as a :class:`networkx.DiGraph`.

Nodes are hand states at segment boundaries, ``(hand, k)`` with ``hand`` the hand's value
(``"left"`` / ``"right"``) and ``k`` in ``0..n``: ``k = 0`` is the start pose, ``k >= 1``
the goal of segment ``k``. Node attributes: ``hand``, ``boundary`` (k), ``segment`` (k, or
None for the start), ``type`` (the goal's spatial type value; ``"global"`` for the start,
a resting pose in the world frame) and ``pose`` (the start pose or the segment's last
demonstrated pose, None for a hand without waypoints).

Each hand and segment gives one ``kind="trajectory"`` edge ``(hand, k-1) -> (hand, k)`` with
``type`` (the trajectory's spatial type), ``segment``, ``name``, ``category`` and, for
``sym``, ``grounding`` (the global grounding that, with the relative constraints, describes
the symmetric segment: "a combination of relative and global", Sec. III-C) and ``holds``
(the name of the object the hand holds during the segment, or None). The graph attribute
``objects`` lists the names of the task's declared objects.

Where a hand's trajectory or goal is relative, a ``kind="coupling"`` edge runs from the
reference hand's node to the constrained hand's node of that boundary, ``(other, k) ->
(hand, k)``, with ``relative`` listing what is relative (``("trajectory", "goal")`` or a
part of it). In ``sym`` both directions exist.

Examples
--------
>>> from spatial_graph.bundled import load_bundled
>>> g = spatial_graph(load_bundled("roll-dough"))
>>> g.number_of_nodes(), len(trajectory_edges(g)), len(coupling_edges(g))
(10, 8, 2)
>>> g.edges[("left", 2), ("left", 3)]["category"], g.nodes[("right", 3)]["type"]
('sym', 'relative')
>>> g = spatial_graph(load_bundled("roll-dough-objects"))
>>> g.graph["objects"], g.edges[("right", 2), ("right", 3)]["holds"]
(('rolling-pin', 'bowl'), 'rolling-pin')
"""

from __future__ import annotations

import networkx as nx

from spatial_graph.model import Task
from spatial_graph.vocabulary import Hand, SpatialType

__all__ = ["node_id", "spatial_graph", "trajectory_edges", "coupling_edges", "held_objects"]


def node_id(hand: Hand, boundary: int) -> tuple[str, int]:
    """The graph node of ``hand`` at segment boundary ``boundary`` (0 = start)."""
    return (hand.value, boundary)


def spatial_graph(task: Task) -> nx.DiGraph:
    """The spatial graph of ``task`` (Fig. 6): hand states, trajectories and couplings."""
    g = nx.DiGraph(
        name=task.name,
        segments=len(task.segments),
        objects=tuple(o.name for o in task.objects),
    )
    for hand in Hand:
        g.add_node(
            node_id(hand, 0),
            hand=hand.value,
            boundary=0,
            segment=None,
            type=SpatialType.GLOBAL.value,
            pose=task.start(hand),
        )
    for k, seg in enumerate(task.segments, start=1):
        for hand in Hand:
            spec = seg.hand(hand)
            g.add_node(
                node_id(hand, k),
                hand=hand.value,
                boundary=k,
                segment=k,
                type=spec.goal.value,
                pose=spec.waypoints[-1].pose if spec.waypoints else None,
            )
            attrs: dict[str, object] = {
                "kind": "trajectory",
                "type": spec.trajectory.value,
                "segment": k,
                "name": seg.name,
                "category": seg.category.value,
                "holds": seg.hold.of(hand),
            }
            if seg.grounding is not None:
                attrs["grounding"] = seg.grounding.value
            g.add_edge(node_id(hand, k - 1), node_id(hand, k), **attrs)
        for hand in Hand:
            spec = seg.hand(hand)
            relative = tuple(
                part
                for part, kind in (("trajectory", spec.trajectory), ("goal", spec.goal))
                if kind is SpatialType.RELATIVE
            )
            if relative:
                g.add_edge(
                    node_id(hand.other, k),
                    node_id(hand, k),
                    kind="coupling",
                    relative=relative,
                    segment=k,
                    category=seg.category.value,
                )
    return g


def trajectory_edges(g: nx.DiGraph) -> list[tuple[object, object]]:
    """The per-hand trajectory edges of a spatial graph, in segment order."""
    edges = [(u, v) for u, v, kind in g.edges(data="kind") if kind == "trajectory"]
    return sorted(edges, key=lambda e: (g.edges[e]["segment"], str(e[0])))


def coupling_edges(g: nx.DiGraph) -> list[tuple[object, object]]:
    """The coupling edges (a relative constraint between the hands), in segment order."""
    edges = [(u, v) for u, v, kind in g.edges(data="kind") if kind == "coupling"]
    return sorted(edges, key=lambda e: (g.edges[e]["segment"], str(e[0])))


def held_objects(g: nx.DiGraph) -> dict[int, dict[str, str]]:
    """Per segment (1-based) that holds anything: hand value -> the object it holds."""
    out: dict[int, dict[str, str]] = {}
    for u, v in trajectory_edges(g):
        held = g.edges[u, v].get("holds")
        if held is not None:
            out.setdefault(g.edges[u, v]["segment"], {})[u[0]] = held
    return out
