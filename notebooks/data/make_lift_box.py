"""Regenerate ``lift-box.csv``: a synthetic demonstration of both hands lifting a box.

Run from this folder: ``python make_lift_box.py``. The demonstration (25 Hz, 10 s, poses in
the TALOS ``base_link`` frame, metres and radians) has three phases that notebook 04 cuts
into segments:

* 0-3 s: both hands reach the sides of a box, independently (``uncoord_bi``);
* 3-7 s: both hands lift the box together and carry it 5 cm forward (``sym``: the right
  hand keeps its offset in the left hand's frame);
* 7-10 s: both hands release the box and return to rest (``uncoord_bi``).

Hand-held demonstrations are noisy: a seeded 1 mm position noise is added. The last two
columns, ``left_object`` and ``right_object``, name what each hand holds (``box`` from 3 s
until 7 s, empty otherwise); readers that only want the poses may ignore them.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

RATE_HZ = 25.0
REST = {"left": np.array([0.40, 0.22, 0.10]), "right": np.array([0.40, -0.22, 0.10])}
GRASP = {"left": np.array([0.44, 0.18, 0.05]), "right": np.array([0.44, -0.18, 0.05])}
LIFT = np.array([0.05, 0.0, 0.08])  # box displacement while carried [m]
HELD = (3.0, 7.0)  # the box is in both hands for HELD[0] <= t < HELD[1] [s]


def _smooth(u: np.ndarray) -> np.ndarray:
    """Minimum-jerk profile 0 -> 1 on u in [0, 1]."""
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10 - 15 * u + 6 * u**2)


def position(hand: str, t: np.ndarray) -> np.ndarray:
    """Noise-free demonstrated position of ``hand`` at times ``t`` [s]."""
    reach = _smooth(t / 3.0)[:, None]
    lift = _smooth((t - 3.0) / 4.0)[:, None]
    back = _smooth((t - 7.0) / 3.0)[:, None]
    carried = REST[hand] + reach * (GRASP[hand] - REST[hand]) + lift * LIFT
    return (1 - back) * carried + back * REST[hand]


def main() -> None:
    rng = np.random.default_rng(7)
    t = np.round(np.arange(0.0, 10.0 + 1e-9, 1.0 / RATE_HZ), 6)
    rows = [t]
    for hand in ("left", "right"):
        p = position(hand, t) + rng.normal(0.0, 0.001, (len(t), 3))
        zero = np.zeros_like(t)  # the hands keep their orientation
        rows += [p[:, 0], p[:, 1], p[:, 2], zero, zero, zero]
    header = ["t"] + [
        f"{h}_{f}" for h in ("left", "right") for f in ("x", "y", "z", "roll", "pitch", "yaw")
    ]
    header += ["left_object", "right_object"]
    out = Path(__file__).with_name("lift-box.csv")
    with out.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        for row in np.column_stack(rows):
            held = "box" if HELD[0] <= row[0] < HELD[1] else ""
            writer.writerow([f"{row[0]:.2f}"] + [f"{v:.5f}" for v in row[1:]] + [held, held])


if __name__ == "__main__":
    main()
