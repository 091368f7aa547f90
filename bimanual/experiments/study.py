"""Study files: a grid of runs (tasks x robots x pushes x seeds) and the run of one point.

A study file is YAML (or JSON)::

    study: push-magnitude
    tasks: [sym-leader-switch, asym-r-dom]     # bundled task names or task file paths
    robots: [talos]                            # bundled profile names or profile paths
    pushes: {hand: [left], force_N: [0, 50, 100], direction: [[0, 0, -1]], window_s: [[1, 1.5]]}
    seeds: 3                                   # 0, 1, 2; or a list: [0, 7, 11]
    max_time_s: 6                              # optional: stop each run after 6 s simulated

Every combination is one :class:`StudyRun`; the runs are numbered in the order of the file
(tasks outermost, then robots, hands, forces, directions, windows, seeds), which is the
order of the results table. A push of ``force_N: 0`` is a run without a push (a baseline
beside the pushed runs). Paths are relative to the study file.

:func:`load_study` reads every task file and profile once: each run carries their content
(a :class:`TaskSource` and the loaded profile), so that a worker on another machine needs
only the package, and a digest of everything the run depends on (the task's bytes, the
profile's, its model and SRDF files', the package version): a run id changes whenever one
of them does, which is what resuming matches on.

:func:`run_point` simulates one run and returns its row; it never raises: a run that fails
is a row whose ``outcome`` is ``failed`` and whose ``error`` says why.

Examples
--------
>>> spec = StudySpec.model_validate(
...     {"study": "s", "tasks": ["uni-r"], "pushes": {"force_N": [0, 50]}, "seeds": 2}
... )
>>> [(r.force_N, r.seed) for r in spec.runs()]
[(0.0, 0), (0.0, 1), (50.0, 0), (50.0, 1)]
"""

from __future__ import annotations

import hashlib
import itertools
import math
import os
import stat
from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from controller.profile import DEFAULT_ROBOT, RobotProfile
from petrinet_bim.validation import ValidatedTask, validate_task
from spatial_graph.bundled import bundled_task_names, bundled_task_path
from spatial_graph.errors import ConfigurationError, TaskError, TaskInvalid
from spatial_graph.loader import load_task, parse_task, parse_text, read_document

__all__ = [
    "COLUMNS",
    "StudyError",
    "StudyRun",
    "StudySpec",
    "PushGrid",
    "Study",
    "TaskSource",
    "load_study",
    "run_point",
    "warm_worker",
]

MAX_RUNS = 1_000_000
#: Simulated seconds of runs a worker is sent in one task, at most (:meth:`Study.batch_size`).
BATCH_SIMULATED_S = 10.0
#: Runs a worker is sent in one task, at most.
MAX_BATCH = 8
#: (task, robot) pairs a worker warms with, at most, before only one per robot.
MAX_WARM_PAIRS = 16
#: Simulated seconds of the run :func:`warm_worker` makes of each task on each robot.
WARM_SIMULATED_S = 0.002
_Finite = Annotated[float, Field(allow_inf_nan=False)]
_Name = Annotated[str, Field(min_length=1, max_length=200)]


class StudyError(ConfigurationError):
    """A study file that cannot be used; the message names the file and the field.

    ``problems`` holds one line per problem found (every field the schema refuses, each
    with the file's name), the message the first of them with how many more there are."""

    def __init__(self, message: str, problems: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.problems = problems or (message,)


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class PushGrid(_Frozen):
    """The pushes of a study: every combination of ``hand``, ``force_N`` [N] (magnitude,
    >= 0; 0 means no push), unit-normalised ``direction`` (world axes) and ``window_s``
    ``[t0, t1]`` [s] during which the force acts on the hand's wrist."""

    hand: list[Literal["left", "right"]] = Field(default_factory=lambda: ["left"], min_length=1)
    force_N: list[Annotated[_Finite, Field(ge=0, le=10_000)]] = Field(min_length=1)
    direction: list[tuple[_Finite, _Finite, _Finite]] = Field(
        default_factory=lambda: [(0.0, 0.0, -1.0)], min_length=1
    )
    window_s: list[tuple[_Finite, _Finite]] = Field(
        default_factory=lambda: [(1.0, 1.5)], min_length=1
    )

    @field_validator("direction")
    @classmethod
    def _unit(cls, value: list[tuple[float, float, float]]) -> list[tuple[float, float, float]]:
        out = []
        for d in value:
            norm = math.sqrt(sum(c * c for c in d))
            if not norm > 1e-9:
                raise ValueError(f"a direction must not be the zero vector, got {list(d)}")
            out.append((d[0] / norm, d[1] / norm, d[2] / norm))
        return out

    @field_validator("window_s")
    @classmethod
    def _window(cls, value: list[tuple[float, float]]) -> list[tuple[float, float]]:
        for t0, t1 in value:
            if not 0 <= t0 < t1 <= 3600:
                raise ValueError(f"a window needs 0 <= t0 < t1 <= 3600 s, got [{t0}, {t1}]")
        return value


class StudySpec(_Frozen):
    """A study file's contents (see the module docstring)."""

    study: Annotated[str, Field(min_length=1, max_length=100, pattern=r"^[A-Za-z0-9_.-]+$")]
    tasks: list[_Name] = Field(min_length=1)
    robots: list[_Name] = Field(default_factory=lambda: [DEFAULT_ROBOT], min_length=1)
    pushes: PushGrid | None = None
    seeds: Annotated[int, Field(ge=1, le=100_000)] | list[Annotated[int, Field(ge=0)]] = 1
    max_time_s: Annotated[_Finite, Field(gt=0, le=3600)] | None = None

    @field_validator("seeds")
    @classmethod
    def _seeds(cls, value: int | list[int]) -> int | list[int]:
        if isinstance(value, list):
            if not value:
                raise ValueError("seeds must name at least one seed")
            if len(set(value)) != len(value):
                raise ValueError("seeds must not repeat")
            if max(value) >= 2**32:
                raise ValueError("a seed must be below 2**32")
        return value

    @property
    def seed_list(self) -> tuple[int, ...]:
        """The seeds of every grid point."""
        return tuple(range(self.seeds)) if isinstance(self.seeds, int) else tuple(self.seeds)

    @property
    def size(self) -> int:
        """The number of runs."""
        p = self.pushes
        pushes = 1 if p is None else len(p.hand) * len(p.force_N) * len(p.direction)
        windows = 1 if p is None else len(p.window_s)
        return len(self.tasks) * len(self.robots) * pushes * windows * len(self.seed_list)

    def runs(self) -> tuple[StudyRun, ...]:
        """Every run of the grid, numbered in the file's order."""
        p = self.pushes
        hands: list[str | None] = [None] if p is None else list(p.hand)
        forces = [0.0] if p is None else [float(f) for f in p.force_N]
        directions = [(0.0, 0.0, 0.0)] if p is None else p.direction
        windows = [(0.0, 0.0)] if p is None else p.window_s
        grid = itertools.product(
            self.tasks, self.robots, hands, forces, directions, windows, self.seed_list
        )
        return tuple(
            StudyRun(i, t, r, h, f, tuple(d), tuple(w), s, self.max_time_s)  # type: ignore[arg-type]
            for i, (t, r, h, f, d, w, s) in enumerate(grid)
        )


@dataclass(frozen=True)
class StudyRun:
    """One point of a study's grid: ``task`` and ``robot`` as the file names them, the
    pushed ``hand`` (``None``: the study has no pushes), ``force_N`` [N] along the unit
    ``direction`` during ``window_s`` [s], the ``seed`` and the run's ``max_time_s``."""

    index: int
    task: str
    robot: str
    hand: str | None
    force_N: float
    direction: tuple[float, float, float]
    window_s: tuple[float, float]
    seed: int
    max_time_s: float | None
    #: a digest of everything the run depends on besides the fields above (the task
    #: file's bytes, the profile's, its model and SRDF files', the package version)
    inputs_digest: str = ""

    @property
    def point(self) -> str:
        """The run's grid point: the run id without the digest of its inputs' content."""
        d = ",".join(repr(float(c)) for c in self.direction)
        w = ",".join(repr(float(c)) for c in self.window_s)
        return (
            f"{self.task}|{self.robot}|{self.hand}|{float(self.force_N)!r}|{d}|{w}|"
            f"{self.seed}|{self.max_time_s!r}"
        )

    @property
    def run_id(self) -> str:
        """What identifies the run's inputs (not its position): resuming matches on it."""
        return f"{self.point}|{self.inputs_digest}"

    def inputs(self) -> dict[str, Any]:
        """The input columns of the run's row."""
        return {
            "run": self.index,
            "task": self.task,
            "robot": self.robot,
            "hand": self.hand,
            "force_N": float(self.force_N),
            "direction_x": float(self.direction[0]),
            "direction_y": float(self.direction[1]),
            "direction_z": float(self.direction[2]),
            "window_t0_s": float(self.window_s[0]),
            "window_t1_s": float(self.window_s[1]),
            "seed": int(self.seed),
            "max_time_s": None if self.max_time_s is None else float(self.max_time_s),
        }


#: The results table's columns and their types, in order (``None`` where a value is absent).
COLUMNS: tuple[tuple[str, str], ...] = (
    ("run", "int"),
    ("run_id", "str"),
    ("task", "str"),
    ("category", "str"),
    ("robot", "str"),
    ("hand", "str"),
    ("force_N", "float"),
    ("direction_x", "float"),
    ("direction_y", "float"),
    ("direction_z", "float"),
    ("window_t0_s", "float"),
    ("window_t1_s", "float"),
    ("seed", "int"),
    ("max_time_s", "float"),
    ("outcome", "str"),
    ("cause", "str"),
    ("error", "str"),
    ("completion_time_s", "float"),
    ("simulated_s", "float"),
    ("mean_error_left_mm", "float"),
    ("max_error_left_mm", "float"),
    ("mean_error_right_mm", "float"),
    ("max_error_right_mm", "float"),
    ("max_error_mm", "float"),
    ("max_rel_error_mm", "float"),
    ("mujoco_warnings", "int"),
    # held objects (null for an object-free task): over the task's objects
    ("objects", "str"),
    ("internal_force_max_N", "float"),
    ("internal_force_mean_N", "float"),
    ("objects_slipped", "int"),
    ("objects_dropped", "int"),
    # the category specs and the task file's specs checked on the run (sim.specs)
    ("specs_checked", "int"),
    ("specs_violated", "int"),
    ("specs_violated_names", "str"),
    ("specs_min_robustness", "float"),
)
_METRICS = [name for name, _ in COLUMNS[COLUMNS.index(("outcome", "str")) :]]


def _round(value: object, digits: int = 4) -> float | None:
    if value is None:
        return None
    v = float(value)  # type: ignore[arg-type]
    return round(v, digits) if math.isfinite(v) else None


@dataclass(frozen=True)
class TaskSource:
    """A task file's content as read on the machine that loaded the study: its ``text``,
    the ``suffix`` that says how to parse it (``.json`` or YAML) and the ``path`` it was
    read from (for messages only). Sent with every run, so no worker reads the file."""

    text: str
    suffix: str
    path: str

    @classmethod
    def read(cls, path: str | Path) -> TaskSource:
        """The task file at ``path`` (bounded as :func:`spatial_graph.loader.read_document`
        reads it; raises its :class:`~spatial_graph.errors.TaskUnreadable`)."""
        from spatial_graph.errors import TaskUnreadable
        from spatial_graph.files import InputRefused, read_bounded
        from spatial_graph.loader import MAX_FILE_BYTES

        p = Path(path)
        try:
            raw = read_bounded(p, MAX_FILE_BYTES, "task file")
        except InputRefused as exc:
            raise TaskUnreadable(str(exc)) from None
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            raise TaskUnreadable(f"cannot read {p}: not UTF-8 text (byte {exc.start})") from None
        return cls(text, p.suffix, str(p))


@lru_cache(maxsize=64)
def _validated_text(text: str, suffix: str) -> ValidatedTask:
    return validate_task(parse_task(parse_text(text, suffix)))


@lru_cache(maxsize=64)
def _validated(task_file: str) -> ValidatedTask:
    return validate_task(load_task(task_file))


def _validated_source(task: TaskSource | str) -> ValidatedTask:
    if isinstance(task, TaskSource):
        return _validated_text(task.text, task.suffix)
    return _validated(task)


def _category(validated: ValidatedTask) -> str:
    seen: list[str] = []
    for seg in validated.task.segments:
        if seg.category.value not in seen:
            seen.append(seg.category.value)
    return "+".join(seen)


def run_point(run: StudyRun, task: TaskSource | str, robot: RobotProfile | str) -> dict[str, Any]:
    """Simulate ``run`` (its ``task``: the file's content, or a path read here; its
    ``robot``: a loaded profile, a bundled name or a path) and return its row:
    :data:`COLUMNS`. Never raises for a failed run."""
    from sim.perturbation import Perturbation
    from sim.runner import SimConfig, simulate
    from spatial_graph.vocabulary import Hand

    row: dict[str, Any] = {name: None for name, _ in COLUMNS}
    row.update(run.inputs())
    row["run_id"] = run.run_id
    try:
        validated = _validated_source(task)
        row["category"] = _category(validated)
        pushes = []
        if run.hand is not None and run.force_N > 0:
            force = tuple(run.force_N * c for c in run.direction)
            pushes.append(Perturbation(Hand(run.hand), run.window_s[0], run.window_s[1], force))  # type: ignore[arg-type]
        result = simulate(
            validated,
            pushes,
            seed=run.seed,
            config=SimConfig(max_time_s=run.max_time_s),
            robot=robot,
        )
    except Exception as exc:  # a failed run is a row with its error, never a lost study
        row["outcome"] = "failed"
        row["error"] = f"{type(exc).__name__}: {exc}".splitlines()[0][:500]
        return row
    summary = result.summary()
    hands = summary["hands"]
    row["outcome"] = result.outcome
    row["cause"] = result.cause
    row["completion_time_s"] = _round(result.completion_time_s)
    row["simulated_s"] = _round(summary["simulated_seconds"])
    for hand in ("left", "right"):
        row[f"mean_error_{hand}_mm"] = _round(hands[hand]["mean_error_mm"])  # type: ignore[index]
        row[f"max_error_{hand}_mm"] = _round(hands[hand]["max_error_mm"])  # type: ignore[index]
    both = [row["max_error_left_mm"], row["max_error_right_mm"]]
    row["max_error_mm"] = max((v for v in both if v is not None), default=None)
    row["max_rel_error_mm"] = _round(summary["relative"]["max_error_mm"])  # type: ignore[index]
    row["mujoco_warnings"] = int(result.warnings)
    broken = [v.spec.name for v in result.specs if not v.satisfied]
    finite = [v.robustness for v in result.specs if math.isfinite(v.robustness)]
    row["specs_checked"] = len(result.specs)
    row["specs_violated"] = len(broken)
    row["specs_violated_names"] = "; ".join(broken) or None
    row["specs_min_robustness"] = _round(min(finite), 6) if finite else None
    held = summary.get("objects") or {}
    if held:
        row["objects"] = "+".join(sorted(held))
        peaks = [o["internal_force_max_N"] for o in held.values()]  # type: ignore[index]
        means = [o["internal_force_mean_N"] for o in held.values()]  # type: ignore[index]
        row["internal_force_max_N"] = _round(max((v for v in peaks if v is not None), default=None))
        row["internal_force_mean_N"] = _round(
            max((v for v in means if v is not None), default=None)
        )
        row["objects_slipped"] = sum(bool(o["slipped"]) for o in held.values())  # type: ignore[index]
        row["objects_dropped"] = sum(bool(o["dropped"]) for o in held.values())  # type: ignore[index]
    return row


def warm_worker(pairs: tuple[tuple[TaskSource | str, RobotProfile | str], ...]) -> int:
    """Prepare this process for runs of each ``(task, robot)`` of ``pairs``: import the
    simulator and make a run of :data:`WARM_SIMULATED_S` of each, which validates the task
    and compiles the robot (or the task's scene) and the start posture into this process's
    caches, where every later run of them finds them. A pair that fails is left (its runs
    report why); returns how many warmed. The caches hold only what the inputs determine,
    so a warmed worker's rows are the rows of a cold one."""
    from sim.runner import SimConfig, simulate

    warmed = 0
    for task, robot in pairs:
        try:
            validated = _validated_source(task)
            simulate(
                validated, (), seed=0, config=SimConfig(max_time_s=WARM_SIMULATED_S), robot=robot
            )
        except Exception:  # noqa: BLE001 - the study's own runs of the pair report it
            continue
        warmed += 1
    return warmed


@dataclass(frozen=True)
class Study:
    """A loaded study: the ``spec``, the file it came from, where each task and robot named
    in it lives (``task_files``/``robot_files``: name as written -> path or name), what
    each run is sent (``task_sources``: the task file's content; ``robots``: a bundled
    name, or the profile loaded here), each robot's profile name (``robot_names``) and a
    digest of each task's and robot's content (``task_digests``, ``robot_digests``)."""

    spec: StudySpec
    path: Path
    task_files: dict[str, str]
    robot_files: dict[str, str]

    task_digests: dict[str, str] = field(default_factory=dict)
    task_sources: dict[str, TaskSource] = field(default_factory=dict)
    robots: dict[str, RobotProfile | str] = field(default_factory=dict)
    robot_names: dict[str, str] = field(default_factory=dict)
    robot_digests: dict[str, str] = field(default_factory=dict)

    def inputs_digest(self, task: str, robot: str) -> str:
        """The digest of everything a run of ``task`` on ``robot`` depends on besides its
        grid point: the task's and the robot's content and the package version."""
        parts = (self.task_digests.get(task, ""), self.robot_digests.get(robot, ""), _version())
        return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:16]

    def runs(self) -> tuple[StudyRun, ...]:
        """Every run of the study, in table order (each carrying its inputs' digest)."""
        return tuple(
            replace(r, inputs_digest=self.inputs_digest(r.task, r.robot)) for r in self.spec.runs()
        )

    def _inputs(self, task: str, robot: str) -> tuple[TaskSource | str, RobotProfile | str]:
        """The task and robot named ``task`` and ``robot``: content, not paths, wherever
        the study has it (a study built by hand may give only the paths)."""
        return (
            self.task_sources.get(task, self.task_files[task]),
            self.robots.get(robot, self.robot_files[robot]),
        )

    def job_args(self, run: StudyRun) -> tuple[StudyRun, TaskSource | str, RobotProfile | str]:
        """The arguments of :func:`run_point` for ``run`` (:meth:`_inputs`)."""
        return (run, *self._inputs(run.task, run.robot))

    def warm_args(self) -> tuple[tuple[TaskSource | str, RobotProfile | str], ...]:
        """The ``(task, robot)`` pairs a worker of this study warms with (the argument of
        :func:`warm_worker`, as the runs are sent them): every pair of the study when it
        has at most :data:`MAX_WARM_PAIRS`, else the first task of each robot (imports and
        the robot's model; each other task is prepared by its first run in the worker)."""
        pairs = list(dict.fromkeys((r.task, r.robot) for r in self.spec.runs()))
        if len(pairs) > MAX_WARM_PAIRS:
            pairs = list({robot: (task, robot) for task, robot in reversed(pairs)}.values())[::-1]
        return tuple(self._inputs(t, r) for t, r in pairs)

    def batch_size(self) -> int:
        """At most how many runs a worker gets in one task: runs capped at ``max_time_s``
        simulated seconds go in batches of up to :data:`BATCH_SIMULATED_S` simulated
        seconds (at most :data:`MAX_BATCH` runs), so that short runs pay the scheduling per
        batch; runs without a cap last their task and go one by one."""
        cap = self.spec.max_time_s
        if cap is None:
            return 1
        return max(1, min(MAX_BATCH, int(BATCH_SIMULATED_S // cap)))


@lru_cache(maxsize=1)
def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"bimanual {version('bimanual')}"
    except PackageNotFoundError:  # a source checkout run without installing
        import bimanual

        return f"bimanual {getattr(bimanual, '__version__', '?')}"


def _file_digest(h: Any, path: Path, what: str, limit: int) -> None:
    """Feed the bytes of the regular file at ``path`` into ``h`` (at most ``limit`` bytes,
    read in chunks; a device, FIFO or larger file is refused with :class:`InputRefused`)."""
    from spatial_graph.files import InputRefused, read_bounded

    try:
        mode = os.stat(path).st_mode
    except OSError:
        h.update(f"{what}: missing\n".encode())  # the profile's own check names it
        return
    if not stat.S_ISREG(mode):
        raise InputRefused(f"{what} {path}: not a regular file", "not-regular")
    h.update(f"{what} {os.path.basename(path)}\n".encode())
    h.update(read_bounded(path, limit, what))


def _is_profile_path(text: str) -> bool:
    """Whether :func:`controller.profile.load_profile` reads ``text`` as a file (else it is
    a bundled profile's name)."""
    return text.endswith((".yaml", ".yml")) or "/" in text or Path(text).is_file()


def _robot_digest(target: str, profile: RobotProfile) -> str:
    """A digest of the profile file's bytes and of the model and SRDF files it names."""
    from controller.model_source import MAX_MODEL_BYTES
    from controller.profile import MAX_PROFILE_BYTES, bundled_profile_path

    source = Path(target) if _is_profile_path(target) else None
    h = hashlib.sha256()
    _file_digest(h, source or bundled_profile_path(target), "robot profile", MAX_PROFILE_BYTES)
    _file_digest(h, profile.model_path, "robot model", MAX_MODEL_BYTES)
    if profile.srdf_path is not None:
        _file_digest(h, profile.srdf_path, "robot SRDF", MAX_MODEL_BYTES)
    return h.hexdigest()[:16]


def _format(path: Path, exc: ValidationError) -> StudyError:
    """Every problem pydantic found, one line each. A field that takes either of two forms
    (``seeds``: a count or a list) fails once per form: the branch names are dropped from
    the location and a "not of this type" error is dropped where the field has another."""
    found: list[tuple[str, str, str]] = []
    for err in exc.errors():
        loc = [str(p) for p in err["loc"] if not (isinstance(p, str) and ("[" in p or "-" in p))]
        found.append((".".join(loc) or "(top level)", err["type"], err["msg"]))
    lines = []
    for where, kind, msg in found:
        top = where.split(".")[0]
        others = [w for w, k, _ in found if w.split(".")[0] == top and not k.endswith("_type")]
        if kind.endswith("_type") and others:
            continue
        line = f"{path}: {where}: {msg}"
        if line not in lines:
            lines.append(line)
    more = f" (and {len(lines) - 1} more)" if len(lines) > 1 else ""
    return StudyError(lines[0] + more, tuple(lines))


def _resolve_task(base: Path, study_path: Path, name: str) -> str:
    if name in bundled_task_names():
        return str(bundled_task_path(name))
    path = Path(name).expanduser()
    path = path if path.is_absolute() else base / path
    if not path.is_file():
        raise StudyError(
            f"{study_path}: tasks: {name!r} is neither a bundled task nor a task file "
            f"(bundled: {', '.join(bundled_task_names())})"
        )
    return str(path.resolve())


def _resolve_robot(base: Path, study_path: Path, name: str) -> tuple[str, RobotProfile]:
    from controller.profile import load_profile

    target = name
    if name.endswith((".yaml", ".yml")) or "/" in name:
        p = Path(name).expanduser()
        target = str((p if p.is_absolute() else base / p).resolve())
    try:
        return target, load_profile(target)
    except Exception as exc:  # noqa: BLE001 - any unusable profile is a study error
        message = getattr(exc, "message", str(exc))
        raise StudyError(f"{study_path}: robots: {name!r}: {message}") from None


def load_study(path: str | Path) -> Study:
    """Read and check the study file at ``path``: its fields (every problem, in
    :attr:`StudyError.problems`), that every task and robot it names exists, and that every
    task is valid; read each task file and profile once (what the runs are sent). Raises
    :class:`StudyError` (or :class:`~spatial_graph.errors.TaskUnreadable` for a file that
    cannot be read)."""
    from spatial_graph.files import InputRefused

    study_path = Path(path)
    try:
        doc = read_document(study_path)
    except TaskInvalid as exc:  # not YAML/JSON, not UTF-8
        raise StudyError(f"{study_path}: {exc.message}") from None
    if not isinstance(doc, dict):
        raise StudyError(f"{study_path}: a study file must be a mapping with a 'study' key")
    try:
        spec = StudySpec.model_validate(doc)
    except ValidationError as exc:
        raise _format(study_path, exc) from None
    if spec.size > MAX_RUNS:
        raise StudyError(f"{study_path}: {spec.size} runs is more than {MAX_RUNS}")
    base = study_path.resolve().parent
    tasks = {n: _resolve_task(base, study_path, n) for n in dict.fromkeys(spec.tasks)}
    robots = {n: _resolve_robot(base, study_path, n) for n in dict.fromkeys(spec.robots)}
    sources: dict[str, TaskSource] = {}
    for name, file in tasks.items():
        try:
            sources[name] = TaskSource.read(file)
            _validated_text(sources[name].text, sources[name].suffix)
        except TaskError as exc:
            raise StudyError(
                f"{study_path}: tasks: {name!r} is not a valid task: [{exc.code.value}] "
                f"{exc.message}"
            ) from None
    robot_digests = {}
    for name, (target, profile) in robots.items():
        try:
            robot_digests[name] = _robot_digest(target, profile)
        except InputRefused as exc:
            raise StudyError(f"{study_path}: robots: {name!r}: {exc.message}") from None
    digests = {
        name: hashlib.sha256(src.text.encode()).hexdigest()[:16] for name, src in sources.items()
    }
    bundled = {n for n, (target, _) in robots.items() if not _is_profile_path(target)}
    return Study(
        spec,
        study_path,
        tasks,
        {n: target for n, (target, _) in robots.items()},
        digests,
        sources,
        {n: (n if n in bundled else profile) for n, (_, profile) in robots.items()},
        {n: profile.name for n, (_, profile) in robots.items()},
        robot_digests,
    )
