"""ISO/IEC 15909-2 PNML export and import of place/transition nets (net type
``http://www.pnml.org/version-2009/grammar/ptnet``), so nets open in other Petri-net tools
and nets from them can be verified here.

Export writes the standard elements (``place`` with ``initialMarking``, ``transition``,
``arc`` with ``inscription``, all on one ``page``) and keeps our metadata in
``toolspecific tool="bimanual"`` elements: a place's hand, segment and role; a transition's
segment, kind, category and guard (as text for people and as structured atoms); the net's
final marking. Other tools ignore them.

Import treats the file as untrusted. It is parsed here, never by ``snakes.pnml.loads``
(which unpickles ``<object type="pickle">`` and executes ``<declare>`` at load time):

- a first pass with a bare expat parser refuses any ``DOCTYPE`` or ``ENTITY`` declaration
  (so no entity expansion, no billion-laughs bomb, no external entity), elements nested
  deeper than :data:`MAX_DEPTH` and more than :data:`MAX_ELEMENTS` elements; files larger
  than :data:`MAX_BYTES` are refused before parsing;
- ``object`` and ``declare`` elements (SNAKES' executable content) anywhere are refused;
- guards are rebuilt from the structured atoms (enumerations checked, numbers parsed with
  ``float`` and required finite); the guard text is informational and never evaluated.

Refusals raise :class:`PnmlRefused`, malformed content :class:`PnmlError`.

Examples
--------
>>> from petrinet_bim.compose import SegmentKind, compose_kinds
>>> from spatial_graph.vocabulary import Category
>>> net = compose_kinds([SegmentKind(Category.SYM), SegmentKind(Category.UNI_R)])
>>> from_pnml(to_pnml(net)) == net
True
>>> from_pnml('<!DOCTYPE x [<!ENTITY a "b">]><pnml/>')
Traceback (most recent call last):
...
petrinet_bim.pnml.PnmlRefused: PNML refused: DOCTYPE declarations are not accepted
"""

from __future__ import annotations

import math
import os
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path
from xml.parsers import expat

from petrinet_bim.guards import TRUE, Atom, Comparison, Guard, Quantity
from petrinet_bim.net import NetError, PetriNet, Place, Role, Transition, normalise
from spatial_graph.vocabulary import Category, Hand

__all__ = [
    "PTNET",
    "PNML_NS",
    "PnmlError",
    "PnmlRefused",
    "to_pnml",
    "from_pnml",
    "read_pnml",
    "write_pnml",
    "write_atomic",
    "MAX_BYTES",
    "MAX_DEPTH",
    "MAX_ELEMENTS",
]

PNML_NS = "http://www.pnml.org/version-2009/grammar/pnml"
PTNET = "http://www.pnml.org/version-2009/grammar/ptnet"
TOOL = "bimanual"
TOOL_VERSION = "1"
#: Largest PNML file accepted [bytes].
MAX_BYTES = 32 * 1024 * 1024
#: Deepest element nesting accepted.
MAX_DEPTH = 64
#: Most elements accepted.
MAX_ELEMENTS = 2_000_000
_FORBIDDEN = {"object", "declare"}


class PnmlError(ValueError):
    """A PNML document that is malformed or not a place/transition net."""


class PnmlRefused(PnmlError):
    """A PNML document refused for safety (DOCTYPE/ENTITY, executable content, too big)."""

    def __init__(self, reason: str) -> None:
        super().__init__(f"PNML refused: {reason}")
        self.reason = reason


# ----------------------------------------------------------------------------- export


def _text(parent: ET.Element, tag: str, value: str) -> ET.Element:
    el = ET.SubElement(parent, tag)
    ET.SubElement(el, "text").text = value
    return el


def _tool(parent: ET.Element) -> ET.Element:
    return ET.SubElement(parent, "toolspecific", tool=TOOL, version=TOOL_VERSION)


def to_pnml(net: PetriNet) -> str:
    """``net`` as a PNML document (a ``str`` with an XML declaration)."""
    root = ET.Element("pnml", xmlns=PNML_NS)
    n = ET.SubElement(root, "net", id="net0", type=PTNET)
    _text(n, "name", net.name)
    page = ET.SubElement(n, "page", id="page0")
    pid = {p.name: f"p{i}" for i, p in enumerate(net.places)}
    initial = dict(normalise(net.initial))
    for p in net.places:
        el = ET.SubElement(page, "place", id=pid[p.name])
        _text(el, "name", p.name)
        if initial.get(p.name):
            _text(el, "initialMarking", str(initial[p.name]))
        attrs = {"role": p.role.value}
        if p.hand is not None:
            attrs["hand"] = p.hand.value
        if p.segment is not None:
            attrs["segment"] = str(p.segment)
        ET.SubElement(_tool(el), "place", attrs)
    arcs = 0
    for i, t in enumerate(net.transitions):
        tid = f"t{i}"
        el = ET.SubElement(page, "transition", id=tid)
        _text(el, "name", t.name)
        attrs = {"kind": t.kind}
        if t.segment is not None:
            attrs["segment"] = str(t.segment)
        if t.category is not None:
            attrs["category"] = t.category.value
        meta = ET.SubElement(_tool(el), "transition", attrs)
        g = ET.SubElement(meta, "guard", text=str(t.guard))
        for a in t.guard.atoms:
            aa = {
                "quantity": a.quantity.value,
                "hand": a.hand.value,
                "op": a.op.value,
                "offset": repr(a.offset),
            }
            if a.other is not None:
                aa["other"] = a.other.value
            ET.SubElement(g, "atom", aa)
        for src, dst, arcs_ in ((None, tid, t.pre), (tid, None, t.post)):
            for p, w in arcs_:
                a_el = ET.SubElement(
                    page, "arc", id=f"a{arcs}", source=src or pid[p], target=dst or pid[p]
                )
                arcs += 1
                if w != 1:
                    _text(a_el, "inscription", str(w))
    if net.final is not None:
        fin = ET.SubElement(_tool(n), "finalMarking")
        for p, k in normalise(net.final):
            ET.SubElement(fin, "place", idref=pid[p], tokens=str(k))
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def write_atomic(path: str | os.PathLike[str], data: str | bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename,
    so no reader ever sees a half-written file."""
    target = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(
            dir=target.parent or ".", prefix=f".{target.name}.", suffix=".tmp"
        )
    except OSError as exc:  # name the file asked for, not the temporary one
        raise type(exc)(exc.errno, f"cannot write {target}: {exc.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data.encode() if isinstance(data, str) else data)
            fh.flush()
            os.fsync(fh.fileno())
        # mkstemp makes the file private (0600); give it the permissions a plain open would
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise type(exc)(exc.errno, f"cannot write {target}: {exc.strerror}") from None
        raise


def write_pnml(net: PetriNet, path: str | os.PathLike[str]) -> None:
    """Write ``net`` as PNML to ``path`` atomically."""
    write_atomic(path, to_pnml(net))


# ----------------------------------------------------------------------------- import


def _screen(data: bytes) -> None:
    """The safety pass: no DOCTYPE/ENTITY, bounded depth and size, no executable content."""
    if len(data) > MAX_BYTES:
        raise PnmlRefused(f"file larger than {MAX_BYTES} bytes")
    parser = expat.ParserCreate()
    depth = 0
    count = 0

    def doctype(*_: object) -> None:
        raise PnmlRefused("DOCTYPE declarations are not accepted")

    def entity(*_: object) -> None:
        raise PnmlRefused("ENTITY declarations are not accepted")

    def start(name: str, _attrs: object) -> None:
        nonlocal depth, count
        depth += 1
        count += 1
        if depth > MAX_DEPTH:
            raise PnmlRefused(f"elements nested deeper than {MAX_DEPTH}")
        if count > MAX_ELEMENTS:
            raise PnmlRefused(f"more than {MAX_ELEMENTS} elements")
        if name.rsplit(":", 1)[-1] in _FORBIDDEN:
            raise PnmlRefused(f"<{name}> elements (executable content) are not accepted")

    def end(_name: str) -> None:
        nonlocal depth
        depth -= 1

    parser.StartDoctypeDeclHandler = doctype
    parser.EntityDeclHandler = entity
    parser.UnparsedEntityDeclHandler = entity
    parser.ExternalEntityRefHandler = lambda *_: 0  # type: ignore[assignment]
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        parser.Parse(data, True)
    except expat.ExpatError as exc:
        raise PnmlError(f"not well-formed XML: {exc}") from None


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _children(el: ET.Element, name: str) -> list[ET.Element]:
    return [c for c in el if _local(c.tag) == name]


def _child_text(el: ET.Element, name: str) -> str | None:
    for c in _children(el, name):
        for t in _children(c, "text"):
            return (t.text or "").strip()
    return None


def _int(value: str | None, what: str, minimum: int) -> int:
    try:
        n = int(value or "")
    except ValueError:
        raise PnmlError(f"{what}: not an integer: {value!r}") from None
    if n < minimum:
        raise PnmlError(f"{what}: {n} < {minimum}")
    return n


def _enum(cls: type, value: str | None, what: str) -> object:
    try:
        return cls(value)
    except ValueError:
        choices = ", ".join(m.value for m in cls)  # type: ignore[attr-defined]
        raise PnmlError(f"{what}: {value!r} is not one of {choices}") from None


def _our_tool(el: ET.Element) -> ET.Element | None:
    for c in _children(el, "toolspecific"):
        if c.get("tool") == TOOL:
            return c
    return None


def _place_meta(el: ET.Element) -> tuple[Hand | None, int | None, Role]:
    tool = _our_tool(el)
    meta = _children(tool, "place") if tool is not None else []
    if not meta:
        return None, None, Role.OTHER
    m = meta[0]
    hand = _enum(Hand, m.get("hand"), "place hand") if m.get("hand") is not None else None
    seg = _int(m.get("segment"), "place segment", 0) if m.get("segment") is not None else None
    role = _enum(Role, m.get("role", "other"), "place role")
    return hand, seg, role  # type: ignore[return-value]


def _guard(g: ET.Element | None) -> Guard:
    if g is None:
        return TRUE
    atoms = []
    for a in _children(g, "atom"):
        try:
            offset = float(a.get("offset", ""))
        except ValueError:
            raise PnmlError(f"guard atom offset {a.get('offset')!r} is not a number") from None
        if not math.isfinite(offset):
            raise PnmlError("guard atom offset is not finite")
        other = a.get("other")
        atoms.append(
            Atom(
                _enum(Quantity, a.get("quantity"), "guard quantity"),  # type: ignore[arg-type]
                _enum(Hand, a.get("hand"), "guard hand"),  # type: ignore[arg-type]
                _enum(Comparison, a.get("op"), "guard op"),  # type: ignore[arg-type]
                offset,
                _enum(Hand, other, "guard other hand") if other is not None else None,  # type: ignore[arg-type]
            )
        )
    return Guard(tuple(atoms))


def _nodes(page: ET.Element, out: dict[str, list[ET.Element]]) -> None:
    for c in page:
        tag = _local(c.tag)
        if tag in ("place", "transition", "arc", "referencePlace", "referenceTransition"):
            out.setdefault(tag, []).append(c)
        elif tag == "page":
            _nodes(c, out)


def from_pnml(document: str | bytes) -> PetriNet:
    """The place/transition net of a PNML document (the first ``net`` element).

    Place and transition names are the ``name`` texts where present and unique, else the
    ids. Reference nodes are resolved to the nodes they refer to; parallel arcs add up.
    """
    data = document.encode() if isinstance(document, str) else document
    _screen(data)
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise PnmlError(f"not well-formed XML: {exc}") from None
    nets = [root] if _local(root.tag) == "net" else _children(root, "net")
    if _local(root.tag) not in ("pnml", "net") or not nets:
        raise PnmlError("no <pnml><net> element")
    n = nets[0]
    if n.get("type") != PTNET:
        raise PnmlError(f"net type {n.get('type')!r} is not a place/transition net ({PTNET})")
    nodes: dict[str, list[ET.Element]] = {}
    _nodes(n, nodes)
    ids: set[str] = set()
    for tag in nodes:
        for el in nodes[tag]:
            i = el.get("id")
            if not i or i in ids:
                raise PnmlError(f"<{tag}> with missing or duplicate id {i!r}")
            ids.add(i)

    def names(elements: list[ET.Element]) -> dict[str, str]:
        raw = {el.get("id", ""): _child_text(el, "name") for el in elements}
        given = [v for v in raw.values() if v]
        unique = len(set(given)) == len(given) and not (set(given) & (set(raw) - set(given)))
        return {i: (v if unique and v else i) for i, v in raw.items()}

    pname = names(nodes.get("place", []))
    tname = names(nodes.get("transition", []))
    for tag, table in (("referencePlace", pname), ("referenceTransition", tname)):
        refs = {el.get("id", ""): el.get("ref", "") for el in nodes.get(tag, [])}
        for rid in refs:
            seen, cur = set(), rid
            while cur in refs and cur not in seen:
                seen.add(cur)
                cur = refs[cur]
            if cur not in table:
                raise PnmlError(f"<{tag} id={rid!r}> refers to no {tag[9:].lower()}")
            table[rid] = table[cur]
    places = []
    initial = []
    for el in nodes.get("place", []):
        hand, seg, role = _place_meta(el)
        name = pname[el.get("id", "")]
        places.append(Place(name, hand, seg, role))
        text = _child_text(el, "initialMarking")
        if text:
            k = _int(text, f"initial marking of {name}", 0)
            if k:
                initial.append((name, k))
    pre: dict[str, dict[str, int]] = {t: {} for t in tname.values()}
    post: dict[str, dict[str, int]] = {t: {} for t in tname.values()}
    for el in nodes.get("arc", []):
        src, dst = el.get("source", ""), el.get("target", "")
        w_text = _child_text(el, "inscription")
        w = 1 if w_text in (None, "") else _int(w_text, f"arc {el.get('id')} inscription", 1)
        if src in pname and dst in tname:
            d = pre[tname[dst]]
            d[pname[src]] = d.get(pname[src], 0) + w
        elif src in tname and dst in pname:
            d = post[tname[src]]
            d[pname[dst]] = d.get(pname[dst], 0) + w
        else:
            raise PnmlError(f"arc {el.get('id')!r} does not join a place and a transition")
    transitions = []
    for el in nodes.get("transition", []):
        name = tname[el.get("id", "")]
        tool = _our_tool(el)
        meta = _children(tool, "transition") if tool is not None else []
        seg, kind, cat, guard = None, "", None, TRUE
        if meta:
            m = meta[0]
            seg = _int(m.get("segment"), "transition segment", 0) if m.get("segment") else None
            kind = m.get("kind", "")
            cat = _enum(Category, m.get("category"), "category") if m.get("category") else None
            gs = _children(m, "guard")
            guard = _guard(gs[0] if gs else None)
        transitions.append(
            Transition(
                name,
                tuple(pre[name].items()),
                tuple(post[name].items()),
                guard,
                seg,
                kind,
                cat,  # type: ignore[arg-type]
            )
        )
    final = None
    tool = _our_tool(n)
    if tool is not None:
        for fin in _children(tool, "finalMarking"):
            entries = []
            for pl in _children(fin, "place"):
                ref = pl.get("idref", "")
                if ref not in pname:
                    raise PnmlError(f"final marking refers to unknown place {ref!r}")
                entries.append((pname[ref], _int(pl.get("tokens"), "final tokens", 1)))
            final = normalise(entries)
    try:
        return PetriNet(
            _child_text(n, "name") or n.get("id", "net"),
            tuple(places),
            tuple(transitions),
            normalise(initial),
            final,
        )
    except NetError as exc:
        raise PnmlError(str(exc)) from None


def read_pnml(path: str | os.PathLike[str]) -> PetriNet:
    """:func:`from_pnml` of the file at ``path`` (refused before reading when too large)."""
    p = Path(path)
    if p.stat().st_size > MAX_BYTES:
        raise PnmlRefused(f"file larger than {MAX_BYTES} bytes")
    return from_pnml(p.read_bytes())
