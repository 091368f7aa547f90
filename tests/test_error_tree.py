"""Every exception class the packages define is a BimanualError with a stable code, and no
module raises a plain builtin exception outside pydantic validators and a short allow-list.

Each module of spatial_graph, petrinet_bim, controller, sim and bimanual is imported; a
module that needs an optional extra that is not installed here is skipped, nothing else.
"""

from __future__ import annotations

import ast
import builtins
import importlib
import inspect
import pkgutil
from pathlib import Path
from types import ModuleType

import pytest

import bimanual
import controller
import petrinet_bim
import sim
import spatial_graph
from spatial_graph.errors import BimanualError, ErrorCode

PACKAGES = (spatial_graph, petrinet_bim, controller, sim, bimanual)

#: Optional extras a module may import at its top; without them the module is skipped.
OPTIONAL = {"distributed", "dask", "rerun", "pyarrow", "snakes", "pm4py", "OpenGL"}

#: Exceptions that may stay outside the tree: internal control flow only, never raised to a
#: caller. ``_Stop`` is how the numpy explorer's level functions in
#: ``petrinet_bim.reachability`` end the search at the state cap or at an unsafe firing;
#: one ``except`` in that module catches it. (``_Cap`` in ``explore`` is local to that
#: function, so it is not visible here.)
NOT_BIMANUAL: frozenset[str] = frozenset({"petrinet_bim.reachability._Stop"})


def _module_names() -> list[str]:
    names = []
    for pkg in PACKAGES:
        names.append(pkg.__name__)
        for info in pkgutil.walk_packages(pkg.__path__, prefix=f"{pkg.__name__}."):
            if info.name.rsplit(".", 1)[-1] == "__main__":
                continue  # running it is its point: importing it would run the CLI
            names.append(info.name)
    return sorted(names)


def _import(name: str) -> ModuleType:
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        missing = (exc.name or "").split(".")[0]
        if missing in OPTIONAL:
            pytest.skip(f"{name} needs the optional package {missing}")
        raise


def _exception_classes(module: ModuleType) -> list[type[BaseException]]:
    return [
        obj
        for _, obj in inspect.getmembers(module, inspect.isclass)
        if issubclass(obj, BaseException) and obj.__module__ == module.__name__
    ]


@pytest.mark.parametrize("name", _module_names())
def test_every_exception_is_a_bimanual_error(name: str) -> None:
    module = _import(name)
    for cls in _exception_classes(module):
        qualified = f"{cls.__module__}.{cls.__qualname__}"
        if qualified in NOT_BIMANUAL:
            continue
        assert issubclass(cls, BimanualError), f"{qualified} is not a BimanualError"


def test_the_layer_errors_carry_their_codes_and_keep_their_builtin_bases() -> None:
    from bimanual.experiments.parallel import JobError
    from petrinet_bim.analysis import CheckFailed, CheckResult
    from petrinet_bim.compiled import CompileError, SchedulerError
    from petrinet_bim.draw import DrawError
    from petrinet_bim.net import NetError
    from petrinet_bim.pnml import PnmlError, PnmlRefused, PnmlUnsupported
    from petrinet_bim.reachability import ExplorationError, StateSpaceTooLarge
    from sim.render import RenderUnavailable

    cases: list[tuple[BimanualError, ErrorCode, type[BaseException]]] = [
        (NetError("n"), ErrorCode.NET, ValueError),
        (CompileError("c"), ErrorCode.SCHEDULER, NetError),
        (SchedulerError("s"), ErrorCode.SCHEDULER, Exception),
        (StateSpaceTooLarge("t", (), ()), ErrorCode.EXPLORATION, ExplorationError),
        (CheckFailed(CheckResult("bounded", False, "x")), ErrorCode.CHECK, AssertionError),
        (DrawError("d"), ErrorCode.DRAW, ValueError),
        (RenderUnavailable("r"), ErrorCode.UNAVAILABLE, RuntimeError),
        (JobError(3, ValueError("bad")), ErrorCode.JOB, RuntimeError),
        (PnmlError("p", code="marking", element="place 'p'"), ErrorCode.PNML_MARKING, ValueError),
        (PnmlRefused("DOCTYPE"), ErrorCode.PNML_REFUSED, PnmlError),
        (PnmlUnsupported("coloured"), ErrorCode.PNML_UNSUPPORTED, PnmlError),
    ]
    for err, code, base in cases:
        assert isinstance(err, base)
        assert err.code is code
        assert str(err) == err.message


def test_a_pnml_code_keeps_the_value_the_cli_prints() -> None:
    import json

    from petrinet_bim.pnml import PnmlError

    err = PnmlError("bad", code="marking", element="place 'p'")
    assert err.code == "marking" and err.element == "place 'p'"
    assert json.loads(json.dumps({"code": err.code})) == {"code": "marking"}
    with pytest.raises(ValueError):
        PnmlError("bad", code="net")  # not a PNML code


# --- no plain builtin raises -------------------------------------------------------------

#: The builtin exception classes a module must not raise directly: every ``Exception``
#: subclass of :mod:`builtins` except the ``OSError`` family (a path that is not a folder
#: is the file system's own kind of error, and the CLI prints any ``OSError`` with exit 2).
#: ``SystemExit`` and the other ``BaseException``-only classes are not errors at all.
_BUILTIN_ERRORS = frozenset(
    name
    for name, obj in vars(builtins).items()
    if isinstance(obj, type) and issubclass(obj, Exception) and not issubclass(obj, OSError)
)

#: Decorators whose functions run inside pydantic, which turns their ``ValueError`` into a
#: ``ValidationError`` (the loaders then raise a TaskError, RobotError or StudyError).
_PYDANTIC_VALIDATORS = frozenset({"field_validator", "model_validator"})

#: (file, function) -> why a plain builtin raise stays there.
PLAIN_RAISES: dict[tuple[str, str], str] = {
    ("spatial_graph/errors.py", "TaskInvalid.__init__"): (
        "invariant: the toolkit never builds a TaskInvalid without problems"
    ),
    ("spatial_graph/loader.py", "_check_depth"): (
        "caught by parse_text, which turns it into a TaskInvalid (code schema)"
    ),
    ("spatial_graph/loader.py", "_unique_pairs"): (
        "json.loads hook; caught by parse_text, which turns it into a TaskInvalid (schema)"
    ),
    ("controller/motion.py", "MotionGenerator._check"): (
        "invariant: the steps come from the scheduler of the generator's own task"
    ),
    ("controller/motion.py", "MotionGenerator.targets_into"): (
        "invariant: the steps come from the scheduler of the generator's own task"
    ),
    ("petrinet_bim/properties/ltl.py", "buchi"): (
        "invariant: the tableau sees only the nodes nnf builds (a formula of the AST)"
    ),
    ("petrinet_bim/properties/ltl.py", "_Product.path"): (
        "invariant: asked only for a state the search reached (the path exists)"
    ),
    ("bimanual/__init__.py", "__getattr__"): (
        "a module __getattr__ must raise AttributeError (hasattr and getattr rely on it)"
    ),
    ("bimanual/cli/net.py", "_write_files"): (
        "caught by run() right above it and printed with exit 2"
    ),
}


def _decorator_name(node: ast.expr) -> str:
    target = node.func if isinstance(node, ast.Call) else node
    if isinstance(target, ast.Attribute):
        return target.attr
    return target.id if isinstance(target, ast.Name) else ""


class _Raises(ast.NodeVisitor):
    """Every ``raise X(...)`` / ``raise X`` of a builtin error name, with the qualified name
    of the function around it, outside pydantic validators."""

    def __init__(self) -> None:
        self.scope: list[str] = []
        self.in_validator = 0
        self.found: list[tuple[str, int, str]] = []

    def visit_ClassDef(self, node: ast.ClassDef) -> None:
        self.scope.append(node.name)
        self.generic_visit(node)
        self.scope.pop()

    def _function(self, node: ast.FunctionDef | ast.AsyncFunctionDef) -> None:
        validator = any(_decorator_name(d) in _PYDANTIC_VALIDATORS for d in node.decorator_list)
        self.scope.append(node.name)
        self.in_validator += validator
        self.generic_visit(node)
        self.in_validator -= validator
        self.scope.pop()

    visit_FunctionDef = _function
    visit_AsyncFunctionDef = _function

    def visit_Raise(self, node: ast.Raise) -> None:
        exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
        if isinstance(exc, ast.Name) and exc.id in _BUILTIN_ERRORS and not self.in_validator:
            self.found.append((".".join(self.scope) or "<module>", node.lineno, exc.id))
        self.generic_visit(node)


def _source_files() -> list[Path]:
    return sorted(f for pkg in PACKAGES for d in pkg.__path__ for f in Path(d).rglob("*.py"))


def test_no_module_raises_a_plain_builtin_exception() -> None:
    root = Path(__file__).resolve().parent.parent
    used: set[tuple[str, str]] = set()
    plain: list[str] = []
    for file in _source_files():
        rel = file.resolve().relative_to(root).as_posix()
        visitor = _Raises()
        visitor.visit(ast.parse(file.read_text(encoding="utf-8"), filename=rel))
        for function, line, name in visitor.found:
            if (rel, function) in PLAIN_RAISES:
                used.add((rel, function))
            else:
                plain.append(f"{rel}:{line} ({function}): raise {name}")
    assert not plain, "raise a BimanualError subclass instead:\n" + "\n".join(plain)
    assert used == set(PLAIN_RAISES), f"stale allow-list entries: {set(PLAIN_RAISES) - used}"


def test_the_argument_and_lookup_errors_keep_their_builtin_bases() -> None:
    from spatial_graph.errors import (
        ArgumentTypeError,
        ConfigurationError,
        UnknownBundledTask,
        UnknownCategory,
        UnknownKey,
    )

    cases: list[tuple[BimanualError, ErrorCode, tuple[type[BaseException], ...]]] = [
        (ConfigurationError("c"), ErrorCode.CONFIG, (ValueError,)),
        (ArgumentTypeError("a"), ErrorCode.CONFIG, (ConfigurationError, TypeError, ValueError)),
        (UnknownKey("k"), ErrorCode.CONFIG, (ConfigurationError, KeyError)),
        (UnknownBundledTask("b"), ErrorCode.SCHEMA, (KeyError,)),
        (UnknownCategory("u"), ErrorCode.SCHEMA, (ValueError,)),
    ]
    for err, code, bases in cases:
        assert isinstance(err, bases)
        assert err.code is code
        assert str(err) == err.message  # a KeyError would quote it


def test_former_builtin_raises_are_bimanual_errors_with_their_messages() -> None:
    from petrinet_bim.analysis import CheckResult, verdict
    from sim.render import parse_size
    from spatial_graph.bundled import bundled_task_path
    from spatial_graph.vocabulary import Category

    with pytest.raises(KeyError) as lookup:
        bundled_task_path("nope")
    assert isinstance(lookup.value, BimanualError) and lookup.value.code is ErrorCode.SCHEMA
    assert str(lookup.value).startswith("no bundled task 'nope'; available: ")
    with pytest.raises(ValueError, match="valid: uni_l") as category:
        Category.parse("bimanual")
    assert isinstance(category.value, BimanualError)
    with pytest.raises(ValueError, match="640x480") as size:
        parse_size("big")
    assert isinstance(size.value, BimanualError) and size.value.code is ErrorCode.CONFIG
    with pytest.raises(KeyError) as check:
        verdict([CheckResult("safe", True)], "live")
    assert isinstance(check.value, BimanualError) and str(check.value) == "'live'"
