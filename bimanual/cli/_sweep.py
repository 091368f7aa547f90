"""``bimanual experiment sweep STUDY.yaml [--jobs N | --scheduler tcp://HOST:PORT |
--scheduler tls://HOST:PORT [--tls-ca-file CA.pem --tls-cert CERT.pem --tls-key KEY.pem]]
[--out DIR] [--json]``: every run of a study file (:func:`bimanual.sweep`).

Runs go to ``--jobs`` local processes (default: the machine's cores) or, with
``--scheduler``, to the Dask cluster at that address (``tls://``: encrypted, with the
certificates given or those of the Dask configuration); the table is the same either way.
Files go to ``--out`` (default ``out/study-<study name>``); a rerun with the same folder
skips the runs already done, and says on stderr which journal rows it did not reuse (a
malformed row, a run of other inputs: both run again). ``--json`` prints ``{"study",
"runs", "executed", "skipped", "outcomes", "files", "warnings"}``.

Exit codes: 0 every run has a row (failed runs included), 1 the executor lost runs (a
worker died, the scheduler had no worker for 60 s or went away), 2 usage error (bad study
file, every problem on a line; unreachable scheduler or one that is not Dask; a bad
certificate; output path not a folder or in use by another sweep; a missing optional
package).
"""

from __future__ import annotations

import argparse
import sys
import time

from bimanual.cli._common import print_json, print_refusal

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The sweep's arguments on the ``experiment`` parser (unused by the other names)."""
    parser.add_argument(
        "study", nargs="?", metavar="STUDY.yaml", help="sweep: the study file (see docs/studies.md)"
    )
    parser.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help="sweep: run on the Dask cluster whose scheduler listens there (tls://HOST:PORT: "
        "encrypted, see --tls-ca-file)",
    )
    parser.add_argument(
        "--tls-ca-file",
        metavar="CA.pem",
        help="sweep, tls:// scheduler: the certificate authority of the cluster's certificates "
        "(default: distributed.comm.tls.ca-file of the Dask configuration)",
    )
    parser.add_argument(
        "--tls-cert",
        metavar="CERT.pem",
        help="sweep, tls:// scheduler: this client's certificate (default: the Dask "
        "configuration's distributed.comm.tls.client.cert)",
    )
    parser.add_argument(
        "--tls-key",
        metavar="KEY.pem",
        help="sweep, tls:// scheduler: the certificate's private key (default: the Dask "
        "configuration's distributed.comm.tls.client.key)",
    )


def run(args: argparse.Namespace) -> int:
    """Run the study named by ``args.study``; exit code as in the module docstring."""
    from bimanual.experiments.cluster import TLSFiles, WorkersGone
    from bimanual.experiments.parallel import JobError
    from bimanual.experiments.study import StudyError
    from bimanual.studies import ExperimentInfeasible, sweep
    from spatial_graph.errors import BimanualError

    prog = "bimanual experiment sweep"
    if args.study is None:
        print(f"{prog}: error: name the study file: {prog} STUDY.yaml", file=sys.stderr)
        return 2
    if args.scheduler is not None and args.jobs is not None:
        print(f"{prog}: error: give --jobs or --scheduler, not both", file=sys.stderr)
        return 2
    if args.seeds is not None:
        print(
            f"{prog}: error: --seeds is not used by sweep: the study names its seeds",
            file=sys.stderr,
        )
        return 2
    if getattr(args, "robot", None) is not None:  # --robot of the other experiments
        print(
            f"{prog}: error: --robot is not used by sweep: the study names its robots",
            file=sys.stderr,
        )
        return 2
    tls = TLSFiles(args.tls_ca_file, args.tls_cert, args.tls_key)
    if tls.given() and args.scheduler is None:
        print(f"{prog}: error: --tls-ca-file, --tls-cert and --tls-key need --scheduler "
              "tls://HOST:PORT", file=sys.stderr)  # fmt: skip
        return 2

    def warn(line: str) -> None:
        print(f"{prog}: warning: {line}", file=sys.stderr)

    wall0 = time.perf_counter()
    try:
        result = sweep(
            args.study,
            out=args.out,
            jobs=args.jobs,
            scheduler=args.scheduler,
            feasibility=not args.no_feasibility,
            tls=tls,
            on_warning=warn,
        )
    except StudyError as exc:
        for line in exc.problems:  # every problem of the file, as validate lists a task's
            print(f"{prog}: error: [{exc.code.value}] {line}", file=sys.stderr)
        return 2
    except WorkersGone as exc:
        print(f"{prog}: error: {exc.message} (rerun with the same --out to resume)",
              file=sys.stderr)  # fmt: skip
        return 1
    except ExperimentInfeasible as exc:
        print_refusal(prog, exc, "pass --no-feasibility to run it anyway")
        return 1
    except JobError as exc:
        print(f"{prog}: error: {exc} (rerun with the same --out to resume)", file=sys.stderr)
        return 1
    except BimanualError as exc:  # an address, a certificate, a folder in use...
        print(f"{prog}: error: [{exc.code.value}] {exc.message}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - wall0
    if args.json:
        print_json(result.to_json())
    else:
        counts = ", ".join(f"{n} {o}" for o, n in result.outcomes().items())
        print(
            f"study {result.study}: {len(result.rows)} runs ({counts}); "
            f"{result.executed} run now, {result.skipped} already done ({wall:.1f} s wall)"
        )
    where = sys.stderr if args.json else sys.stdout
    folder = result.paths[0].parent if result.paths else args.out
    print(f"wrote {len(result.paths)} files to {folder}/", file=where)
    return 0
