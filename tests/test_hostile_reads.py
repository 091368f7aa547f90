"""Hostile input (issue 26): every reader refuses devices and FIFOs and enforces its size
limit while reading; `net` keeps its one-line errors, its one JSON object and honest exit
codes on absurd nets."""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest

from controller.profile import MAX_PROFILE_BYTES, bundled_profile_path, load_profile
from petrinet_bim import pnml
from petrinet_bim.compose import SegmentKind, compose_kinds
from spatial_graph.bundled import bundled_task_path
from spatial_graph.errors import RobotError
from spatial_graph.files import InputRefused, OutputError, read_bounded
from spatial_graph.vocabulary import Category

PTNET = "http://www.pnml.org/version-2009/grammar/ptnet"
FOUR_GIB = 4 * 1024**3


def _cap_memory() -> None:  # runs in the child: the 4 GiB cap of the issue
    resource.setrlimit(resource.RLIMIT_AS, (FOUR_GIB, FOUR_GIB))


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bimanual.cli", *args],
        capture_output=True,
        text=True,
        timeout=300,
        preexec_fn=_cap_memory,
    )


def test_read_bounded_reads_a_file_up_to_its_limit(tmp_path: Path):
    f = tmp_path / "a.txt"
    f.write_bytes(b"x" * 100)
    assert read_bounded(f, 100, "thing") == b"x" * 100
    with pytest.raises(InputRefused, match=r"thing .*a.txt: larger than 99 bytes") as exc:
        read_bounded(f, 99, "thing")
    assert exc.value.reason == "too-large" and isinstance(exc.value, OSError)


@pytest.mark.parametrize(
    ("make", "kind"),
    [
        (lambda p: p.symlink_to("/dev/zero"), "a character device"),
        (lambda p: os.mkfifo(p), "a FIFO"),
        (lambda p: p.mkdir(), "a directory"),
    ],
)
def test_read_bounded_refuses_what_is_not_a_regular_file(tmp_path: Path, make, kind):
    target = tmp_path / "model.urdf"
    make(target)  # a FIFO without a writer: a plain open would block for ever
    with pytest.raises(
        InputRefused, match=f"robot model .*model.urdf: not a regular file \\({kind}\\)"
    ):
        read_bounded(target, 1 << 20, "robot model")


@pytest.mark.skipif(not Path("/proc/self/maps").exists(), reason="needs Linux /proc")
def test_read_bounded_enforces_the_limit_while_reading_not_by_stat():
    assert os.stat("/proc/self/maps").st_size == 0  # the file system says empty
    with pytest.raises(InputRefused, match="larger than 16 bytes"):
        read_bounded("/proc/self/maps", 16)


def _profile(tmp_path: Path, model: str, pad: int = 0) -> Path:
    text = bundled_profile_path("talos").read_text()
    lines = [
        f"model: {{urdf: {model}}}" if ln.startswith("model:") else ln
        for ln in text.splitlines()
        if not ln.startswith("srdf:")
    ]
    out = tmp_path / "robot.yaml"
    out.write_text("\n".join(lines) + "\n" + ("#" + "x" * pad + "\n" if pad else ""))
    return out


def test_profile_naming_dev_zero_is_a_one_line_robot_error(tmp_path: Path):
    from controller.model_source import read_description

    profile = load_profile(_profile(tmp_path, "/dev/zero"))
    with pytest.raises(RobotError, match=r"robot model /dev/zero: not a regular file"):
        read_description(profile)


def test_profile_over_its_limit_is_refused(tmp_path: Path):
    path = _profile(tmp_path, "x.urdf", pad=MAX_PROFILE_BYTES)
    with pytest.raises(RobotError, match="robot profile .*: larger than 1 MiB"):
        load_profile(path)


@pytest.mark.slow  # CLI subprocesses under a 4 GiB memory cap
def test_cli_refuses_a_dev_zero_model_in_one_line_under_a_memory_cap(tmp_path: Path):
    profile = _profile(tmp_path, "/dev/zero")
    task = tmp_path / "task.yaml"
    text = bundled_task_path("roll-dough").read_text()
    body = "\n".join(ln for ln in text.splitlines() if not ln.startswith("robot:"))
    task.write_text(f"robot: {profile}\n{body}\n")
    for args in (
        ("validate", str(task)),  # a plain validate of an untrusted task bundle
        ("validate", "--robot", str(profile), str(bundled_task_path("roll-dough"))),
    ):
        r = _cli(*args)
        assert r.returncode == 2, (args, r.stderr)
        assert "Traceback" not in r.stderr and "MemoryError" not in r.stderr
        assert "robot model /dev/zero: not a regular file" in r.stderr
    r = _cli("robot", "check", str(profile))
    assert "Traceback" not in r.stderr and "not a regular file" in r.stdout + r.stderr


def _pnml(places: str, transitions: str = "", arcs: str = "") -> str:
    return (
        f'<pnml><net id="n" type="{PTNET}"><page id="g">{places}{transitions}{arcs}'
        "</page></net></pnml>"
    )


def test_net_on_a_symlink_to_dev_zero_gives_one_json_object(tmp_path: Path):
    f = tmp_path / "net.pnml"
    f.symlink_to("/dev/zero")
    r = _cli("net", str(f), "--json")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    out = json.loads(r.stdout)
    assert "not a regular file (a character device)" in out["error"]["message"]


def test_pnml_over_the_limit_is_refused_while_reading(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.setattr(pnml, "MAX_BYTES", 16)
    with pytest.raises(pnml.PnmlRefused, match="larger than 16 bytes"):
        pnml.read_pnml_document("/proc/self/maps")  # reports size 0


def test_a_marking_of_5000_digits_is_one_line_and_strict_json(tmp_path: Path):
    f = tmp_path / "big.pnml"
    f.write_text(
        _pnml(f'<place id="p"><initialMarking><text>{"9" * 5000}</text></initialMarking></place>')
    )
    with pytest.raises(pnml.PnmlError, match="initial marking of 5000 digits is too large"):
        pnml.read_pnml_document(f)
    r = _cli("net", str(f), "--json")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    out = json.loads(r.stdout, parse_constant=lambda c: pytest.fail(f"not strict JSON: {c}"))
    assert out["error"]["code"] == "marking" and "5000 digits" in out["error"]["message"]


def test_max_states_0_with_json_is_a_usage_error_in_one_object():
    r = _cli("net", str(bundled_task_path("roll-dough")), "--max-states", "0", "--json")
    assert r.returncode == 2
    out = json.loads(r.stdout)
    assert out["error"]["code"] == "usage" and "--max-states" in out["error"]["message"]
    assert r.stderr.count("\n") == 1


def test_an_undecided_check_never_exits_0(tmp_path: Path):
    f = tmp_path / "ok-cycle.pnml"
    f.write_text(
        _pnml(
            '<place id="a"><initialMarking><text>1</text></initialMarking></place><place id="b"/>',
            '<transition id="t"/><transition id="u"/>',
            '<arc id="1" source="a" target="t"/><arc id="2" source="t" target="b"/>'
            '<arc id="3" source="b" target="u"/><arc id="4" source="u" target="a"/>',
        )
    )
    assert _cli("net", str(f)).returncode == 0  # the whole cycle: every check decided
    r = _cli("net", str(f), "--max-states", "1", "--json")
    out = json.loads(r.stdout)
    assert out["checks"]["no_dead_transitions"] is None
    assert out["undecided"] == ["no_dead_transitions"] and r.returncode == 1


def test_snakes_own_pnml_is_read():
    from snakes.pnml import dumps

    from petrinet_bim.snakes_bridge import to_snakes

    net = compose_kinds([SegmentKind(Category.SYM), SegmentKind(Category.ASYM_R_DOM)])
    doc = pnml.read_document(dumps(to_snakes(net)))
    assert doc.dialect == "SNAKES" and doc.net.initial == net.initial

    def arcs(n):
        return {(t.name, frozenset(t.pre), frozenset(t.post)) for t in n.transitions}

    assert arcs(doc.net) == arcs(net)


def test_snakes_coloured_tokens_are_refused():
    doc = (
        '<pnml><net id="w"><place id="p"><type domain="instance"/><initialMarking>'
        "<multiset/></initialMarking></place></net></pnml>"
    )
    with pytest.raises(pnml.PnmlUnsupported, match="SNAKES place type"):
        pnml.read_document(doc)


def test_write_pnml_refuses_what_the_reader_would_refuse(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    net = compose_kinds([SegmentKind(Category.SYM)] * 3)
    monkeypatch.setattr(pnml, "MAX_BYTES", 4096)  # as a 6,500-segment task's 36 MB file
    out = tmp_path / "net.pnml"
    with pytest.raises(OutputError, match="over the 4 KiB a PNML file may have"):
        pnml.write_pnml(net, out)
    assert not out.exists()
    monkeypatch.setattr(pnml, "MAX_BYTES", 1 << 20)
    pnml.write_pnml(net, out)
    assert pnml.read_pnml(out) == net  # what is written is read back
