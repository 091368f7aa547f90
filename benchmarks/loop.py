"""Cost of one closed-loop step against a bare ``mj_step`` on the same TALOS model.

``python benchmarks/loop.py [--json] [--steps N]`` prints ``mj_step_us`` (median of a bare
``mj_step`` with gravity-compensating controls), ``loop_step_us`` (median of one
:meth:`sim.robot_loop.ArmLoop.step`: kinematics, impedance law, physics), their ``ratio``
and the ``realtime_factor`` (simulated seconds per wall second of the loop, at 1 ms steps).

The loop step is the one function :func:`loop_step` so that the full task loop (scheduler +
motion generation + impedance + physics) can replace it in one place. Timings are medians
over blocks of steps, measured alternately in the same process.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable

import mujoco

from sim.robot_loop import ArmLoop

_BLOCK = 200


def _median_us(fn: Callable[[], object], blocks: int) -> float:
    samples = []
    for _ in range(blocks):
        start = time.perf_counter()
        for _ in range(_BLOCK):
            fn()
        samples.append((time.perf_counter() - start) / _BLOCK * 1e6)
    return statistics.median(samples)


def loop_step(loop: ArmLoop, targets: tuple[object, object]) -> Callable[[], object]:
    """The measured loop step (one control period)."""
    left, right = targets

    def step() -> object:
        return loop.step(left, right)  # type: ignore[arg-type]

    return step


def measure(steps: int = 20000) -> dict[str, float]:
    """Medians [us] of the bare step and of the loop step on the same model."""
    loop = ArmLoop(seed=0)
    bare = loop.robot.make_data()
    model = loop.model

    def mj_step() -> None:
        bare.ctrl[:] = bare.qfrc_bias
        mujoco.mj_step(model, bare)

    blocks = max(1, steps // _BLOCK)
    step = loop_step(loop, loop.initial_targets())
    for fn in (mj_step, step):  # warm up
        _median_us(fn, 5)
    bare_us, loop_us = [], []
    for _ in range(5):
        bare_us.append(_median_us(mj_step, blocks // 5 or 1))
        loop_us.append(_median_us(step, blocks // 5 or 1))
    mj = statistics.median(bare_us)
    lp = statistics.median(loop_us)
    return {
        "mj_step_us": mj,
        "loop_step_us": lp,
        "ratio": lp / mj,
        "realtime_factor": model.opt.timestep * 1e6 / lp,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--steps", type=int, default=20000, help="steps per measurement")
    args = parser.parse_args(argv)
    result = measure(args.steps)
    if args.json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key:>16}: {value:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
