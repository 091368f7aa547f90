"""``bimanual falsify FILE --spec FORMULA|NAME [--robot R] [--hands left,right]
[--force-max N] [--window-min S] [--window-max S] [--budget N] [--method {cmaes,random}]
[--popsize N] [--sigma0 S] [--start centre|sample] [--seed N]
[--jobs N | --scheduler tcp://HOST:PORT] [--out DIR] [--json]``.

Validates FILE and checks that the robot can do it, as ``simulate`` does, then searches the
pushes on the wrists (:func:`bimanual.falsify`: the hand, the start and duration of the
push inside the task's nominal duration, a force of at most ``--force-max`` newtons, the
robot profile's push by default) for the least robust run of the spec, with CMA-ES or
random points, a batch of simulations at a time. ``--spec`` names a spec of the task (its
file's ``specs:`` or a category spec, by name) or is a formula. It prints whether a push
breaks the spec, the least robustness found, that push, the simulations used and a
``bimanual simulate`` command that reproduces the run exactly (``--json``: the object of
:meth:`~bimanual.falsification.FalsificationResult.to_json`). ``--out DIR`` writes
``runs.csv`` (the ARCH-COMP columns), ``simulations.csv`` and ``falsification.json``.

Exit codes: 0 the spec held in every run tried (not falsified), 1 a push falsifies it, or
the file is invalid or the robot cannot do it, 2 unreadable file or usage error (a spec
that is neither a name nor a formula, bad numbers, ``--jobs`` with ``--scheduler``, an
unreachable scheduler).
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import TYPE_CHECKING

from bimanual.cli._common import output_dir, positive_int, print_json, print_problems
from bimanual.cli._robot import add_robot_arguments, print_infeasible

if TYPE_CHECKING:
    from bimanual.falsification import FalsificationResult

__all__ = ["register", "run"]

PROG = "bimanual falsify"


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the ``falsify`` sub-command."""
    from bimanual.falsification.search import BATCH, SIGMA0, STARTS

    parser = subparsers.add_parser(
        "falsify",
        help="search the pushes on the wrists for one that breaks an STL spec",
        description="Search the pushes on the wrists (hand, window, force) for the least "
        "robust run of a specification, with CMA-ES or random search.",
    )
    parser.add_argument("file", metavar="FILE", help="task file (.yaml, .yml, .json)")
    parser.add_argument(
        "--spec",
        required=True,
        metavar="FORMULA|NAME",
        help="the STL specification: a formula over the trace's columns, e.g. "
        "'always(e_rel < 0.004)', or the name of a spec of the task (docs/specs.md)",
    )
    add_robot_arguments(parser, gate=False)
    parser.add_argument(
        "--hands",
        type=_hands,
        default=("left", "right"),
        metavar="left,right",
        help="the wrists a push may act on: left, right or left,right (default both)",
    )
    parser.add_argument(
        "--force-max",
        type=_positive("--force-max"),
        metavar="N",
        help="the largest force [N] of a push (default: the robot profile's push, 100 N on TALOS)",
    )
    parser.add_argument(
        "--window-min",
        type=_positive("--window-min"),
        metavar="S",
        help="the shortest push [s] (default 0.2)",
    )
    parser.add_argument(
        "--window-max",
        type=_positive("--window-max"),
        metavar="S",
        help="the longest push [s] (default 2.0; at most the task's duration)",
    )
    parser.add_argument(
        "--budget",
        type=positive_int,
        default=100,
        metavar="N",
        help="the most simulations to run (default 100)",
    )
    parser.add_argument(
        "--method",
        choices=("cmaes", "random"),
        default="cmaes",
        help="how the pushes are proposed (default cmaes)",
    )
    parser.add_argument(
        "--popsize",
        type=positive_int,
        default=BATCH,
        metavar="N",
        help=f"simulations per batch: CMA-ES's population size (default {BATCH}, 2 to 256)",
    )
    parser.add_argument(
        "--sigma0",
        type=_positive("--sigma0"),
        default=SIGMA0,
        metavar="S",
        help=f"CMA-ES's initial step size in units of the push box (default {SIGMA0}, at most 1)",
    )
    parser.add_argument(
        "--start",
        choices=STARTS,
        default="centre",
        help="where CMA-ES starts: from the push box's centre, no push at all (default), or "
        "from the best of a first batch drawn uniformly from the box (the first batch of "
        "--method random)",
    )
    parser.add_argument(
        "--seed",
        type=_seed,
        default=0,
        help="seed of the search and of every run's noise and initial state (integer >= 0)",
    )
    parser.add_argument(
        "--jobs",
        type=positive_int,
        metavar="N",
        help="worker processes for each batch of simulations (default: the machine's "
        "cores, at most the batch)",
    )
    parser.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help="run the simulations on the Dask cluster whose scheduler listens there",
    )
    parser.add_argument(
        "--out", metavar="DIR", help="write runs.csv, simulations.csv and falsification.json"
    )
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.set_defaults(func=run)


def _hands(text: str) -> tuple[str, ...]:
    """``--hands``: ``left``, ``right`` or both, comma-separated."""
    hands = tuple(h.strip().lower() for h in text.split(","))
    if not hands or any(h not in ("left", "right") for h in hands):
        raise argparse.ArgumentTypeError(f"expected left, right or left,right, got {text!r}")
    return hands


def _positive(flag: str):  # type: ignore[no-untyped-def]
    """A finite number > 0 (seconds, newtons)."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}") from None
        if not (math.isfinite(value) and value > 0):
            raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
        return value

    parse.__name__ = flag.lstrip("-").replace("-", " ")
    return parse


def _seed(text: str) -> int:
    """``--seed``: an integer in [0, 2^63)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text!r}") from None
    if not 0 <= value < 2**63:
        raise argparse.ArgumentTypeError(f"must be an integer in [0, 2^63), got {text}")
    return value


def _usage(message: str) -> int:
    print(f"{PROG}: error: {message}", file=sys.stderr)
    return 2


def _window(args: argparse.Namespace) -> tuple[float, float] | None:
    from bimanual.falsification.space import DEFAULT_WINDOW

    lo = DEFAULT_WINDOW[0] if args.window_min is None else args.window_min
    hi = DEFAULT_WINDOW[1] if args.window_max is None else args.window_max
    return (lo, hi) if lo <= hi else None


def _print_summary(r: FalsificationResult) -> None:
    from sim.specs import robustness_text

    p = r.perturbation
    rho = r.robustness
    value = robustness_text(rho)
    verdict = "FALSIFIED" if r.falsified else "not falsified"
    print(
        f"{r.task} on {r.robot}: {verdict} after {r.simulations} simulation"
        f"{'s' if r.simulations != 1 else ''} ({r.method}, seed {r.seed}, {r.seconds:.1f} s)"
    )
    print(f"  spec {r.spec.name}: {r.spec.formula}")
    print(f"  least robustness {value} ({r.best.outcome} run)")
    force = ", ".join(f"{f:.1f}" for f in p.force)
    print(
        f"  push on the {p.hand.value} wrist for {p.t0:.3f} <= t < {p.t1:.3f} s, "
        f"force ({force}) N, |f| = {math.hypot(*p.force):.1f} N"
    )
    print(f"  reproduce: {r.command}")


def run(args: argparse.Namespace) -> int:
    """Falsify the spec on FILE; exit code as in the module docstring."""
    if args.scheduler is not None and args.jobs is not None:
        return _usage("give --jobs or --scheduler, not both")
    window = _window(args)
    if window is None:
        return _usage("--window-min must not be more than --window-max (default 0.2 and 2.0 s)")
    from bimanual.experiments.parallel import JobError, default_jobs
    from bimanual.falsification import falsify
    from bimanual.falsification.search import check_search_options
    from bimanual.simulation import prepare
    from bimanual.validation import validate
    from sim.stl import SpecError
    from spatial_graph.errors import ConfigurationError

    logic = validate(args.file, feasibility=False)
    if logic.unreadable:
        print(f"bimanual: error: {logic.problems[0].describe()}", file=sys.stderr)
        return 2
    if not logic.sound:
        print_problems(logic.problems, args.file)
        return 1
    checked = prepare(logic, args.robot, feasibility=False)
    assert checked.profile is not None
    if checked.problems:
        print_infeasible(checked.problems, args.file, checked.profile.name, False)
        return 1
    try:
        check_search_options(args.popsize, args.sigma0, args.start)
    except ConfigurationError as exc:
        return _usage(str(exc))
    out = output_dir(args.out) if args.out else None
    jobs = 1 if args.scheduler else args.jobs or min(default_jobs(), args.popsize)
    try:
        result = falsify(
            checked,
            args.spec,
            robot=args.robot,
            hands=args.hands,
            force_max=args.force_max,
            window=window,
            budget=args.budget,
            method=args.method,
            seed=args.seed,
            jobs=jobs,
            scheduler=args.scheduler,
            popsize=args.popsize,
            sigma0=args.sigma0,
            start=args.start,
        )
    except SpecError as exc:
        return _usage(f"--spec: {exc}")
    except JobError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print_json(result.to_json())
    else:
        _print_summary(result)
    if out is not None:
        paths = result.write(out)
        where = sys.stderr if args.json else sys.stdout
        print(f"wrote {len(paths)} files to {out}/", file=where)
    return 1 if result.falsified else 0
