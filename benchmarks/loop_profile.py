"""Where one control-loop step's microseconds go, per robot: the profile behind ``benchmarks.loop``.

``python -m benchmarks.loop_profile [--steps N] [--task NAME] [--robots A,B] [--cprofile K]``
runs ``N`` steps of :class:`sim.runner.TaskLoop` (the bundled task, default ``roll-dough``,
restarted when it ends) per robot with a timer around each stage and prints, per robot,
the mean microseconds per step of:

* ``sense``: :meth:`sim.plant.MujocoPlant.sense` (``mj_step1``, the two site Jacobians,
  measurement noise, object wrenches);
* ``impedance``: :meth:`controller.impedance.ImpedanceController.compute`;
* ``scheduler``: :meth:`petrinet_bim.scheduler.Scheduler.step`;
* ``phases`` and ``motion``: :meth:`controller.motion.MotionGenerator.advance_phases` and
  :meth:`~controller.motion.MotionGenerator.targets_into`;
* ``twist``: the target twists' finite difference and low-pass;
* ``update (rest)``: the rest of :meth:`controller.task_controller.TaskController.update`;
* ``apply``, ``physics step`` (``mj_step2`` and the objects' row), ``health``;
* ``loop (rest)``: :meth:`controller.loop.ControlLoop.step` itself: the trace row, the
  posture record, grasps, stall and completion bookkeeping;

and a bare ``mj_step`` of the same model for scale (gravity-compensating controls, from
the state the run reached after 500 steps). The
timers cost about a microsecond per stage, so the stages add up to more than
``benchmarks.loop`` measures; compare stages, not totals. ``--cprofile K`` adds the top
``K`` functions by own time (cProfile, untimed run).
"""

from __future__ import annotations

import argparse
import copy
import cProfile
import io
import pstats
import time
from collections.abc import Callable

import mujoco

from controller.profile import bundled_profile_names
from petrinet_bim.validation import ValidatedTask, validate_task
from sim.runner import TaskLoop
from spatial_graph.bundled import bundled_task_path
from spatial_graph.loader import load_task

_STAGES = (
    "sense",
    "impedance",
    "scheduler",
    "phases",
    "motion",
    "twist",
    "update (rest)",
    "apply",
    "physics step",
    "health",
    "loop (rest)",
)


class _Timed:
    """A stand-in for an object whose named methods are timed into ``totals``; every other
    attribute is the wrapped object's (for objects with ``__slots__``)."""

    def __init__(self, inner: object, methods: dict[str, str], totals: dict[str, float]) -> None:
        self.__dict__["_inner"] = inner
        for name, stage in methods.items():
            self.__dict__[name] = _timer(getattr(inner, name), stage, totals)

    def __getattr__(self, name: str) -> object:
        return getattr(self.__dict__["_inner"], name)


def _timer(
    fn: Callable[..., object], stage: str, totals: dict[str, float]
) -> Callable[..., object]:
    """``fn`` adding its wall time to ``totals[stage]``."""
    clock = time.perf_counter

    def timed(*args: object) -> object:
        t0 = clock()
        out = fn(*args)
        totals[stage] += clock() - t0
        return out

    return timed


def _instrumented(validated: ValidatedTask, robot: str, totals: dict[str, float]) -> TaskLoop:
    """A fresh loop whose stages add their time to ``totals``."""
    loop = TaskLoop(validated, seed=0, robot=robot)
    ctrl = loop.controller
    plant = loop.plant
    for obj, name, stage in (
        (plant, "sense", "sense"),
        (plant, "apply", "apply"),
        (plant, "step", "physics step"),
        (plant, "health", "health"),
        (ctrl.impedance, "compute", "impedance"),
        (ctrl._twist, "update", "twist"),
        (ctrl, "update", "update"),
    ):
        setattr(obj, name, _timer(getattr(obj, name), stage, totals))
    ctrl.scheduler = _Timed(ctrl.scheduler, {"step": "scheduler"}, totals)  # type: ignore[assignment]
    ctrl.generator = _Timed(  # type: ignore[assignment]
        ctrl.generator, {"advance_phases": "phases", "targets_into": "motion"}, totals
    )
    return loop


def profile(steps: int, task: str, robot: str) -> dict[str, float]:
    """Mean [us] per step of each stage (module docs), ``step`` (the whole loop step, timed
    from outside) and ``mj_step`` (bare, same model)."""
    validated = validate_task(load_task(bundled_task_path(task)))
    warm = TaskLoop(validated, seed=0, robot=robot)
    for _ in range(500):  # caches and the first steps' one-off work, untimed
        warm.step()
    totals = dict.fromkeys((*_STAGES, "update", "step"), 0.0)
    loop = _instrumented(validated, robot, totals)
    clock = time.perf_counter
    for _ in range(steps):
        t0 = clock()
        running = loop.step()
        totals["step"] += clock() - t0
        if not running:
            loop = _instrumented(validated, robot, totals)
    inner = sum(totals[s] for s in ("impedance", "scheduler", "phases", "motion", "twist"))
    totals["update (rest)"] = totals["update"] - inner
    outer = sum(totals[s] for s in ("sense", "update", "apply", "physics step", "health"))
    totals["loop (rest)"] = totals["step"] - outer
    model = warm.plant.model
    data = copy.copy(warm.plant.data)
    act, dofs = warm.robot.actuator_index, warm.robot.qvel_index
    t0 = clock()
    for _ in range(steps):
        data.ctrl[act] = data.qfrc_bias[dofs]
        mujoco.mj_step(model, data)
    bare = (clock() - t0) / steps
    out = {s: totals[s] / steps * 1e6 for s in (*_STAGES, "step")}
    out["mj_step"] = bare * 1e6
    return out


def _top_functions(steps: int, task: str, robot: str, k: int) -> str:
    validated = validate_task(load_task(bundled_task_path(task)))
    loop = TaskLoop(validated, seed=0, robot=robot)
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(steps):
        if not loop.step():
            loop = TaskLoop(validated, seed=0, robot=robot)
    prof.disable()
    text = io.StringIO()
    pstats.Stats(prof, stream=text).sort_stats("tottime").print_stats(k)
    return text.getvalue()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000, help="steps per robot")
    parser.add_argument("--task", default="roll-dough", help="bundled task to run")
    parser.add_argument("--robots", default=",".join(bundled_profile_names()))
    parser.add_argument("--cprofile", type=int, default=0, help="top K functions (0: none)")
    args = parser.parse_args(argv)
    robots = [r for r in args.robots.split(",") if r]
    rows = {r: profile(args.steps, args.task, r) for r in robots}
    print(f"{'us per step':>16}" + "".join(f"{r:>9}" for r in robots))
    for stage in (*_STAGES, "step", "mj_step"):
        print(f"{stage:>16}" + "".join(f"{rows[r][stage]:9.2f}" for r in robots))
    if args.cprofile:
        for r in robots:
            print(f"--- {r}: cProfile, {args.steps} steps, top {args.cprofile} by own time")
            print(_top_functions(args.steps, args.task, r, args.cprofile))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
