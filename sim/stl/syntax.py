"""The abstract syntax of Signal Temporal Logic specifications, as frozen values.

A specification is a tree of frozen dataclasses (hashable, equal by value) of two sorts:

* **expressions** (:class:`Expr`) are numbers at every sample: :class:`Signal` (a column of
  the trace), :class:`Const`, :class:`Neg` (unary minus), :class:`Abs` and :class:`BinOp`
  (``+``, ``-``, ``*``);
* **formulas** (:class:`Formula`) hold or not at a sample, with a robustness degree: the
  atom :class:`Compare` (two expressions and one of :data:`COMPARISONS`), :class:`TrueF`,
  :class:`FalseF`, the connectives :class:`Not`, :class:`And`, :class:`Or` (n-ary, at
  least two children), :class:`Implies`, and the temporal operators :class:`Always`,
  :class:`Eventually` and :class:`Until` with bounds ``a <= b`` in seconds (``b`` is
  ``None`` for an unbounded operator, whose ``a`` is then 0).

The constructors check what they are given and raise :class:`SpecError` (code ``spec``; also
a ``ValueError``): a comparison compares expressions, a connective takes formulas, bounds
are finite, non-negative and ordered, constants are finite.

Every node has ``.text``, canonical text that :func:`sim.stl.parse.parse_spec` reads back to
an equal value (``str()`` is the same text), and ``.signals``, the frozenset of the signal
names it uses. The text is parenthesised where the grammar needs it and a little more
(``(a - b) + c``, ``(a implies b) implies c``, ``always (x > 0)``), so that it also reads
the same in rtamt, except for a unary minus of a non-constant (rtamt has only signed
literals) and quoted names. A name that is not an identifier, or is a word of the
language, is written in double quotes with ``\\"`` and ``\\\\`` escapes.

Examples
--------
>>> f = Always(1.5, 3.5, Compare("<", Signal("e_rel"), Const(0.002)))
>>> f.text
'always[1.5:3.5] (e_rel < 0.002)'
>>> g = Implies(Compare(">", Signal("mode_L"), Const(1.5)),
...             Eventually(0, 2, Compare("<", Signal("mode_L"), Const(1.5))))
>>> str(Always(0, None, g))
'always (mode_L > 1.5 implies eventually[0:2] (mode_L < 1.5))'
>>> sorted(And((f, Compare(">=", Signal("rolling-pin_f_int"), Const(-1)))).signals)
['e_rel', 'rolling-pin_f_int']
>>> Compare(">=", Signal("rolling-pin_f_int"), Const(-1)).text
'"rolling-pin_f_int" >= -1'
>>> try:
...     Always(3, 1, TrueF())
... except SpecError as exc:
...     print(exc.code.value, "|", exc)
spec | Always: the interval [3:1] is empty (its start is after its end)
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import cached_property
from typing import ClassVar

from spatial_graph.errors import BimanualError, ErrorCode

__all__ = [
    "ARITHMETIC",
    "COMPARISONS",
    "KEYWORDS",
    "RESERVED",
    "Abs",
    "Always",
    "And",
    "BinOp",
    "Compare",
    "Const",
    "Eventually",
    "Expr",
    "FalseF",
    "Formula",
    "Implies",
    "Neg",
    "Not",
    "Or",
    "Signal",
    "SpecError",
    "TrueF",
    "Until",
    "format_number",
    "horizon",
    "quote_name",
]


class SpecError(BimanualError, ValueError):
    """A specification that cannot be built, read or evaluated (bad operand, unknown or
    missing signal, bad trace); code ``spec``; also a ``ValueError``."""

    def __init__(self, message: str) -> None:
        BimanualError.__init__(self, ErrorCode.SPEC, message)


#: The comparisons, as the text writes them (rtamt's spelling: ``!==`` is "not equal";
#: the parser also reads ``!=``).
COMPARISONS: tuple[str, ...] = ("<", "<=", ">", ">=", "==", "!==")

#: The arithmetic operators of :class:`BinOp`.
ARITHMETIC: tuple[str, ...] = ("+", "-", "*")

#: Words of the language; a signal of that name is written in double quotes.
KEYWORDS: frozenset[str] = frozenset(
    {
        "not", "and", "or", "implies", "always", "eventually", "until", "true", "false",
        "TRUE", "FALSE", "abs",
    }
)  # fmt: skip

#: Words of rtamt's language that this one does not read: the parser refuses them with a
#: clear message, so they are quoted too when they name a signal.
RESERVED: frozenset[str] = frozenset(
    {
        "iff", "xor", "unless", "historically", "once", "since", "next", "prev", "s_next",
        "s_prev", "rise", "fall", "sqrt", "exp", "pow", "log", "ln",
    }
)  # fmt: skip

#: An unquoted signal name.
IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def quote_name(name: str) -> str:
    """``name`` as the parser reads it: bare when it is an identifier and not a word of
    the language, else in double quotes with ``"`` and ``\\`` escaped.

    >>> quote_name("e_rel"), quote_name("rolling-pin_f_int"), quote_name("until")
    ('e_rel', '"rolling-pin_f_int"', '"until"')
    """
    if IDENTIFIER.fullmatch(name) and name not in KEYWORDS and name not in RESERVED:
        return name
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def format_number(value: float) -> str:
    """The shortest text of ``value`` that reads back to it: an integer without ``.0``.

    >>> format_number(2.0), format_number(0.002), format_number(-1.5), format_number(1e-05)
    ('2', '0.002', '-1.5', '1e-05')
    """
    if value.is_integer() and abs(value) < 1e16:
        return str(int(value))
    return repr(float(value))


# Precedence levels of the text, loosest first (parse.py reads the same levels).
_IMPLIES, _OR, _AND, _UNTIL, _PREFIX, _CMP, _ADD, _MUL, _NEG, _ATOM = range(1, 11)


class _Node:
    """Base of every node: the precedence of its text, its text and its signals."""

    _prec: ClassVar[int] = _ATOM

    @cached_property
    def text(self) -> str:
        """Canonical text: :func:`sim.stl.parse.parse_spec` reads it back to an equal
        value."""
        return self._text()

    @cached_property
    def signals(self) -> frozenset[str]:
        """The names of the signals the node reads."""
        out: frozenset[str] = frozenset()
        for child in self._children():
            out |= child.signals
        return out

    def _text(self) -> str:  # pragma: no cover - every node class defines it
        raise SpecError(f"{type(self).__name__} is not a node of the syntax")

    def _children(self) -> tuple[_Node, ...]:
        return ()

    def __str__(self) -> str:
        return self.text


def _wrap(child: _Node, above: int) -> str:
    """``child``'s text, in parentheses unless it binds tighter than level ``above``."""
    return child.text if child._prec > above else f"({child.text})"


def _number(owner: str, what: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise SpecError(f"{owner}: {what} is a number, not {value!r}")
    out = float(value)
    if not math.isfinite(out):
        raise SpecError(f"{owner}: {what} is a finite number, not {value!r}")
    return out


def _expr(owner: str, value: object) -> Expr:
    if isinstance(value, Formula):
        raise SpecError(f"{owner} takes arithmetic expressions, not the formula {value.text!r}")
    if not isinstance(value, Expr):
        raise SpecError(f"{owner} takes arithmetic expressions, not {value!r}")
    return value


def _formula(owner: str, value: object) -> Formula:
    if isinstance(value, Expr):
        raise SpecError(
            f"{owner} takes formulas, not the arithmetic expression {value.text!r} "
            f"(compare it, e.g. {value.text} > 0)"
        )
    if not isinstance(value, Formula):
        raise SpecError(f"{owner} takes formulas, not {value!r}")
    return value


# --- expressions --------------------------------------------------------------------------


class Expr(_Node):
    """Base of the arithmetic expressions: a number at every sample."""


@dataclass(frozen=True)
class Signal(Expr):
    """The trace's column ``name``; written bare, or in double quotes when the name is not
    an identifier (``"rolling-pin_f_int"``)."""

    name: str

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise SpecError(f"Signal: a name is a non-empty string, not {self.name!r}")

    def _text(self) -> str:
        return quote_name(self.name)

    @cached_property
    def signals(self) -> frozenset[str]:
        return frozenset((self.name,))


@dataclass(frozen=True)
class Const(Expr):
    """A finite number (stored as a float)."""

    value: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "value", _number("Const", "the value", self.value))

    def _text(self) -> str:
        return format_number(self.value)


@dataclass(frozen=True)
class Neg(Expr):
    """Minus ``child``; written ``-x`` (``-(1)`` for a constant, since ``-1`` is the
    constant -1)."""

    _prec: ClassVar[int] = _NEG
    child: Expr

    def __post_init__(self) -> None:
        _expr("Neg", self.child)

    def _children(self) -> tuple[_Node, ...]:
        return (self.child,)

    def _text(self) -> str:
        if isinstance(self.child, Signal | Abs):
            return f"-{self.child.text}"
        return f"-({self.child.text})"


@dataclass(frozen=True)
class Abs(Expr):
    """The absolute value of ``child``; written ``abs(x - y)``."""

    child: Expr

    def __post_init__(self) -> None:
        _expr("Abs", self.child)

    def _children(self) -> tuple[_Node, ...]:
        return (self.child,)

    def _text(self) -> str:
        return f"abs({self.child.text})"


@dataclass(frozen=True)
class BinOp(Expr):
    """``left op right``, ``op`` one of ``+ - *`` (:data:`ARITHMETIC`)."""

    op: str
    left: Expr
    right: Expr

    def __post_init__(self) -> None:
        if self.op not in ARITHMETIC:
            raise SpecError(f"BinOp: the operator is one of {ARITHMETIC}, not {self.op!r}")
        _expr(f"'{self.op}'", self.left)
        _expr(f"'{self.op}'", self.right)

    @property
    def _prec(self) -> int:  # type: ignore[override]
        return _MUL if self.op == "*" else _ADD

    def _children(self) -> tuple[_Node, ...]:
        return (self.left, self.right)

    def _text(self) -> str:
        level = self._prec
        left = _wrap(self.left, level - 1)
        # rtamt reads ``a - b + c`` as ``a - (b + c)`` ('+' binds tighter than '-' in its
        # grammar): a '-' left of a '+' is written in parentheses, so the text means the
        # same in both.
        if self.op == "+" and isinstance(self.left, BinOp) and self.left.op == "-":
            left = f"({self.left.text})"
        return f"{left} {self.op} {_wrap(self.right, level)}"


# --- formulas ----------------------------------------------------------------------------


class Formula(_Node):
    """Base of the formulas: true or false at a sample, with a robustness degree."""


@dataclass(frozen=True)
class Compare(Formula):
    """``left op right``, ``op`` one of :data:`COMPARISONS`; robustness ``right - left``
    for ``<``/``<=``, ``left - right`` for ``>``/``>=``, ``-|left - right|`` for ``==``
    and ``|left - right|`` for ``!==``."""

    _prec: ClassVar[int] = _CMP
    op: str
    left: Expr
    right: Expr

    def __post_init__(self) -> None:
        if self.op not in COMPARISONS:
            raise SpecError(f"Compare: the comparison is one of {COMPARISONS}, not {self.op!r}")
        _expr(f"the comparison '{self.op}'", self.left)
        _expr(f"the comparison '{self.op}'", self.right)

    def _children(self) -> tuple[_Node, ...]:
        return (self.left, self.right)

    def _text(self) -> str:
        return f"{self.left.text} {self.op} {self.right.text}"


@dataclass(frozen=True)
class TrueF(Formula):
    """Always true (robustness +inf); written ``true``."""

    def _text(self) -> str:
        return "true"


@dataclass(frozen=True)
class FalseF(Formula):
    """Never true (robustness -inf); written ``false``."""

    def _text(self) -> str:
        return "false"


@dataclass(frozen=True)
class Not(Formula):
    """``not child`` (robustness: minus the child's)."""

    _prec: ClassVar[int] = _PREFIX
    child: Formula

    def __post_init__(self) -> None:
        _formula("not", self.child)

    def _children(self) -> tuple[_Node, ...]:
        return (self.child,)

    def _text(self) -> str:
        return f"not {_prefix_operand(self.child)}"


def _prefix_operand(child: Formula) -> str:
    """A prefix operator's operand: nested prefix operators and ``true``/``false`` bare,
    anything else (a comparison included) in parentheses."""
    if child._prec == _PREFIX or isinstance(child, TrueF | FalseF):
        return child.text
    return f"({child.text})"


def _children_tuple(owner: str, children: object) -> tuple[Formula, ...]:
    if isinstance(children, _Node) or not isinstance(children, tuple | list):
        raise SpecError(f"{owner}: the children are a tuple of formulas, not {children!r}")
    out = tuple(_formula(owner.lower(), c) for c in children)
    if len(out) < 2:
        raise SpecError(f"{owner}: needs at least two children, not {len(out)}")
    return out


@dataclass(frozen=True)
class And(Formula):
    """``a and b and ...`` (robustness: the minimum). The parser reads a chain
    ``a and b and c`` as one node with three children; a parenthesised conjunction stays
    one child."""

    _prec: ClassVar[int] = _AND
    children: tuple[Formula, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "children", _children_tuple("And", self.children))

    def _children(self) -> tuple[_Node, ...]:
        return self.children

    def _text(self) -> str:
        return " and ".join(_wrap(c, _AND) for c in self.children)


@dataclass(frozen=True)
class Or(Formula):
    """``a or b or ...`` (robustness: the maximum); chains as for :class:`And`."""

    _prec: ClassVar[int] = _OR
    children: tuple[Formula, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "children", _children_tuple("Or", self.children))

    def _children(self) -> tuple[_Node, ...]:
        return self.children

    def _text(self) -> str:
        return " or ".join(_wrap(c, _OR) for c in self.children)


@dataclass(frozen=True)
class Implies(Formula):
    """``left implies right``: ``(not left) or right``."""

    _prec: ClassVar[int] = _IMPLIES
    left: Formula
    right: Formula

    def __post_init__(self) -> None:
        _formula("implies", self.left)
        _formula("implies", self.right)

    def _children(self) -> tuple[_Node, ...]:
        return (self.left, self.right)

    def _text(self) -> str:
        return f"{_wrap(self.left, _IMPLIES)} implies {_wrap(self.right, _IMPLIES)}"


def _bounds(owner: str, a: object, b: object) -> tuple[float, float | None]:
    lo = _number(owner, "the start of the interval", a)
    if lo < 0:
        raise SpecError(f"{owner}: the start of the interval is >= 0, not {a!r}")
    if b is None:
        if lo != 0:
            raise SpecError(f"{owner}: an unbounded operator starts at 0 (b=None), not at {a!r}")
        return 0.0, None
    hi = _number(owner, "the end of the interval", b)
    if hi < lo:
        raise SpecError(
            f"{owner}: the interval [{format_number(lo)}:{format_number(hi)}] is empty "
            "(its start is after its end)"
        )
    return lo, hi


def _interval(a: float, b: float | None) -> str:
    return "" if b is None else f"[{format_number(a)}:{format_number(b)}]"


@dataclass(frozen=True)
class Always(Formula):
    """``always[a:b] child``: ``child`` holds at every sample whose time is in
    ``[t + a, t + b]`` (``b`` None: every sample from ``t`` on, written ``always``)."""

    _prec: ClassVar[int] = _PREFIX
    a: float
    b: float | None
    child: Formula

    def __post_init__(self) -> None:
        a, b = _bounds("Always", self.a, self.b)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        _formula("always", self.child)

    def _children(self) -> tuple[_Node, ...]:
        return (self.child,)

    def _text(self) -> str:
        return f"always{_interval(self.a, self.b)} {_prefix_operand(self.child)}"


@dataclass(frozen=True)
class Eventually(Formula):
    """``eventually[a:b] child``: ``child`` holds at some sample whose time is in
    ``[t + a, t + b]`` (``b`` None: some sample from ``t`` on)."""

    _prec: ClassVar[int] = _PREFIX
    a: float
    b: float | None
    child: Formula

    def __post_init__(self) -> None:
        a, b = _bounds("Eventually", self.a, self.b)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        _formula("eventually", self.child)

    def _children(self) -> tuple[_Node, ...]:
        return (self.child,)

    def _text(self) -> str:
        return f"eventually{_interval(self.a, self.b)} {_prefix_operand(self.child)}"


@dataclass(frozen=True)
class Until(Formula):
    """``left until[a:b] right``: ``right`` holds at some sample ``j`` whose time is in
    ``[t + a, t + b]`` and ``left`` holds at every sample from ``t`` up to, not including,
    ``j`` (rtamt's convention; ``b`` None: any ``j`` from ``t`` on)."""

    _prec: ClassVar[int] = _UNTIL
    a: float
    b: float | None
    left: Formula
    right: Formula

    def __post_init__(self) -> None:
        a, b = _bounds("Until", self.a, self.b)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        _formula("until", self.left)
        _formula("until", self.right)

    def _children(self) -> tuple[_Node, ...]:
        return (self.left, self.right)

    def _text(self) -> str:
        return (
            f"{_wrap(self.left, _UNTIL)} until{_interval(self.a, self.b)} "
            f"{_wrap(self.right, _UNTIL)}"
        )


def horizon(formula: Formula) -> float:
    """How far past the start of a run [s] the formula's robustness at the start looks:
    the samples after it cannot change the verdict (``inf`` for an unbounded operator).
    ``always[a:b] f`` looks to ``b`` plus ``f``'s horizon, a boolean combination to the
    furthest of its parts, a comparison only at its own sample."""
    if isinstance(formula, Always | Eventually):
        return math.inf if formula.b is None else formula.b + horizon(formula.child)
    if isinstance(formula, Until):
        if formula.b is None:
            return math.inf
        return formula.b + max(horizon(formula.left), horizon(formula.right))
    children = [c for c in formula._children() if isinstance(c, Formula)]
    return max((horizon(c) for c in children), default=0.0)
