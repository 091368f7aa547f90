"""PNML export and import of place/transition nets, so nets open in other Petri-net tools
and nets from them can be verified here.

Export writes ISO/IEC 15909-2 PNML (net type ``http://www.pnml.org/version-2009/grammar/ptnet``):
``place`` with ``initialMarking``, ``transition``, ``arc`` with ``inscription``, all on one
``page``. Our metadata goes into ``toolspecific tool="bimanual"`` elements: a place's hand,
segment and role; a transition's segment, kind, category and guard (as text for people and
as structured atoms); the net's final marking. The final marking is also written the way
pm4py and ProM write it (``<finalmarkings>``), and an invisible transition gets ProM's
``activity="$invisible$"`` mark, so those tools read both. Other tools ignore the rest.

Import reads the dialects found in the wild (see :data:`DIALECTS`):

- ISO ``ptnet`` and ``pnmlcoremodel`` (pm4py and ProM export the latter), labels as
  ``<text>``; pm4py/ProM ``<finalmarkings>`` and ProM's invisible transitions
  (``toolspecific tool="ProM" activity="$invisible$"``, kept as transitions of kind
  ``invisible``);
- PIPE (``type="P/T net"``, labels as ``<value>``, token counts as ``N`` or
  ``Default,N``); PIPE's rates, priorities and timed flags are performance annotations:
  the net is verified as the underlying place/transition net, with a warning where they
  would change which markings are reachable (immediate and timed transitions mixed, or
  immediate priorities that differ);
- the attribute form of TAPAAL's untimed nets (``initialMarking="N"``, ``weight="N"``).

Anything that would change the meaning of a place/transition net and cannot be
interpreted is an error naming the element, never a silent zero: a marking or inscription
that is not a count, a second ``initialMarking``, an inhibitor, reset or timed arc, a place
capacity, coloured (high-level) content, time invariants. Coloured and timed nets are
refused with the reason.

Import treats the file as untrusted. It is parsed here, never by ``snakes.pnml.loads``
(which unpickles ``<object type="pickle">`` and executes ``<declare>`` at load time):

- a first pass with a bare expat parser refuses any ``DOCTYPE`` or ``ENTITY`` declaration
  (so no entity expansion, no billion-laughs bomb, no external entity), elements nested
  deeper than :data:`MAX_DEPTH` and more than :data:`MAX_ELEMENTS` elements; files larger
  than :data:`MAX_BYTES` are refused while they are read (at most that many bytes plus
  one are read, whatever the file system reports), and so is anything that is not a
  regular file (``/dev/zero``, a FIFO, a socket, also through a symbolic link);
- a token count or arc weight of more than :data:`MAX_DIGITS` digits is refused;
- ``object`` and ``declare`` elements (SNAKES' executable content) anywhere are refused;
- guards are rebuilt from the structured atoms (enumerations checked, numbers parsed with
  ``float`` and required finite); the guard text is informational and never evaluated.

Refusals raise :class:`PnmlRefused`, unsupported net classes :class:`PnmlUnsupported`,
malformed content :class:`PnmlError`; each carries a ``code`` and the ``element`` at fault.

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
>>> doc = read_document(
...     '<pnml><net id="n" type="P/T net"><place id="P0"><initialMarking>'
...     '<value>Default,2</value></initialMarking></place></net></pnml>'
... )
>>> doc.dialect, doc.net.initial
('PIPE', (('P0', 2),))
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from xml.parsers import expat

from petrinet_bim.guards import TRUE, Atom, Comparison, Guard, Quantity
from petrinet_bim.net import Marking, NetError, PetriNet, Place, Role, Transition, normalise
from spatial_graph.errors import BimanualError, ConfigurationError, ErrorCode
from spatial_graph.files import InputRefused, OutputError, format_size, read_bounded, write_atomic
from spatial_graph.vocabulary import Category, Hand

__all__ = [
    "PTNET",
    "PNMLCORE",
    "PNML_NS",
    "DIALECTS",
    "INVISIBLE",
    "PnmlError",
    "PnmlRefused",
    "PnmlUnsupported",
    "PnmlDocument",
    "to_pnml",
    "from_pnml",
    "read_document",
    "read_pnml",
    "read_pnml_document",
    "write_pnml",
    "MAX_BYTES",
    "MAX_DEPTH",
    "MAX_ELEMENTS",
    "MAX_DIGITS",
]

PNML_NS = "http://www.pnml.org/version-2009/grammar/pnml"
PTNET = "http://www.pnml.org/version-2009/grammar/ptnet"
PNMLCORE = "http://www.pnml.org/version-2009/grammar/pnmlcoremodel"
PIPE_TYPE = "P/T net"
#: The dialect of SNAKES' own ``snakes.pnml.dumps`` (a net element without a ``type``).
SNAKES = "SNAKES"
#: Net types read as place/transition nets, with the dialect each stands for.
DIALECTS: dict[str, str] = {
    PTNET: "ISO ptnet",
    PNMLCORE: "ISO pnmlcoremodel",
    "http://www.pnml.org/version-2009/grammar/ptnet.pntd": "ISO ptnet",
    "http://www.informatik.hu-berlin.de/top/pntd/ptNetb": "PNML 2004 ptnet",
    PIPE_TYPE: "PIPE",
}
#: Net types of coloured (high-level) nets, refused with this reason.
_COLOURED_TYPES = ("symmetricnet", "highlevelnet", "hlpn", "pt-hlpng", "coloured", "colored")
#: ``Transition.kind`` of a ProM/pm4py invisible (silent) transition.
INVISIBLE = "invisible"
TOOL = "bimanual"
TOOL_VERSION = "1"
#: Largest PNML file accepted [bytes].
MAX_BYTES = 32 * 1024 * 1024
#: Deepest element nesting accepted.
MAX_DEPTH = 64
#: Most elements accepted.
MAX_ELEMENTS = 2_000_000
_FORBIDDEN = {"object", "declare"}


#: The codes a :class:`PnmlError` can carry (their values are what ``bimanual net`` prints).
PNML_CODES = frozenset(
    {
        ErrorCode.PNML_SYNTAX,
        ErrorCode.PNML_MARKING,
        ErrorCode.PNML_INSCRIPTION,
        ErrorCode.PNML_ARC,
        ErrorCode.PNML_STRUCTURE,
        ErrorCode.PNML_CAPACITY,
        ErrorCode.PNML_REFUSED,
        ErrorCode.PNML_UNSUPPORTED,
    }
)


class PnmlError(BimanualError, ValueError):
    """A PNML document that is malformed or not a place/transition net.

    ``code`` (an :class:`~spatial_graph.errors.ErrorCode` of :data:`PNML_CODES`, given as the
    code or its value) names the kind of problem: ``syntax``, ``marking``, ``inscription``,
    ``arc``, ``structure``, ``capacity``, ``refused``, ``unsupported``. ``element`` is the
    element at fault (for instance ``place 'P0'``) or ``None``.
    """

    def __init__(
        self,
        message: str,
        *,
        code: ErrorCode | str = ErrorCode.PNML_SYNTAX,
        element: str | None = None,
    ) -> None:
        code = ErrorCode(code)
        if code not in PNML_CODES:
            raise ConfigurationError(f"{code.value!r} is not a PNML error code")
        BimanualError.__init__(self, code, message)
        self.element = element


class PnmlRefused(PnmlError):
    """A PNML document refused for safety (DOCTYPE/ENTITY, executable content, too big)."""

    def __init__(self, reason: str) -> None:
        super().__init__(f"PNML refused: {reason}", code=ErrorCode.PNML_REFUSED)
        self.reason = reason


class PnmlUnsupported(PnmlError):
    """A net of a class we do not verify (coloured, timed, inhibitor or reset arcs,
    capacities): ``reason`` says which."""

    def __init__(self, reason: str, *, element: str | None = None) -> None:
        where = f"{element}: " if element else ""
        super().__init__(
            f"{where}not a place/transition net: {reason}",
            code=ErrorCode.PNML_UNSUPPORTED,
            element=element,
        )
        self.reason = reason


@dataclass(frozen=True)
class PnmlDocument:
    """An imported net with what the reader knows about its file: the ``dialect`` it was
    read as (a value of :data:`DIALECTS`, or ``"bimanual"`` for our own exports),
    ``warnings`` (sentences about content read with a caveat) and ``final_source`` (where
    the final marking came from: ``"bimanual"``, ``"finalmarkings"`` or ``None``)."""

    net: PetriNet
    dialect: str
    warnings: tuple[str, ...] = ()
    final_source: str | None = None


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
        if t.kind == INVISIBLE:
            ET.SubElement(
                el, "toolspecific", tool="ProM", version="6.4", activity="$invisible$"
            ).set("localNodeID", tid)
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
        marking = ET.SubElement(ET.SubElement(n, "finalmarkings"), "marking")
        for p, k in normalise(net.final):
            ET.SubElement(ET.SubElement(marking, "place", idref=pid[p]), "text").text = str(k)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def write_pnml(net: PetriNet, path: str | os.PathLike[str]) -> None:
    """Write ``net`` as PNML to ``path`` atomically.

    The toolkit reads back what it writes: a net whose PNML would be larger than
    :data:`MAX_BYTES` or hold more than :data:`MAX_ELEMENTS` elements (the limits the
    reader enforces on every file) raises :class:`~spatial_graph.files.OutputError` and
    nothing is written."""
    text = to_pnml(net).encode()
    if len(text) > MAX_BYTES:
        raise OutputError(
            f"{path}: the PNML of net {net.name!r} would be {len(text) / 1e6:.1f} MB, over "
            f"the {format_size(MAX_BYTES)} a PNML file may have, so no reader of ours "
            "could read it back; nothing written (verify the task file itself)"
        )
    elements = text.count(b"<") - text.count(b"</") - text.count(b"<?")
    if elements > MAX_ELEMENTS:
        raise OutputError(
            f"{path}: the PNML of net {net.name!r} would hold {elements} elements, over the "
            f"{MAX_ELEMENTS} a PNML file may have; nothing written"
        )
    write_atomic(path, text)


# ----------------------------------------------------------------------------- import


def _screen(data: bytes) -> None:
    """The safety pass: no DOCTYPE/ENTITY, bounded depth and size, no executable content."""
    if len(data) > MAX_BYTES:
        raise PnmlRefused(f"larger than {format_size(MAX_BYTES)}")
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


#: The error code of a label that cannot be read, by label name.
_LABEL_CODES = {
    "initialMarking": ErrorCode.PNML_MARKING,
    "inscription": ErrorCode.PNML_INSCRIPTION,
    "capacity": ErrorCode.PNML_CAPACITY,
}


def _label(el: ET.Element, name: str, owner: str, *, strict: bool = True) -> str | None:
    """The text of label ``name`` of ``el``: ``<name><text>..</text></name>`` (ISO) or
    ``<name><value>..</value></name>`` (PIPE); ``None`` when the label is absent.

    ``strict``: a repeated label, or one with neither ``<text>`` nor ``<value>``, is an
    error naming ``owner`` (for names it is ignored instead).
    """
    found = _children(el, name)
    if not found:
        return None
    if len(found) > 1:
        if not strict:
            return None
        raise PnmlError(
            f"{owner}: {len(found)} <{name}> elements (one expected)",
            code=_LABEL_CODES.get(name, ErrorCode.PNML_SYNTAX),
            element=owner,
        )
    texts = _children(found[0], "text") + _children(found[0], "value")
    if len(texts) != 1:
        if not strict:
            return None
        raise PnmlError(
            f"{owner}: <{name}> holds no single <text> or <value> element",
            code=_LABEL_CODES.get(name, ErrorCode.PNML_SYNTAX),
            element=owner,
        )
    return (texts[0].text or "").strip()


def _child_text(el: ET.Element, name: str) -> str | None:
    return _label(el, name, "", strict=False)


#: Most digits of a token count or arc weight (10**18 tokens is more than any net holds; a
#: longer number is refused rather than handed to ``int``, whose own limit is 4300 digits).
MAX_DIGITS = 18


def _digits(value: str) -> bool:
    return value.isascii() and value.isdigit()


def _check_digits(text: str, what: str, owner: str, code: ErrorCode) -> None:
    """Refuse a count of more than :data:`MAX_DIGITS` digits, naming it by its length."""
    for part in text.split(","):
        digits = part.strip().lstrip("0")
        if len(digits) > MAX_DIGITS and _digits(digits):
            raise PnmlError(
                f"{owner}: {what} of {len(digits)} digits is too large "
                f"(at most {MAX_DIGITS} digits)",
                code=code,
                element=owner,
            )


def _count(text: str, what: str, owner: str, code: ErrorCode, minimum: int) -> int:
    """A token count or arc weight: ``N`` (ISO, PIPE) or PIPE's ``Class,N[,Class,N...]``
    with tokens of one class only."""
    _check_digits(text, what, owner, code)
    parts = [s.strip() for s in text.split(",")]
    if len(parts) > 1:
        if len(parts) % 2 or not all(_digits(n) for n in parts[1::2]):
            raise PnmlError(f"{owner}: {what} {text!r} is not a count", code=code, element=owner)
        classes = {c for c, n in zip(parts[::2], parts[1::2], strict=True) if int(n)}
        if len(classes) > 1:
            raise PnmlUnsupported(
                f"{what} {text!r} has tokens of several colours ({', '.join(sorted(classes))})",
                element=owner,
            )
        n = sum(int(x) for x in parts[1::2])
    elif _digits(parts[0]):
        n = int(parts[0])
    else:
        raise PnmlError(f"{owner}: {what} {text!r} is not a count", code=code, element=owner)
    if n < minimum:
        raise PnmlError(f"{owner}: {what} {n} < {minimum}", code=code, element=owner)
    return n


def _int(value: str | None, what: str, minimum: int) -> int:
    _check_digits(value or "", what, what, ErrorCode.PNML_STRUCTURE)
    try:
        n = int(value or "")
    except ValueError:
        raise PnmlError(
            f"{what}: not an integer: {value!r}", code=ErrorCode.PNML_STRUCTURE
        ) from None
    if n < minimum:
        raise PnmlError(f"{what}: {n} < {minimum}", code=ErrorCode.PNML_STRUCTURE)
    return n


def _enum(cls: type, value: str | None, what: str) -> object:
    try:
        return cls(value)
    except ValueError:
        choices = ", ".join(m.value for m in cls)  # type: ignore[attr-defined]
        raise PnmlError(
            f"{what}: {value!r} is not one of {choices}", code=ErrorCode.PNML_STRUCTURE
        ) from None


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
            raise PnmlError(
                f"guard atom offset {a.get('offset')!r} is not a number",
                code=ErrorCode.PNML_STRUCTURE,
            ) from None
        if not math.isfinite(offset):
            raise PnmlError("guard atom offset is not finite", code=ErrorCode.PNML_STRUCTURE)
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


def _is_snakes(n: ET.Element) -> bool:
    """SNAKES' ``snakes.pnml.dumps`` writes a net without a ``type``, each place with a
    ``<type domain=...>`` and its marking as a ``<multiset>``."""
    for page in (n, *_children(n, "page")):
        for place in _children(page, "place"):
            if any(t.get("domain") for t in _children(place, "type")):
                return True
            for m in _children(place, "initialMarking"):
                if _children(m, "multiset"):
                    return True
    return False


def _snakes_marking(el: ET.Element, what: str) -> int:
    """Tokens of a SNAKES place: black tokens (``<token/>``) only, on a place of the
    ``universal`` type; a typed place or a coloured token (any other value) is refused."""
    for t in _children(el, "type"):
        if t.get("domain") != "universal" or len(t):
            raise PnmlUnsupported(
                f"SNAKES place type {t.get('domain')!r} (a coloured place)", element=what
            )
    total = 0
    for m in _children(el, "initialMarking"):
        for ms in _children(m, "multiset"):
            for item in _children(ms, "item"):
                values = _children(item, "value")
                if len(values) != 1 or [_local(c.tag) for c in values[0]] != ["token"]:
                    raise PnmlUnsupported(
                        "SNAKES token that is not a black token (a coloured net)", element=what
                    )
                mult = _children(item, "multiplicity")
                text = (mult[0].text or "").strip() if len(mult) == 1 else ""
                total += _count(text, "multiplicity", what, ErrorCode.PNML_MARKING, 0)
        if not _children(m, "multiset") and (_children(m, "text") or _children(m, "value")):
            total += _count(
                _label(el, "initialMarking", what) or "0",
                "initial marking",
                what,
                ErrorCode.PNML_MARKING,
                0,
            )
    return total


def _net_dialect(root: ET.Element, n: ET.Element) -> str:
    """The dialect of net element ``n`` from its ``type``; coloured, timed and unknown
    types raise."""
    ntype = (n.get("type") or "").strip()
    where = f"net {n.get('id', '')!r}"
    dialect = DIALECTS.get(ntype) or DIALECTS.get(ntype.rstrip("/"))
    if dialect is None and not ntype and _is_snakes(n):
        dialect = SNAKES
    if dialect is None:
        low = ntype.lower()
        if any(word in low for word in _COLOURED_TYPES):
            raise PnmlUnsupported(
                f"net type {ntype!r} is a coloured (high-level) net", element=where
            )
        if "time" in low or "tapn" in low:
            raise PnmlUnsupported(f"net type {ntype!r} is a timed net", element=where)
        known = ", ".join(sorted({k for k in DIALECTS}))
        raise PnmlError(
            f"{where}: net type {ntype!r} is not a place/transition net (read: {known})",
            code=ErrorCode.PNML_STRUCTURE,
            element=where,
        )
    for feature in _children(root, "feature"):  # TAPAAL's net classes
        for attr, what in (("isTimed", "a timed-arc net"), ("isColored", "a coloured net")):
            if feature.get(attr, "false").lower() == "true":
                raise PnmlUnsupported(f"TAPAAL {what} ({attr}=true)", element=where)
    if _children(root, "shared-place") or _children(root, "shared-transition"):
        raise PnmlUnsupported("TAPAAL shared places or transitions join several components")
    if dialect == "PIPE" and (_children(root, "feature") or _local(root.tag) != root.tag):
        dialect = "TAPAAL"
    if _children(n, "declaration") or _children(n, "declarations"):
        raise PnmlUnsupported("<declaration> of sorts and variables (coloured net)", element=where)
    return dialect


def _arc_weight(el: ET.Element, what: str) -> int:
    """The weight of arc ``el``; arcs that are not plain place/transition arcs raise."""
    for c in el:
        tag = _local(c.tag)
        if tag == "hlinscription":
            raise PnmlUnsupported("coloured arc (<hlinscription>)", element=what)
        if tag in ("type", "arctype"):  # PIPE <type value=...>, pm4py <arctype><text>
            kind = c.get("value") or _child_text(el, tag) or ""
            if kind.strip().lower() != "normal":
                raise PnmlUnsupported(f"{kind.strip() or 'unknown'} arc", element=what)
        if tag == "tagged" and (_child_text(el, "tagged") or "").lower() == "true":
            raise PnmlUnsupported("PIPE tagged arc", element=what)
    kind = el.get("type")
    attr_inscription = el.get("inscription")
    if kind is not None and kind.lower() != "normal":
        trivial = kind.lower() == "timed" and (attr_inscription or "").replace(" ", "") in (
            "[0,inf)",
            "",
        )
        if not trivial:
            raise PnmlUnsupported(f"{kind} arc", element=what)
        attr_inscription = None
    weights = []
    text = _label(el, "inscription", what)
    for label, value in (
        ("inscription", text),
        ("weight", el.get("weight")),
        ("inscription", attr_inscription),
    ):
        if value is not None:
            weights.append(_count(value, label, what, ErrorCode.PNML_INSCRIPTION, 1))
    if len(set(weights)) > 1:
        raise PnmlError(
            f"{what}: inscriptions disagree ({', '.join(map(str, weights))})",
            code=ErrorCode.PNML_INSCRIPTION,
            element=what,
        )
    return weights[0] if weights else 1


def _place_marking(el: ET.Element, what: str) -> int:
    """Initial tokens of place ``el``; coloured places, capacities and time invariants
    raise."""
    for c in el:
        tag = _local(c.tag)
        if tag in ("hlinitialMarking", "type"):
            raise PnmlUnsupported(f"coloured place (<{tag}>)", element=what)
    cap = _label(el, "capacity", what)
    if cap is not None and _count(cap, "capacity", what, ErrorCode.PNML_CAPACITY, 0) != 0:
        raise PnmlUnsupported(
            f"place capacity {cap} (a capacity changes the firing rule)", element=what
        )
    invariant = el.get("invariant")
    if invariant is not None and invariant.replace(" ", "") not in ("<inf", ""):
        raise PnmlUnsupported(f"time invariant {invariant!r} (timed net)", element=what)
    counts = []
    text = _label(el, "initialMarking", what)
    if text is not None:
        counts.append(_count(text, "initial marking", what, ErrorCode.PNML_MARKING, 0))
    if el.get("initialMarking") is not None:
        counts.append(
            _count(el.get("initialMarking", ""), "initial marking", what, ErrorCode.PNML_MARKING, 0)
        )
    if len(set(counts)) > 1:
        raise PnmlError(
            f"{what}: initial markings disagree ({', '.join(map(str, counts))})",
            code=ErrorCode.PNML_MARKING,
            element=what,
        )
    return counts[0] if counts else 0


def _timing_warnings(timing: dict[str, tuple[bool, int]], dialect: str) -> list[str]:
    """Where PIPE's stochastic semantics reaches fewer markings than the P/T net."""
    if not timing:
        return []
    immediate = sorted(t for t, (timed, _) in timing.items() if not timed)
    timed = [t for t, (is_timed, _) in timing.items() if is_timed]
    out = []
    if immediate and timed:
        out.append(
            f"{dialect} timing ignored: immediate transitions ({', '.join(immediate[:5])}"
            f"{', ...' if len(immediate) > 5 else ''}) take priority over timed ones in its "
            "stochastic semantics; verified as the place/transition net, which may reach "
            "markings that semantics never visits"
        )
    if len({timing[t][1] for t in immediate}) > 1:
        out.append(
            f"{dialect} priorities ignored: immediate transitions of different priority; "
            "verified as the place/transition net"
        )
    return out


def _final_markings(
    n: ET.Element, pname: dict[str, str], warnings: list[str]
) -> tuple[Marking | None, str | None]:
    """Our final marking, else the first of pm4py/ProM's ``<finalmarkings>``."""
    ours = None
    tool = _our_tool(n)
    if tool is not None:
        for fin in _children(tool, "finalMarking"):
            entries = []
            for pl in _children(fin, "place"):
                ref = pl.get("idref", "")
                if ref not in pname:
                    raise PnmlError(
                        f"final marking refers to unknown place {ref!r}",
                        code=ErrorCode.PNML_MARKING,
                    )
                entries.append((pname[ref], _int(pl.get("tokens"), "final tokens", 1)))
            ours = normalise(entries)
    theirs: list[Marking] = []
    for fms in _children(n, "finalmarkings"):
        for k, marking in enumerate(_children(fms, "marking")):
            what = f"final marking {k + 1}"
            entries = []
            for pl in _children(marking, "place"):
                ref = pl.get("idref", "")
                if ref not in pname:
                    raise PnmlError(
                        f"{what}: refers to unknown place {ref!r}",
                        code=ErrorCode.PNML_MARKING,
                        element=what,
                    )
                texts = _children(pl, "text") + _children(pl, "value")
                if len(texts) != 1:
                    raise PnmlError(
                        f"{what}: place {ref!r} holds no single <text> token count",
                        code=ErrorCode.PNML_MARKING,
                        element=what,
                    )
                tokens = (texts[0].text or "").strip()
                entries.append(
                    (pname[ref], _count(tokens, "tokens", what, ErrorCode.PNML_MARKING, 0))
                )
            theirs.append(normalise(entries))
    if ours is not None:
        if theirs and theirs[0] != ours:
            warnings.append("<finalmarkings> differs from our final marking; ours is used")
        return ours, TOOL
    nonempty = [m for m in theirs if m]
    if len(nonempty) < len(theirs):
        warnings.append("an empty final marking in <finalmarkings> is ignored")
    if not nonempty:
        return None, None
    if len(set(nonempty)) > 1:
        warnings.append(
            f"{len(set(nonempty))} different final markings in <finalmarkings>; the first is used"
        )
    return nonempty[0], "finalmarkings"


def _is_invisible(el: ET.Element) -> bool:
    """ProM/pm4py mark of a silent transition."""
    for c in _children(el, "toolspecific"):
        if c.get("activity") == "$invisible$":
            return True
        for prop in _children(c, "property"):
            if prop.get("key") == "invisible" and (prop.text or "").strip().lower() == "true":
                return True
    return False


def read_document(document: str | bytes) -> PnmlDocument:
    """The place/transition net of a PNML document (its first ``net`` element), with the
    dialect it was read as and the reader's warnings.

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
        raise PnmlError("no <pnml><net> element", code=ErrorCode.PNML_STRUCTURE)
    warnings: list[str] = []
    n = nets[0]
    if len(nets) > 1:
        warnings.append(f"the file holds {len(nets)} nets; the first ({n.get('id')!r}) is read")
    dialect = _net_dialect(root, n)
    nodes: dict[str, list[ET.Element]] = {}
    _nodes(n, nodes)
    if not nodes.get("place") and not nodes.get("transition"):
        raise PnmlError(
            "the net has no <place> or <transition> elements",
            code=ErrorCode.PNML_STRUCTURE,
            element="net",
        )
    ids: set[str] = set()
    for tag in nodes:
        for el in nodes[tag]:
            i = el.get("id")
            if not i or i in ids:
                raise PnmlError(
                    f"<{tag}> with missing or duplicate id {i!r}", code=ErrorCode.PNML_STRUCTURE
                )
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
                raise PnmlError(
                    f"<{tag} id={rid!r}> refers to no {tag[9:].lower()}",
                    code=ErrorCode.PNML_STRUCTURE,
                )
            table[rid] = table[cur]
    ours = _our_tool(n) is not None
    places = []
    initial = []
    for el in nodes.get("place", []):
        hand, seg, role = _place_meta(el)
        ours = ours or _our_tool(el) is not None
        name = pname[el.get("id", "")]
        places.append(Place(name, hand, seg, role))
        where = f"place {el.get('id')!r}"
        k = _snakes_marking(el, where) if dialect == SNAKES else _place_marking(el, where)
        if k:
            initial.append((name, k))
    pre: dict[str, dict[str, int]] = {t: {} for t in tname.values()}
    post: dict[str, dict[str, int]] = {t: {} for t in tname.values()}
    for el in nodes.get("arc", []):
        what = f"arc {el.get('id')!r}"
        src, dst = el.get("source", ""), el.get("target", "")
        w = _arc_weight(el, what)
        if src in pname and dst in tname:
            d = pre[tname[dst]]
            d[pname[src]] = d.get(pname[src], 0) + w
        elif src in tname and dst in pname:
            d = post[tname[src]]
            d[pname[dst]] = d.get(pname[dst], 0) + w
        else:
            raise PnmlError(
                f"{what} does not join a place and a transition",
                code=ErrorCode.PNML_ARC,
                element=what,
            )
    transitions = []
    timing: dict[str, tuple[bool, int]] = {}
    guarded = []
    for el in nodes.get("transition", []):
        tid = el.get("id", "")
        what = f"transition {tid!r}"
        name = tname[tid]
        if _children(el, "condition"):
            raise PnmlUnsupported("coloured transition guard (<condition>)", element=what)
        timed = _child_text(el, "timed")
        if timed is not None:  # PIPE: exponential (timed) or immediate transition
            prio = _child_text(el, "priority")
            timing[name] = (
                timed.lower() == "true",
                int(prio) if prio and _digits(prio) and len(prio) <= MAX_DIGITS else 1,
            )
        if el.get("guard") is not None or (dialect == SNAKES and _children(el, "guard")):
            guarded.append(name)
        tool = _our_tool(el)
        meta = _children(tool, "transition") if tool is not None else []
        seg, kind, cat, guard = None, "", None, TRUE
        if meta:
            ours = True
            m = meta[0]
            seg = _int(m.get("segment"), "transition segment", 0) if m.get("segment") else None
            kind = m.get("kind", "")
            cat = _enum(Category, m.get("category"), "category") if m.get("category") else None
            gs = _children(m, "guard")
            guard = _guard(gs[0] if gs else None)
        elif _is_invisible(el):
            kind = INVISIBLE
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
    warnings.extend(_timing_warnings(timing, dialect))
    if guarded:
        warnings.append(
            f"data guards of {len(guarded)} transitions ({', '.join(guarded[:3])}"
            f"{', ...' if len(guarded) > 3 else ''}) are treated as free choices"
        )
    final, final_source = _final_markings(n, pname, warnings)
    try:
        net = PetriNet(
            _child_text(n, "name") or n.get("id", "net"),
            tuple(places),
            tuple(transitions),
            normalise(initial),
            final,
        )
    except NetError as exc:
        raise PnmlError(str(exc), code=ErrorCode.PNML_STRUCTURE) from None
    return PnmlDocument(net, TOOL if ours else dialect, tuple(warnings), final_source)


def from_pnml(document: str | bytes) -> PetriNet:
    """The place/transition net of a PNML document (see :func:`read_document`)."""
    return read_document(document).net


def _read_file(path: str | os.PathLike[str]) -> bytes:
    """The bytes of a PNML file: a regular file (a device, FIFO or socket is refused before
    a byte is read) of at most :data:`MAX_BYTES`, counted while reading."""
    try:
        return read_bounded(path, MAX_BYTES, "PNML file")
    except InputRefused as exc:
        if exc.reason in ("too-large", "not-regular"):
            raise PnmlRefused(exc.message.removeprefix(f"PNML file {path}: ")) from None
        raise


def read_pnml_document(path: str | os.PathLike[str]) -> PnmlDocument:
    """:func:`read_document` of the file at ``path``; :class:`PnmlRefused` when it is not a
    regular file or holds more than :data:`MAX_BYTES` (found while reading), an
    ``OSError`` when it cannot be opened."""
    return read_document(_read_file(path))


def read_pnml(path: str | os.PathLike[str]) -> PetriNet:
    """:func:`from_pnml` of the file at ``path`` (read as :func:`read_pnml_document`
    reads it)."""
    return from_pnml(_read_file(path))
