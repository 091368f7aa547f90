"""Read a property from text: CTL, LTL (``A φ``) and place bounds, with the task vocabulary.

Grammar
-------
State atoms:

* a place name, true when it holds a token: an identifier ``[A-Za-z_][A-Za-z0-9_.-]*``
  (a ``-`` followed by ``>`` ends it, so ``a->b`` is an implication) or a double-quoted
  string with ``\\"`` and ``\\\\`` escapes (for other names and for keywords);
* ``tokens(P + Q ...) OP N``, OP one of ``<  <=  =  !=  >=  >``: the places' token sum
  compared to the count N;
* ``fireable(T, U ...)``: at least one of the transitions is enabled; ``deadlock``: none is;
  ``true``, ``false``;
* the task vocabulary ``ready(HAND, N)``, ``active(HAND, N)``, ``paused(HAND, N)``,
  ``completed(HAND, N)``, ``leader(HAND, N)``: HAND ``left`` or ``right``, N a 1-based
  segment number or a segment name in double quotes. They name a place of a task net
  (segment k: ``s{k-1}.L1`` ready, ``L2`` active, ``L3`` paused; completed is the next
  segment's ready place, or ``s{k-1}.L4`` for the last segment; leader ``s{k-1}.lead_L`` in
  a leader-switch ``sym`` segment; ``R`` for the right hand), so they need ``net`` (and
  ``segments``, the task's segment names, for a name).

Operators, loosest first (all binary ones are infix):

=============  ===========================================  =================
level          operators                                    grouping
=============  ===========================================  =================
1              ``<->``                                      left: ``(a <-> b) <-> c``
2              ``->``                                       right: ``a -> (b -> c)``
3              ``|``                                        n-ary: ``Or((a, b, c))``
4              ``&``                                        n-ary: ``And((a, b, c))``
5              ``U`` (LTL only)                             right: ``a U (b U c)``
6              ``!``, ``EX AX EF AF EG AG``, ``X F G``       prefix
=============  ===========================================  =================

So ``!a & b`` is ``(!a) & b``, ``AG a -> b`` is ``(AG a) -> b`` (write ``AG (a -> b)``),
``a U b & c`` is ``(a U b) & c`` and ``F a U b`` is ``(F a) U b``. A parenthesised
conjunction stays one argument: ``(a & b) & c`` is ``And((And((a, b)), c))``.

Properties: a CTL state formula (CTL operators and ``E[f U g]``, ``A[f U g]``); an LTL
property ``A φ``, where φ uses ``X``, ``F``, ``G``, ``U`` and no CTL operator; a bound
``bound(P + Q ...)``. ``A φ`` and ``bound(...)`` are whole properties (nothing around
them). ``A`` followed by ``[`` is CTL's ``A[f U g]``; followed by anything else it
quantifies an LTL path formula, so ``A G a`` is LTL and ``AG a`` is CTL (one word).

Errors raise :class:`FormulaSyntaxError` (a :class:`PropertyError`) with the 1-based
``column`` and a message that shows the text with a caret under that column; with ``net``,
an unknown place or transition raises :class:`PropertyError` naming up to 3 close matches.

Examples
--------
>>> parse_formula("AG (s0.L3 -> EF fireable(s0.resume_L))")
AG(arg=Implies(left=Marked(place='s0.L3'), right=EF(arg=Fireable(transitions=('s0.resume_L',)))))
>>> str(parse_formula("A G (a -> F b)"))
'A G (a -> F b)'
>>> parse_formula("tokens(a + b) <= 1 & !deadlock") == And(
...     (Tokens(("a", "b"), "<=", 1), Not(Deadlock())))
True
>>> try:
...     parse_formula("AG (a &")
... except FormulaSyntaxError as exc:
...     print(exc.column)
...     print(exc)
8
expected a formula, found the end of the text at column 8
  AG (a &
         ^
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from petrinet_bim.net import PetriNet, Role
from petrinet_bim.properties.syntax import (
    AF,
    AG,
    AU,
    AX,
    COMPARISONS,
    EF,
    EG,
    EU,
    EX,
    IDENTIFIER,
    KEYWORDS,
    AllPaths,
    And,
    Deadlock,
    FalseF,
    Finally,
    Fireable,
    Formula,
    Globally,
    Iff,
    Implies,
    Marked,
    Next,
    Not,
    Or,
    PlaceBound,
    PropertyError,
    Tokens,
    TrueF,
    Until,
)
from petrinet_bim.templates import lead_place, place_name
from spatial_graph.errors import caret_line
from spatial_graph.vocabulary import Hand

__all__ = ["FormulaSyntaxError", "MAX_NESTING", "parse_formula", "VOCABULARY"]

#: The deepest nesting of parentheses and prefix operators the parser reads (deeper text
#: is refused with a FormulaSyntaxError rather than a RecursionError).
MAX_NESTING = 64

#: The task words: ``word(HAND, N)`` names a place of the task net.
VOCABULARY: tuple[str, ...] = ("ready", "active", "paused", "completed", "leader")

_CTL_UNARY: dict[str, Callable[[Formula], Formula]] = {
    "EX": EX,
    "AX": AX,
    "EF": EF,
    "AF": AF,
    "EG": EG,
    "AG": AG,
}
_LTL_UNARY: dict[str, Callable[[Formula], Formula]] = {"X": Next, "F": Finally, "G": Globally}
_PREFIX = frozenset(_CTL_UNARY) | frozenset(_LTL_UNARY) | {"E", "A"}  # nest when read


class FormulaSyntaxError(PropertyError):
    """Text that is not a property; ``column`` (1-based) is where reading stopped, ``reason``
    says why, and the message shows the text with a caret under the column."""

    def __init__(self, reason: str, text: str, column: int) -> None:
        self.reason = reason
        self.text = text
        self.column = column
        super().__init__(f"{reason} at column {column}\n{caret_line(text, column)}")


@dataclass(frozen=True)
class _Token:
    kind: str  # "name", "string", "kw", "num", "op", "end"
    value: str
    column: int

    def describe(self) -> str:
        if self.kind == "end":
            return "the end of the text"
        if self.kind == "string":
            return f"the string {self.value!r}"
        return f"{self.value!r}"


_OPS = ("<->", "->", "<=", ">=", "!=", "<", ">", "=", "!", "&", "|", "(", ")", "[", "]")
_OPS += (",", "+")
_NUMBER = re.compile(r"[0-9]+")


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
                    raise FormulaSyntaxError("unterminated quoted name", text, i + 1)
                if text[j] == '"':
                    break
                if text[j] == "\\":
                    if j + 1 < len(text) and text[j + 1] in '"\\':
                        chars.append(text[j + 1])
                        j += 2
                        continue
                    raise FormulaSyntaxError(
                        'a quoted name allows only the escapes \\" and \\\\', text, j + 1
                    )
                chars.append(text[j])
                j += 1
            out.append(_Token("string", "".join(chars), i + 1))
            i = j + 1
            continue
        m = IDENTIFIER.match(text, i) or _NUMBER.match(text, i)
        if m:
            word = m.group()
            kind = "num" if word[0].isdigit() else "kw" if word in KEYWORDS else "name"
            out.append(_Token(kind, word, i + 1))
            i = m.end()
            continue
        op = next((o for o in _OPS if text.startswith(o, i)), None)
        if op is None:
            raise FormulaSyntaxError(f"unexpected character {c!r}", text, i + 1)
        out.append(_Token("op", op, i + 1))
        i += len(op)
    out.append(_Token("end", "", len(text) + 1))
    return out


class _Parser:
    """Recursive descent over the tokens; ``mode`` is ``"state"`` or ``"path"`` (in A φ)."""

    def __init__(self, text: str, net: PetriNet | None, segments: Sequence[str] | None) -> None:
        self.text = text
        self.toks = _tokens(text)
        self.i = 0
        self.depth = 0
        self.net = net
        self.segments = None if segments is None else list(segments)
        #: (name, "place" | "transition", column) of every name written in the text
        self.names: list[tuple[str, str, int]] = []

    # --- tokens ---

    @property
    def tok(self) -> _Token:
        return self.toks[self.i]

    def peek(self, ahead: int = 1) -> _Token:
        return self.toks[min(self.i + ahead, len(self.toks) - 1)]

    def at(self, value: str, kind: str | None = None) -> bool:
        t = self.tok
        return t.value == value and t.kind in ((kind,) if kind else ("op", "kw"))

    def bracket_follows(self) -> bool:
        """Whether the next token is ``[`` (``A[f U g]`` rather than ``A φ``)."""
        nxt = self.peek()
        return nxt.kind == "op" and nxt.value == "["

    def advance(self) -> _Token:
        t = self.tok
        self.i += 1
        return t

    def fail(self, reason: str, token: _Token | None = None) -> FormulaSyntaxError:
        return FormulaSyntaxError(reason, self.text, (token or self.tok).column)

    def expect(self, value: str, what: str | None = None) -> _Token:
        if not self.at(value):
            raise self.fail(f"expected {what or repr(value)}, found {self.tok.describe()}")
        return self.advance()

    def build(self, column: int, make: Callable[..., Formula], *args: object) -> Formula:
        """``make(*args)``, a constructor's PropertyError turned into one at ``column``."""
        try:
            return make(*args)
        except FormulaSyntaxError:
            raise
        except PropertyError as exc:
            raise FormulaSyntaxError(exc.message, self.text, column) from None

    # --- properties ---

    def property(self) -> Formula:
        start = self.tok
        if start.kind == "kw" and start.value == "A" and not self.bracket_follows():
            self.advance()
            path = self.expr("path")
            result = self.build(start.column, AllPaths, path)
        elif start.kind == "kw" and start.value == "bound":
            result = self.bound()
        else:
            result = self.expr("state")
        if self.tok.kind != "end":
            if isinstance(result, PlaceBound):
                raise self.fail("bound(...) is a whole property: nothing may follow it")
            raise self.fail(
                self.unexpected_message("path" if isinstance(result, AllPaths) else "state")
            )
        return result

    def unexpected_message(self, mode: str) -> str:
        t = self.tok
        if t.kind == "kw" and t.value == "U" and mode == "state":
            return "U is an LTL operator outside E[f U g] and A[f U g]: write the property as A φ"
        if t.kind in ("name", "string", "kw", "num") or t.value in ("(", "!"):
            return f"expected an operator or the end, found {t.describe()}"
        return f"unexpected {t.describe()}"

    def bound(self) -> Formula:
        start = self.advance()
        self.expect("(")
        places = self.name_list("+", "place")
        self.expect(")", "')' or '+'")
        return self.build(start.column, PlaceBound, places)

    # --- levels ---

    def nested(self) -> None:
        """Count one more level of nesting; refuse text nested deeper than Python's stack."""
        self.depth += 1
        if self.depth > MAX_NESTING:
            raise self.fail(f"the formula nests more than {MAX_NESTING} levels deep")

    def expr(self, mode: str) -> Formula:
        left = self.implies(mode)
        while self.at("<->"):
            op = self.advance()
            left = self.build(op.column, Iff, left, self.implies(mode))
        return left

    def implies(self, mode: str) -> Formula:
        left = self.disjunction(mode)
        if self.at("->"):
            op = self.advance()
            return self.build(op.column, Implies, left, self.implies(mode))
        return left

    def disjunction(self, mode: str) -> Formula:
        start = self.tok.column
        args = [self.conjunction(mode)]
        while self.at("|"):
            self.advance()
            args.append(self.conjunction(mode))
        return args[0] if len(args) == 1 else self.build(start, Or, tuple(args))

    def conjunction(self, mode: str) -> Formula:
        start = self.tok.column
        args = [self.until(mode)]
        while self.at("&"):
            self.advance()
            args.append(self.until(mode))
        return args[0] if len(args) == 1 else self.build(start, And, tuple(args))

    def until(self, mode: str) -> Formula:
        left = self.unary(mode)
        if mode == "path" and self.at("U", "kw"):
            op = self.advance()
            return self.build(op.column, Until, left, self.until(mode))
        return left

    def unary(self, mode: str) -> Formula:
        t = self.tok
        if not (self.at("!") or self.at("(") or (t.kind == "kw" and t.value in _PREFIX)):
            return self.prefixed(mode)
        self.nested()
        try:
            return self.prefixed(mode)
        finally:
            self.depth -= 1

    def prefixed(self, mode: str) -> Formula:
        t = self.tok
        if self.at("!"):
            self.advance()
            return self.build(t.column, Not, self.unary(mode))
        if t.kind == "kw" and t.value in _CTL_UNARY:
            if mode == "path":
                raise self.fail(
                    f"the CTL operator {t.value} cannot stand inside A φ (an LTL path "
                    f"formula takes no path quantifier; {t.value[1]} alone is LTL's)"
                )
            self.advance()
            return self.build(t.column, _CTL_UNARY[t.value], self.unary(mode))
        if t.kind == "kw" and t.value in _LTL_UNARY:
            if mode == "state":
                raise self.fail(
                    f"{t.value} is an LTL operator: write the property as A φ "
                    f"(A {t.value} ...), or use the CTL operators E{t.value}/A{t.value}"
                )
            self.advance()
            return self.build(t.column, _LTL_UNARY[t.value], self.unary(mode))
        return self.primary(mode)

    def primary(self, mode: str) -> Formula:
        t = self.tok
        if self.at("("):
            self.advance()
            inner = self.expr(mode)
            self.expect(")", "')' or an operator")
            return inner
        if t.kind in ("name", "string"):
            self.advance()
            self.names.append((t.value, "place", t.column))
            return self.build(t.column, Marked, t.value)
        if t.kind == "kw":
            return self.keyword(mode)
        if t.kind == "end":
            raise self.fail("expected a formula, found the end of the text")
        raise self.fail(f"expected a formula, found {t.describe()}")

    def keyword(self, mode: str) -> Formula:
        t = self.tok
        word = t.value
        if word in ("E", "A"):
            if mode == "path" and self.bracket_follows():
                raise self.fail(f"{word}[f U g] is CTL and cannot stand inside A φ (write f U g)")
            if not self.bracket_follows():
                if word == "A":
                    raise self.fail(
                        "A φ (an LTL property) is a whole property: nothing may stand "
                        "around it (for CTL write A[f U g], AX, AF, AG)"
                    )
                raise self.fail("E is followed by [f U g] (or write EX, EF, EG)")
            self.advance()
            self.advance()
            left = self.expr("state")
            self.expect("U", "'U' of E[f U g]" if word == "E" else "'U' of A[f U g]")
            right = self.expr("state")
            self.expect("]", "']' or an operator")
            return self.build(t.column, EU if word == "E" else AU, left, right)
        if word in ("true", "false", "deadlock"):
            self.advance()
            return {"true": TrueF, "false": FalseF, "deadlock": Deadlock}[word]()
        if word == "tokens":
            self.advance()
            self.expect("(")
            places = self.name_list("+", "place")
            self.expect(")", "')' or '+'")
            op = self.tok
            if op.kind != "op" or op.value not in COMPARISONS:
                raise self.fail(f"expected a comparison {' '.join(COMPARISONS)} after tokens(...)")
            self.advance()
            num = self.tok
            if num.kind != "num":
                raise self.fail(f"expected a token count after {op.value}")
            self.advance()
            return self.build(t.column, Tokens, places, op.value, int(num.value))
        if word == "fireable":
            self.advance()
            self.expect("(")
            transitions = self.name_list(",", "transition")
            self.expect(")", "')' or ','")
            return self.build(t.column, Fireable, transitions)
        if word == "bound":
            raise self.fail("bound(...) is a whole property, not part of a formula")
        if word in VOCABULARY:
            return self.vocabulary()
        raise self.fail(f"expected a formula, found {t.describe()}")

    def name_list(self, sep: str, what: str) -> tuple[str, ...]:
        names = [self.name(what)]
        while self.at(sep):
            self.advance()
            names.append(self.name(what))
        return tuple(names)

    def name(self, what: str) -> str:
        t = self.tok
        if t.kind not in ("name", "string"):
            hint = " (a keyword as a name is written in double quotes)" if t.kind == "kw" else ""
            raise self.fail(f"expected a {what} name, found {t.describe()}{hint}")
        self.advance()
        self.names.append((t.value, what, t.column))
        return t.value

    # --- task vocabulary ---

    def vocabulary(self) -> Formula:
        start = self.advance()
        word = start.value
        self.expect("(")
        hand_tok = self.tok
        if hand_tok.kind != "name" or hand_tok.value not in ("left", "right"):
            raise self.fail(f"expected the hand (left or right), found {hand_tok.describe()}")
        hand = Hand(hand_tok.value)
        self.advance()
        self.expect(",")
        seg_tok = self.tok
        if seg_tok.kind not in ("num", "string"):
            raise self.fail(
                f"expected a segment number (1, 2, ...) or a segment name in double quotes, "
                f"found {seg_tok.describe()}"
            )
        self.advance()
        self.expect(")")
        place = self.resolve(word, hand, seg_tok)
        return self.build(start.column, Marked, place)

    def resolve(self, word: str, hand: Hand, seg_tok: _Token) -> str:
        """The place of a task word in ``self.net`` (errors point at the segment token)."""
        segment = seg_tok.value if seg_tok.kind == "num" else repr(seg_tok.value)
        what = f"{word}({hand.value}, {segment})"
        if self.net is None:
            raise self.fail(f"{what} names a place of a task net: pass net=", seg_tok)
        count = 1 + max((p.segment for p in self.net.places if p.segment is not None), default=-1)
        if count == 0:
            raise self.fail(f"{what}: the net {self.net.name!r} has no task segments", seg_tok)
        if seg_tok.kind == "num":
            k = int(seg_tok.value)
            if not 1 <= k <= count:
                raise self.fail(f"{what}: the net has segments 1 to {count}", seg_tok)
        else:
            if self.segments is None:
                raise self.fail(f"{what}: a segment name needs segments= (the task's)", seg_tok)
            matches = [i for i, s in enumerate(self.segments) if s == seg_tok.value]
            if not matches:
                close = difflib.get_close_matches(seg_tok.value, self.segments, n=3)
                hint = f"; close matches: {', '.join(map(repr, close))}" if close else ""
                raise self.fail(f"{what}: no segment named {seg_tok.value!r}{hint}", seg_tok)
            if len(matches) > 1:
                raise self.fail(
                    f"{what}: segments {', '.join(str(m + 1) for m in matches)} share that "
                    "name: use the number",
                    seg_tok,
                )
            k = matches[0] + 1
            if k > count:
                raise self.fail(f"{what}: the net has segments 1 to {count}", seg_tok)
        category = next(
            (t.category.value for t in self.net.transitions if t.segment == k - 1 and t.category),
            None,
        )
        where = f"segment {k}" + (f" ({category})" if category else "")
        if word == "leader":
            name = lead_place(k - 1, hand)
            if name not in {p.name for p in self.net.places}:
                raise self.fail(f"{what}: {where} has no leader place", seg_tok)
            return name
        if word == "completed":
            name = (
                place_name(k, hand, Role.READY)
                if k < count
                else place_name(k - 1, hand, Role.COMPLETED)
            )
        else:
            name = place_name(k - 1, hand, Role(word))
        if name not in {p.name for p in self.net.places}:
            raise self.fail(f"{what}: the {hand.value} hand is never {word} in {where}", seg_tok)
        return name

    # --- names against the net ---

    def check_names(self) -> None:
        if self.net is None:
            return
        known = {
            "place": {p.name for p in self.net.places},
            "transition": {t.name for t in self.net.transitions},
        }
        for name, what, column in self.names:
            if name not in known[what]:
                close = difflib.get_close_matches(name, sorted(known[what]), n=3)
                hint = f"; close matches: {', '.join(map(repr, close))}" if close else ""
                raise PropertyError(
                    f"no {what} {name!r} in the net {self.net.name!r}{hint} (column {column})"
                    f"\n{caret_line(self.text, column)}"
                )


def parse_formula(
    text: str, *, net: PetriNet | None = None, segments: Sequence[str] | None = None
) -> Formula:
    """The property written in ``text`` (grammar and precedence in the module docstring).

    With ``net``, every place and transition name must be one of the net's (else a
    :class:`PropertyError` naming up to 3 close matches) and the task words (``ready(left,
    2)`` ...) resolve to its places; ``segments`` (the task's segment names, in order) lets
    a task word name its segment, ``paused(left, "roll dough")``. Raises
    :class:`FormulaSyntaxError` for text that is not a property.
    """
    if not isinstance(text, str):
        raise PropertyError(f"a property is text, not {type(text).__name__}")
    parser = _Parser(text, net, segments)
    result = parser.property()
    parser.check_names()
    return result
