"""``infer`` with object columns writes tasks that validate: rigid holds, releases between
two objects, boundaries exactly where an object column changes; and the report of an
ambiguous segment says what the kinematics read and what chose."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from _demos import demonstration, phase, write_csv
from _demos_independent import generate

from bimanual import cli
from bimanual.inference import infer as infer_task
from bimanual.inference import inference_problems
from spatial_graph.demonstration import Demonstration
from spatial_graph.infer import DecisionParams, infer
from spatial_graph.infer.holds import RELEASE_S, insert_releases
from spatial_graph.loader import load_task
from spatial_graph.objects import entry_poses, relative_pose_change
from spatial_graph.vocabulary import Category, Hand

NOISE_M = 0.002
NOISE_RAD = math.radians(1.0)


def _lift(seed: int = 0) -> tuple[Demonstration, list[float]]:
    """Reach (each hand on its own), lift a tray in both hands, put it down and part."""
    return demonstration(
        [
            phase(2.0, left=(0.05, -0.06, 0.0), right=(0.05, 0.06, 0.0)),
            phase(3.0, left=(0.0, 0.0, 0.15), right=(0.0, 0.0, 0.15), hold=("tray", "tray")),
            phase(2.0, left=(0.0, 0.08, -0.05), right=(0.03, -0.08, 0.0)),
        ],
        noise_m=NOISE_M,
        noise_rad=NOISE_RAD,
        seed=seed,
    )


def _largest_relative_change(path_or_task: object) -> float:
    """The largest relative-pose change [m] of a held segment of a written task."""
    task = load_task(path_or_task) if isinstance(path_or_task, Path) else path_or_task
    entries = entry_poses({Hand.LEFT: task.start_left, Hand.RIGHT: task.start_right}, task.segments)
    worst = 0.0
    for seg, entry in zip(task.segments, entries, strict=True):
        if seg.hold.both is not None:
            change = relative_pose_change(seg, entry[Hand.LEFT], entry[Hand.RIGHT])
            assert change is not None
            worst = max(worst, change[0])
    return worst


def test_a_noisy_two_hand_hold_is_written_rigid(tmp_path: Path) -> None:
    demo, _ = _lift()
    result = infer_task(demo, name="lift")
    assert result.valid, [p.describe() for p in result.problems]
    held = [s for s in result.inference.segments if s.hold[Hand.LEFT] == "tray"]
    assert [s.category for s in held] == [Category.SYM]
    path = result.write(tmp_path / "lift.yaml")
    # the recording's 2 mm / 1 degree noise moves the raw relative pose by centimetres;
    # the written waypoints keep one fitted relative pose (rounding to micrometres left)
    assert _largest_relative_change(path) < 1e-5
    raw = np.linalg.norm(demo.left[:, :3] - demo.right[:, :3], axis=1)
    assert np.ptp(raw[100:250]) > 0.005  # the noise would have broken the rule


def test_an_object_switch_between_segments_gets_a_release(tmp_path: Path) -> None:
    demo, _ = demonstration(
        [
            phase(2.5, left=(0.08, 0.0, 0.05), hold=("cup", None)),
            phase(2.5, left=(-0.05, 0.05, 0.0), hold=("lid", None)),
        ],
        noise_m=NOISE_M,
        noise_rad=NOISE_RAD,
    )
    result = infer_task(demo, name="switch")
    assert result.valid, [p.describe() for p in result.problems]
    segs = result.inference.segments
    holds = [s.hold[Hand.LEFT] for s in segs]
    k = holds.index("lid")
    assert holds[k - 1] is None and holds[k - 2] == "cup"  # the release, in between
    release = segs[k - 1]
    first_lid = float(demo.t[list(demo.objects[Hand.LEFT]).index("lid")])  # type: ignore[index]
    assert release.end_s == pytest.approx(first_lid)  # the switch stays where the columns say
    assert release.duration == pytest.approx(RELEASE_S, abs=0.03)
    assert "release" in release.evidence
    assert any(f"release inserted at {first_lid:g} s" in note for note in result.notes)
    result.write(tmp_path / "switch.yaml")
    assert load_task(tmp_path / "switch.yaml").segments[k - 1].hold.of(Hand.LEFT) is None


def test_a_hold_that_starts_mid_demonstration_is_a_boundary(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # the hands move in parallel from the start, but the tray is held only from 2 s on:
    # the written task must not hold it before
    demo, _ = demonstration(
        [
            phase(2.0, left=(0.06, 0.0, 0.02), right=(0.06, 0.0, 0.02)),
            phase(3.0, left=(0.0, 0.05, 0.12), right=(0.0, 0.05, 0.12), hold=("tray", "tray")),
        ],
        noise_m=NOISE_M,
        noise_rad=NOISE_RAD,
    )
    csv = tmp_path / "late.csv"
    write_csv(demo, csv)
    out = tmp_path / "late.yaml"
    assert cli.main(["infer", str(csv), "--out", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    first_held = float(demo.t[list(demo.objects[Hand.LEFT]).index("tray")])  # type: ignore[index]
    starts = [s["start_s"] for s in doc["segments"]]
    assert first_held in starts
    for seg in doc["segments"]:
        expected = "tray" if seg["start_s"] >= first_held else None
        assert seg["hold"] == {"left": expected, "right": expected}
    assert out.exists() and _largest_relative_change(out) < 1e-5


def test_the_ambiguity_report_ranks_the_kinematic_reading_first(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    demo, _ = _lift()
    bare = Demonstration(demo.t, demo.left, demo.right)
    lift = next(s for s in infer(bare).segments if 2.5 < 0.5 * (s.start_s + s.end_s) < 4.5)
    assert lift.ambiguous and lift.category is Category.UNCOORD_BI
    readings = lift.evidence["readings"]
    assert readings[0]["category"] == "sym"  # type: ignore[index]
    assert readings[0]["confidence"] > lift.confidence  # type: ignore[index]
    assert len(lift.alternatives) <= 2 and lift.alternatives[0][0] is Category.SYM
    line = str(lift.evidence["ambiguity"])
    assert line.startswith("sym 0.") and line.endswith("chose uncoord_bi (--prefer free)")
    assert lift.evidence["chosen_by"] == "prefer free"
    coupled = next(
        s for s in infer(bare, prefer="coupled").segments if 2.5 < 0.5 * (s.start_s + s.end_s) < 4.5
    )
    assert coupled.category is Category.SYM and "--prefer coupled" in str(
        coupled.evidence["ambiguity"]
    )
    csv = tmp_path / "bare.csv"
    write_csv(bare, csv)
    assert cli.main(["infer", str(csv), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    for seg in doc["segments"]:
        if seg["ambiguous"]:
            assert len(seg["alternatives"]) <= 2
            assert seg["evidence"]["readings"][0]["confidence"] >= seg["confidence"]


def test_a_segment_decided_without_ambiguity_names_no_readings() -> None:
    demo, _ = _lift()
    for seg in infer(demo).segments:
        if not seg.ambiguous:
            assert "readings" not in seg.evidence and "chosen_by" not in seg.evidence


@pytest.mark.parametrize("seed", range(12))
def test_every_task_of_the_independent_generator_validates(seed: int) -> None:
    g = generate(seed)
    result = infer(g.demo)
    problems = inference_problems(result, f"independent-{seed}")
    assert not problems, [p.describe() for p in problems]
    # every change of an object column is a segment boundary
    objects = g.demo.objects
    assert objects is not None
    starts = {s.start_s for s in result.segments}
    for hand in (Hand.LEFT, Hand.RIGHT):
        names = objects[hand]
        for i in range(1, len(names) - 1):
            if names[i] != names[i - 1]:
                assert float(g.demo.t[i]) in starts, (hand, float(g.demo.t[i]))


def test_no_room_for_a_release_is_left_to_the_validation() -> None:
    demo, _ = demonstration(
        [phase(1.0, left=(0.05, 0.0, 0.0), hold=("a", None))]
        + [phase(1.0, left=(0.0, 0.05, 0.0), hold=("b", None))]
    )
    result = infer(demo)
    segs = list(result.segments[:1])
    one = (len(demo.t) - 1, len(demo.t))
    # a single-sample segment on either side: nothing to carve the release from
    single = [
        *segs,
        type(segs[0])(**{**segs[0].__dict__, "hold": {Hand.LEFT: "b", Hand.RIGHT: None}}),
    ]
    out, spans, releases = insert_releases(single, [(0, 1), one], demo.t)
    assert releases == [] and len(out) == 2


def test_the_drift_of_the_relative_pose_tells_a_rigid_pair_from_free_hands() -> None:
    from spatial_graph.infer import compute_features

    demo, _ = _lift()
    f = compute_features(demo)
    assert f.drift is not None
    lift = (demo.t > 2.8) & (demo.t < 4.2)  # the middle of the lift, both hands on the tray
    part = (demo.t > 5.6) & (demo.t < 6.4)  # parting, each hand on its own way
    assert float(np.median(f.drift[lift])) < 0.005
    assert float(np.median(f.drift[part])) > 0.02
    # the drift is steadier than the coupling speed on the rigid pair (the tracker noise)
    assert np.std(f.drift[lift]) < np.std(f.coupling_speed[lift])


def test_sym_needs_a_relative_pose_that_stays_rigid() -> None:
    # both hands rise 30 cm together, the right also slides 4 cm towards the left: parallel
    # enough to read as coupled (without the rule, prefer coupled takes sym), but not one
    # rigid body
    demo, _ = demonstration(
        [phase(3.0, left=(0.0, 0.0, 0.30), right=(0.0, 0.04, 0.30))],
        noise_m=NOISE_M,
        noise_rad=NOISE_RAD,
    )
    bare = Demonstration(demo.t, demo.left, demo.right)
    lax = DecisionParams(rigid_mm=1e9, rigid_deg=1e9)
    assert [s.category for s in infer(bare, prefer="coupled", decision=lax).segments] == [
        Category.SYM
    ]
    for seg in infer(bare, prefer="coupled").segments:
        variation = seg.evidence["relative_pose_variation"]["position_mm"]  # type: ignore[index]
        assert variation > 15.0
        assert seg.category is not Category.SYM
