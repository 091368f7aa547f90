"""The spatial graph (Fig. 6) and its drawing."""

from __future__ import annotations

import pytest

from spatial_graph.bundled import bundled_task_names, load_bundled
from spatial_graph.draw import draw_spatial_graph
from spatial_graph.graph import coupling_edges, node_id, spatial_graph, trajectory_edges
from spatial_graph.vocabulary import Hand


@pytest.mark.parametrize("name", bundled_task_names())
def test_one_node_per_boundary_and_one_edge_per_hand_segment(name: str) -> None:
    task = load_bundled(name)
    g = spatial_graph(task)
    n = len(task.segments)
    assert g.number_of_nodes() == 2 * (n + 1)
    assert len(trajectory_edges(g)) == 2 * n
    for k, seg in enumerate(task.segments, start=1):
        for hand in Hand:
            edge = g.edges[node_id(hand, k - 1), node_id(hand, k)]
            assert edge["type"] == seg.hand(hand).trajectory.value
            assert g.nodes[node_id(hand, k)]["type"] == seg.hand(hand).goal.value


@pytest.mark.parametrize(
    ("name", "couplings"),
    [
        ("uncoord-bi", []),
        ("uni-l", []),
        ("asym-r-dom", [(("left", 1), ("right", 1))]),
        ("asym-l-dom", [(("right", 1), ("left", 1))]),
        ("sym-shared", [(("left", 1), ("right", 1)), (("right", 1), ("left", 1))]),
        ("loosely-start", [(("left", 1), ("right", 1))]),
    ],
)
def test_coupling_edges_run_from_reference_to_constrained_hand(name, couplings) -> None:
    g = spatial_graph(load_bundled(name))
    assert sorted(coupling_edges(g)) == sorted(couplings)


def test_loosely_coupling_is_goal_only_and_sym_carries_grounding() -> None:
    g = spatial_graph(load_bundled("loosely-end"))
    assert g.edges[("left", 1), ("right", 1)]["relative"] == ("goal",)
    g = spatial_graph(load_bundled("roll-dough"))
    assert g.edges[("left", 2), ("left", 3)]["grounding"] == "leader-switch"
    assert "grounding" not in g.edges[("left", 0), ("left", 1)]
    assert g.nodes[("right", 1)]["pose"] is None


def test_draw_writes_a_png(tmp_path) -> None:
    out = draw_spatial_graph(load_bundled("sym-shared"), tmp_path / "g.png")
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 1000
