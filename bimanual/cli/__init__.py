"""The ``bimanual`` command line: a thin shell over the Python API (:mod:`bimanual`).

One module per command under ``bimanual.cli`` parses its arguments, calls the API and
prints; the parser of every command is built without importing the simulator, so
``bimanual --help`` is quick. Every command returns an exit code; bad input never produces
a traceback: errors of the toolkit (:class:`~spatial_graph.errors.BimanualError`) and
operating-system errors (an output path that is a file, a full disk) are printed as one
line and mapped to exit code 2 unless the command handled them. Output cut short by a
closed pipe (``bimanual validate ... | head``) ends quietly with exit code 141, as a
command killed by ``SIGPIPE`` does.

Examples
--------
>>> args = build_parser().parse_args(["simulate", "task.yaml", "--seed", "3"])
>>> args.command, args.file, args.seed, args.perturb
('simulate', 'task.yaml', 3, [])
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from spatial_graph.errors import BimanualError

__all__ = ["main", "build_parser"]

# Offscreen rendering (``--video``, the demo's frames) needs a GL backend without a display;
# MuJoCo reads this when it is first imported, which the command modules do.
os.environ.setdefault("MUJOCO_GL", "egl")

#: Sub-command modules, each exposing ``register(subparsers)`` that sets ``func``.
COMMANDS: tuple[str, ...] = (
    "validate",
    "net",
    "simulate",
    "falsify",
    "experiment",
    "demo",
    "robot",
    "infer",
)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors exit with code 2 and one message."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        print(f"bimanual: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser with every sub-command registered (or just ``only``: importing a command
    module imports what it needs, MuJoCo and matplotlib included, so ``bimanual validate``
    does not pay for the simulator)."""
    parser = _Parser(
        prog="bimanual",
        description="Validate, verify and simulate category-based bimanual tasks.",
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in COMMANDS if only is None else (only,):
        try:
            module = importlib.import_module(f"bimanual.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"bimanual.cli.{name}":
                continue
            raise
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script ``bimanual``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(argv[0] if argv and argv[0] in COMMANDS else None)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except BrokenPipeError:
        return _closed_pipe()
    except BimanualError as exc:
        print(f"bimanual: error: [{exc.code.value}] {exc.message}", file=sys.stderr)
        return 2
    except OSError as exc:  # an output path that cannot be written, a full disk...
        print(f"bimanual: error: {exc}", file=sys.stderr)
        return 2
    except RecursionError:  # a YAML/JSON document nested thousands deep (a robot profile...)
        print("bimanual: error: an input file is nested too deeply to read", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("bimanual: interrupted", file=sys.stderr)
        return 130


def _closed_pipe() -> int:
    """The reader of stdout went away: point stdout at /dev/null so that the interpreter's
    final flush does not complain, and exit as ``SIGPIPE`` would."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except OSError:
        pass
    return 141


if __name__ == "__main__":
    raise SystemExit(main())
