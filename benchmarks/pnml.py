"""Benchmark: verifying foreign PNML nets, against pm4py and SNAKES, and the reduced method
against explicit exploration.

``python -m benchmarks.pnml [--json] [--repeats N] [--cap SECONDS]`` (needs the ``bench``
extra: pm4py) measures three things in one run:

- ``rows``: every net of ``benchmarks/data/`` (pm4py discoveries, PIPE examples) and some of
  our task nets exported as PNML. Ours is the full check (:func:`~petrinet_bim.verify.
  verify_net`: exploration and every check), median of ``--repeats`` runs; pm4py is
  ``construct_reachability_graph`` on the net pm4py itself reads from the same file (PIPE
  files, which pm4py cannot read, get our import); SNAKES is its ``StateGraph`` of the same
  net. Each baseline runs once in a child process and is stopped after ``--cap`` seconds
  (``null``; the ratio is then a lower bound, marked ``ratio_is_lower_bound``). State
  counts must agree (``same_states``), and pm4py's edge count (one per marking and
  enabled transition) with ours (``same_edges``): both sides build the whole graph.
- ``soundness``: for every net with a final marking, our verdict (``sound`` and
  ``workflow_net``) against pm4py's Woflan soundness check, also capped.
- ``reduced``: concurrent nets (``n`` parallel steps of a workflow net, ``2**n + 2``
  markings; independent cycles; dining philosophers): states and seconds of the explicit
  exploration against the reduced searches for ``deadlock_free`` and ``safe``, which must
  give the same verdicts.

Parsing is not timed for either side. A baseline's time is one run (seconds each), ours
the median of several (milliseconds, where one run is at the mercy of a busy machine).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import statistics
import sys
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path

from petrinet_bim.compose import SegmentKind, compose_kinds, task_net
from petrinet_bim.net import PetriNet, Place, Transition
from petrinet_bim.pnml import read_pnml_document, to_pnml
from petrinet_bim.snakes_bridge import snakes_state_count
from petrinet_bim.stubborn import reduced_deadlock, reduced_safe
from petrinet_bim.verify import verify_net
from spatial_graph.bundled import bundled_task_path
from spatial_graph.loader import load_task
from spatial_graph.vocabulary import Category

DATA = Path(__file__).resolve().parent / "data"
MAX_STATES = 3_000_000


def _child(fn: Callable[[], object], cap: float) -> tuple[object, float] | None:
    """``(fn(), seconds)`` run in a forked child process, ``None`` past ``cap`` seconds."""
    ctx = mp.get_context("fork")
    queue = ctx.Queue()

    def target() -> None:
        warnings.filterwarnings("ignore")
        t0 = time.perf_counter()
        value = fn()
        queue.put((value, time.perf_counter() - t0))

    proc = ctx.Process(target=target)
    proc.start()
    try:
        return queue.get(timeout=cap)
    except Exception:  # queue.Empty: the cap passed
        return None
    finally:
        proc.kill()
        proc.join()


def _pm4py_states(path: str) -> Callable[[], tuple[tuple[int, int], float]]:
    """pm4py's whole reachability graph of the net it reads from ``path``: ``((states,
    edges), seconds)``, the reading not timed. ``construct_reachability_graph`` lists
    every reachable marking and, per marking, one edge per enabled transition: the scope
    of our exploration (``edges`` equals our ``edge_count``)."""

    def run() -> tuple[tuple[int, int], float]:
        import pm4py
        from pm4py.objects.petri_net.utils import reachability_graph

        net, im, _ = pm4py.read_pnml(path)
        t0 = time.perf_counter()
        rg = reachability_graph.construct_reachability_graph(net, im)
        return (len(rg.states), len(rg.transitions)), time.perf_counter() - t0

    return run


def _pm4py_sound(path: str) -> Callable[[], bool]:
    def run() -> bool:
        import pm4py
        from pm4py.algo.analysis.woflan import algorithm as woflan

        net, im, fm = pm4py.read_pnml(path)
        t0 = time.perf_counter()
        ok = woflan.apply(
            net, im, fm, parameters={"print_diagnostics": False, "return_asap_when_not_sound": True}
        )
        return bool(ok), time.perf_counter() - t0

    return run  # type: ignore[return-value]


def _ours(net: PetriNet, repeats: int) -> tuple[object, float]:
    runs = [
        verify_net(net, max_states=MAX_STATES, explicit_limit=MAX_STATES) for _ in range(repeats)
    ]
    first = runs[0]
    assert all(r.checks == first.checks and r.states == first.states for r in runs)
    return first, statistics.median(r.seconds for r in runs)


def _collected(tmp: Path) -> list[tuple[str, str, PetriNet, str | None]]:
    """``(name, source, net, file pm4py can read or None)`` of every benchmark net."""
    out = []
    for path in sorted((DATA / "pm4py").glob("*.pnml")):
        out.append((path.stem, "pm4py", read_pnml_document(path).net, str(path)))
    for path in sorted((DATA / "pipe").glob("*.xml")):
        net = read_pnml_document(path).net
        mine = tmp / f"{path.stem}.pnml"
        mine.write_text(to_pnml(net))
        out.append((path.stem, "PIPE", net, str(mine)))
    ours = [
        ("roll-dough", task_net(load_task(bundled_task_path("roll-dough")))),
        ("uncoord-32", compose_kinds([SegmentKind(Category.UNCOORD_BI)] * 32, "uncoord-32")),
        ("uncoord-64", compose_kinds([SegmentKind(Category.UNCOORD_BI)] * 64, "uncoord-64")),
    ]
    for name, net in ours:
        mine = tmp / f"{name}.pnml"
        mine.write_text(to_pnml(net))
        out.append((name, "bimanual", net, str(mine)))
    return out


def _t(name: str, pre: dict[str, int], post: dict[str, int]) -> Transition:
    return Transition(name, tuple(pre.items()), tuple(post.items()))


def parallel_workflow(n: int) -> PetriNet:
    """Split into ``n`` concurrent steps, then join: ``2**n + 2`` markings, sound."""
    places = (Place("i"), Place("o"), *(Place(f"{x}{k}") for k in range(n) for x in "pq"))
    ts = (
        _t("split", {"i": 1}, {f"p{k}": 1 for k in range(n)}),
        _t("join", {f"q{k}": 1 for k in range(n)}, {"o": 1}),
        *(_t(f"step{k}", {f"p{k}": 1}, {f"q{k}": 1}) for k in range(n)),
    )
    return PetriNet(f"parallel-{n}", places, ts, (("i", 1),), (("o", 1),))


def cycles(n: int) -> PetriNet:
    """``n`` independent two-place cycles: ``2**n`` markings, live, no deadlock."""
    places = tuple(Place(f"{x}{k}") for k in range(n) for x in "ab")
    ts = tuple(
        t
        for k in range(n)
        for t in (
            _t(f"go{k}", {f"a{k}": 1}, {f"b{k}": 1}),
            _t(f"back{k}", {f"b{k}": 1}, {f"a{k}": 1}),
        )
    )
    return PetriNet(f"cycles-{n}", places, ts, tuple((f"a{k}", 1) for k in range(n)))


def philosophers(n: int) -> PetriNet:
    """``n`` dining philosophers taking the left fork, then the right: deadlocks when all
    hold their left fork."""
    places = tuple(Place(f"{x}{k}") for k in range(n) for x in ("think", "left", "eat", "fork"))
    ts = []
    for k in range(n):
        right = f"fork{(k + 1) % n}"
        ts += [
            _t(f"take_left{k}", {f"think{k}": 1, f"fork{k}": 1}, {f"left{k}": 1}),
            _t(f"take_right{k}", {f"left{k}": 1, right: 1}, {f"eat{k}": 1}),
            _t(f"put{k}", {f"eat{k}": 1}, {f"think{k}": 1, f"fork{k}": 1, right: 1}),
        ]
    initial = tuple((f"{x}{k}", 1) for k in range(n) for x in ("think", "fork"))
    return PetriNet(f"philosophers-{n}", places, tuple(ts), initial)


def _reduced_row(net: PetriNet) -> dict[str, object]:
    t0 = time.perf_counter()
    full = verify_net(net, max_states=MAX_STATES)
    explicit_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    dead, safe = reduced_deadlock(net), reduced_safe(net)
    reduced_s = time.perf_counter() - t0
    states = dead.states + safe.states
    row = {
        "net": net.name,
        "explicit_states": full.states,
        "explicit_seconds": full.seconds,
        "explicit_wall_seconds": explicit_s,
        "reduced_states": states,
        "reduced_deadlock_states": dead.states,
        "reduced_safe_states": safe.states,
        "reduced_seconds": reduced_s,
        "state_ratio": full.states / states if full.states else None,
        "time_ratio": full.seconds / reduced_s if reduced_s else None,
        "deadlock_free": dead.holds,
        "safe": safe.holds,
        "agree": dead.holds == full.verdict("deadlock_free") and safe.holds == full.verdict("safe"),
    }
    return row


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; print tables or (``--json``) one JSON object."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--repeats", type=int, default=5, metavar="N")
    ap.add_argument("--cap", type=float, default=120.0, metavar="SECONDS")
    ap.add_argument("--sound-cap", type=float, default=60.0, metavar="SECONDS")
    ap.add_argument(
        "--reduced-max",
        type=int,
        default=20,
        metavar="N",
        help="largest parallel workflow: 2**N + 2 markings (default 20)",
    )
    args = ap.parse_args(argv)
    try:
        import pm4py  # noqa: F401
    except ImportError:
        print("benchmarks.pnml needs pm4py: pip install '.[bench]'", file=sys.stderr)
        return 2
    warnings.filterwarnings("ignore")
    say = (lambda *a: None) if args.json else (lambda *a: print(*a, flush=True))
    rows, soundness = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for name, source, net, path in _collected(Path(tmp)):
            report, ours_s = _ours(net, max(1, args.repeats))
            row: dict[str, object] = {
                "net": name,
                "source": source,
                "places": len(net.places),
                "transitions": len(net.transitions),
                "states": report.states,
                "edges": report.edges,
                "method": report.method,
                "seconds": ours_s,
            }
            for base, fn in (
                ("pm4py", _pm4py_states(path) if path else None),
                ("snakes", lambda net=net: (snakes_state_count(net), None)),
            ):
                res = _child(fn, args.cap) if fn else None
                if res is None:
                    row[f"{base}_states"] = None
                    row[f"{base}_seconds"] = None
                    row[f"{base}_ratio"] = args.cap / ours_s
                    row[f"{base}_ratio_is_lower_bound"] = True
                    continue
                (count, inner), outer = res  # type: ignore[misc]
                secs = inner if inner is not None else outer
                if isinstance(count, tuple):  # pm4py: (states, edges)
                    count, row[f"{base}_edges"] = count
                row[f"{base}_states"] = count
                row[f"{base}_seconds"] = secs
                row[f"{base}_ratio"] = secs / ours_s
                row[f"{base}_ratio_is_lower_bound"] = False
            row["same_states"] = all(
                row[f"{b}_states"] in (None, report.states) for b in ("pm4py", "snakes")
            )
            pm4py_edges = row.get("pm4py_edges")
            row["same_edges"] = None if pm4py_edges is None else pm4py_edges == report.edges
            rows.append(row)

            def fmt(base: str, row: dict[str, object] = row) -> str:
                if row[f"{base}_seconds"] is None:
                    return f"{base} >{args.cap:.0f} s (>= {row[f'{base}_ratio']:.0f}x)"
                return (
                    f"{base} {row[f'{base}_states']} states {row[f'{base}_seconds']:.3f} s "
                    f"({row[f'{base}_ratio']:.0f}x)"
                )

            say(
                f"{name:<22} {source:<8} states {report.states!s:>8}  ours {ours_s:.4f} s  "
                f"{fmt('pm4py')}  {fmt('snakes')}  same {row['same_states']}"
                f" edges {report.edges} same {row['same_edges']}"
            )
            if net.final is not None and path is not None:
                res = _child(_pm4py_sound(path), args.sound_cap)
                ours_sound = report.verdict("sound")
                wf = report.workflow.holds if report.workflow else None
                entry = {
                    "net": name,
                    "states": report.states,
                    "sound": ours_sound,
                    "workflow_net": wf,
                    "sound_detail": next(c.detail for c in report.checks if c.name == "sound"),
                    "workflow_detail": report.workflow.detail if report.workflow else None,
                    "pm4py_sound": None if res is None else res[0][0],  # type: ignore[index]
                    "pm4py_seconds": None if res is None else res[0][1],  # type: ignore[index]
                }
                entry["agree"] = (
                    None
                    if entry["pm4py_sound"] is None
                    else bool(ours_sound and wf) == entry["pm4py_sound"]
                )
                soundness.append(entry)
                say(
                    f"    sound {ours_sound} workflow_net {wf}  pm4py woflan "
                    f"{entry['pm4py_sound']}  agree {entry['agree']}"
                )
    reduced = []
    nets = [parallel_workflow(n) for n in (10, 14, 18, args.reduced_max)]
    nets += [cycles(16), philosophers(8), philosophers(10), philosophers(12)]
    for net in nets:
        r = _reduced_row(net)
        reduced.append(r)
        say(
            f"{r['net']:<16} explicit {r['explicit_states']:>8} states "
            f"{r['explicit_seconds']:.3f} s"
            f"  reduced {r['reduced_deadlock_states']:>5}+{r['reduced_safe_states']} states "
            f"{r['reduced_seconds']:.4f} s  "
            f"{r['state_ratio']:.0f}x fewer  deadlock_free {r['deadlock_free']} "
            f"safe {r['safe']} agree {r['agree']}"
        )
    out = {
        "timing": f"ours: median of {args.repeats} runs; pm4py, SNAKES, Woflan: one run each",
        "cap_seconds": args.cap,
        "rows": rows,
        "soundness": soundness,
        "reduced": reduced,
    }
    if args.json:
        print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
