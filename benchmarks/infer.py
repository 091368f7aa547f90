"""Accuracy of ``bimanual infer`` on demonstrations made from known tasks, against baselines.

    python -m benchmarks.infer [--json] [--random N] [--seed S] [--repeat K]

Demonstrations: every bundled task in which some hand moves in every segment (all but
``scenario-unimanual``, whose hand holds a pose against pushes) and ``N`` (default 100)
randomly composed tasks of 3-8 segments, categories drawn uniformly from all seven, 1.5-4 s
each, with random motions that fit the category:

* ``uni_*`` moves one hand, the other rests;
* ``uncoord_bi``: two tasks of their own, each hand in its own half of the workspace
  (|y| >= 8 cm on its side);
* ``loosely``: no contact, but the hand with the relative goal ends next to the other hand
  (8-16 cm from its goal, on its own side: pour next to the cup), heading there while the
  other hand moves a little on a global trajectory; a random sync mode;
* asymmetric: the follower moves in its leader's frame while the leader rests or moves;
* ``sym`` moves the pair rigidly.

Each task's motion plan (:class:`controller.trajectory.TaskPlan`: piecewise minimum-jerk
through the waypoints, which is what the controller tracks in an unperturbed run) is
sampled at 50 Hz and 2 mm (per axis) / 1 degree (per axis) Gaussian noise is added. The
objects the hands hold are derived from the categories where the task names none: ``sym``
holds one object in both hands, an asymmetric leader holds the reference object and its
follower a tool half of the time, an acting hand of another category holds something a
third of the time; a hand keeps its object into the next segment where it holds one there,
or (chance ``SWITCH_P``) takes another one straight away, without a release; a new grasp is
recorded late half of the time (the object column starts 0.1-0.4 s into the segment, so a
hold starts mid-segment and, in the first segment, mid-demonstration).

Each demonstration is inferred with the object columns (``frame_accuracy_objects``) and
without (``frame_accuracy``, default ``prefer free``; ``frame_accuracy_prefer_coupled``).
The default is also scored by ``coverage_free``: the share of frames whose true category
is the chosen one or a listed alternative of a segment marked ambiguous, with
``ambiguous_share_free`` (frames in ambiguous segments) and
``most_alternatives_ambiguous``. Every task inferred with objects is validated as
``bimanual validate`` reads its file (no robot: spatial and temporal checks):
``valid_objects`` counts those that pass, ``invalid_objects`` names the first problems.
Reported: frame-wise category accuracy, boundary errors [s] (each true boundary between two
*different* categories, to the nearest inferred boundary; boundaries between two segments of
one category cannot be seen and are not scored), the accuracy of each hand's (trajectory,
goal) types per frame, and the confusion matrix (rows: truth, columns: inferred; frames, with
objects). Baselines from the same run: the per-sample most probable category without the
segmentation (``baseline_framewise``, with its segment count per demonstration) and the
majority category (``baseline_majority``).

Without objects two kinds of frame cannot be told apart by any method:
``ceiling_without_objects`` is the accuracy left once they are counted wrong. ``sym``
frames are parallel motion, which is ambiguous and read as ``uncoord_bi`` unless ``prefer
coupled`` is asked for; an asymmetric follower whose leader does not move (the leader
moves less than 1 cm in the segment) makes the same motion as a unimanual hand, and
``uni_*`` is twice as frequent. ``ceiling_without_objects_prefer_coupled`` counts only the
second kind.

``--repeat K`` also runs the random set for seeds ``S .. S+K-1`` and reports the mean,
least and largest of the headline measures (``repeat``): one seed's 100 demonstrations
leave about +-1.5 points of seed-to-seed spread.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time

import numpy as np

from bimanual.inference import inference_problems
from controller.trajectory import TaskPlan
from spatial_graph.bundled import bundled_task_names, load_bundled
from spatial_graph.demonstration import Demonstration
from spatial_graph.infer import CATEGORIES, Inference, infer
from spatial_graph.model import HandSpec, Pose, Segment, Task, Waypoint
from spatial_graph.validate import spatial_problems
from spatial_graph.vocabulary import (
    DEFAULT_TYPES,
    Category,
    Grounding,
    Hand,
    SpatialType,
    Sync,
)

RATE_HZ = 50.0
NOISE_POS_M = 0.002
NOISE_ROT_RAD = math.radians(1.0)
#: The goals, row by row: accuracy with objects, without them under ``prefer coupled``,
#: the default's coverage (chosen, or listed by an ambiguous segment), the share of tasks
#: with objects that validate, the median boundary error [s].
GOALS = {
    "frame_accuracy_objects": 0.95,
    "frame_accuracy_prefer_coupled": 0.85,
    "coverage_free": 0.95,
    "valid_share_objects": 1.0,
    "boundary_median_s": 0.15,
}
#: Chance that a hand holding its own object takes another one straight away (no release
#: in the recording), and that a grasp is recorded late: the object column starts
#: ``GRASP_DELAY_S`` into the segment, as a gripper closes after the hand arrives.
SWITCH_P = 0.25
GRASP_LATE_P = 0.5
GRASP_DELAY_S = (0.1, 0.4)
S = SpatialType
LO = np.array([0.28, -0.40, -0.10])  # workspace box [m]
HI = np.array([0.65, 0.40, 0.30])


def _rot(axis_angle: np.ndarray) -> np.ndarray:
    theta = float(np.linalg.norm(axis_angle))
    if theta < 1e-12:
        return np.eye(3)
    k = axis_angle / theta
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(theta) * kx + (1 - math.cos(theta)) * kx @ kx


def _rpy(r: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (XYZ extrinsic, R = Rz Ry Rx) of rotation matrices (N, 3, 3)."""
    pitch = -np.arcsin(np.clip(r[:, 2, 0], -1.0, 1.0))
    roll = np.arctan2(r[:, 2, 1], r[:, 2, 2])
    yaw = np.arctan2(r[:, 1, 0], r[:, 0, 0])
    return np.column_stack([roll, pitch, yaw])


def _pose(m: np.ndarray) -> Pose:
    return Pose.from_matrix(m)


def _matrix(p: np.ndarray, r: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = p
    return m


def _random_step(
    rng: np.random.Generator, m: np.ndarray, reach: float, half: Hand | None = None
) -> np.ndarray:
    """``m`` moved by a random displacement of ``reach``-ish metres and up to 20 degrees,
    kept in the workspace box (and in ``half``'s side of it, |y| >= 0.08 m, if given)."""
    d = rng.normal(size=3)
    d *= rng.uniform(0.5, 1.0) * reach / np.linalg.norm(d)
    lo, hi = LO.copy(), HI.copy()
    if half is Hand.LEFT:
        lo[1] = 0.08
    elif half is Hand.RIGHT:
        hi[1] = -0.08
    p = np.clip(m[:3, 3] + d, lo, hi)
    r = _rot(rng.normal(size=3) * math.radians(8.0)) @ m[:3, :3]
    return _matrix(p, r)


def _next_to(rng: np.random.Generator, other: np.ndarray, m: np.ndarray) -> np.ndarray:
    """A pose 8-16 cm from ``other``, on the side where ``m`` is, turned up to ~20 degrees
    from ``m``: a goal relative to the other hand."""
    away = m[:3, 3] - other[:3, 3]
    away /= max(float(np.linalg.norm(away)), 1e-9)
    d = away + rng.normal(0.0, 0.3, 3)
    d *= rng.uniform(0.08, 0.16) / np.linalg.norm(d)
    p = np.clip(other[:3, 3] + d, LO, HI)
    r = _rot(rng.normal(size=3) * math.radians(8.0)) @ m[:3, :3]
    return _matrix(p, r)


def random_task(rng: np.random.Generator, index: int) -> Task:
    """A task of 3-8 random segments whose motions fit their categories."""
    pose = {
        Hand.LEFT: _matrix(np.array([0.42, 0.22, 0.10]), np.eye(3)),
        Hand.RIGHT: _matrix(np.array([0.42, -0.22, 0.10]), np.eye(3)),
    }
    start = (_pose(pose[Hand.LEFT]), _pose(pose[Hand.RIGHT]))
    segments = []
    for k in range(int(rng.integers(3, 9))):
        category = CATEGORIES[int(rng.integers(len(CATEGORIES)))]
        duration = round(float(rng.uniform(1.5, 4.0)), 2)
        n_wp = int(rng.integers(1, 4))
        times = [round(duration * (i + 1) / n_wp, 6) for i in range(n_wp)]
        wps: dict[Hand, list[np.ndarray]] = {Hand.LEFT: [], Hand.RIGHT: []}
        types = dict(DEFAULT_TYPES.get(category, {}))
        grounding = sync = None
        if category in (Category.UNI_L, Category.UNI_R):
            hand = Hand.LEFT if category is Category.UNI_L else Hand.RIGHT
            m = pose[hand]
            for _ in times:
                m = _random_step(rng, m, 0.10)
                wps[hand].append(m)
        elif category is Category.UNCOORD_BI:
            # two unrelated tasks: each hand works in its own half of the workspace
            for hand in (Hand.LEFT, Hand.RIGHT):
                m = pose[hand]
                for _ in times:
                    m = _random_step(rng, m, 0.10, half=hand)
                    wps[hand].append(m)
        elif category is Category.LOOSELY:
            # no contact, but the relative hand's goal is a pose next to the other hand's
            # goal (pour next to the cup, bring a part to the fixture): it approaches it
            rel = Hand.RIGHT if rng.random() < 0.5 else Hand.LEFT
            types = {rel: (S.GLOBAL, S.RELATIVE), rel.other: (S.GLOBAL, S.GLOBAL)}
            sync = Sync(("none", "start", "end", "both")[int(rng.integers(4))])
            m = pose[rel.other]
            for _ in times:
                m = _random_step(rng, m, 0.06)
                wps[rel.other].append(m)
            goal = _next_to(rng, wps[rel.other][-1], pose[rel])
            p0 = pose[rel][:3, 3]
            for i, _ in enumerate(times):
                u = (i + 1) / len(times)
                p = p0 + u * (goal[:3, 3] - p0)
                if i + 1 < len(times):
                    p = np.clip(p + rng.normal(0.0, 0.01, 3), LO, HI)
                wps[rel].append(_matrix(p, goal[:3, :3]))
        elif category is Category.SYM:
            grounding = Grounding.LEADER_SWITCH
            centre = 0.5 * (pose[Hand.LEFT][:3, 3] + pose[Hand.RIGHT][:3, 3])
            g = _matrix(centre, np.eye(3))
            g_inv = np.linalg.inv(g)
            for _ in times:
                g = _random_step(rng, g, 0.10)
                for hand in (Hand.LEFT, Hand.RIGHT):
                    wps[hand].append(g @ g_inv @ pose[hand])
        else:  # asymmetric: the leader holds the reference, the follower acts relative to it
            leader = Hand.LEFT if category is Category.ASYM_R_DOM else Hand.RIGHT
            follower = leader.other
            rel = np.linalg.inv(pose[leader]) @ pose[follower]
            lead = pose[leader]
            moves = rng.random() < 0.5
            for _ in times:
                if moves:
                    lead = _random_step(rng, lead, 0.06)
                wps[leader].append(lead)
                step = rng.normal(size=3)
                step *= rng.uniform(0.04, 0.08) / np.linalg.norm(step)
                rel = rel.copy()
                rel[:3, 3] += step
                follow = lead @ rel
                follow[:3, 3] = np.clip(follow[:3, 3], LO, HI)
                rel = np.linalg.inv(lead) @ follow
                wps[follower].append(follow)
        specs = {}
        for hand in (Hand.LEFT, Hand.RIGHT):
            trajectory, goal = types[hand]
            waypoints = tuple(Waypoint(t, _pose(m)) for t, m in zip(times, wps[hand], strict=False))
            specs[hand] = HandSpec(trajectory, goal, waypoints)
            if wps[hand]:
                pose[hand] = _pose(wps[hand][-1]).matrix()
        segments.append(
            Segment(
                f"{category.value} {k + 1}",
                category,
                duration,
                specs[Hand.LEFT],
                specs[Hand.RIGHT],
                grounding=grounding,
                sync=sync,
            )
        )
    task = Task(f"random-{index}", start[0], start[1], tuple(segments))
    problems = spatial_problems(task)
    if problems:
        raise RuntimeError(f"generated an invalid task: {problems[0].describe()}")
    return task


def _holds(task: Task, rng: np.random.Generator) -> list[dict[Hand, str | None]]:
    """What each hand holds per segment: the task's own ``hold`` where it has one, else
    derived from the categories (module docstring)."""
    out: list[dict[Hand, str | None]] = []
    previous: dict[Hand, str | None] = {Hand.LEFT: None, Hand.RIGHT: None}
    counter = 0

    def new(prefix: str) -> str:
        nonlocal counter
        counter += 1
        return f"{prefix}{counter}"

    own = any(not seg.hold.empty for seg in task.segments)  # the task names its objects
    for seg in task.segments:
        if own:
            held = {h: seg.hold.of(h) for h in (Hand.LEFT, Hand.RIGHT)}
            out.append(held)
            previous = held
            continue
        c = seg.category
        held = {Hand.LEFT: None, Hand.RIGHT: None}
        if c is Category.SYM:
            shared = previous[Hand.LEFT] if previous[Hand.LEFT] == previous[Hand.RIGHT] else None
            name = shared or new("object")
            held = {Hand.LEFT: name, Hand.RIGHT: name}
        elif c in (Category.ASYM_L_DOM, Category.ASYM_R_DOM):
            leader = Hand.LEFT if c is Category.ASYM_R_DOM else Hand.RIGHT
            switch = rng.random() < SWITCH_P  # a new reference, straight from the old one
            held[leader] = (None if switch else previous[leader]) or new("reference")
            if rng.random() < 0.5:
                held[leader.other] = new("tool")
        else:
            for hand in (Hand.LEFT, Hand.RIGHT):
                if seg.hand(hand).acts and rng.random() < 1 / 3:
                    keep = previous[hand] is not None and previous[hand] != previous[hand.other]
                    keep = keep and rng.random() >= SWITCH_P  # or it takes another one
                    held[hand] = previous[hand] if keep else new("item")
        out.append(held)
        previous = held
    return out


def _grasp_delays(
    holds: list[dict[Hand, str | None]], task: Task, rng: np.random.Generator
) -> list[dict[Hand, float]]:
    """Per segment and hand, how late [s] into the segment its object column starts: for
    a new grasp (the hand held something else or nothing before), with chance
    ``GRASP_LATE_P`` a delay drawn from ``GRASP_DELAY_S`` (at most a third of the segment),
    else 0. The hand holds nothing until then, so the hold starts mid-segment."""
    out = []
    previous: dict[Hand, str | None] = {Hand.LEFT: None, Hand.RIGHT: None}
    for held, seg in zip(holds, task.segments, strict=True):
        delay = {}
        for hand in (Hand.LEFT, Hand.RIGHT):
            new = held[hand] is not None and held[hand] != previous[hand]
            late = new and rng.random() < GRASP_LATE_P
            cap = seg.duration / 3
            delay[hand] = min(float(rng.uniform(*GRASP_DELAY_S)), cap) if late else 0.0
        out.append(delay)
        previous = held
    return out


def demonstrate(
    task: Task, rng: np.random.Generator
) -> tuple[Demonstration, np.ndarray, list[Segment]]:
    """A noisy 50 Hz demonstration of ``task``'s plan, with object columns; also the true
    segment index per sample and the segments."""
    plan = TaskPlan(task)
    holds = _holds(task, rng)
    late = _grasp_delays(holds, task, rng)
    rows: dict[Hand, list[np.ndarray]] = {Hand.LEFT: [], Hand.RIGHT: []}
    names: dict[Hand, list[str | None]] = {Hand.LEFT: [], Hand.RIGHT: []}
    truth = []
    times = []
    t0 = 0.0
    dt = 1.0 / RATE_HZ
    for k, seg in enumerate(task.segments):
        n = int(round(seg.duration * RATE_HZ))
        first = 0 if k == 0 else 1
        for i in range(first, n + 1):
            phi = i / n
            times.append(t0 + i * dt)
            truth.append(k)
            for hand in (Hand.LEFT, Hand.RIGHT):
                rows[hand].append(plan.desired(k, hand, phi))
                grasped = i * dt >= late[k][hand]
                names[hand].append(holds[k][hand] if grasped else None)
        t0 += n * dt
    t = np.array(times)
    arrays = {}
    for hand in (Hand.LEFT, Hand.RIGHT):
        m = np.array(rows[hand])
        p = m[:, :3, 3] + rng.normal(0.0, NOISE_POS_M, (len(t), 3))
        noise = rng.normal(0.0, NOISE_ROT_RAD, (len(t), 3))
        r = np.array([_rot(n) @ mi[:3, :3] for n, mi in zip(noise, m, strict=True)])
        arrays[hand] = np.column_stack([p, _rpy(r)])
    objects = {hand: tuple(names[hand]) for hand in (Hand.LEFT, Hand.RIGHT)}
    demo = Demonstration(t, arrays[Hand.LEFT], arrays[Hand.RIGHT], objects)
    return demo, np.array(truth), list(task.segments)


def _shows_motion(task: Task, least_m: float = 0.01) -> bool:
    """Whether some hand moves at least ``least_m`` [m] in every segment of ``task``'s plan:
    a segment in which no hand moves (a pose held against pushes) shows no category."""
    plan = TaskPlan(task)
    for k in range(len(task.segments)):
        reach = 0.0
        for hand in (Hand.LEFT, Hand.RIGHT):
            p = np.array([plan.desired(k, hand, phi)[:3, 3] for phi in np.linspace(0, 1, 21)])
            reach = max(reach, float(np.max(np.linalg.norm(p - p[0], axis=1))))
        if reach < least_m:
            return False
    return True


def _still_leaders(task: Task, least_m: float = 0.01) -> set[int]:
    """0-based indices of the asymmetric segments whose leader moves less than ``least_m``
    [m] (its follower then moves like a unimanual hand)."""
    plan = TaskPlan(task)
    out = set()
    for k, seg in enumerate(task.segments):
        if seg.category not in (Category.ASYM_L_DOM, Category.ASYM_R_DOM):
            continue
        leader = Hand.LEFT if seg.category is Category.ASYM_R_DOM else Hand.RIGHT
        p = np.array([plan.desired(k, leader, phi)[:3, 3] for phi in np.linspace(0, 1, 21)])
        if float(np.max(np.linalg.norm(p - p[0], axis=1))) < least_m:
            out.add(k)
    return out


def _without_objects(demo: Demonstration) -> Demonstration:
    return Demonstration(demo.t, demo.left, demo.right)


def _boundary_errors(
    truth: np.ndarray, segs: list[Segment], t: np.ndarray, ends: list[float]
) -> list[float]:
    errors = []
    inferred = np.array(ends[:-1]) if len(ends) > 1 else np.array([])
    for k in range(1, len(segs)):
        if segs[k].category is segs[k - 1].category:
            continue
        tb = float(t[np.flatnonzero(truth == k)[0]])
        errors.append(float(np.min(np.abs(inferred - tb))) if len(inferred) else float("inf"))
    return errors


def _types_of(seg: Segment) -> dict[Hand, tuple[SpatialType, SpatialType]]:
    return {h: (seg.hand(h).trajectory, seg.hand(h).goal) for h in (Hand.LEFT, Hand.RIGHT)}


def _median(values: list[float]) -> float | None:
    """Median of ``values``, a missed boundary (no inferred one at all) counting as infinite."""
    return round(statistics.median(values), 4) if values else None


def _except(confusion: np.ndarray, category: Category) -> float:
    """Frame accuracy over the frames whose true category is not ``category``."""
    keep = [i for i, c in enumerate(CATEGORIES) if c is not category]
    sub = confusion[np.ix_(keep, range(len(CATEGORIES)))]
    return round(float(sum(confusion[i, i] for i in keep) / max(sub.sum(), 1)), 4)


def _finite_max(values: list[float]) -> float | None:
    finite = [v for v in values if math.isfinite(v)]
    return round(max(finite), 4) if finite else None


def _coverage(result: Inference, t: np.ndarray, truth: np.ndarray) -> tuple[int, int, int]:
    """Frames whose true category is the chosen one or a listed alternative of an
    ambiguous segment, frames in ambiguous segments, and the most alternatives an
    ambiguous segment lists."""
    ends = [s.end_s for s in result.segments]
    seg_of = np.clip(np.searchsorted(ends, t, side="left"), 0, len(ends) - 1)
    covered = marked = 0
    for k, seg in enumerate(result.segments):
        mine = seg_of == k
        ok = {CATEGORIES.index(seg.category)}
        if seg.ambiguous:
            ok |= {CATEGORIES.index(c) for c, _ in seg.alternatives}
            marked += int(mine.sum())
        covered += int(np.isin(truth[mine], list(ok)).sum())
    alts = max((len(s.alternatives) for s in result.segments if s.ambiguous), default=0)
    return covered, marked, alts


def evaluate(tasks: list[tuple[str, Task]], seed: int) -> dict[str, object]:
    """Run every demonstration three ways and the baselines; the JSON of the module docstring."""
    rng = np.random.default_rng(seed)
    k = len(CATEGORIES)
    confusion = np.zeros((k, k), dtype=np.int64)
    confusion_no = np.zeros((k, k), dtype=np.int64)
    hits = {"objects": 0, "free": 0, "coupled": 0, "framewise": 0, "majority": 0}
    type_hits = 0
    frames = 0
    boundaries: list[float] = []
    boundaries_no: list[float] = []
    framewise_segments = []
    inferred_segments = []
    true_segments = []
    seconds = 0.0
    failures = []
    blind_free = 0
    blind_coupled = 0
    covered = 0
    ambiguous_frames = 0
    most_alternatives = 0
    valid = 0
    invalid: list[dict[str, object]] = []
    for name, task in tasks:
        demo, truth, segs = demonstrate(task, rng)
        true_cat = np.array([CATEGORIES.index(segs[i].category) for i in truth])
        n = len(truth)
        frames += n
        still = _still_leaders(task)
        for k, seg in enumerate(segs):
            count = int(np.sum(truth == k))
            if seg.category is Category.SYM:
                blind_free += count
            elif k in still:
                blind_free += count
                blind_coupled += count
        start = time.perf_counter()
        with_obj = infer(demo)
        seconds += time.perf_counter() - start
        bare = _without_objects(demo)
        free = infer(bare)
        coupled = infer(bare, prefer="coupled")
        problems = inference_problems(with_obj, name)
        valid += not problems
        if problems:
            invalid.append({"demo": name, "problem": problems[0].describe()})
        cover, marked, alts = _coverage(free, demo.t, true_cat)
        covered += cover
        ambiguous_frames += marked
        most_alternatives = max(most_alternatives, alts)
        for key, result in (("objects", with_obj), ("free", free), ("coupled", coupled)):
            pred = np.array([CATEGORIES.index(c) for c in result.category_at(demo.t)])
            hits[key] += int(np.sum(pred == true_cat))
            if key == "objects":
                np.add.at(confusion, (true_cat, pred), 1)
                acc = float(np.mean(pred == true_cat))
                if acc < 0.8:
                    failures.append({"demo": name, "frame_accuracy": round(acc, 3)})
                ends = [s.end_s for s in result.segments]
                boundaries += _boundary_errors(truth, segs, demo.t, ends)
                seg_of = np.clip(np.searchsorted(ends, demo.t, side="left"), 0, len(ends) - 1)
                for i in range(n):
                    inferred = result.segments[int(seg_of[i])]
                    want = _types_of(segs[truth[i]])
                    type_hits += int(inferred.left == want[Hand.LEFT])
                    type_hits += int(inferred.right == want[Hand.RIGHT])
                inferred_segments.append(len(result.segments))
                true_segments.append(len(segs))
            if key == "free":
                np.add.at(confusion_no, (true_cat, pred), 1)
                ends = [s.end_s for s in result.segments]
                boundaries_no += _boundary_errors(truth, segs, demo.t, ends)
        framewise = np.argmax(with_obj.posteriors, axis=1)
        hits["framewise"] += int(np.sum(framewise == true_cat))
        framewise_segments.append(int(np.count_nonzero(np.diff(framewise))) + 1)
        hits["majority"] += int(np.sum(true_cat == CATEGORIES.index(Category.UNCOORD_BI)))
    finite = [b for b in boundaries if math.isfinite(b)]
    return {
        "demos": len(tasks),
        "frames": frames,
        "frame_accuracy": round(hits["free"] / frames, 4),
        "frame_accuracy_prefer_coupled": round(hits["coupled"] / frames, 4),
        "frame_accuracy_objects": round(hits["objects"] / frames, 4),
        "coverage_free": round(covered / frames, 4),
        "ambiguous_share_free": round(ambiguous_frames / frames, 4),
        "most_alternatives_ambiguous": most_alternatives,
        "valid_objects": valid,
        "valid_share_objects": round(valid / len(tasks), 4),
        "invalid_objects": invalid[:10],
        "boundary_median_s": round(statistics.median(finite), 4) if finite else None,
        "boundary_p90_s": round(float(np.percentile(finite, 90)), 4) if finite else None,
        "boundary_max_s": round(max(finite), 4) if finite else None,
        "boundaries": len(boundaries),
        "boundary_median_s_without_objects": _median(boundaries_no),
        "boundary_max_s_without_objects": _finite_max(boundaries_no),
        "boundaries_missed": len(boundaries) - len(finite),
        "type_accuracy": round(type_hits / (2 * frames), 4),
        "segments_true_mean": round(statistics.mean(true_segments), 2),
        "segments_inferred_mean": round(statistics.mean(inferred_segments), 2),
        "ceiling_without_objects": round(1.0 - blind_free / frames, 4),
        "ceiling_without_objects_prefer_coupled": round(1.0 - blind_coupled / frames, 4),
        "baseline_framewise": round(hits["framewise"] / frames, 4),
        "baseline_framewise_segments_mean": round(statistics.mean(framewise_segments), 1),
        "baseline_majority": round(hits["majority"] / frames, 4),
        "infer_seconds_per_demo": round(seconds / len(tasks), 4),
        "categories": [c.value for c in CATEGORIES],
        "confusion": confusion.tolist(),
        "confusion_without_objects": confusion_no.tolist(),
        "frame_accuracy_objects_except_loosely": _except(confusion, Category.LOOSELY),
        "frame_accuracy_except_loosely": _except(confusion_no, Category.LOOSELY),
        "per_category_accuracy_objects": {
            c.value: round(float(confusion[i, i] / max(confusion[i].sum(), 1)), 3)
            for i, c in enumerate(CATEGORIES)
        },
        "per_category_accuracy": {
            c.value: round(float(confusion_no[i, i] / max(confusion_no[i].sum(), 1)), 3)
            for i, c in enumerate(CATEGORIES)
        },
        "worst": sorted(failures, key=lambda f: f["frame_accuracy"])[:10],
    }


REPEATED = (
    "frame_accuracy_objects",
    "frame_accuracy",
    "frame_accuracy_prefer_coupled",
    "coverage_free",
    "ambiguous_share_free",
    "most_alternatives_ambiguous",
    "valid_share_objects",
    "boundary_median_s",
    "boundary_median_s_without_objects",
)


def _random_set(seed: int, n: int) -> list[tuple[str, Task]]:
    rng = np.random.default_rng(seed + 1)
    return [(f"random-{i}", random_task(rng, i)) for i in range(n)]


def main() -> None:
    """Run the benchmark; print a table or (``--json``) one JSON object."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--random", type=int, default=100, help="randomly composed tasks")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=1, help="seeds for the random set's spread")
    args = ap.parse_args()
    if args.random < 1 or args.repeat < 1:
        ap.error("--random and --repeat must be at least 1")
    bundled = [
        (name, task) for name in bundled_task_names() if _shows_motion(task := load_bundled(name))
    ]
    random = _random_set(args.seed, args.random)
    out: dict[str, object] = {
        "seed": args.seed,
        "all": evaluate(bundled + random, args.seed),
        "bundled": evaluate(bundled, args.seed),
        "random": evaluate(random, args.seed),
        "goals": GOALS,
    }
    if args.repeat > 1:
        runs = [out["random"]] + [
            evaluate(_random_set(s, args.random), s)
            for s in range(args.seed + 1, args.seed + args.repeat)
        ]
        out["repeat"] = {
            "seeds": list(range(args.seed, args.seed + args.repeat)),
            **{
                key: {
                    "mean": round(statistics.mean(r[key] for r in runs), 4),  # type: ignore[index]
                    "min": min(r[key] for r in runs),  # type: ignore[index]
                    "max": max(r[key] for r in runs),  # type: ignore[index]
                }
                for key in REPEATED
            },
        }
    if args.json:
        print(json.dumps(out, indent=2))
        return
    print(
        f"{'set':8} {'demos':>5} {'acc obj':>8} {'acc cpl':>8} {'cover':>6} {'ambig':>6} "
        f"{'alts':>4} {'valid':>9} {'acc':>6} {'bnd med':>8} {'bnd max':>8} {'types':>6} "
        f"{'frmwise':>8} {'majority':>8}"
    )
    for key in ("all", "bundled", "random"):
        r = out[key]
        print(
            f"{key:8} {r['demos']:5d} {r['frame_accuracy_objects']:8.3f} "
            f"{r['frame_accuracy_prefer_coupled']:8.3f} {r['coverage_free']:6.3f} "
            f"{r['ambiguous_share_free']:6.3f} {r['most_alternatives_ambiguous']:4d} "
            f"{str(r['valid_objects']) + '/' + str(r['demos']):>9} "
            f"{r['frame_accuracy']:6.3f} {r['boundary_median_s']:8.3f} "
            f"{r['boundary_max_s']:8.3f} {r['type_accuracy']:6.3f} {r['baseline_framewise']:8.3f} "
            f"{r['baseline_majority']:8.3f}"
        )
    r = out["all"]
    print(
        f"\nboundaries (all): {r['boundaries']} scored, median {r['boundary_median_s']} s, "
        f"p90 {r['boundary_p90_s']} s with objects; "
        f"median {r['boundary_median_s_without_objects']} s, "
        f"max {r['boundary_max_s_without_objects']} s without"
    )
    print(
        f"segments per demo: true {r['segments_true_mean']}, "
        f"inferred {r['segments_inferred_mean']}, "
        f"framewise baseline {r['baseline_framewise_segments_mean']}"
    )
    print("\nconfusion (all, objects given; rows truth, columns inferred):")
    names = [c[:10] for c in r["categories"]]
    print(" " * 11 + " ".join(f"{n:>10}" for n in names))
    for n, row in zip(names, r["confusion"], strict=True):
        print(f"{n:>10} " + " ".join(f"{v:10d}" for v in row))
    print(
        "accuracy on frames not truly loosely: "
        f"{r['frame_accuracy_objects_except_loosely']} with objects, "
        f"{r['frame_accuracy_except_loosely']} without"
    )
    print("per-category accuracy with objects:", r["per_category_accuracy_objects"])
    print("per-category accuracy without objects:", r["per_category_accuracy"])
    print("worst demos:", r["worst"])
    print("tasks with objects that do not validate:", r["invalid_objects"])
    print(
        f"ceiling without objects (sym and still-leader asymmetric frames lost): "
        f"{r['ceiling_without_objects']}, with prefer coupled "
        f"{r['ceiling_without_objects_prefer_coupled']}"
    )
    if "repeat" in out:
        rep = out["repeat"]
        print(f"\nrandom set over seeds {rep['seeds']}:")  # type: ignore[index]
        for key in REPEATED:
            m = rep[key]  # type: ignore[index]
            print(f"  {key:38} mean {m['mean']}  min {m['min']}  max {m['max']}")


if __name__ == "__main__":
    main()
