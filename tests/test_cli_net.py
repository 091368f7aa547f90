from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from petrinet_bim.pnml import from_pnml
from spatial_graph.bundled import bundled_task_names, bundled_task_path


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "bimanual.cli", "net", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.mark.slow  # a CLI subprocess per bundled task
@pytest.mark.parametrize("name", bundled_task_names())
def test_bundled_tasks_pass_every_check(name):
    r = _run(str(bundled_task_path(name)), "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["method"] == "explicit" and out["states"] > 0
    assert all(v is not False for v in out["checks"].values())
    assert out["counterexamples"] == {}


@pytest.mark.slow  # CLI subprocesses
def test_outputs_and_pnml_reimport(tmp_path: Path):
    src = bundled_task_path("roll-dough")
    pnml, dot, png = tmp_path / "n.pnml", tmp_path / "n.dot", tmp_path / "n.png"
    r = _run(str(src), "--pnml", str(pnml), "--dot", str(dot), "--png", str(png))
    assert r.returncode == 0, r.stderr
    assert "method: explicit" in r.stdout and "deadlock_free" in r.stdout
    assert dot.read_text().startswith("digraph") and png.read_bytes()[:4] == b"\x89PNG"
    again = _run(str(pnml), "--json")
    assert again.returncode == 0
    first = json.loads(_run(str(src), "--json").stdout)
    assert json.loads(again.stdout)["states"] == first["states"]
    assert from_pnml(pnml.read_bytes()).name == "roll-dough"


def test_broken_pnml_net_fails_with_counterexample(tmp_path: Path):
    ns = "http://www.pnml.org/version-2009/grammar/ptnet"
    doc = (
        f'<pnml><net id="n" type="{ns}"><page id="g">'
        '<place id="a"><initialMarking><text>1</text></initialMarking></place><place id="b"/>'
        '<transition id="t"/><arc id="x" source="a" target="t"/><arc id="y" source="t" target="b"/>'
        "</page></net></pnml>"
    )
    f = tmp_path / "dead.pnml"
    f.write_text(doc)
    r = _run(str(f), "--json")
    assert r.returncode == 1
    out = json.loads(r.stdout)
    assert out["checks"]["deadlock_free"] is False and out["checks"]["completes"] is None
    assert out["counterexamples"]["deadlock_free"] == {
        "marking": {"b": 1},
        "firing_sequence": ["t"],
    }


@pytest.mark.slow  # CLI subprocess
def test_unbounded_pnml_net(tmp_path: Path):
    ns = "http://www.pnml.org/version-2009/grammar/ptnet"
    doc = (
        f'<pnml><net id="n" type="{ns}"><page id="g">'
        '<place id="a"><initialMarking><text>1</text></initialMarking></place><place id="b"/>'
        '<transition id="t"/><arc id="x" source="a" target="t"/><arc id="y" source="t" target="b"/>'
        '<arc id="z" source="t" target="a"/></page></net></pnml>'
    )
    f = tmp_path / "grow.pnml"
    f.write_text(doc)
    r = _run(str(f), "--json")
    out = json.loads(r.stdout)
    assert r.returncode == 1 and out["checks"]["bounded"] is False and out["states"] is None


@pytest.mark.parametrize(
    "doc",
    [
        '<!DOCTYPE x [<!ENTITY a "aaaa">]><pnml>&a;</pnml>',
        '<pnml><net id="n"><object type="pickle">x</object></net></pnml>',
    ],
)
def test_refused_pnml_exits_2(tmp_path: Path, doc: str):
    f = tmp_path / "evil.pnml"
    f.write_text(doc)
    r = _run(str(f))
    assert r.returncode == 2 and "refused" in r.stderr


def test_unknown_suffix_exits_2(tmp_path: Path):
    f = tmp_path / "x.txt"
    f.write_text("hi")
    assert _run(str(f)).returncode == 2


MISMATCH = """\
version: 1
name: mismatch
start:
  left:  {position: [0.40, 0.22, 0.10], rpy: [0, 0, 0]}
  right: {position: [0.40, -0.22, 0.10], rpy: [0, 0, 0]}
segments:
  - category: uni_r
    duration: 2.0
    left:
      trajectory: global
      goal: global
      waypoints: [{t: 2.0, position: [0.45, 0.22, 0.10], rpy: [0, 0, 0]}]
    right: {trajectory: unspecified, goal: unspecified}
"""


def test_invalid_task_is_not_verified(tmp_path: Path):
    f = tmp_path / "mismatch.yaml"
    f.write_text(MISMATCH)
    r = _run(str(f))
    assert r.returncode == 1 and "pass" not in r.stdout
    assert "[category-mismatch]" in r.stderr and "TASK INVALID" in r.stderr
    out = json.loads(_run(str(f), "--json").stdout)
    assert out["valid"] is False and out["errors"][0]["code"] == "category-mismatch"
    assert all(v is None for v in out["checks"].values())


def _pm4py_style(n: int) -> str:
    """A pm4py-style workflow net: split into ``n`` parallel steps, join."""
    core = "http://www.pnml.org/version-2009/grammar/pnmlcoremodel"
    places = '<place id="i"><initialMarking><text>1</text></initialMarking></place><place id="o"/>'
    places += "".join(f'<place id="p{k}"/><place id="q{k}"/>' for k in range(n))
    ts = '<transition id="split"><toolspecific tool="ProM" version="6.4" activity="$invisible$"/>'
    ts += '</transition><transition id="join"/>'
    ts += "".join(f'<transition id="t{k}"/>' for k in range(n))
    arcs = '<arc id="a" source="i" target="split"/><arc id="b" source="join" target="o"/>'
    for k in range(n):
        arcs += (
            f'<arc id="s{k}" source="split" target="p{k}"/><arc id="x{k}" source="p{k}" '
            f'target="t{k}"/><arc id="y{k}" source="t{k}" target="q{k}"/>'
            f'<arc id="j{k}" source="q{k}" target="join"/>'
        )
    final = '<finalmarkings><marking><place idref="o"><text>1</text></place></marking>'
    return (
        f'<pnml><net id="w" type="{core}"><page id="n0">{places}{ts}{arcs}</page>'
        f"{final}</finalmarkings></net></pnml>"
    )


def test_pm4py_workflow_net_is_sound(tmp_path: Path):
    f = tmp_path / "w.pnml"
    f.write_text(_pm4py_style(3))
    r = _run(str(f), "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["dialect"] == "ISO pnmlcoremodel" and out["states"] == 2**3 + 2
    assert out["checks"]["sound"] is True and out["checks"]["deadlock_free"] is True
    assert out["workflow_net"] is True


@pytest.mark.slow  # CLI subprocess, big net
def test_big_net_always_gets_a_json_report(tmp_path: Path):
    f = tmp_path / "w.pnml"
    f.write_text(_pm4py_style(14))
    r = _run(str(f), "--json", "--max-states", "1000")
    assert r.returncode == 1, r.stderr  # deadlock_free and safe decided, soundness not: never 0
    out = json.loads(r.stdout)
    assert "sound" in out["undecided"] and "deadlock_free" not in out["undecided"]
    assert out["states"] is None and out["states_lower_bound"] == 1000
    assert "state cap" in out["reason"] and out["method"] == "reduced"
    assert out["checks"]["deadlock_free"] is True and out["methods"]["deadlock_free"] == "reduced"
    assert out["checks"]["safe"] is True and out["checks"]["sound"] is None
    text = _run(str(f), "--max-states", "1000")
    assert "at least 1000 states" in text.stdout and "[reduced]" not in text.stdout


def test_pipe_file_with_xml_suffix(tmp_path: Path):
    f = tmp_path / "two.xml"
    f.write_text(
        '<?xml version="1.0" encoding="iso-8859-1"?><pnml><net id="Net-One" type="P/T net">'
        '<place id="P0"><name><value>P0</value></name><initialMarking><value>2</value>'
        '</initialMarking></place><place id="P1"><name><value>P1</value></name>'
        "<initialMarking><value>0</value></initialMarking></place>"
        '<transition id="T0"><name><value>T0</value></name></transition>'
        '<arc id="a" source="P0" target="T0"><inscription><value>1</value></inscription></arc>'
        '<arc id="b" source="T0" target="P1"><inscription><value>1</value></inscription></arc>'
        "</net></pnml>"
    )
    out = json.loads(_run(str(f), "--json").stdout)
    assert out["dialect"] == "PIPE" and out["states"] == 3
    assert out["checks"]["safe"] is False and out["checks"]["deadlock_free"] is False


def test_unreadable_pnml_prints_a_json_report_naming_the_element(tmp_path: Path):
    f = tmp_path / "bad.pnml"
    f.write_text(
        '<pnml><net id="n" type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="g">'
        '<place id="p"><initialMarking><text>lots</text></initialMarking></place></page>'
        "</net></pnml>"
    )
    r = _run(str(f), "--json")
    assert r.returncode == 2 and "place 'p'" in r.stderr
    out = json.loads(r.stdout)
    assert out["error"]["element"] == "place 'p'" and out["error"]["code"] == "marking"
