"""Short synthetic demonstrations for the inference tests: minimum-jerk motions of each
hand (or of a rigid pair), sampled at 50 Hz, with a small seeded noise."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from spatial_graph.demonstration import Demonstration

RATE_HZ = 50.0
LEFT0 = np.array([0.42, 0.22, 0.10])
RIGHT0 = np.array([0.42, -0.22, 0.10])


def min_jerk(u: np.ndarray) -> np.ndarray:
    """0 -> 1 on u in [0, 1], zero velocity and acceleration at both ends."""
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10 - 15 * u + 6 * u**2)


def phase(
    duration: float,
    left: Sequence[float] | None = None,
    right: Sequence[float] | None = None,
    hold: tuple[str | None, str | None] = (None, None),
    yaw: tuple[float, float] = (0.0, 0.0),
) -> dict[str, object]:
    """One phase: each hand's displacement [m] (None: rests) and yaw change [rad]."""
    return {"duration": duration, "left": left, "right": right, "hold": hold, "yaw": yaw}


def demonstration(
    phases: Sequence[dict[str, object]],
    *,
    noise_m: float = 3e-4,
    seed: int = 0,
    objects: bool = True,
    noise_rad: float = 0.0,
) -> tuple[Demonstration, list[float]]:
    """The demonstration of ``phases`` (each hand moves by its displacement with a
    minimum-jerk profile over the phase) and the phase end times [s]; ``noise_m`` [m] and
    ``noise_rad`` [rad] are the Gaussian noise per axis of positions and angles."""
    rng = np.random.default_rng(seed)
    p = {"left": LEFT0.copy(), "right": RIGHT0.copy()}
    angle = {"left": 0.0, "right": 0.0}
    times, rows, names, ends = [], {"left": [], "right": []}, {"left": [], "right": []}, []
    t0 = 0.0
    for k, ph in enumerate(phases):
        duration = float(ph["duration"])  # type: ignore[arg-type]
        n = int(round(duration * RATE_HZ))
        start = {h: p[h].copy() for h in p}
        start_angle = dict(angle)
        for i in range(0 if k == 0 else 1, n + 1):
            s = float(min_jerk(np.array(i / n)))
            times.append(t0 + i / RATE_HZ)
            for j, h in enumerate(("left", "right")):
                d = ph[h]
                pos = start[h] + (s * np.asarray(d) if d is not None else 0.0)
                yaw = start_angle[h] + s * ph["yaw"][j]  # type: ignore[index]
                rows[h].append([*pos, 0.0, 0.0, yaw])
                names[h].append(ph["hold"][j])  # type: ignore[index]
        for j, h in enumerate(("left", "right")):
            if ph[h] is not None:
                p[h] = start[h] + np.asarray(ph[h])
            angle[h] = start_angle[h] + ph["yaw"][j]  # type: ignore[index]
        t0 += n / RATE_HZ
        ends.append(round(t0, 6))
    t = np.array(times)
    arrays = {}
    for h in ("left", "right"):
        a = np.array(rows[h])
        a[:, :3] += rng.normal(0.0, noise_m, (len(t), 3))
        if noise_rad > 0:
            a[:, 3:] += rng.normal(0.0, noise_rad, (len(t), 3))
        arrays[h] = a
    held = None
    if objects:
        from spatial_graph.vocabulary import Hand

        held = {Hand.LEFT: tuple(names["left"]), Hand.RIGHT: tuple(names["right"])}
    return Demonstration(t, arrays["left"], arrays["right"], held), ends


def write_csv(demo: Demonstration, path: object) -> None:
    """Write ``demo`` in the CSV form ``bimanual infer`` reads (object columns where the
    demonstration has them, empty for nothing held)."""
    from pathlib import Path

    from spatial_graph.vocabulary import Hand

    axes = ("x", "y", "z", "roll", "pitch", "yaw")
    header = ["t", *(f"left_{a}" for a in axes), *(f"right_{a}" for a in axes)]
    if demo.objects is not None:
        header += ["left_object", "right_object"]
    lines = [",".join(header)]
    for i, t in enumerate(demo.t):
        row = [repr(float(t)), *(repr(float(v)) for v in demo.left[i])]
        row += [repr(float(v)) for v in demo.right[i]]
        if demo.objects is not None:
            row += [demo.objects[h][i] or "" for h in (Hand.LEFT, Hand.RIGHT)]
        lines.append(",".join(row))
    Path(str(path)).write_text("\n".join(lines) + "\n", encoding="utf-8")
