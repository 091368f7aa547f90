"""Property tests of the command line: whatever the argv, every sub-command ends in a result
(exit 0 or 1) or in a clear error (exit 2, with a line on stderr that says what is wrong),
never in a traceback and never with a half-written output file.

Every example runs ``bimanual.cli.main`` in this process. Inputs are chosen so that an example
ends fast: files that cannot be read or are not valid tasks, flags that are refused before
any simulation starts, and (where a command succeeds quickly) tiny inputs. The commands
that would start a long run (``simulate`` of a valid task, ``experiment``, ``demo``) get a
bad value for sure, beside whatever else is drawn.
"""

from __future__ import annotations

import contextlib
import io
import json
import re
import shutil
import uuid
from collections.abc import Sequence
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from bimanual.cli import COMMANDS, main
from bimanual.cli.experiment import EXPERIMENTS
from controller.profile import bundled_profile_names

ROOT = Path(__file__).resolve().parents[1]
VALID_TASK = str(ROOT / "spatial_graph" / "tasks" / "uni-r.yaml")
# no shrinking: a failing example is reported as drawn, and the suite's time stays bounded
_SETTINGS = settings(
    max_examples=40,
    deadline=None,
    phases=[Phase.explicit, Phase.reuse, Phase.generate],
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


@pytest.fixture(scope="module")
def scratch(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Bad inputs of every kind, and a tiny demonstration for ``infer``."""
    d = tmp_path_factory.mktemp("argv")
    (d / "binary.yaml").write_bytes(bytes(range(256)) * 4)
    (d / "binary.csv").write_bytes(b"\x00\xff\xfe\x89PNG" * 100)
    (d / "empty.yaml").write_text("")
    (d / "null.yaml").write_text("null\n")
    (d / "list.yaml").write_text("- 1\n- 2\n")
    (d / "deep.yaml").write_text("[" * 5000 + "]" * 5000)
    (d / "deep.json").write_text('{"a":' * 3000 + "1" + "}" * 3000)
    (d / "not-a-task.yaml").write_text("version: 1\nname: x\nsegments: 3\n")
    valid = Path(VALID_TASK).read_text()
    assert "duration: " in valid
    (d / "nan.yaml").write_text(valid.replace("duration: ", "duration: .nan #"))
    bomb = "a: &a [x, x, x, x, x, x, x, x, x]\n"
    for i in range(1, 9):
        prev, name = chr(96 + i), chr(97 + i)
        bomb += f"{name}: &{name} [" + ", ".join([f"*{prev}"] * 9) + "]\n"
    (d / "bomb.yaml").write_text(bomb)
    with (d / "huge.yaml").open("wb") as fh:  # sparse: beyond the 4 MiB a task file may have
        fh.truncate(5 * 1024 * 1024)
    shutil.copy(d / "huge.yaml", d / "huge.csv")
    (d / "bad.pnml").write_text("<pnml><net")
    (d / "entity.pnml").write_text('<!DOCTYPE x [<!ENTITY a "b">]><pnml>&a;</pnml>')
    (d / "a-folder.yaml").mkdir()
    (d / "a-file").write_text("x")
    (d / "header-only.csv").write_text("t,left_x\n")
    rows = (ROOT / "notebooks" / "data" / "lift-box.csv").read_text().splitlines()
    (d / "tiny-demo.csv").write_text("\n".join(rows[:60]) + "\n")
    return d


def bad_paths(d: Path) -> st.SearchStrategy[str]:
    """Paths that no command can use as an input file."""
    names = [
        "missing.yaml",
        "binary.yaml",
        "binary.csv",
        "empty.yaml",
        "null.yaml",
        "list.yaml",
        "deep.yaml",
        "deep.json",
        "not-a-task.yaml",
        "nan.yaml",
        "bomb.yaml",
        "huge.yaml",
        "huge.csv",
        "bad.pnml",
        "entity.pnml",
        "a-folder.yaml",
        "a-file/under-a-file.yaml",
        "header-only.csv",
        "x" * 300 + ".yaml",  # a name longer than the file system allows
    ]
    return st.sampled_from([str(d / n) for n in names] + ["", "-", "/proc/self/mem"])


#: Numbers that are wrong somewhere: negative, zero, NaN, infinite, huge, tiny, not numbers.
NUMBERS = st.one_of(
    st.sampled_from(
        ["-5", "-1", "0", "-0", "nan", "NaN", "inf", "-inf", "1e308", "1e-300", "0.5", "3"]
        + ["99999999999999999999", "0x1f", "", "abc", "1,2", " 7", "1_000", "\u0662"]
    ),
    st.integers(-(10**30), 10**30).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)
#: Values an option that wants a count >= 1 (or a seed >= 0) refuses.
BAD_COUNTS = st.one_of(
    st.sampled_from(["-5", "0", "-0", "nan", "inf", "1e308", "1.5", "", "abc", "0x1f"]),
    st.integers(-(10**30), -1).map(str),
    st.floats(allow_nan=True).map(repr),  # "5.0", "nan", "1e+300": never an integer
)
BAD_SEEDS = st.one_of(
    st.sampled_from(["-5", "-1", "nan", "inf", "1e308", "2.5", "", "x", str(2**63), str(10**30)]),
    st.integers(-(10**30), -1).map(str),
)
TEXT = st.text(
    st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"), max_size=40
)
JUNK_FLAGS = st.sampled_from(["--bogus", "-x", "--json=1", "--", "--seed", "--out", "-h"])


def robots(d: Path) -> st.SearchStrategy[str]:
    """Robot arguments no profile answers to."""
    return st.one_of(
        bad_paths(d),
        TEXT.filter(lambda s: s.strip() not in bundled_profile_names()),
    )


def outputs(d: Path) -> st.SearchStrategy[str]:
    """Output paths: fresh ones, and ones that cannot be written."""
    return st.sampled_from(
        [
            "OUT/x.png",
            "OUT/x.yaml",
            "OUT/x.json",
            "OUT/deeper/x.pnml",
            str(d / "a-file"),
            str(d / "a-file" / "under-a-file.png"),
            str(d / "a-folder.yaml"),
            "/proc/not-writable.png",
        ]
    )


def _tmp_files(root: Path) -> list[Path]:
    return [p for p in root.rglob("*") if p.name.endswith(".tmp")]


def check_argv(argv: Sequence[str], out_root: Path, scratch_dir: Path) -> tuple[int, str, str]:
    """Run ``main(argv)`` with ``OUT`` in the arguments replaced by a fresh folder; assert the
    contract and return (exit code, stdout, stderr)."""
    out = out_root / uuid.uuid4().hex
    argv = [a.replace("OUT", str(out)) if a.startswith("OUT") else a for a in argv]
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse: usage error (2) or --help (0)
            code = exc.code if isinstance(exc.code, int) else 2
    err = stderr.getvalue()
    assert "Traceback" not in err, err
    assert code in (0, 1, 2), (argv, code, err)
    if code == 2:
        lines = [line for line in err.splitlines() if line.strip()]
        assert lines, f"exit 2 without a message: {argv}"
        # a line of ours says what is wrong: "bimanual CMD: [error: ]...", "FILE: [code] ..."
        ours = r"^bimanual[a-z ]*: |error: |\[[a-z-]+\] "
        assert any(re.search(ours, line) for line in lines), (argv, lines)
    assert not _tmp_files(out_root) and not _tmp_files(scratch_dir), "a temporary file left"
    if out.exists():
        for path in out.rglob("*"):
            if path.suffix == ".json" and path.is_file():
                json.loads(path.read_text())
            if path.suffix == ".png" and path.is_file():
                assert path.read_bytes()[:4] == b"\x89PNG"
    asked_help = any(a in ("-h", "--help") for a in argv)
    if "--json" in argv and code in (0, 1) and stdout.getvalue().strip() and not asked_help:
        json.loads(stdout.getvalue())
    return code, stdout.getvalue(), err


def test_every_command_is_covered() -> None:
    assert set(COMMANDS) == {
        "validate", "net", "simulate", "falsify", "experiment", "demo", "robot", "infer"
    }  # fmt: skip


@_SETTINGS
@given(data=st.data())
def test_validate(data: st.DataObject, scratch: Path, tmp_path: Path) -> None:
    files = data.draw(
        st.lists(st.one_of(bad_paths(scratch), st.just(VALID_TASK)), min_size=1, max_size=3)
    )
    argv = ["validate", *files]
    if data.draw(st.booleans()):
        argv.append("--json")
    if data.draw(st.booleans()):
        argv += ["--draw", data.draw(outputs(scratch))]
    if data.draw(st.booleans()):
        argv += ["--robot", data.draw(robots(scratch))]
    if data.draw(st.booleans()):
        argv.append(data.draw(JUNK_FLAGS))
    check_argv(argv, tmp_path, scratch)


@_SETTINGS
@given(data=st.data())
def test_net(data: st.DataObject, scratch: Path, tmp_path: Path) -> None:
    argv = ["net", data.draw(st.one_of(bad_paths(scratch), st.just(VALID_TASK)))]
    for flag in ("--pnml", "--dot", "--png"):
        if data.draw(st.booleans()):
            argv += [flag, data.draw(outputs(scratch))]
    if data.draw(st.booleans()):
        argv.append("--json")
    if data.draw(st.booleans()):
        argv.append(data.draw(JUNK_FLAGS))
    check_argv(argv, tmp_path, scratch)


def perturbs() -> st.SearchStrategy[str]:
    """``--perturb`` values: right and wrong hands, counts and numbers."""
    hand = st.sampled_from(["left", "right", "LEFT", "both", ""])
    return st.one_of(
        st.builds(lambda h, n: ",".join([h, *n]), hand, st.lists(NUMBERS, min_size=0, max_size=7)),
        TEXT,
    )


@_SETTINGS
@given(data=st.data())
def test_simulate(data: st.DataObject, scratch: Path, tmp_path: Path) -> None:
    # a valid task only with a seed that is refused: no simulation ever starts
    valid = data.draw(st.booleans())
    argv = ["simulate", VALID_TASK if valid else data.draw(bad_paths(scratch))]
    if valid or data.draw(st.booleans()):
        argv += ["--seed", data.draw(BAD_SEEDS if valid else NUMBERS)]
    for _ in range(data.draw(st.integers(0, 2))):
        argv += ["--perturb", data.draw(perturbs())]
    if data.draw(st.booleans()):
        argv += ["--robot", data.draw(st.one_of(robots(scratch), st.just("talos")))]
    for flag in ("--out", "--video"):
        if data.draw(st.booleans()):
            argv += [flag, data.draw(outputs(scratch))]
    for flag in ("--json", "--no-feasibility"):
        if data.draw(st.booleans()):
            argv.append(flag)
    code, _, _ = check_argv(argv, tmp_path, scratch)
    assert code != 0


def test_simulate_negative_seed_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["simulate", VALID_TASK, "--seed", "-5"])
    err = capsys.readouterr().err
    assert info.value.code == 2 and "--seed: must be an integer in [0, 2^63), got -5" in err


@_SETTINGS
@given(data=st.data())
def test_experiment(data: st.DataObject, scratch: Path, tmp_path: Path) -> None:
    name = data.draw(st.sampled_from([*EXPERIMENTS, "nope", ""]))
    argv = ["experiment", name]
    # something is wrong for sure: a bad count, or (sweep) a bad study file
    if name == "sweep":
        argv.append(data.draw(bad_paths(scratch)))
    else:
        argv += [data.draw(st.sampled_from(["--seeds", "--jobs"])), data.draw(BAD_COUNTS)]
    if data.draw(st.booleans()):
        argv += ["--jobs", data.draw(NUMBERS)]
    if data.draw(st.booleans()):
        argv += ["--out", data.draw(outputs(scratch))]
    if data.draw(st.booleans()):
        argv += ["--scheduler", data.draw(TEXT)]
    if data.draw(st.booleans()):
        argv.append("--json")
    code, _, _ = check_argv(argv, tmp_path, scratch)
    assert code == 2


@pytest.mark.slow  # the whole demo in a subprocess
@_SETTINGS
@given(data=st.data())
def test_demo(data: st.DataObject, scratch: Path, tmp_path: Path) -> None:
    # the demo runs for a minute: every example names an unusable robot or output folder
    argv = ["demo"]
    if data.draw(st.booleans()):
        # an empty --robot means the default robot: that one would run
        argv += ["--robot", data.draw(robots(scratch).filter(lambda s: s != ""))]
        if data.draw(st.booleans()):
            argv += ["--out", data.draw(outputs(scratch))]
    else:
        unusable = [str(scratch / "a-file"), str(scratch / "a-file" / "sub")]
        argv += ["--out", data.draw(st.sampled_from(unusable))]
    code, _, _ = check_argv(argv, tmp_path, scratch)
    assert code == 2


@pytest.mark.slow  # CLI subprocesses
@_SETTINGS
@given(data=st.data())
def test_robot(data: st.DataObject, scratch: Path, tmp_path: Path) -> None:
    if data.draw(st.booleans()):
        argv = ["robot", "list"]
    else:
        argv = ["robot", "check", data.draw(robots(scratch))]
    if data.draw(st.booleans()):
        argv.append("--json")
    if data.draw(st.booleans()):
        argv.append(data.draw(JUNK_FLAGS))
    check_argv(argv, tmp_path, scratch)


@_SETTINGS
@given(data=st.data())
def test_infer(data: st.DataObject, scratch: Path, tmp_path: Path) -> None:
    demo = str(scratch / "tiny-demo.csv")
    argv = ["infer", data.draw(st.one_of(bad_paths(scratch), st.just(demo)))]
    for flag in ("--step", "--min-segment"):
        if data.draw(st.booleans()):
            argv += [flag, data.draw(NUMBERS)]
    if data.draw(st.booleans()):
        argv += ["--prefer", data.draw(st.sampled_from(["free", "coupled", "both", ""]))]
    if data.draw(st.booleans()):
        argv += ["--name", data.draw(TEXT)]
    if data.draw(st.booleans()):
        argv += ["--out", data.draw(outputs(scratch))]
    if data.draw(st.booleans()):
        argv.append("--json")
    check_argv(argv, tmp_path, scratch)


#: Every token any sub-command takes, plus junk: shuffled into argv of any shape.
_TOKENS = [
    "--json", "--draw", "--robot", "--pnml", "--dot", "--png", "--perturb", "--seed", "--out",
    "--video", "--no-feasibility", "--step", "--min-segment", "--prefer", "--name", "list",
    "check", "--bogus", "-", "--", "-1", "nan", "1e308", "left,0,1,0,0,-5",
]  # fmt: skip


@_SETTINGS
@given(data=st.data())
def test_token_soup(data: st.DataObject, scratch: Path, tmp_path: Path) -> None:
    command = data.draw(st.sampled_from(["validate", "net", "simulate", "robot", "infer"]))
    tokens = st.one_of(st.sampled_from(_TOKENS), bad_paths(scratch), NUMBERS, TEXT)
    argv = [command, *data.draw(st.lists(tokens, max_size=8))]
    check_argv(argv, tmp_path, scratch)
