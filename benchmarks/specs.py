"""What checking specifications costs a run: the STL monitor against the simulation.

``python -m benchmarks.specs [--json] [--robot NAME] [--repeats N] [--rtamt]`` runs every
bundled task once, unperturbed, on one robot (default ``talos``) with no spec checked,
then times checking on its trace every category spec of the task plus the five user
specs of :data:`USER_SPECS` (median of ``--repeats`` checks, default 5):

* ``simulate_seconds``: the run's own wall time (the control loop, as ``simulate``
  reports it);
* ``monitor_seconds``: :func:`sim.specs.check_specs` on the finished run (the signals
  taken from the trace, every formula parsed, its robustness and first violation);
* ``overhead`` = monitor / simulate. The goal: at most 0.05 in every row.

With ``--rtamt`` each row also times the ``rtamt`` library's offline discrete-time monitor
on the same formulas and trace (``rtamt_seconds``; the ``bench`` extra installs it), the
reason the monitor is our own: see docs/specs.md.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from petrinet_bim.validation import validate_task
from sim.runner import SimResult, simulate
from sim.specs import Spec, category_specs, check_specs
from spatial_graph.bundled import bundled_task_names, load_bundled

#: Five specs a user might add to any task, over signals every run has.
USER_SPECS: tuple[Spec, ...] = (
    Spec("left hand within 5 cm in the first 2 s", "always[0:2](e_a_L < 0.05)"),
    Spec(
        "relative error below 5 cm unless pushed",
        "always((push_L_N < 0.5 and push_R_N < 0.5) implies e_rel < 0.05)",
    ),
    Spec("both phases complete", "eventually(phi_L > 0.99 and phi_R > 0.99)"),
    Spec(
        "a left pause ends within 3 s",
        "always(abs(mode_L - 2) < 0.5 implies eventually[0:3](abs(mode_L - 2) > 0.5))",
    ),
    Spec(
        "orientation within 20 deg until the right phase is past half",
        "(e_rot_L_deg < 20 and e_rot_R_deg < 20) until (phi_R > 0.5)",
    ),
)


def _rtamt_seconds(result: SimResult, specs: tuple[Spec, ...]) -> float:
    """rtamt's offline discrete-time monitor on ``specs`` (those without quoted object
    columns, which rtamt cannot name) over ``result``'s trace, sampling period 1 ms."""
    import rtamt  # the bench extra; never imported by the package

    header = result.csv_header()
    rows = result.csv_rows()
    times = result.t.tolist()
    t0 = time.perf_counter()
    for spec in specs:
        if '"' in spec.formula:
            continue
        mon = rtamt.StlDiscreteTimeOfflineSpecification()
        data: dict[str, list[float]] = {"time": times}
        for i, name in enumerate(header):
            if name.isidentifier() and name in spec.formula:
                mon.declare_var(name, "float")
                data[name] = rows[:, i].tolist()
        mon.set_sampling_period(1, "ms", 0.1)
        mon.spec = spec.formula
        mon.parse()
        mon.evaluate(data)
    return time.perf_counter() - t0


def measure(name: str, robot: str, repeats: int, with_rtamt: bool) -> dict[str, object]:
    """One row: the run's time and the median time of checking its specs."""
    task = load_bundled(name)
    validated = validate_task(task)
    result = simulate(validated, robot=robot, category_specs=False)
    specs = category_specs(task) + USER_SPECS
    times = []
    verdicts = ()
    for _ in range(repeats):
        t0 = time.perf_counter()
        verdicts = check_specs(result, specs)
        times.append(time.perf_counter() - t0)
    monitor = statistics.median(times)
    row: dict[str, object] = {
        "task": name,
        "robot": robot,
        "samples": len(result.t),
        "specs": len(specs),
        "violated": sum(not v.satisfied for v in verdicts),
        "simulate_seconds": result.wall_seconds,
        "monitor_seconds": monitor,
        "overhead": monitor / result.wall_seconds,
    }
    if with_rtamt:
        row["rtamt_seconds"] = _rtamt_seconds(result, specs)
    return row


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--robot", default="talos")
    parser.add_argument("--repeats", type=int, default=5, help="checks per row (median)")
    parser.add_argument("--rtamt", action="store_true", help="also time rtamt's monitor")
    parser.add_argument("--tasks", default="", help="comma-separated bundled tasks (all)")
    args = parser.parse_args(argv)
    names = [n for n in args.tasks.split(",") if n] or list(bundled_task_names())
    # warm the imports and the model cache untimed
    simulate(validate_task(load_bundled("uni-l")), robot=args.robot, category_specs=False)
    rows = []
    for name in names:
        rows.append(measure(name, args.robot, args.repeats, args.rtamt))
        if not args.json:
            r = rows[-1]
            extra = f"  rtamt {r['rtamt_seconds']:7.2f} s" if "rtamt_seconds" in r else ""
            print(
                f"{r['task']:28} {r['specs']:3} specs {r['samples']:6} samples  simulate "
                f"{r['simulate_seconds']:6.2f} s  monitor {1e3 * r['monitor_seconds']:7.2f} ms"
                f"  overhead {100 * r['overhead']:5.2f} %{extra}",
                flush=True,
            )
    worst = max(float(r["overhead"]) for r in rows)
    if args.json:
        print(json.dumps({"rows": rows, "worst_overhead": worst, "goal": 0.05}))
    else:
        met = sum(float(r["overhead"]) <= 0.05 for r in rows)
        print(f"worst overhead {100 * worst:.2f} %; goal <= 5 % met in {met} of {len(rows)} rows")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
