"""The scene in the feasibility check (issue 23): arms and held objects against the fixed
boxes (code ``collision`` naming the box), resting objects within reach of the hands that
take them (code ``object``), the static torques of what the hands hold (code ``force``).
Tasks are built in Python: a tray resting on a narrow stand on the table, taken at its two
ends, lifted and brought back."""

from __future__ import annotations

import math

import numpy as np
import pytest

from controller.feasibility import check_feasibility, nominal_plan, timeline
from controller.feasibility_scene import SUPPORT_TOLERANCE_M, holding_plan
from spatial_graph.errors import ErrorCode
from spatial_graph.model import (
    HandSpec,
    HeldObject,
    Hold,
    ObjectShape,
    Pose,
    Scene,
    SceneBox,
    Segment,
    Table,
    Task,
    Waypoint,
)
from spatial_graph.vocabulary import Category, Grounding, Hand, SpatialType

G, R = SpatialType.GLOBAL, SpatialType.RELATIVE
START_L, START_R = (0.40, 0.22, 0.10), (0.40, -0.22, 0.10)


def _spec(kind: SpatialType, t: float, p: tuple[float, float, float]) -> HandSpec:
    return HandSpec(kind, kind, (Waypoint(t, Pose(p)),))


def tray_task(
    *,
    x: float = 0.45,
    tray_z: float = 0.05,
    lift: float = 0.10,
    mass: float = 0.5,
    squeeze: float | None = None,
    boxes: tuple[SceneBox, ...] = (),
    stand: bool = True,
) -> Task:
    """Reach the tray's ends (uncoord_bi), lift it (sym, both hands hold it), come back."""
    tray = HeldObject(
        "tray",
        ObjectShape.BOX,
        (0.1, 0.01, 0.15),  # its local z (the grip axis) runs along the world's -y
        mass,
        30.0,
        at=Pose.from_rpy((x, 0.0, tray_z), (math.pi / 2, 0.0, 0.0)),
        squeeze_N=squeeze,
    )
    fixed = (SceneBox("stand", (x, 0.0, 0.02), (0.05, 0.05, 0.02)),) if stand else ()
    scene = Scene(Table((0.55, 0.0, -0.05), (0.25, 0.5, 0.02)), fixed + boxes)
    segments = (
        Segment(
            "reach",
            Category.UNCOORD_BI,
            2.0,
            _spec(G, 2.0, (x, 0.15, tray_z)),
            _spec(G, 2.0, (x, -0.15, tray_z)),
        ),
        Segment(
            "lift",
            Category.SYM,
            2.0,
            _spec(R, 2.0, (x, 0.15, tray_z + lift)),
            _spec(R, 2.0, (x, -0.15, tray_z + lift)),
            grounding=Grounding.SHARED,
            hold=Hold("tray", "tray"),
        ),
        Segment("back", Category.UNCOORD_BI, 2.0, _spec(G, 2.0, START_L), _spec(G, 2.0, START_R)),
    )
    return Task("tray", Pose(START_L), Pose(START_R), segments, scene=scene, objects=(tray,))


def _problems(task: Task, code: ErrorCode, robot: str = "talos"):  # type: ignore[no-untyped-def]
    return [p for p in check_feasibility(task, robot).problems if p.code is code]


def test_a_tray_taken_from_its_stand_and_lifted_is_feasible() -> None:
    """The tray rests on the stand (a resting contact at its pick-up), the grippers stay
    clear of the table and the stand."""
    assert check_feasibility(tray_task(), "talos").problems == ()


def test_a_tray_lifted_into_a_shelf_collides_with_the_shelf_by_its_depth() -> None:
    shelf = SceneBox("shelf", (0.45, 0.0, 0.12), (0.05, 0.05, 0.02))
    hits = _problems(tray_task(boxes=(shelf,)), ErrorCode.COLLISION)
    assert [(p.segment, p.segment_name, p.hand) for p in hits] == [(2, "lift", Hand.LEFT)]
    msg = hits[0].message
    assert "'tray' held by the left hand enters the box 'shelf'" in msg
    deepest = float(msg.rsplit("by ", 1)[1].split(" mm")[0])
    assert 25.0 < deepest < 35.0  # the tray (2 cm thick) passes 10-14 cm: 3 cm inside
    assert 2.0 < hits[0].time < 4.0


def test_grippers_pushed_into_the_table_collide_naming_the_table() -> None:
    """The tray flat on the table: the TALOS wrist and gripper bodies reach about 5 cm
    below the TCP, deeper into the table than a resting contact allows."""
    hits = _problems(tray_task(tray_z=-0.02, stand=False), ErrorCode.COLLISION)
    assert {p.hand for p in hits} == {Hand.LEFT, Hand.RIGHT}
    assert all("enters the box 'table'" in p.message for p in hits)
    assert any("resting contact allows" in p.message for p in hits)
    first = min(hits, key=lambda p: p.time)
    assert first.segment_name == "reach" and first.time < 2.0


def test_a_box_away_from_the_plan_changes_nothing() -> None:
    far = SceneBox("shelf", (0.2, 0.8, 0.5), (0.05, 0.05, 0.05))
    assert check_feasibility(tray_task(boxes=(far,)), "talos").problems == ()


@pytest.mark.parametrize("robot", ["talos", "pr2"])
def test_a_resting_object_out_of_reach_is_an_object_problem_with_the_distance(robot: str) -> None:
    hits = _problems(tray_task(x=0.9), ErrorCode.OBJECT, robot)
    assert [(p.segment, p.hand) for p in hits] == [(2, Hand.LEFT), (2, Hand.RIGHT)]
    msg = hits[0].message
    assert "the 'tray' left grasp point (0.90, 0.15, 0.05) is out of reach of the left hand" in msg
    beyond = float(msg.split("(", 2)[2].split(" m beyond")[0])
    assert 0.05 < beyond < 0.5


def test_a_heavy_tray_exceeds_a_torque_limit_naming_the_joint() -> None:
    hits = _problems(tray_task(mass=40.0), ErrorCode.FORCE)
    assert {(p.segment_name, p.hand) for p in hits} == {
        ("lift", Hand.LEFT),
        ("lift", Hand.RIGHT),
    }
    msg = hits[0].message
    assert "holding 'tray' (its 196.2 N weight share and the 2 N squeeze)" in msg
    assert "arm_left_" in msg and "limit 20.0 Nm" in msg
    assert _problems(tray_task(mass=0.5), ErrorCode.FORCE) == []


def test_the_squeeze_alone_can_exceed_the_torque_limits() -> None:
    hits = _problems(tray_task(squeeze=300.0), ErrorCode.FORCE)
    assert hits and "and the 300 N squeeze" in hits[0].message
    assert _problems(tray_task(squeeze=10.0), ErrorCode.FORCE) == []


def test_held_objects_follow_the_hand_from_their_resting_pose() -> None:
    task = tray_task()
    plan = nominal_plan(task)
    hold = holding_plan(task, plan.t, plan.targets, timeline(task))
    grasp = [e for e in hold.events if e.kind == "grasp"]
    assert [(e.hand, e.two_handed) for e in grasp] == [(0, True), (1, True)]
    assert grasp[0].supports == (1,)  # resting on the stand (the table is box 0)
    s = grasp[0].sample
    assert abs(plan.t[s] - 2.0) < 1e-9
    assert abs(hold.poses[0, s, 2, 3] - 0.05) < 1e-9  # at its resting pose when taken
    lifted = int(abs(plan.t - 4.0).argmin())
    assert abs(hold.poses[0, lifted, 2, 3] - 0.15) < 1e-9  # lifted with the hands
    assert hold.carried[0].sum() == ((plan.t >= 2.0 - 1e-9) & (plan.t <= 4.0 + 1e-9)).sum()
    assert SUPPORT_TOLERANCE_M == 0.02


def test_an_object_without_at_is_brought_between_the_hands() -> None:
    task = tray_task()
    obj = task.objects[0]
    free = Task(
        task.name,
        task.start_left,
        task.start_right,
        task.segments,
        scene=Scene(Table((0.55, 0.0, -0.05), (0.25, 0.5, 0.02))),
        objects=(HeldObject(obj.name, obj.shape, obj.size, obj.mass, obj.max_force),),
    )
    plan = nominal_plan(free)
    hold = holding_plan(free, plan.t, plan.targets, timeline(free))
    s = next(e.sample for e in hold.events if e.kind == "grasp")
    pose = hold.poses[0, s]
    assert [round(float(v), 6) for v in pose[:3, 3]] == [0.45, 0.0, 0.05]
    assert [round(float(v), 6) for v in pose[:3, 2]] == [0.0, -1.0, 0.0]  # z: left to right
    assert check_feasibility(free, "talos").problems == ()


def test_a_grasp_reach_stops_at_its_tolerance_and_answers_as_the_full_solve(monkeypatch) -> None:
    """The grasp-reach check ends each solve at the first posture within the grasp
    tolerance; across the edge of the reach (the tray moved out step by step) it reports
    the same problems, distances included, as solving every start to the end."""
    import controller.feasibility as feasibility

    xs = (0.70, 0.80, 0.82, 0.83, 0.84, 0.86)
    early = [_problems(tray_task(x=x), ErrorCode.OBJECT) for x in xs]
    full_refine = feasibility._Solver.refine

    def refine(self, q, goal, iterations=60, position_only=False, enough=None):  # type: ignore[no-untyped-def]
        return full_refine(self, q, goal, iterations, position_only)

    monkeypatch.setattr(feasibility._Solver, "refine", refine)
    full = [_problems(tray_task(x=x), ErrorCode.OBJECT) for x in xs]
    assert early == full
    assert early[0] == [] and early[-1] != []  # the grid crosses the edge


def test_a_refine_that_accepts_its_start_returns_it_unchanged() -> None:
    from controller.feasibility import _Solver, _to_pin
    from controller.robot_model import load_arm_model

    arm = load_arm_model("talos")
    solver = _Solver(arm)
    goal = np.array(arm.tcp_poses(arm.nominal_q))
    goal[0, 0, 3] += 0.05
    q0 = _to_pin(arm, arm.nominal_q)
    seen: list[list[float]] = []

    def enough(errs: list[float]) -> bool:
        seen.append(errs)
        return True

    q, errs = solver.refine(q0.copy(), goal, enough=enough)
    assert len(seen) == 1 and np.array_equal(q, q0)
    assert errs[0] == pytest.approx(0.05, abs=1e-9) and errs[2] < 1e-9
    _, converged = solver.refine(q0.copy(), goal)
    assert converged[0] < 1e-6
