"""Properties in the Model Checking Contest's XML format, and the Contest's answer lines.

The Contest (https://mcc.lip6.fr) gives each examination's formulas as a
``<property-set xmlns="http://mcc.lip6.fr/">`` of ``<property>`` elements, each with an
``<id>``, a ``<description>`` and a ``<formula>``. :func:`read_mcc_properties` reads them
into :class:`MccProperty` values whose ``formula`` is our AST
(:mod:`petrinet_bim.properties.syntax`):

============================================  ==============================================
Contest XML                                   AST
============================================  ==============================================
``exists-path``/``all-paths`` over            ``EX``/``AX``, ``EF``/``AF``, ``EG``/``AG``,
``next``, ``finally``, ``globally``,          ``EU``/``AU`` (CTL, and the Reachability
``until`` (``before``, ``reach``) whose       categories: ``EF s``, ``AG s``)
operands are state formulas
``all-paths`` over a path formula with        ``AllPaths(path)`` with ``Next``, ``Finally``,
path operators nested without quantifiers     ``Globally``, ``Until`` (LTL)
``exists-path`` over such a path formula      ``Not(AllPaths(Not(path)))``
``negation``, ``conjunction``,                ``Not``, ``And``, ``Or`` (a connective with one
``disjunction``                               operand is that operand)
``integer-le(tokens-count(P), c)``            ``Tokens(P, "<=", c)``
``integer-le(c, tokens-count(P))``            ``Tokens(P, ">=", c)``
``integer-le(c, d)``                          ``TrueF()`` or ``FalseF()``
``is-fireable`` (``transition`` children)     ``Fireable(ts)`` (any of them enabled)
``deadlock``, ``true``, ``false``             ``Deadlock()``, ``TrueF()``, ``FalseF()``
``place-bound`` (``place`` children)          ``PlaceBound(places)`` (UpperBounds)
============================================  ==============================================

Places and transitions are named by their PNML ``id`` (the Contest's formulas use the ids;
:func:`~petrinet_bim.pnml.read_pnml` names a node by its ``name`` text when those are
unique, which in the Contest's nets are the ids). Two token counts compared
(``integer-le(tokens-count(p), tokens-count(q))``) are no atom of our AST: such a property
is not read, and :func:`read_mcc_properties` returns its id with the reason next to the
properties it did read.

The file is untrusted. It is parsed with a bare expat parser fed while the file is read:
``DOCTYPE`` and ``ENTITY`` declarations are refused (no entity expansion, no external
entity), as are files past :data:`MAX_BYTES` (counted while reading, not taken from the
file system), elements nested deeper than :data:`MAX_DEPTH`, more than
:data:`MAX_ELEMENTS` elements and integer constants longer than 18 digits. Every error is
a :class:`~petrinet_bim.properties.syntax.PropertyError` naming the property and the
element path (``property 'X': formula/all-paths/globally/integer-le``).

:func:`mcc_lines` prints results the way the Contest's tools do (ITS-Tools'
``MccDonePropertyPrinter``; the per-formula ``CANNOT_COMPUTE`` form as other entrants
print it)::

    FORMULA <id> TRUE TECHNIQUES EXPLICIT
    FORMULA <id> FALSE TECHNIQUES EXPLICIT STUBBORN_SETS
    FORMULA <id> 3 TECHNIQUES EXPLICIT                 (UpperBounds)
    FORMULA <id> CANNOT_COMPUTE TECHNIQUES EXPLICIT    (not decided)

:func:`read_text_properties` reads our own text syntax, one formula a line.

Examples
--------
>>> doc = '''<property-set xmlns="http://mcc.lip6.fr/"><property><id>R-00</id>
... <description>d</description><formula><exists-path><finally><integer-le>
... <tokens-count><place>p</place><place>q</place></tokens-count>
... <integer-constant>3</integer-constant></integer-le></finally></exists-path></formula>
... </property></property-set>'''
>>> props, failed = parse_mcc_properties(doc)
>>> props[0].id, props[0].formula
('R-00', EF(arg=Tokens(places=('p', 'q'), op='<=', n=3)))
>>> failed
[]
>>> mcc_lines([("R-00", True), ("R-01", None)])
['FORMULA R-00 TRUE TECHNIQUES EXPLICIT', 'FORMULA R-01 CANNOT_COMPUTE TECHNIQUES EXPLICIT']
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from xml.parsers import expat

from petrinet_bim.net import PetriNet
from petrinet_bim.properties.syntax import (
    AF,
    AG,
    AU,
    AX,
    EF,
    EG,
    EU,
    EX,
    AllPaths,
    And,
    Deadlock,
    FalseF,
    Finally,
    Fireable,
    Formula,
    Globally,
    Next,
    Not,
    Or,
    PlaceBound,
    PropertyError,
    Tokens,
    TrueF,
    Until,
)
from spatial_graph.files import InputRefused, read_bounded

__all__ = [
    "MCC_NS",
    "MAX_BYTES",
    "MAX_DEPTH",
    "MAX_ELEMENTS",
    "MccProperty",
    "parse_mcc_properties",
    "read_mcc_entries",
    "read_mcc_properties",
    "read_text_properties",
    "mcc_lines",
]

#: The namespace of the Contest's property files.
MCC_NS = "http://mcc.lip6.fr/"
#: Largest property file accepted [bytes], counted while reading.
MAX_BYTES = 32 * 1024 * 1024
#: Deepest element nesting accepted.
MAX_DEPTH = 256
#: Most elements accepted.
MAX_ELEMENTS = 2_000_000
_MAX_DIGITS = 18
_CHUNK = 1 << 16


@dataclass(frozen=True)
class MccProperty:
    """One property of a Contest file: its ``id`` (printed back in the answer line), its
    ``description`` and its ``formula``."""

    id: str
    description: str
    formula: Formula


# ----------------------------------------------------------------------------- XML


@dataclass
class _El:
    tag: str
    line: int
    children: list[_El] = field(default_factory=list)
    chunks: list[str] = field(default_factory=list)

    @property
    def text(self) -> str:
        return "".join(self.chunks).strip()


class _Reader:
    """An expat parser that builds :class:`_El` trees and refuses what is not plain XML."""

    def __init__(self, where: str) -> None:
        self.where = where
        self.size = 0
        self.count = 0
        self.stack: list[_El] = []
        self.root: _El | None = None
        p = expat.ParserCreate(namespace_separator=" ")
        p.StartDoctypeDeclHandler = self._doctype
        p.EntityDeclHandler = self._entity
        p.UnparsedEntityDeclHandler = self._entity
        p.ExternalEntityRefHandler = self._external
        p.StartElementHandler = self._start
        p.EndElementHandler = self._end
        p.CharacterDataHandler = self._chars
        p.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
        self.parser = p

    def _refuse(self, why: str) -> PropertyError:
        return PropertyError(f"{self.where}: refused: {why}")

    def _doctype(self, *_: object) -> None:
        raise self._refuse("DOCTYPE declarations are not accepted")

    def _entity(self, *_: object) -> None:
        raise self._refuse("ENTITY declarations are not accepted")

    def _external(self, *_: object) -> int:
        raise self._refuse("external entities are not accepted")

    def _start(self, name: str, _attrs: object) -> None:
        self.count += 1
        if self.count > MAX_ELEMENTS:
            raise self._refuse(f"more than {MAX_ELEMENTS} elements")
        if len(self.stack) >= MAX_DEPTH:
            raise self._refuse(f"elements nested deeper than {MAX_DEPTH}")
        ns, _, local = name.rpartition(" ")
        if ns not in ("", MCC_NS):
            raise PropertyError(
                f"{self.where}: line {self.parser.CurrentLineNumber}: element <{local}> of "
                f"namespace {ns!r}, not the Contest's {MCC_NS!r}"
            )
        el = _El(local, self.parser.CurrentLineNumber)
        if self.stack:
            self.stack[-1].children.append(el)
        else:
            self.root = el
        self.stack.append(el)

    def _end(self, _name: str) -> None:
        self.stack.pop()

    def _chars(self, data: str) -> None:
        if self.stack:
            self.stack[-1].chunks.append(data)

    def feed(self, data: bytes, final: bool = False) -> None:
        self.size += len(data)
        if self.size > MAX_BYTES:
            raise self._refuse(f"larger than {MAX_BYTES} bytes")
        try:
            self.parser.Parse(data, final)
        except expat.ExpatError as exc:
            raise PropertyError(f"{self.where}: not well-formed XML: {exc}") from None


def _parse_xml(chunks: Iterable[bytes], where: str) -> _El:
    reader = _Reader(where)
    for data in chunks:
        reader.feed(data)
    reader.feed(b"", True)
    assert reader.root is not None  # expat rejects a document without an element
    return reader.root


def _file_chunks(path: Path) -> Iterable[bytes]:
    """The file in chunks, read by :func:`~spatial_graph.files.read_bounded`: a regular
    file only (a device or FIFO is refused before a byte is read), within
    :data:`MAX_BYTES` counted while reading."""
    data = _read_limited(path)
    for start in range(0, len(data), _CHUNK):
        yield data[start : start + _CHUNK]


def _read_limited(path: Path) -> bytes:
    """The bytes of a property file; :class:`PropertyError` when it is not a regular file
    or is larger than :data:`MAX_BYTES` (counted while reading)."""
    try:
        return read_bounded(path, MAX_BYTES, "property file")
    except InputRefused as exc:
        if exc.reason == "too-large":
            raise PropertyError(f"{path}: refused: larger than {MAX_BYTES} bytes") from None
        raise PropertyError(exc.message) from None


# ----------------------------------------------------------------------------- formulas


_PATH_OPS = ("next", "finally", "globally", "until")
_LTL_EXAMINATIONS = ("-LTLCardinality-", "-LTLFireability-")


class _Located(PropertyError):
    """A :class:`PropertyError` that already names the property and the element path."""


class _Mapper:
    """Maps one property's ``<formula>`` content to the AST; errors name the element
    path. ``ltl``: read every ``all-paths`` as an LTL property ``A φ``."""

    def __init__(self, pid: str, ltl: bool) -> None:
        self.pid = pid
        self.ltl = ltl

    def error(self, path: tuple[str, ...], message: str) -> PropertyError:
        return _Located(f"property {self.pid!r}: {'/'.join(path)}: {message}")

    def build(self, path: tuple[str, ...], ctor: Callable[..., Formula], *args: object) -> Formula:
        """``ctor(*args)``, with the AST's own refusal located at ``path``."""
        try:
            return ctor(*args)
        except _Located:
            raise
        except PropertyError as exc:
            raise self.error(path, f"not supported: {exc.message}") from None

    def only(self, el: _El, path: tuple[str, ...], n: int = 1) -> list[_El]:
        if len(el.children) != n:
            raise self.error(path, f"<{el.tag}> needs {n} child element(s), has {len(el.children)}")
        return el.children

    def names(self, el: _El, path: tuple[str, ...], child: str) -> tuple[str, ...]:
        out = []
        if not el.children:
            raise self.error(path, f"<{el.tag}> names no <{child}>")
        for c in el.children:
            if c.tag != child:
                raise self.error((*path, c.tag), f"<{el.tag}> holds <{child}> elements only")
            if c.children or not c.text:
                raise self.error((*path, c.tag), f"<{child}> holds a name (its PNML id) only")
            out.append(c.text)
        return tuple(out)

    # state formulas -----------------------------------------------------------------

    def state(self, el: _El, path: tuple[str, ...]) -> Formula:
        path = (*path, el.tag)
        tag = el.tag
        if tag in ("all-paths", "exists-path"):
            (body,) = self.only(el, path)
            return self.quantified(tag == "all-paths", body, path)
        if tag == "negation":
            (arg,) = self.only(el, path)
            return self.build(path, Not, self.state(arg, path))
        if tag in ("conjunction", "disjunction"):
            return self.connective(tag, [self.state(c, path) for c in el.children], path)
        if tag == "integer-le":
            a, b = self.only(el, path, 2)
            return self.compare(self.integer(a, path), self.integer(b, path), path)
        if tag == "is-fireable":
            names = tuple(dict.fromkeys(self.names(el, path, "transition")))  # any of them
            return self.build(path, Fireable, names)
        if tag in ("deadlock", "true", "false"):
            self.only(el, path, 0)
            return {"deadlock": Deadlock, "true": TrueF, "false": FalseF}[tag]()
        if tag in _PATH_OPS:
            raise self.error(path, f"path operator <{tag}> outside all-paths/exists-path")
        if tag == "place-bound":
            raise self.error(path, "<place-bound> is a whole formula (UpperBounds), not an operand")
        raise self.error(path, f"unknown element <{tag}>")

    def connective(self, tag: str, args: list[Formula], path: tuple[str, ...]) -> Formula:
        if not args:
            raise self.error(path, f"<{tag}> without operands")
        if len(args) == 1:
            return args[0]
        return self.build(path, And if tag == "conjunction" else Or, tuple(args))

    def integer(self, el: _El, path: tuple[str, ...]) -> int | tuple[str, ...]:
        path = (*path, el.tag)
        if el.tag == "integer-constant":
            self.only(el, path, 0)
            text = el.text
            digits = text[1:] if text[:1] in ("+", "-") else text
            if not (digits.isascii() and digits.isdigit()) or len(digits) > _MAX_DIGITS:
                raise self.error(path, f"not an integer of at most {_MAX_DIGITS} digits: {text!r}")
            return int(text)
        if el.tag == "tokens-count":
            return self.names(el, path, "place")
        raise self.error(path, f"<{el.tag}> is not an integer expression")

    def compare(
        self, a: int | tuple[str, ...], b: int | tuple[str, ...], path: tuple[str, ...]
    ) -> Formula:
        if isinstance(a, int) and isinstance(b, int):
            return TrueF() if a <= b else FalseF()
        if isinstance(a, tuple) and isinstance(b, int):
            # a count is never negative: sum <= -1 holds nowhere
            return FalseF() if b < 0 else self.build(path, Tokens, a, "<=", b)
        if isinstance(a, int) and isinstance(b, tuple):
            return TrueF() if a <= 0 else self.build(path, Tokens, b, ">=", a)
        raise self.error(
            path,
            "not supported: two token counts compared (tokens-count <= tokens-count) are no "
            "atom of the formula language (Tokens compares a count with a constant)",
        )

    def quantified(self, universal: bool, body: _El, path: tuple[str, ...]) -> Formula:
        if self.ltl and universal:
            return self.build(path, AllPaths, self.path(body, path))
        ctl = self.ctl(universal, body, path)
        if ctl is not None:
            return ctl
        if not universal:
            raise self.error(
                path,
                "not supported: exists-path over a path formula with nested path operators "
                "(E φ of CTL*/LTL; only A φ is an LTL property here)",
            )
        return self.build(path, AllPaths, self.path(body, path))

    def ctl(self, universal: bool, body: _El, path: tuple[str, ...]) -> Formula | None:
        """The CTL formula of a quantifier over one temporal operator whose operands are
        state formulas, or ``None`` when ``body`` is another path formula."""
        sub = (*path, body.tag)
        if body.tag in ("next", "finally", "globally"):
            (arg,) = self.only(body, sub)
            if self.free_path_operator(arg):
                return None
            ops = {"next": (AX, EX), "finally": (AF, EF), "globally": (AG, EG)}[body.tag]
            return self.build(sub, ops[0 if universal else 1], self.state(arg, sub))
        if body.tag == "until":
            before, reach = self.until_operands(body, sub)
            if self.free_path_operator(before) or self.free_path_operator(reach):
                return None
            left = self.state(before, (*sub, "before"))
            right = self.state(reach, (*sub, "reach"))
            return self.build(sub, AU if universal else EU, left, right)
        if self.free_path_operator(body):
            return None
        return self.state(body, path)  # A s = E s = s for a state formula s

    def free_path_operator(self, el: _El) -> bool:
        """Whether ``el`` holds a path operator outside any quantifier."""
        if el.tag in _PATH_OPS:
            return True
        if el.tag in ("all-paths", "exists-path"):
            return False
        return any(self.free_path_operator(c) for c in el.children)

    def until_operands(self, el: _El, path: tuple[str, ...]) -> tuple[_El, _El]:
        if [c.tag for c in el.children] != ["before", "reach"]:
            raise self.error(path, "<until> needs <before> then <reach>")
        before, reach = el.children
        b = self.only(before, (*path, "before"))[0]
        r = self.only(reach, (*path, "reach"))[0]
        return b, r

    # path formulas (LTL) ------------------------------------------------------------

    def path(self, el: _El, path: tuple[str, ...]) -> Formula:
        sub = (*path, el.tag)
        tag = el.tag
        if not self.free_path_operator(el):
            return self.state(el, path)
        if tag in ("next", "finally", "globally"):
            (arg,) = self.only(el, sub)
            ctor = {"next": Next, "finally": Finally, "globally": Globally}[tag]
            return self.build(sub, ctor, self.path(arg, sub))
        if tag == "until":
            before, reach = self.until_operands(el, sub)
            left = self.path(before, (*sub, "before"))
            return self.build(sub, Until, left, self.path(reach, (*sub, "reach")))
        if tag == "negation":
            (arg,) = self.only(el, sub)
            return self.build(sub, Not, self.path(arg, sub))
        if tag in ("conjunction", "disjunction"):
            return self.connective(tag, [self.path(c, sub) for c in el.children], sub)
        raise self.error(sub, f"<{tag}> cannot hold path operators")

    # a whole formula --------------------------------------------------------------------

    def formula(self, el: _El, path: tuple[str, ...]) -> Formula:
        (body,) = self.only(el, path)
        if body.tag == "place-bound":
            sub = (*path, body.tag)
            return self.build(sub, PlaceBound, self.names(body, sub, "place"))
        return self.state(body, path)


def _is_ltl(pid: str, ltl: bool | None) -> bool:
    if ltl is not None:
        return ltl
    return any(e in f"-{pid}-" for e in _LTL_EXAMINATIONS)


def _property(el: _El, k: int, ltl: bool | None) -> MccProperty:
    where = f"property-set/property[{k}]"
    parts: dict[str, _El] = {}
    for c in el.children:
        if c.tag in parts:
            raise PropertyError(f"{where}: line {c.line}: a second <{c.tag}>")
        parts[c.tag] = c
    if "id" not in parts or not parts["id"].text:
        raise PropertyError(f"{where}: line {el.line}: <property> without an <id>")
    pid = parts["id"].text
    if any(ch.isspace() for ch in pid):
        raise PropertyError(f"{where}: property id {pid!r} holds white space")
    m = _Mapper(pid, _is_ltl(pid, ltl))
    extra = sorted(set(parts) - {"id", "description", "formula", "expected"})
    if extra:
        raise m.error(("property",), f"unknown element <{extra[0]}>")
    if "formula" not in parts:
        raise m.error(("property",), "no <formula>")
    desc = parts["description"].text if "description" in parts else ""
    return MccProperty(pid, desc, m.formula(parts["formula"], ("formula",)))


def _properties(
    root: _El, where: str, ltl: bool | None
) -> tuple[list[MccProperty], list[tuple[str, str]]]:
    entries = _entries(root, where, ltl)
    props = [e for e in entries if isinstance(e, MccProperty)]
    return props, [e for e in entries if not isinstance(e, MccProperty)]


def _entries(root: _El, where: str, ltl: bool | None) -> list[MccProperty | tuple[str, str]]:
    """Every property of the set in file order: read, or ``(id, reason)``."""
    if root.tag != "property-set":
        raise PropertyError(f"{where}: the root element is <{root.tag}>, not <property-set>")
    entries: list[MccProperty | tuple[str, str]] = []
    seen: set[str] = set()
    for k, el in enumerate(root.children, 1):
        if el.tag != "property":
            raise PropertyError(f"{where}: line {el.line}: <{el.tag}> in <property-set>")
        ids = [c.text for c in el.children if c.tag == "id"]
        pid = ids[0] if ids else ""
        if pid and pid in seen:
            raise PropertyError(f"{where}: property id {pid!r} given twice")
        seen.add(pid)
        try:
            entries.append(_property(el, k, ltl))
        except _Located as exc:
            entries.append((pid, str(exc)))
    return entries


def parse_mcc_properties(
    document: str | bytes, *, where: str = "<string>", ltl: bool | None = None
) -> tuple[list[MccProperty], list[tuple[str, str]]]:
    """The properties of a Contest property document, and ``(id, reason)`` of each
    property that could not be read (an unsupported construct, a malformed formula).
    A document that is not a property set, or is refused, raises
    :class:`~petrinet_bim.properties.syntax.PropertyError`; so does a property without
    an id or an id given twice.

    ``ltl`` says how an ``all-paths`` reads: ``None`` (the default) reads every one
    as LTL ``A φ`` in a property whose id names an LTL examination
    (``...-LTLCardinality-...``, ``...-LTLFireability-...``), and elsewhere as CTL when
    it quantifies one temporal operator over state formulas, as LTL when path operators
    nest without quantifiers; ``True`` and ``False`` force the LTL and the mixed
    reading. (With a dead marking read as its own successor, as both our checkers do, the
    two readings agree on ``AX f`` and ``A X f``; the LTL reading keeps the formula's
    category as the file states it.)
    """
    data = document.encode() if isinstance(document, str) else document
    chunks = (data[i : i + _CHUNK] for i in range(0, len(data), _CHUNK))
    return _properties(_parse_xml(chunks, where), where, ltl)


def read_mcc_properties(
    path: str | os.PathLike[str], *, ltl: bool | None = None
) -> tuple[list[MccProperty], list[tuple[str, str]]]:
    """:func:`parse_mcc_properties` of the file at ``path``, read in chunks and refused
    as soon as it passes :data:`MAX_BYTES`.

    ``ltl`` says how an ``all-paths`` reads: ``None`` (the default) reads every one
    as LTL ``A φ`` in a property whose id names an LTL examination
    (``...-LTLCardinality-...``, ``...-LTLFireability-...``), and elsewhere as CTL when
    it quantifies one temporal operator over state formulas, as LTL when path operators
    nest without quantifiers; ``True`` and ``False`` force the LTL and the mixed
    reading. (With a dead marking read as its own successor, as both our checkers do, the
    two readings agree on ``AX f`` and ``A X f``; the LTL reading keeps the formula's
    category as the file states it.)
    """
    return _properties(_read_root(path), str(path), ltl)


def read_mcc_entries(
    path: str | os.PathLike[str], *, ltl: bool | None = None
) -> list[MccProperty | tuple[str, str]]:
    """The file's properties in file order, as :func:`read_mcc_properties` reads them:
    each an :class:`MccProperty`, or ``(id, reason)`` where it could not be read."""
    return _entries(_read_root(path), str(path), ltl)


def _read_root(path: str | os.PathLike[str]) -> _El:
    p = Path(path)
    try:
        return _parse_xml(_file_chunks(p), str(p))
    except OSError as exc:
        raise PropertyError(f"{p}: cannot read: {exc.strerror or exc}") from None


# ----------------------------------------------------------------------------- text files


def read_text_properties(
    path: str | os.PathLike[str], *, net: PetriNet | None = None
) -> list[MccProperty]:
    """The formulas of a text file, one a line in our text syntax
    (:func:`petrinet_bim.properties.parse.parse_formula`, with ``net`` checking the
    names), optionally named ``NAME: formula`` (otherwise ``line<N>``); blank lines and
    ``#`` comments (whole lines or line ends, outside double quotes) are skipped. The
    ``description`` is the formula's text. An error names the file and line."""
    from petrinet_bim.properties.parse import parse_formula

    p = Path(path)
    try:
        text = _read_limited(p).decode("utf-8")
    except OSError as exc:
        raise PropertyError(f"{p}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise PropertyError(f"{p}: not UTF-8 text: {exc.reason}") from None
    out: list[MccProperty] = []
    seen: set[str] = set()
    for n, raw in enumerate(text.splitlines(), 1):
        line = _uncomment(raw).strip()
        if not line:
            continue
        name, formula = f"line{n}", line
        head, sep, rest = line.partition(":")
        if sep and _is_name(head.strip()):
            name, formula = head.strip(), rest.strip()
        if name in seen:
            raise PropertyError(f"{p}:{n}: property name {name!r} given twice")
        seen.add(name)
        try:
            f = parse_formula(formula, net=net)
        except PropertyError as exc:
            raise PropertyError(f"{p}:{n}: {exc.message}") from None
        out.append(MccProperty(name, formula, f))
    return out


def _uncomment(line: str) -> str:
    """``line`` up to a ``#`` outside double quotes (``\\"`` escapes a quote)."""
    quoted = escaped = False
    for i, c in enumerate(line):
        if escaped:
            escaped = False
        elif c == "\\" and quoted:
            escaped = True
        elif c == '"':
            quoted = not quoted
        elif c == "#" and not quoted:
            return line[:i]
    return line


def _is_name(s: str) -> bool:
    return bool(s) and all(c.isalnum() or c in "_-." for c in s)


# ----------------------------------------------------------------------------- answers

#: What :func:`mcc_lines` accepts per property: a result of the checkers (``holds``;
#: ``value`` for a bound), a bare verdict or bound, or ``None`` (not decided).
Answer = object


def _verdict(prop: MccProperty | str, result: Answer) -> tuple[str, str | None]:
    """The answer word of one result and the extra technique it was found with."""
    bound = isinstance(prop, MccProperty) and isinstance(prop.formula, PlaceBound)
    method = getattr(result, "method", None)
    extra = "STUBBORN_SETS" if method == "reduced" else None
    if result is None:
        return "CANNOT_COMPUTE", None
    if isinstance(result, bool):
        return ("TRUE" if result else "FALSE"), None
    if isinstance(result, int):
        return str(result), None
    holds = getattr(result, "holds", None)
    value = getattr(result, "value", None)
    if bound or (holds is None and isinstance(value, int) and not isinstance(value, bool)):
        if isinstance(value, int) and not isinstance(value, bool):
            return str(value), extra
        return "CANNOT_COMPUTE", None
    if holds is True:
        return "TRUE", extra
    if holds is False:
        return "FALSE", extra
    return "CANNOT_COMPUTE", None


def mcc_lines(
    results: Mapping[str, Answer] | Iterable[tuple[MccProperty | str, Answer]],
    techniques: str | Sequence[str] = "EXPLICIT",
) -> list[str]:
    """The Contest's answer lines, one per property, in the order given.

    ``results`` maps property ids (or :class:`MccProperty` values) to results: a
    ``PropertyResult`` (``holds`` ``True``/``False`` gives ``TRUE``/``FALSE``; for a
    ``PlaceBound`` property, or a result with no verdict but an integer ``value``, the
    bound), a bare ``bool`` or ``int``, or ``None``. A property not decided (``holds`` and
    ``value`` ``None``) gives ``CANNOT_COMPUTE``. ``techniques`` are the Contest's
    technique keywords (a string or a sequence); a result of method ``"reduced"`` adds
    ``STUBBORN_SETS``.
    """
    base = [techniques] if isinstance(techniques, str) else list(techniques)
    base = [w for t in base for w in t.split()]
    if not base:
        raise PropertyError("the Contest's answer lines need at least one technique")
    pairs = results.items() if isinstance(results, Mapping) else results
    lines = []
    for prop, result in pairs:
        pid = prop.id if isinstance(prop, MccProperty) else prop
        if not pid or any(ch.isspace() for ch in pid):
            raise PropertyError(f"property id {pid!r} is empty or holds white space")
        word, extra = _verdict(prop, result)
        tech = base + ([extra] if extra and extra not in base else [])
        lines.append(f"FORMULA {pid} {word} TECHNIQUES {' '.join(tech)}")
    return lines
