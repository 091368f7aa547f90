"""Plots of a simulated run in the style of the paper's Figs. 8 and 10 (headless, Agg).

* :func:`positions_figure` (Fig. 8): per hand, actual and desired TCP positions over time,
  perturbation windows shaded, pauses marked.
* :func:`computed_figure` (Fig. 10): per hand, actual and computed (target) x, y, z.
* :func:`errors_figure`: ``e_a,L``, ``e_a,R``, ``e_rel`` over time with the pause/resume
  thresholds of each segment, and below them the orientation errors [deg].
* :func:`internal_force_figure`: per held object the internal force over time against its
  ``max_force``, slips and drops marked (a run with objects, :mod:`sim.objects`).

Every time axis marks the segment boundaries (dotted, with the segment's number, name and
category), shades pushes (red) and paused intervals (grey), and has a legend for both.

Figures are built with the object-oriented API (``matplotlib.figure.Figure``), never
``pyplot``, so nothing opens a window and nothing leaks between runs.
"""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from petrinet_bim.modes import Mode
from sim.runner import MODE_CODES, SimResult
from spatial_graph.vocabulary import Hand

__all__ = ["positions_figure", "computed_figure", "errors_figure", "internal_force_figure"]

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


_SHADE_LEGEND = [
    Patch(color="tab:red", alpha=0.25, label="push acting"),
    Patch(color="0.5", alpha=0.35, label="hand paused"),
]


def _segment_starts(result: SimResult) -> list[tuple[float, int]]:
    """(time, 0-based segment) where the left or the right hand enters a segment."""
    out: list[tuple[float, int]] = []
    if not len(result.t):
        return out
    seen = set()
    for k in range(2):
        seg = result.segment[:, k]
        for i in np.flatnonzero(np.diff(seg)) + 1:
            s = int(seg[i])
            if s not in seen:
                seen.add(s)
                out.append((float(result.t[i]), s))
    out.append((float(result.t[0]), int(min(result.segment[0]))))
    return sorted(set(out))


def _boundaries(ax, result: SimResult, label: bool) -> None:  # type: ignore[no-untyped-def]
    """Dotted segment boundaries; with ``label`` the segment's number, name and category."""
    for t, k in _segment_starts(result):
        ax.axvline(t, color="0.35", ls=":", lw=0.8)
        if label and k < len(result.segment_names):
            name = result.segment_names[k]
            cat = result.segment_categories[k] if k < len(result.segment_categories) else ""
            ax.text(
                t,
                1.0,
                f" {k + 1} {cat}" if len(name) > 14 else f" {k + 1} {name} ({cat})",
                transform=ax.get_xaxis_transform(),
                fontsize=7,
                va="bottom",
                ha="left",
                color="0.25",
                clip_on=False,
            )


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
        _boundaries(ax, result, label=k == 0)
        ax.set_ylabel(f"{hand} TCP [m]")
        ax.grid(alpha=0.3)
    handles, _ = axes[0].get_legend_handles_labels()
    axes[0].legend(
        handles=handles + _SHADE_LEGEND,
        ncol=8,
        fontsize=7,
        loc="upper center",
        bbox_to_anchor=(0.5, 1.32),
    )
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
    """Absolute errors of both hands and the relative error [mm] over time with each
    segment's pause and resume thresholds; below, the orientation errors [deg]. Every
    violated specification is a red line at its first violation, numbered in the legend."""
    fig = Figure(figsize=(10, 6.0), layout="constrained")
    ax, ax_rot = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    ax.plot(result.t, 1e3 * result.e_abs[:, 0], label="e_a,L", color="tab:orange")
    ax.plot(result.t, 1e3 * result.e_abs[:, 1], label="e_a,R", color="tab:purple")
    coupled = result.coupled_mask if len(result.t) else np.zeros(0, dtype=bool)
    rel = np.where(coupled, 1e3 * result.e_rel, np.nan)
    ax.plot(result.t, rel, label="e_rel (coupled segments)", color="k", lw=1.0)
    if result.segment_thresholds and len(result.t):
        # the thresholds of the segment the left hand is in (both hands share a segment's)
        seg = np.clip(result.segment[:, 0], 0, len(result.segment_thresholds) - 1)
        th = 1e3 * np.array(result.segment_thresholds)[seg]
        ax.plot(result.t, th[:, 0], color="tab:red", ls="--", lw=0.9, label="pause threshold")
        ax.plot(result.t, th[:, 1], color="tab:green", ls="--", lw=0.9, label="resume threshold")
    _shade(ax, result)
    _boundaries(ax, result, label=True)
    _violations(ax, result)
    ax.set_ylabel("error [mm]")
    ax.grid(alpha=0.3)
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=handles + _SHADE_LEGEND[:1], fontsize=7, ncol=3, loc="upper right")
    n = len(result.t)
    if len(result.e_rot) == n:
        ax_rot.plot(result.t, np.degrees(result.e_rot[:, 0]), color="tab:orange", label="left")
        ax_rot.plot(result.t, np.degrees(result.e_rot[:, 1]), color="tab:purple", label="right")
    if len(result.e_rel_rot) == n:
        rel_rot = np.where(coupled, np.degrees(result.e_rel_rot), np.nan)
        ax_rot.plot(result.t, rel_rot, color="k", lw=1.0, label="relative (coupled segments)")
    _shade(ax_rot, result)
    _boundaries(ax_rot, result, label=False)
    ax_rot.set_ylabel("orientation error [deg]")
    ax_rot.set_xlabel("time [s]")
    ax_rot.grid(alpha=0.3)
    ax_rot.legend(fontsize=7, ncol=3, loc="upper right")
    fig.suptitle(title or f"{result.task_name}: errors")
    return fig


def _violations(ax: Axes, result: SimResult) -> None:
    """A red vertical line at the first violation of each violated spec, labelled with its
    number and name (the run's order of specs)."""
    broken = [
        (i, v)
        for i, v in enumerate(result.specs, start=1)
        if not v.satisfied and v.first_violation_s is not None
    ]
    for i, v in broken:
        ax.axvline(v.first_violation_s, color="red", lw=1.4, alpha=0.8)
        ax.annotate(
            f"spec {i}",
            (v.first_violation_s, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(2, -10),
            textcoords="offset points",
            color="red",
            fontsize=7,
        )
    if broken:
        names = "; ".join(f"{i}: {v.spec.name}" for i, v in broken[:4])
        more = f" (+{len(broken) - 4} more)" if len(broken) > 4 else ""
        ax.set_title(f"violated: {names}{more}", fontsize=7, color="red", loc="left")


def internal_force_figure(result: SimResult, title: str | None = None) -> Figure:
    """Internal force [N] over time on each object both hands hold at some point (zero while
    fewer than two hands hold it), its ``max_force`` dashed, slips (x) and drops (v)
    marked, pushes shaded, segment boundaries dotted."""
    objects = [o for o in result.objects if o.two_handed.any()]  # one hand: no internal force
    fig = Figure(figsize=(10, 3.5), layout="constrained")
    ax = fig.subplots()
    colours = ("tab:blue", "tab:green", "tab:brown", "tab:pink")
    for i, o in enumerate(objects):
        c = colours[i % len(colours)]
        ax.plot(result.t, o.column("f_int"), color=c, lw=1.0, label=f"{o.obj.name} internal force")
        ax.axhline(o.obj.max_force, color=c, ls="--", lw=0.8, label=f"{o.obj.name} max_force")
        for e in result.object_events:
            if e.object == o.obj.name and e.kind in ("object-slipped", "object-dropped"):
                marker = "x" if e.kind == "object-slipped" else "v"
                ax.plot([e.t], [o.obj.max_force], marker, color="tab:red", ms=9, label=e.kind)
    _shade(ax, result)
    _boundaries(ax, result, label=True)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("internal force [N]")
    ax.grid(alpha=0.3)
    if objects:
        handles, labels = ax.get_legend_handles_labels()
        unique = dict(zip(labels, handles, strict=True))
        ax.legend(unique.values(), unique.keys(), fontsize=8)
    else:
        ax.text(0.5, 0.5, "no object held by both hands", transform=ax.transAxes, ha="center")
    ax.set_title(title or f"{result.task_name}: internal force on held objects")
    return fig


_EVENT_STYLE = {
    "object-grasped": ("tab:green", "^"),
    "object-released": ("tab:gray", "v"),
    "object-slipped": ("tab:red", "x"),
    "object-dropped": ("black", "X"),
}


def objects_figure(result: SimResult, title: str | None = None) -> Figure:
    """One panel per object: its internal force [N] over time, its ``max_force`` (dashed)
    and, for an object both hands hold at some time, its ``squeeze`` (dotted), the spans
    each hand grasps it shaded (left blue, right orange), its events marked (grasped,
    released, slipped, dropped) and how it ended in the panel's title."""
    objects = result.objects
    fig = Figure(figsize=(10, 2.6 * max(1, len(objects)) + 0.6), layout="constrained")
    axes = fig.subplots(max(1, len(objects)), 1, sharex=True, squeeze=False)[:, 0]
    if not objects:
        axes[0].text(0.5, 0.5, "no objects", transform=axes[0].transAxes, ha="center")
    t = result.t
    for ax, o in zip(axes, objects, strict=False):
        ax.plot(t, o.column("f_int"), color="tab:purple", lw=1.0, label="internal force")
        ax.axhline(o.obj.max_force, color="tab:red", ls="--", lw=0.8, label="max_force")
        if o.two_handed.any():  # a squeeze is kept only while both hands hold it
            ax.axhline(o.obj.squeeze, color="tab:purple", ls=":", lw=0.8, label="squeeze")
        for k, (column, colour) in enumerate((("grasp_L", "tab:blue"), ("grasp_R", "tab:orange"))):
            held = o.column(column) > 0
            if held.any():
                ax.fill_between(
                    t,
                    0,
                    1,
                    where=held,
                    transform=ax.get_xaxis_transform(),
                    color=colour,
                    alpha=0.12,
                    lw=0,
                    label=f"{'left' if k == 0 else 'right'} grasp",
                )
        for e in result.object_events:
            if e.object != o.obj.name:
                continue
            colour, marker = _EVENT_STYLE.get(e.kind, ("black", "o"))
            ax.axvline(e.t, color=colour, lw=0.7, alpha=0.6)
            ax.plot(
                [e.t], [1.0], marker, color=colour, ms=7, transform=ax.get_xaxis_transform(),
                label=e.kind, clip_on=False,
            )  # fmt: skip
        _boundaries(ax, result, label=False)
        ax.set_ylabel("force [N]")
        ax.grid(alpha=0.3)
        ax.set_title(
            f"{o.obj.name}: ended {o.ended} ({o.distance_m * 1e3:.0f} mm from where the task "
            f"put it), peak {float(o.column('f_int').max()) if len(t) else 0.0:.1f} N",
            fontsize=9,
            loc="left",
        )
        handles, labels = ax.get_legend_handles_labels()
        unique = dict(zip(labels, handles, strict=True))
        ax.legend(unique.values(), unique.keys(), fontsize=7, ncol=4, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title or f"{result.task_name}: objects")
    return fig
