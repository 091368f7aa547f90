"""Read an STL specification from text: the language of rtamt, over a run's signals.

Grammar
-------
Expressions (numbers at every sample):

* a signal: an identifier ``[A-Za-z_][A-Za-z0-9_]*`` that is not a word of the language,
  or a double-quoted name with ``\\"`` and ``\\\\`` escapes, for any column whose name is
  not an identifier (``"rolling-pin_f_int"``) or is a word;
* a number: ``2``, ``0.002``, ``.5``, ``1.``, ``1e-3``; a minus sign right before a number
  makes a negative constant (``-1.5``), before anything else a :class:`Neg`;
* ``abs(e)``, ``e + e``, ``e - e``, ``e * e``, ``(e)``.

Formulas:

* comparisons ``e < e``, ``e <= e``, ``e > e``, ``e >= e``, ``e == e`` and ``e !== e``
  (rtamt spells "not equal" ``!==``; ``!=`` is read too and written ``!==``);
* ``true``, ``false`` (also ``TRUE``, ``FALSE``);
* ``not f`` (or ``!f``), ``f and g`` (``&``), ``f or g`` (``|``), ``f implies g`` (``->``);
* ``always f``, ``eventually f``, ``f until g``, each with an optional interval right
  after the word: ``always[1.5:3.5] f``, ``always [0, 2] f``. Bounds are non-negative
  numbers of seconds with ``a <= b``; a bound may carry rtamt's unit ``s``, ``ms``, ``us``
  or ``ns`` (``[0:500ms]``; a start without a unit takes the end's, as in rtamt). Without
  an interval the operator looks at the whole rest of the run.

Operators, loosest first: the levels of rtamt's ANTLR grammar (``StlParser.g4``, the
precedence the installed rtamt 0.4.10 parser gives each alternative):

=====  ========================================  ===========================================
level  operators                                 grouping
=====  ========================================  ===========================================
1      ``implies``, ``->``                       left: ``a -> b -> c`` is ``(a -> b) -> c``
2      ``or``, ``|``                             n-ary: ``Or((a, b, c))``
3      ``and``, ``&``                            n-ary: ``And((a, b, c))``
4      ``until[a:b]``                            left: ``a until b until c`` is
                                                 ``(a until b) until c``
5      ``not``, ``!``, ``always``, ``eventually`` prefix; the operand takes comparisons and
                                                 arithmetic only
6      ``<  <=  >  >=  ==  !==``                 none: ``x < y < z`` is an error
7      ``+``, ``-``                              left: ``a - b + c`` is ``(a - b) + c``
8      ``*``                                     left
9      unary ``-``                               prefix: ``-x * y`` is ``(-x) * y``
=====  ========================================  ===========================================

So ``not x > 0 and y > 0`` is ``(not (x > 0)) and (y > 0)``; ``always x > 0 and y > 0`` is
``(always (x > 0)) and (y > 0)`` (write ``always (x > 0 and y > 0)`` for the other
reading); ``always x > 0 until y > 0`` is ``(always (x > 0)) until (y > 0)``;
``a or b and c`` is ``a or (b and c)``; ``a and b until c`` is ``a and (b until c)``;
``a or b implies c`` is ``(a or b) implies c``. A parenthesised conjunction stays one
argument: ``(a and b) and c`` is ``And((And((a, b)), c))``.

Two differences from rtamt: its grammar gives ``+`` and ``-`` two levels, so it reads
``a - b + c`` as ``a - (b + c)`` (here: the usual ``(a - b) + c``; the canonical text
writes ``(a - b) + c``, which both read alike); and rtamt has no unary minus of a
non-constant (``-x``). rtamt's other operators (``iff``, ``xor``, ``unless``, past-time
operators, ``next``, ``rise``, ``sqrt``, ``/`` ...) are refused with a message that names
them, and so is a bare expression where a formula belongs.

Errors raise :class:`SpecSyntaxError` (a :class:`SpecError`) with the 1-based ``column`` and
a message that shows the text with a caret under that column; given ``signals``, an
unknown signal name raises it at the name's column, naming up to 3 close matches.

Examples
--------
>>> parse_spec("always[1.5:3.5](e_rel < 0.002)")
Always(a=1.5, b=3.5, child=Compare(op='<', left=Signal(name='e_rel'), right=Const(value=0.002)))
>>> parse_spec("not x > 0 and y > 0").text
'not (x > 0) and y > 0'
>>> parse_spec("x - y + 1 > 0 -> abs(x) !== 2").text
'(x - y) + 1 > 0 implies abs(x) !== 2'
>>> parse_spec("always[0:500ms] x > 0") == parse_spec("always[0:0.5](x > 0)")
True
>>> try:
...     parse_spec("always[0:2](e_rell < 0.002)", signals=["e_rel", "push_L_N", "t"])
... except SpecSyntaxError as exc:
...     print(exc.column)
...     print(exc)
13
unknown signal 'e_rell'; close matches: 'e_rel' at column 13
  always[0:2](e_rell < 0.002)
              ^
"""

from __future__ import annotations

import difflib
import functools
import math
import re
from collections.abc import Collection
from dataclasses import dataclass

from sim.stl.syntax import (
    KEYWORDS,
    RESERVED,
    Abs,
    Always,
    And,
    BinOp,
    Compare,
    Const,
    Eventually,
    Expr,
    FalseF,
    Formula,
    Implies,
    Neg,
    Not,
    Or,
    Signal,
    SpecError,
    TrueF,
    Until,
    format_number,
)
from spatial_graph.errors import caret_line

__all__ = ["MAX_NESTING", "SpecSyntaxError", "parse_spec"]

#: The deepest nesting of parentheses and prefix operators the parser reads (deeper text
#: is refused with a SpecSyntaxError rather than a RecursionError).
MAX_NESTING = 64

#: Seconds per rtamt time unit.
_UNITS = {"s": 1.0, "ms": 1e3, "us": 1e6, "ns": 1e9}


class SpecSyntaxError(SpecError):
    """Text that is not a specification, or names an unknown signal: ``column`` (1-based)
    is where, ``reason`` says why, and the message shows the text with a caret under the
    column."""

    def __init__(self, reason: str, text: str, column: int) -> None:
        self.reason = reason
        self.text = text
        self.column = column
        super().__init__(f"{reason} at column {column}\n{caret_line(text, column)}")


@dataclass(frozen=True)
class _Token:
    kind: str  # "name", "qname", "kw", "num", "op", "end"
    value: str
    column: int

    def describe(self) -> str:
        if self.kind == "end":
            return "the end of the text"
        if self.kind == "qname":
            return f"the name {self.value!r}"
        return repr(self.value)


_OPS = ("!==", "!=", "==", "<=", ">=", "->", "<", ">", "!", "&", "|", "+", "-", "*")
_OPS += ("(", ")", "[", "]", ":", ",")
_NUMBER = re.compile(r"(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
#: characters of rtamt's language this one does not read, and why
_REFUSED_CHARS = {
    "/": "division is not supported (multiply by the inverse)",
    "=": "a single '=' is not an operator (equality is written ==)",
    ";": "one specification per text (no ';')",
}


def _tokens(text: str) -> list[_Token]:
    out: list[_Token] = []
    i = 0
    while i < len(text):
        c = text[i]
        if c.isspace():
            i += 1
            continue
        if c == '"':
            j, chars = i + 1, []
            while True:
                if j >= len(text):
                    raise SpecSyntaxError("unterminated quoted name", text, i + 1)
                if text[j] == "\\" and j + 1 < len(text) and text[j + 1] in '"\\':
                    chars.append(text[j + 1])
                    j += 2
                elif text[j] == '"':
                    break
                else:
                    chars.append(text[j])
                    j += 1
            if not chars:
                raise SpecSyntaxError("empty quoted name", text, i + 1)
            out.append(_Token("qname", "".join(chars), i + 1))
            i = j + 1
            continue
        m = _NUMBER.match(text, i)
        if m:
            out.append(_Token("num", m.group(), i + 1))
            i = m.end()
            continue
        m = _NAME.match(text, i)
        if m:
            word = m.group()
            kind = "kw" if word in KEYWORDS else "name"
            if word in RESERVED:
                raise SpecSyntaxError(
                    f"{word!r} (an rtamt operator) is not supported; a signal of that name "
                    f'is written in double quotes ("{word}")',
                    text,
                    i + 1,
                )
            out.append(_Token(kind, word, i + 1))
            i = m.end()
            continue
        for op in _OPS:
            if text.startswith(op, i):
                out.append(_Token("op", op, i + 1))
                i += len(op)
                break
        else:
            reason = _REFUSED_CHARS.get(c, f"unexpected character {c!r}")
            raise SpecSyntaxError(reason, text, i + 1)
    out.append(_Token("end", "", len(text) + 1))
    return out


# binding powers of the infix operators (a higher one binds tighter; see the table above)
_IMPLIES_BP, _OR_BP, _AND_BP, _UNTIL_BP, _PREFIX_BP, _CMP_BP, _ADD_BP, _MUL_BP, _NEG_BP = (
    10,
    20,
    30,
    40,
    50,
    60,
    70,
    80,
    90,
)
_INFIX: dict[tuple[str, str], int] = {
    ("kw", "implies"): _IMPLIES_BP,
    ("op", "->"): _IMPLIES_BP,
    ("kw", "or"): _OR_BP,
    ("op", "|"): _OR_BP,
    ("kw", "and"): _AND_BP,
    ("op", "&"): _AND_BP,
    ("kw", "until"): _UNTIL_BP,
    **{("op", c): _CMP_BP for c in ("<", "<=", ">", ">=", "==", "!==", "!=")},
    ("op", "+"): _ADD_BP,
    ("op", "-"): _ADD_BP,
    ("op", "*"): _MUL_BP,
}
#: rtamt's one-letter spellings: plain signal names here
_ONE_LETTER = {"G": "always", "F": "eventually", "U": "until", "W": "unless", "X": "next"}
_WORD = {"->": "implies", "|": "or", "&": "and", "!": "not", "!=": "!=="}


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.toks = _tokens(text)
        self.pos = 0
        self.depth = 0
        self.names: list[tuple[str, int]] = []  # (signal, column) in text order

    # --- tokens ---------------------------------------------------------------------

    def peek(self) -> _Token:
        return self.toks[self.pos]

    def next(self) -> _Token:
        tok = self.toks[self.pos]
        self.pos += 1
        return tok

    def fail(self, reason: str, tok: _Token | int) -> SpecSyntaxError:
        column = tok if isinstance(tok, int) else tok.column
        return SpecSyntaxError(reason, self.text, column)

    def expect(self, value: str, what: str) -> _Token:
        tok = self.next()
        if tok.kind != "op" or tok.value != value:
            raise self.fail(f"expected {value!r} {what}, found {tok.describe()}", tok)
        return tok

    # --- operand checks -------------------------------------------------------------

    def formula(self, node: Expr | Formula, column: int, owner: str) -> Formula:
        if isinstance(node, Expr):
            raise self.fail(
                f"{owner} takes a formula, but {node.text!r} is an arithmetic expression "
                f"(compare it, e.g. {node.text} > 0)",
                column,
            )
        return node

    def expr(self, node: Expr | Formula, column: int, owner: str) -> Expr:
        if isinstance(node, Formula):
            raise self.fail(
                f"{owner} takes arithmetic expressions, but {node.text!r} is a formula",
                column,
            )
        return node

    # --- grammar ----------------------------------------------------------------------

    def top(self) -> Formula:
        first = self.peek()
        if first.kind == "end":
            raise self.fail("empty specification", first)
        node, column = self.parse(0)
        tok = self.peek()
        if tok.kind != "end":
            prev = self.toks[self.pos - 1]
            if prev.kind == "name" and prev.value in _ONE_LETTER and tok.value in "([":
                raise self.fail(
                    f"rtamt's one-letter operator {prev.value!r} is not read here: write "
                    f"{_ONE_LETTER[prev.value]!r} (a signal named {prev.value!r} is "
                    "compared, not applied)",
                    prev,
                )
            raise self.fail(
                f"expected an operator or the end of the text, found {tok.describe()}", tok
            )
        return self.formula(node, column, "a specification")

    def parse(self, min_bp: int) -> tuple[Expr | Formula, int]:
        """The node starting here, with every infix operator binding tighter than
        ``min_bp``, and its column."""
        left, column = self.prefix()
        while True:
            tok = self.peek()
            bp = _INFIX.get((tok.kind, tok.value))
            if bp is None or bp <= min_bp:
                return left, column
            if bp in (_AND_BP, _OR_BP):
                left = self.chain(left, column, bp)
            elif bp == _IMPLIES_BP:
                self.next()
                right, rcol = self.parse(bp)
                left = Implies(
                    self.formula(left, column, "'implies'"),
                    self.formula(right, rcol, "'implies'"),
                )
            elif bp == _UNTIL_BP:
                self.next()
                a, b = self.interval()
                right, rcol = self.parse(bp)
                left = Until(
                    a,
                    b,
                    self.formula(left, column, "'until'"),
                    self.formula(right, rcol, "'until'"),
                )
            elif bp == _CMP_BP:
                self.next()
                op = _WORD.get(tok.value, tok.value)
                right, rcol = self.parse(bp)
                owner = f"the comparison '{op}'"
                left = Compare(op, self.expr(left, column, owner), self.expr(right, rcol, owner))
                nxt = self.peek()
                if _INFIX.get((nxt.kind, nxt.value)) == _CMP_BP:
                    raise self.fail(
                        f"comparisons do not chain: {left.text!r} is a formula, not a "
                        "number (write a < b and b < c)",
                        nxt,
                    )
            else:  # arithmetic
                self.next()
                right, rcol = self.parse(bp)
                owner = f"'{tok.value}'"
                left = BinOp(
                    tok.value, self.expr(left, column, owner), self.expr(right, rcol, owner)
                )

    def chain(self, left: Expr | Formula, column: int, bp: int) -> Formula:
        """``a and b and c`` (or ``or``) as one n-ary node."""
        word = "and" if bp == _AND_BP else "or"
        owner = f"'{word}'"
        children = [self.formula(left, column, owner)]
        while _INFIX.get((self.peek().kind, self.peek().value)) == bp:
            self.next()
            right, rcol = self.parse(bp)
            children.append(self.formula(right, rcol, owner))
        return And(tuple(children)) if bp == _AND_BP else Or(tuple(children))

    def prefix(self) -> tuple[Expr | Formula, int]:
        tok = self.next()
        self.depth += 1
        if self.depth > MAX_NESTING:
            raise self.fail(f"nested deeper than {MAX_NESTING} levels", tok)
        try:
            return self._prefix(tok), tok.column
        finally:
            self.depth -= 1

    def _prefix(self, tok: _Token) -> Expr | Formula:
        kind, value = tok.kind, tok.value
        if kind == "op" and value == "(":
            inner, _ = self.parse(0)
            self.expect(")", "to close the '(' of column " + str(tok.column))
            return inner
        if kind == "op" and value == "-":
            nxt = self.peek()
            if nxt.kind == "num":
                self.next()
                return Const(-self.number(nxt))
            operand, col = self.parse(_NEG_BP)
            return Neg(self.expr(operand, col, "unary minus"))
        if (kind == "kw" and value == "not") or (kind == "op" and value == "!"):
            operand, col = self.parse(_PREFIX_BP)
            return Not(self.formula(operand, col, "'not'"))
        if kind == "kw" and value in ("always", "eventually"):
            a, b = self.interval()
            operand, col = self.parse(_PREFIX_BP)
            child = self.formula(operand, col, f"{value!r} (a temporal operator)")
            return Always(a, b, child) if value == "always" else Eventually(a, b, child)
        if kind == "kw" and value == "abs":
            self.expect("(", "after 'abs'")
            inner, col = self.parse(0)
            self.expect(")", "to close abs(")
            return Abs(self.expr(inner, col, "abs"))
        if kind == "kw" and value in ("true", "TRUE"):
            return TrueF()
        if kind == "kw" and value in ("false", "FALSE"):
            return FalseF()
        if kind in ("name", "qname"):
            self.names.append((value, tok.column))
            return Signal(value)
        if kind == "num":
            return Const(self.number(tok))
        if kind == "kw" and value == "until":
            raise self.fail("'until' needs a formula on its left", tok)
        if kind == "kw" or (kind == "op" and value in _WORD):
            word = _WORD.get(value, value)
            raise self.fail(f"{word!r} needs a formula on its left", tok)
        raise self.fail(f"expected a formula or an expression, found {tok.describe()}", tok)

    def number(self, tok: _Token) -> float:
        value = float(tok.value)
        if not math.isfinite(value):
            raise self.fail(f"the number {tok.value} is too large", tok)
        return value

    def interval(self) -> tuple[float, float | None]:
        """An optional ``[a:b]`` (or ``[a, b]``) after a temporal word, in seconds."""
        if not (self.peek().kind == "op" and self.peek().value == "["):
            return 0.0, None
        open_tok = self.next()
        a, a_unit, a_tok = self.bound()
        sep = self.next()
        if sep.kind != "op" or sep.value not in (":", ","):
            raise self.fail(f"expected ':' between the bounds, found {sep.describe()}", sep)
        b, b_unit, _ = self.bound()
        self.expect("]", "to close the interval")
        if a_unit is None:
            a_unit = b_unit  # rtamt: a start without a unit takes the end's
        lo = a / _UNITS[a_unit or "s"]
        hi = b / _UNITS[b_unit or "s"]
        if lo > hi:
            raise self.fail(
                f"the interval [{format_number(lo)}:{format_number(hi)}] is empty (its "
                "start is after its end)",
                a_tok if a_tok is not None else open_tok,
            )
        return lo, hi

    def bound(self) -> tuple[float, str | None, _Token]:
        tok = self.next()
        if tok.kind == "op" and tok.value == "-":
            raise self.fail("a bound is a non-negative number of seconds", tok)
        if tok.kind != "num":
            raise self.fail(f"expected a bound (a number), found {tok.describe()}", tok)
        value = self.number(tok)
        unit = None
        nxt = self.peek()
        if nxt.kind == "name" and nxt.value in _UNITS:
            self.next()
            unit = nxt.value
        return value, unit, tok


@functools.lru_cache(maxsize=1024)
def _parse_text(text: str) -> tuple[Formula, tuple[tuple[str, int], ...]]:
    parser = _Parser(text)
    return parser.top(), tuple(parser.names)


def parse_spec(text: str, signals: Collection[str] | None = None) -> Formula:
    """The formula ``text`` writes (grammar in the module docstring).

    With ``signals`` (the trace's column names), every signal the text names must be
    among them: an unknown one raises :class:`SpecSyntaxError` at its column, naming up
    to 3 close matches. Parses are cached by text (the check against ``signals`` is
    repeated, and cheap).
    """
    if not isinstance(text, str):
        raise SpecError(f"a specification is text, not {type(text).__name__}")
    formula, names = _parse_text(text)
    if signals is not None:
        known = signals if isinstance(signals, set | frozenset) else frozenset(signals)
        for name, column in names:
            if name not in known:
                close = difflib.get_close_matches(name, sorted(known), n=3)
                hint = f"; close matches: {', '.join(map(repr, close))}" if close else ""
                raise SpecSyntaxError(f"unknown signal {name!r}{hint}", text, column)
    return formula
