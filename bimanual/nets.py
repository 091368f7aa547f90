"""``bimanual.verify``: the Petri net of a task, or a foreign PNML net, verified.

A task's net is its composed task net (once the task passes its spatial checks); a
``.pnml`` (or PIPE ``.xml``) file is read as it is, in any dialect
:mod:`petrinet_bim.pnml` reads. :func:`verify` gives a :class:`NetVerdict` whose
:meth:`~NetVerdict.to_json` is what ``bimanual net --json`` prints. One explicit-state limit
(:data:`EXPLICIT_LIMIT`, the default of :func:`petrinet_bim.verify.verify_net`) and one cap
(:data:`MAX_STATES`) hold for the CLI and the API.

Examples
--------
>>> from spatial_graph.bundled import bundled_task_path
>>> verdict = verify(bundled_task_path("roll-dough"))
>>> verdict.holds, verdict.to_json()["checks"]["deadlock_free"]
(True, True)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from petrinet_bim.limits import DEFAULT_MAX_STATES, EXPLICIT_LIMIT
from spatial_graph.errors import BimanualError, ErrorCode, Problem, TaskInvalid, TaskUnreadable

if TYPE_CHECKING:
    from petrinet_bim.net import PetriNet
    from petrinet_bim.properties.result import PropertyResult
    from petrinet_bim.validation import ValidatedTask
    from petrinet_bim.verify import NetReport
    from spatial_graph.model import Task

__all__ = [
    "EXPLICIT_LIMIT",
    "MAX_STATES",
    "LoadedNet",
    "NetRefused",
    "NetVerdict",
    "PropertyVerdict",
    "load_net",
    "UnsupportedProperty",
    "read_properties",
    "verify",
]

#: Default cap on explicitly explored states (``--max-states``).
MAX_STATES = DEFAULT_MAX_STATES
TASK_SUFFIXES = (".yaml", ".yml", ".json")
PNML_SUFFIXES = (".pnml", ".xml")


class NetRefused(BimanualError):
    """A file that cannot be verified: unreadable, refused for safety (DOCTYPE/ENTITY,
    executable content), a net class we do not verify, or the wrong suffix. ``reason`` is
    the short kind (``unreadable``, ``refused``, ``unsupported``, ``syntax``, ``usage``...)
    and ``element`` the element at fault, if any."""

    def __init__(self, message: str, reason: str = "unreadable", element: str | None = None):
        super().__init__(ErrorCode.SCHEMA, message)
        self.reason = reason
        self.element = element

    def to_json(self, file: str) -> dict[str, object]:
        """What ``bimanual net --json`` prints for a refused file."""
        out = _empty_json(file, self.message)
        out["error"] = {"code": self.reason, "element": self.element, "message": self.message}
        return out


@dataclass(frozen=True)
class LoadedNet:
    """A net with what its reader says: the PNML ``dialect`` (``None`` for a task's net),
    the reader's ``warnings`` and, for a task, its segment names."""

    net: PetriNet
    dialect: str | None = None
    warnings: tuple[str, ...] = ()
    segment_names: tuple[str, ...] | None = None
    #: the properties a task file states, as ``(name, formula text)``
    task_properties: tuple[tuple[str, str], ...] = ()


def _reason(exc: BimanualError) -> str:
    """The short kind of a PNML reader's error (``syntax``, ``refused``...)."""
    return str(exc.code.value)


def load_net(path: str | Path) -> LoadedNet:
    """The net of a file: the composed net of a task file whose spatial checks pass, or an
    imported PNML net. Raises :class:`~spatial_graph.errors.TaskInvalid` for an invalid
    task file and :class:`NetRefused` for anything unreadable or refused."""
    from petrinet_bim.pnml import PnmlError, read_pnml_document
    from spatial_graph.files import InputRefused

    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in PNML_SUFFIXES:
        try:
            doc = read_pnml_document(p)
        except PnmlError as exc:
            reason = _reason(exc)
            message = (
                str(exc) if reason in ("refused", "unsupported") else f"unreadable PNML: {exc}"
            )
            raise NetRefused(f"{path}: {message}", reason, exc.element) from None
        except InputRefused as exc:
            raise NetRefused(exc.message) from None
        except OSError as exc:
            raise NetRefused(f"cannot read {path}: {exc.strerror or exc}") from None
        return LoadedNet(doc.net, doc.dialect, tuple(doc.warnings))
    if suffix in TASK_SUFFIXES:
        from spatial_graph.loader import load_task

        try:
            task = load_task(p)
        except TaskUnreadable as exc:
            raise NetRefused(exc.message) from None
        return _task_net(task)
    raise NetRefused(f"{path}: expected a .yaml, .yml, .json, .pnml or .xml file", "usage")


def _task_net(task: Task) -> LoadedNet:
    from petrinet_bim.compose import task_net
    from spatial_graph.validate import spatial_problems

    problems = spatial_problems(task)
    if problems:
        raise TaskInvalid(problems)
    return LoadedNet(
        task_net(task),
        segment_names=tuple(s.name for s in task.segments),
        task_properties=tuple((p.name, p.formula) for p in task.properties),
    )


@dataclass(frozen=True)
class PropertyVerdict:
    """One property checked on a net: its ``id`` (the name a task file or a property file
    gives it, ``check-N`` for the N-th formula given alone) and the checker's ``result``."""

    id: str
    result: PropertyResult

    @property
    def answered(self) -> bool:
        """A verdict (or, for a bound, a value) was found."""
        r = self.result
        return r.holds is not None or (r.kind == "bound" and r.value is not None)

    @property
    def ok(self) -> bool:
        """The property holds (a bound: it was computed)."""
        r = self.result
        return r.holds is True or (r.kind == "bound" and r.value is not None)

    def to_json(self) -> dict[str, object]:
        """One element of ``properties`` in ``bimanual net --json``."""
        return {"id": self.id, **self.result.to_json()}


@dataclass(frozen=True)
class NetVerdict:
    """The verification of one net: ``file`` as given (``None`` for a value), the
    ``loaded`` net and its ``report``; for a task file whose spatial checks fail,
    ``report`` is ``None`` and ``problems`` lists them (the net is not verified)."""

    file: str | None
    loaded: LoadedNet | None
    report: NetReport | None
    problems: tuple[Problem, ...] = field(default=())
    properties: tuple[PropertyVerdict, ...] = field(default=())

    @property
    def valid(self) -> bool:
        """The task (if this is a task's net) passed its spatial checks."""
        return not self.problems

    @property
    def holds(self) -> bool:
        """Every applicable check passed and every property holds (``False`` also for an
        invalid task, and when a check that applies or a property could not be decided)."""
        return (
            self.report is not None
            and not self.report.failed
            and not self.report.undecided
            and all(p.ok for p in self.properties)
        )

    @property
    def undecided(self) -> tuple[str, ...]:
        """The checks that apply but were not decided, then the ids of the properties
        not answered (in report order)."""
        checks = () if self.report is None else tuple(c.name for c in self.report.undecided)
        return checks + tuple(p.id for p in self.properties if not p.answered)

    @property
    def decided_nothing(self) -> bool:
        """The net was verified but no check got a verdict and no property an answer (an
        exploration capped before it proved anything): ``bimanual net`` exits 2."""
        return (
            self.report is not None
            and not self.report.decided_any
            and not any(p.answered for p in self.properties)
        )

    @property
    def exit_code(self) -> int:
        """What ``bimanual net`` exits with: 0 when :attr:`holds`; 2 when
        :attr:`decided_nothing`; otherwise 1 (a check or property fails or is not decided,
        or the task file is invalid)."""
        if self.holds:
            return 0
        return 2 if self.decided_nothing else 1

    def check_drawing(self, path: str | Path, segment: int | None = None) -> None:
        """Raise :class:`~petrinet_bim.draw.DrawError` when :meth:`draw` would refuse
        ``path`` (a suffix other than ``.png`` or ``.svg``) or there is no net to draw."""
        from petrinet_bim.draw import DrawError

        if self.loaded is None:
            raise DrawError(f"{path}: the task is invalid, there is no net to draw")
        if Path(path).suffix.lower() not in (".png", ".svg"):
            raise DrawError(f"{path}: a drawing is a .png or .svg file")

    def draw(self, path: str | Path, segment: int | None = None) -> Path:
        """Draw the net to ``path`` (PNG or SVG, written atomically): the initial marking,
        or, when a check failed, the first failed check's counterexample (its firing
        sequence numbered in order, its final marking as tokens, named in the caption).
        ``segment`` (0-based) draws the task's summary with that segment in detail; tasks
        longer than :data:`petrinet_bim.draw.MAX_FULL_SEGMENTS` segments are drawn that way
        anyway. A task's net gets its segment names on the bands."""
        from petrinet_bim.draw import draw_net

        self.check_drawing(path, segment)
        assert self.loaded is not None  # checked above
        net = self.loaded.net
        checks = self.report.checks if self.report is not None else ()
        failed = next((c for c in checks if c.holds is False and c.marking is not None), None)
        marking, sequence, title = None, (), None
        if failed is not None:
            marking, sequence = failed.marking, failed.sequence
            title = f"{net.name}: counterexample of {failed.name} ({len(sequence)} firings)"
        else:
            prop = next(
                (p for p in self.properties if p.result.holds is False and p.result.trace),
                None,
            )
            if prop is not None:
                from petrinet_bim.reachability import replay

                trace = prop.result.trace
                assert trace is not None  # chosen for its trace
                sequence = trace.firing_sequence
                marking = replay(net, sequence)
                loop = (
                    "" if trace.loop_start is None else f", loop from firing {trace.loop_start + 1}"
                )
                title = f"{net.name}: counterexample of {prop.id} ({len(sequence)} firings{loop})"
        names = self.loaded.segment_names
        return draw_net(
            net,
            path,
            marking=marking,
            highlight=sequence,
            segment=segment,
            segment_names=None if names is None else list(names),
            title=title,
        )

    def to_json(self) -> dict[str, object]:
        """What ``bimanual net --json`` prints for this file."""
        if self.report is None or self.loaded is None:
            out = _empty_json(self.file, "the task file is invalid")
            out["valid"] = False
            out["errors"] = [p.to_json() for p in self.problems]
            return out
        out = {"file": self.file, **self.report.to_json()}
        if self.loaded.dialect is not None:
            out["dialect"] = self.loaded.dialect
        else:
            out["valid"] = True
        out["properties"] = [p.to_json() for p in self.properties]
        return out


def _empty_json(file: str | None, reason: str) -> dict[str, object]:
    """The report's shape with nothing verified."""
    from petrinet_bim.analysis import CHECKS

    return {
        "file": file,
        "states": None,
        "states_lower_bound": None,
        "edges": None,
        "method": None,
        "methods": {c: None for c in CHECKS},
        "seconds": 0.0,
        "reason": reason,
        "reduced_states": None,
        "checks": {c: None for c in CHECKS},
        "undecided": [],
        "workflow_net": None,
        "details": {},
        "counterexamples": {},
        "warnings": [],
    }


def verify(
    task_or_net: Task | ValidatedTask | PetriNet | LoadedNet | str | Path | object,
    properties: Sequence[object] = (),
    *,
    max_states: int = MAX_STATES,
) -> NetVerdict:
    """Verify a net as ``bimanual net`` does: boundedness, safeness, deadlocks, completion,
    dead transitions, invariants and the category properties, each with the method that
    decided it. Takes a task or net file path, a :class:`~spatial_graph.model.Task`, a
    validated task (or a :class:`~bimanual.validation.Validation`), a
    :class:`~petrinet_bim.net.PetriNet` or a :class:`LoadedNet`. An invalid task is a
    verdict with ``problems``; an unreadable or refused file raises :class:`NetRefused`.

    ``properties`` are checked too, after the properties a task file states: formula
    text in the property language (``"A G (paused(left, 3) -> F active(left, 3))"``,
    named ``check-1``, ``check-2``...), ``(name, text)`` pairs, formula values of
    :mod:`petrinet_bim.properties.syntax`, or properties read from a Contest XML or
    text file (:func:`read_properties`). Text that is not a property, or names a place
    the net lacks, raises :class:`~petrinet_bim.properties.syntax.PropertyError`."""
    from bimanual.validation import Validation
    from petrinet_bim.net import PetriNet
    from petrinet_bim.validation import ValidatedTask
    from petrinet_bim.verify import verify_net
    from spatial_graph.model import Task

    if not isinstance(max_states, int) or isinstance(max_states, bool) or max_states < 1:
        raise BimanualError(
            ErrorCode.CONFIG, f"max_states must be an integer >= 1, got {max_states!r}"
        )
    file: str | None = None
    try:
        if isinstance(task_or_net, str | Path):
            file = str(task_or_net)
            loaded = load_net(task_or_net)
        elif isinstance(task_or_net, LoadedNet):
            loaded = task_or_net
        elif isinstance(task_or_net, PetriNet):
            loaded = LoadedNet(task_or_net)
        elif isinstance(task_or_net, Validation):
            file = task_or_net.file
            if task_or_net.task is None:
                return NetVerdict(file, None, None, task_or_net.problems)
            loaded = _task_net(task_or_net.task)
        elif isinstance(task_or_net, ValidatedTask):
            loaded = LoadedNet(task_or_net.net, segment_names=_names(task_or_net.task))
        elif isinstance(task_or_net, Task):
            loaded = _task_net(task_or_net)
        else:
            from spatial_graph.errors import ArgumentTypeError

            raise ArgumentTypeError(
                "verify takes a task or net file path, a Task, a validated task, a PetriNet "
                f"or a LoadedNet, got {type(task_or_net).__name__}"
            )
    except TaskInvalid as exc:
        return NetVerdict(file, None, None, exc.problems)
    named = _named_properties(loaded, properties)
    report = verify_net(loaded.net, max_states=max_states, warnings=loaded.warnings)
    return NetVerdict(file, loaded, report, properties=_check(loaded, named, max_states))


def _named_properties(loaded: LoadedNet, given: Sequence[object]) -> list[tuple[str, object]]:
    """``(id, formula or error text)`` of the task's own properties, then of ``given``; a
    task's property that does not parse is kept as its message (it is reported undecided,
    with the reason), one given here raises."""
    from petrinet_bim.properties.mcc import MccProperty
    from petrinet_bim.properties.parse import parse_formula
    from petrinet_bim.properties.syntax import PropertyError

    net, names = loaded.net, loaded.segment_names
    out: list[tuple[str, object]] = []
    for name, text in loaded.task_properties:
        try:
            out.append((name, parse_formula(text, net=net, segments=names)))
        except PropertyError as exc:
            out.append((name, exc.message))
    for k, item in enumerate(given, 1):
        if isinstance(item, UnsupportedProperty):
            out.append((item.id, item.reason))
        elif isinstance(item, MccProperty):
            out.append((item.id, item.formula))
        elif isinstance(item, str):
            out.append((f"check-{k}", parse_formula(item, net=net, segments=names)))
        elif isinstance(item, tuple) and len(item) == 2 and isinstance(item[1], str):
            out.append((str(item[0]), parse_formula(item[1], net=net, segments=names)))
        else:
            out.append((f"check-{k}", item))
    return out


def _check(
    loaded: LoadedNet, named: list[tuple[str, object]], max_states: int
) -> tuple[PropertyVerdict, ...]:
    from petrinet_bim.properties.check import check_properties
    from petrinet_bim.properties.result import PropertyResult

    formulas = [f for _, f in named if not isinstance(f, str)]
    results = iter(check_properties(loaded.net, formulas, max_states=max_states))  # type: ignore[arg-type]
    out = []
    for pid, f in named:
        if isinstance(f, str):  # a property that does not parse or is not supported
            result = PropertyResult(f, "ctl", None, reason=f)
        else:
            result = next(results)
        out.append(PropertyVerdict(pid, result))
    return tuple(out)


@dataclass(frozen=True)
class UnsupportedProperty:
    """A property of a Contest file that the formula language cannot hold (two token
    counts compared, say): checked as undecided, with ``reason``."""

    id: str
    reason: str


def read_properties(path: str | Path, net: PetriNet | None = None) -> tuple[object, ...]:
    """The properties of a Contest XML file (``.xml``) or a text file (one formula per
    line, ``NAME: formula``, ``#`` comments), in file order, ready for :func:`verify`; a
    Contest property our language cannot hold is an :class:`UnsupportedProperty` (it
    answers ``CANNOT_COMPUTE``). A file that cannot be read raises
    :class:`~petrinet_bim.properties.syntax.PropertyError`."""
    from petrinet_bim.properties.mcc import MccProperty, read_mcc_entries, read_text_properties

    if Path(path).suffix.lower() == ".xml":
        return tuple(
            e if isinstance(e, MccProperty) else UnsupportedProperty(*e)
            for e in read_mcc_entries(path)
        )
    return tuple(read_text_properties(path, net=net))


def _names(task: Task) -> tuple[str, ...]:
    return tuple(s.name for s in task.segments)
