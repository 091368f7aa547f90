"""A second demonstration generator, independent of ``benchmarks/infer.py``: other segment
lengths (2-5 s), other motion shapes (circular arcs and turns with a raised-cosine speed
profile, not minimum-jerk lines through waypoints), other object habits (holds that start
late into a segment, hands that switch objects without a release). It checks that what the
inference claims does not hold for the benchmark's generator only.

Every category but ``loosely``, 3-5 segments, 50 Hz, 2 mm and 1 degree of Gaussian noise per
axis on every sample, the held spans included.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spatial_graph.demonstration import Demonstration
from spatial_graph.vocabulary import Category, Hand

RATE_HZ = 50.0
NOISE_M = 0.002
NOISE_RAD = math.radians(1.0)
#: The categories drawn (all but ``loosely``).
DRAWN = (
    Category.UNI_L,
    Category.UNI_R,
    Category.UNCOORD_BI,
    Category.ASYM_L_DOM,
    Category.ASYM_R_DOM,
    Category.SYM,
)


@dataclass(frozen=True)
class Generated:
    """A demonstration, the true category per sample and the true segment end times [s]."""

    demo: Demonstration
    truth: tuple[Category, ...]
    ends: tuple[float, ...]


def _rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rx(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _profile(n: int) -> np.ndarray:
    """0 -> 1 over ``n + 1`` samples with a raised-cosine speed (not minimum jerk)."""
    u = np.linspace(0.0, 1.0, n + 1)
    return u - np.sin(2.0 * math.pi * u) / (2.0 * math.pi)


def _arc(rng: np.random.Generator, start: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Positions along a circular arc from ``start``: a random radius (8-20 cm), a turn of
    40-90 degrees about a tilted axis, travelled with the progress ``s``."""
    radius = rng.uniform(0.08, 0.20)
    sweep = math.radians(rng.uniform(40.0, 90.0)) * rng.choice([-1.0, 1.0])
    tilt = _rx(rng.uniform(-0.6, 0.6)) @ _rz(rng.uniform(0.0, 2.0 * math.pi))
    centre = start - tilt @ np.array([radius, 0.0, 0.0])
    angles = sweep * s
    local = np.column_stack([radius * np.cos(angles), radius * np.sin(angles), 0.0 * angles])
    return centre + local @ tilt.T


def _frames(p: np.ndarray, r: np.ndarray) -> np.ndarray:
    out = np.zeros((len(p), 4, 4))
    out[:, :3, :3] = r
    out[:, :3, 3] = p
    out[:, 3, 3] = 1.0
    return out


def _move(rng: np.random.Generator, m: np.ndarray, s: np.ndarray) -> np.ndarray:
    """(N, 4, 4) poses of a hand that moves from ``m`` along an arc and turns about z by
    up to 25 degrees, with the progress ``s``."""
    p = _arc(rng, m[:3, 3], s)
    turn = math.radians(rng.uniform(-25.0, 25.0))
    r = np.array([_rz(turn * si) @ m[:3, :3] for si in s])
    return _frames(p, r)


def _rest(m: np.ndarray, n: int) -> np.ndarray:
    return np.repeat(m[None], n, axis=0)


def _rpy(r: np.ndarray) -> np.ndarray:
    pitch = -np.arcsin(np.clip(r[:, 2, 0], -1.0, 1.0))
    roll = np.arctan2(r[:, 2, 1], r[:, 2, 2])
    yaw = np.arctan2(r[:, 1, 0], r[:, 0, 0])
    return np.column_stack([roll, pitch, yaw])


def _noisy(rng: np.random.Generator, m: np.ndarray) -> np.ndarray:
    p = m[:, :3, 3] + rng.normal(0.0, NOISE_M, (len(m), 3))
    out = []
    for mi in m:
        axis = rng.normal(0.0, NOISE_RAD, 3)
        theta = float(np.linalg.norm(axis))
        k = axis / max(theta, 1e-12)
        kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        noise = np.eye(3) + math.sin(theta) * kx + (1 - math.cos(theta)) * kx @ kx
        out.append(noise @ mi[:3, :3])
    return np.column_stack([p, _rpy(np.array(out))])


def _segment(
    rng: np.random.Generator, category: Category, pose: dict[Hand, np.ndarray], n: int
) -> dict[Hand, np.ndarray]:
    """Both hands' (n + 1, 4, 4) poses over one segment of ``category``."""
    s = _profile(n)
    left, right = pose[Hand.LEFT], pose[Hand.RIGHT]
    if category in (Category.UNI_L, Category.UNI_R):
        hand = Hand.LEFT if category is Category.UNI_L else Hand.RIGHT
        return {hand: _move(rng, pose[hand], s), hand.other: _rest(pose[hand.other], n + 1)}
    if category is Category.UNCOORD_BI:
        return {Hand.LEFT: _move(rng, left, s), Hand.RIGHT: _move(rng, right, s)}
    if category is Category.SYM:
        centre = np.eye(4)
        centre[:3, 3] = 0.5 * (left[:3, 3] + right[:3, 3])
        body = _move(rng, centre, s)
        inv = np.linalg.inv(centre)
        return {Hand.LEFT: body @ (inv @ left), Hand.RIGHT: body @ (inv @ right)}
    leader = Hand.LEFT if category is Category.ASYM_R_DOM else Hand.RIGHT
    lead = _move(rng, pose[leader], s) if rng.random() < 0.6 else _rest(pose[leader], n + 1)
    rel0 = np.linalg.inv(pose[leader]) @ pose[leader.other]
    # the follower works along a line in its leader's frame (5-10 cm, towards it)
    d = -rel0[:3, 3] / np.linalg.norm(rel0[:3, 3]) + rng.normal(0.0, 0.4, 3)
    d *= rng.uniform(0.05, 0.10) / np.linalg.norm(d)
    rel = np.repeat(rel0[None], n + 1, axis=0)
    rel[:, :3, 3] += s[:, None] * d
    return {leader: lead, leader.other: lead @ rel}


def _holds(rng: np.random.Generator, categories: list[Category]) -> list[dict[Hand, str | None]]:
    """What each hand holds per segment: a tray in both hands for ``sym``, a board in the
    leader's hand (a knife in the follower's half of the time) for an asymmetric segment,
    a cup in an acting hand a third of the time otherwise; a hand may switch objects."""
    out: list[dict[Hand, str | None]] = []
    count = 0
    for c in categories:
        count += 1
        held: dict[Hand, str | None] = {Hand.LEFT: None, Hand.RIGHT: None}
        if c is Category.SYM:
            held = {Hand.LEFT: f"tray{count}", Hand.RIGHT: f"tray{count}"}
        elif c in (Category.ASYM_L_DOM, Category.ASYM_R_DOM):
            leader = Hand.LEFT if c is Category.ASYM_R_DOM else Hand.RIGHT
            held[leader] = f"board{count}"
            if rng.random() < 0.5:
                held[leader.other] = f"knife{count}"
        else:
            acting = {
                Category.UNI_L: (Hand.LEFT,),
                Category.UNI_R: (Hand.RIGHT,),
                Category.UNCOORD_BI: (Hand.LEFT, Hand.RIGHT),
            }[c]
            for hand in acting:
                if rng.random() < 1 / 3:
                    held[hand] = f"cup{count}{hand.value[0]}"
        out.append(held)
    return out


def generate(seed: int, objects: bool = True) -> Generated:
    """One demonstration of 3-5 segments of 2-5 s (module docstring)."""
    rng = np.random.default_rng(seed)
    pose = {
        Hand.LEFT: _frames(np.array([[0.45, 0.20, 0.12]]), np.eye(3)[None])[0],
        Hand.RIGHT: _frames(np.array([[0.45, -0.20, 0.12]]), np.eye(3)[None])[0],
    }
    categories = [DRAWN[int(rng.integers(len(DRAWN)))] for _ in range(int(rng.integers(3, 6)))]
    holds = _holds(rng, categories)
    rows: dict[Hand, list[np.ndarray]] = {Hand.LEFT: [], Hand.RIGHT: []}
    names: dict[Hand, list[str | None]] = {Hand.LEFT: [], Hand.RIGHT: []}
    truth: list[Category] = []
    ends: list[float] = []
    t_end = 0.0
    for k, c in enumerate(categories):
        n = int(round(rng.uniform(2.0, 5.0) * RATE_HZ))
        poses = _segment(rng, c, pose, n)
        first = 0 if k == 0 else 1
        # a grasp is recorded 0.2-0.8 s into the segment half of the time
        late = {h: (rng.uniform(0.2, 0.8) if rng.random() < 0.5 else 0.0) for h in rows}
        for i in range(first, n + 1):
            for hand in rows:
                rows[hand].append(poses[hand][i])
                name = holds[k][hand]
                new = k == 0 or holds[k - 1][hand] != name
                names[hand].append(None if new and i / RATE_HZ < late[hand] else name)
            truth.append(c)
        pose = {hand: poses[hand][-1] for hand in rows}
        t_end += n / RATE_HZ
        ends.append(round(t_end, 6))
    t = np.arange(len(truth)) / RATE_HZ
    left = _noisy(rng, np.array(rows[Hand.LEFT]))
    right = _noisy(rng, np.array(rows[Hand.RIGHT]))
    held = {h: tuple(names[h]) for h in rows} if objects else None
    return Generated(Demonstration(t, left, right, held), tuple(truth), tuple(ends))
