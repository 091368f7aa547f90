"""Plots of a simulated run in the style of the paper's Figs. 8 and 10 (headless, Agg).

* :func:`positions_figure` (Fig. 8): per hand, actual and desired TCP positions over time,
  perturbation windows shaded, pauses marked.
* :func:`computed_figure` (Fig. 10): per hand, actual and computed (target) x, y, z.
* :func:`errors_figure`: ``e_a,L``, ``e_a,R``, ``e_rel`` over time with the pause/resume
  thresholds.

Figures are built with the object-oriented API (``matplotlib.figure.Figure``), never
``pyplot``, so nothing opens a window and nothing leaks between runs.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from petrinet_bim.modes import Mode
from sim.runner import MODE_CODES, SimResult
from spatial_graph.vocabulary import Hand

__all__ = ["positions_figure", "computed_figure", "errors_figure"]

_AXES = "xyz"
_COLOURS = {"x": "tab:red", "y": "tab:green", "z": "tab:blue"}
_PAUSED = MODE_CODES[Mode.PAUSED]


def _shade(ax, result: SimResult, hand_index: int | None = None) -> None:  # type: ignore[no-untyped-def]
    """Perturbation windows (red) and, for a hand, its paused intervals (grey)."""
    for p in result.perturbations:
        if hand_index is None or (0 if p.hand is Hand.LEFT else 1) == hand_index:
            ax.axvspan(p.t0, p.t1, color="tab:red", alpha=0.08, lw=0)
    if hand_index is not None and len(result.t):
        paused = result.mode[:, hand_index] == _PAUSED
        edges = np.flatnonzero(np.diff(np.concatenate(([0], paused.astype(int), [0]))))
        for a, b in zip(edges[::2], edges[1::2], strict=True):
            ax.axvspan(result.t[a], result.t[b - 1], color="0.5", alpha=0.15, lw=0)


def _per_hand(result: SimResult, title: str, series: tuple[str, str]) -> Figure:
    fig = Figure(figsize=(10, 6.5), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    arrays = {"desired": result.desired, "computed": result.computed, "measured": result.measured}
    for k, (ax, hand) in enumerate(zip(axes, ("left", "right"), strict=True)):
        for j, a in enumerate(_AXES):
            ax.plot(
                result.t,
                arrays["measured"][:, k, j],
                color=_COLOURS[a],
                lw=1.4,
                label=f"actual {a}",
            )
            other = arrays[series[1]]
            ax.plot(
                result.t,
                other[:, k, j],
                color=_COLOURS[a],
                lw=1.0,
                ls="--",
                label=f"{series[1]} {a}",
            )
        _shade(ax, result, k)
        ax.set_ylabel(f"{hand} TCP [m]")
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=6, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, 1.25))
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    return fig


def positions_figure(result: SimResult, title: str | None = None) -> Figure:
    """Fig. 8 style: actual (solid) and desired (dashed) positions of both hands."""
    return _per_hand(
        result, title or f"{result.task_name}: actual vs desired", ("measured", "desired")
    )


def computed_figure(result: SimResult, title: str | None = None) -> Figure:
    """Fig. 10 style: actual (solid) and computed target (dashed) positions of both hands."""
    return _per_hand(
        result, title or f"{result.task_name}: actual vs computed", ("measured", "computed")
    )


def errors_figure(result: SimResult, title: str | None = None) -> Figure:
    """Absolute errors of both hands and the relative error [mm] over time."""
    fig = Figure(figsize=(10, 3.5), layout="constrained")
    ax = fig.subplots()
    ax.plot(result.t, 1e3 * result.e_abs[:, 0], label="e_a,L", color="tab:orange")
    ax.plot(result.t, 1e3 * result.e_abs[:, 1], label="e_a,R", color="tab:purple")
    rel = np.where(result.coupled_mask, 1e3 * result.e_rel, np.nan)
    ax.plot(result.t, rel, label="e_rel (coupled segments)", color="k", lw=1.0)
    _shade(ax, result)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("error [mm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or f"{result.task_name}: errors")
    return fig
