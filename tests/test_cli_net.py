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
        [sys.executable, "-m", "sim.cli", "net", *args], capture_output=True, text=True, timeout=120
    )


@pytest.mark.parametrize("name", bundled_task_names())
def test_bundled_tasks_pass_every_check(name):
    r = _run(str(bundled_task_path(name)), "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["method"] == "explicit" and out["states"] > 0
    assert all(v is not False for v in out["checks"].values())
    assert out["counterexamples"] == {}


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
