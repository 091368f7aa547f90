"""The STL language of sim.stl: syntax, precedence (rtamt's), errors, canonical text."""

from __future__ import annotations

import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.stl import (
    Abs,
    Always,
    And,
    BinOp,
    Compare,
    Const,
    Eventually,
    FalseF,
    Implies,
    Neg,
    Not,
    Or,
    Signal,
    SpecError,
    SpecSyntaxError,
    TrueF,
    Until,
    parse_spec,
    robustness_signal,
)
from sim.stl.parse import MAX_NESTING
from sim.stl.strategies import expressions, formulas
from spatial_graph.errors import BimanualError, ErrorCode

x, y, z = Signal("x"), Signal("y"), Signal("z")


def gt(e, c=0.0):
    return Compare(">", e, Const(c))


X, Y, Z = gt(x), gt(y), gt(z)


# --- syntax ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("x > 0", X),
        ("x<0.5", Compare("<", x, Const(0.5))),
        ("x <= 1e-3", Compare("<=", x, Const(0.001))),
        ("x >= .5", Compare(">=", x, Const(0.5))),
        ("x == 1.", Compare("==", x, Const(1.0))),
        ("x !== 2", Compare("!==", x, Const(2))),
        ("x != 2", Compare("!==", x, Const(2))),
        ("x > -1.5", Compare(">", x, Const(-1.5))),
        ("-x > 0", gt(Neg(x))),
        ("-(1) > x", Compare(">", Neg(Const(1)), x)),
        ("abs(x - y) < 2", Compare("<", Abs(BinOp("-", x, y)), Const(2))),
        ('"rolling-pin_f_int" > 0', gt(Signal("rolling-pin_f_int"))),
        ('"a \\"b\\" \\\\ c" > 0', gt(Signal('a "b" \\ c'))),
        ('"until" > 0', gt(Signal("until"))),
        ("true", TrueF()),
        ("FALSE", FalseF()),
        ("not x > 0", Not(X)),
        ("!x > 0", Not(X)),
        ("x > 0 & y > 0 | z > 0", Or((And((X, Y)), Z))),
        ("x > 0 -> y > 0", Implies(X, Y)),
        ("always x > 0", Always(0, None, X)),
        ("always[1.5:3.5](x > 0)", Always(1.5, 3.5, X)),
        ("always [ 1.5 : 3.5 ] (x > 0)", Always(1.5, 3.5, X)),
        ("always[0, 2] x > 0", Always(0, 2, X)),
        ("eventually[0:500ms] x > 0", Eventually(0, 0.5, X)),
        ("eventually[1:3ms] x > 0", Eventually(0.001, 0.003, X)),
        ("eventually[1ms:2] x > 0", Eventually(0.001, 2, X)),
        ("eventually[0:20us] x > 0", Eventually(0, 2e-5, X)),
        ("x > 0 until y > 0", Until(0, None, X, Y)),
        ("x > 0 until[0:2] y > 0", Until(0, 2, X, Y)),
        ("x > 0 until [1:2] y > 0", Until(1, 2, X, Y)),
    ],
)
def test_the_syntax(text: str, value: object) -> None:
    assert parse_spec(text) == value


@pytest.mark.parametrize(
    ("text", "value"),
    [
        # arithmetic: * over + -, left-assoc, unary minus tightest
        ("x - y + z > 0", gt(BinOp("+", BinOp("-", x, y), z))),
        ("x - y - z > 0", gt(BinOp("-", BinOp("-", x, y), z))),
        ("x + y * z > 0", gt(BinOp("+", x, BinOp("*", y, z)))),
        ("-x * y > 0", gt(BinOp("*", Neg(x), y))),
        ("-2 * x > 0", gt(BinOp("*", Const(-2), x))),
        ("x * -2 > 0", gt(BinOp("*", x, Const(-2)))),
        ("x - -2 > 0", gt(BinOp("-", x, Const(-2)))),
        # prefix operators take comparisons only
        ("not x > 0 and y > 0", And((Not(X), Y))),
        ("always x > 0 and y > 0", And((Always(0, None, X), Y))),
        ("always x > 0 until y > 0", Until(0, None, Always(0, None, X), Y)),
        ("not always eventually x > 0", Not(Always(0, None, Eventually(0, None, X)))),
        # until between the prefix operators and and
        ("x > 0 and y > 0 until z > 0", And((X, Until(0, None, Y, Z)))),
        ("x > 0 until y > 0 and z > 0", And((Until(0, None, X, Y), Z))),
        ("x > 0 until y > 0 until z > 0", Until(0, None, Until(0, None, X, Y), Z)),
        # and over or over implies; chains are n-ary, implies left-assoc (rtamt)
        ("x > 0 or y > 0 and z > 0", Or((X, And((Y, Z))))),
        ("x > 0 and y > 0 or z > 0", Or((And((X, Y)), Z))),
        ("x > 0 and y > 0 and z > 0", And((X, Y, Z))),
        ("(x > 0 and y > 0) and z > 0", And((And((X, Y)), Z))),
        ("x > 0 or y > 0 implies z > 0", Implies(Or((X, Y)), Z)),
        ("x > 0 implies y > 0 implies z > 0", Implies(Implies(X, Y), Z)),
        ("x > 0 implies (y > 0 implies z > 0)", Implies(X, Implies(Y, Z))),
        ("(x) > (0)", X),
        ("((x > 0))", X),
    ],
)
def test_the_precedence(text: str, value: object) -> None:
    assert parse_spec(text) == value


#: written without parentheses, so that rtamt's grammar decides the grouping ('-' then '+'
#: is left out: rtamt reads ``a - b + c`` as ``a - (b + c)``, see the parse docstring)
RTAMT_TEXTS = [
    "x + y - z > 1",
    "x * y + z > 1",
    "x + y * z > 1",
    "x - y * z > 1",
    "x * y - z > 1",
    "not x > 1 and y > 1",
    "not x > 1 or y > 1 implies z > 1",
    "always x > 1 and y > 1",
    "always x > 1 until y > 1",
    "not x > 1 until y > 1",
    "x > 1 and y > 1 until z > 1",
    "x > 1 until y > 1 or z > 1",
    "x > 1 until y > 1 until z > 1",
    "x > 1 or y > 1 and z > 1",
    "x > 1 implies y > 1 implies z > 1",
    "x > 1 implies y > 1 or z > 1",
    "x > 1 -> y > 1 & z > 1 | x < 2",
    "eventually[1ms:3ms] x > 1 implies always[0:2ms] y > 1 and z > 1",
    "x > 1 until[0:2ms] y > 1 and not z > 1",
    "abs(x - 2) <= 1 and x == 1 or y !== 1",
]


@pytest.mark.parametrize("text", RTAMT_TEXTS)
def test_the_grouping_is_rtamts(text: str) -> None:
    rtamt = pytest.importorskip("rtamt")
    rng = np.random.default_rng(zlib.crc32(text.encode()))
    n = 12
    t = np.arange(n) * 0.001
    data = {k: rng.integers(-1, 4, n).astype(float) for k in "xyz"}
    spec = rtamt.StlDiscreteTimeOfflineSpecification()
    for k in data:
        spec.declare_var(k, "float")
    spec.set_sampling_period(1, "ms", 0.1)
    spec.spec = text
    spec.parse()
    theirs = [
        r for _, r in spec.evaluate({"time": list(t), **{k: list(v) for k, v in data.items()}})
    ]
    ours = robustness_signal(text, t, data)
    np.testing.assert_array_equal(ours, np.array(theirs, dtype=float))
    # the canonical text means the same to rtamt
    spec2 = rtamt.StlDiscreteTimeOfflineSpecification()
    for k in data:
        spec2.declare_var(k, "float")
    spec2.set_sampling_period(1, "ms", 0.1)
    spec2.spec = _ms(parse_spec(text).text)
    spec2.parse()
    again = [
        r for _, r in spec2.evaluate({"time": list(t), **{k: list(v) for k, v in data.items()}})
    ]
    np.testing.assert_array_equal(np.array(again, dtype=float), ours)


def _ms(text: str) -> str:
    """Interval bounds in whole milliseconds (rtamt wants multiples of its period)."""
    import re

    def repl(m: re.Match[str]) -> str:
        a, b = (round(float(v) * 1000) for v in m.groups())
        return f"[{a}ms:{b}ms]"

    return re.sub(r"\[([0-9.e+-]+):([0-9.e+-]+)\]", repl, text)


# --- errors ----------------------------------------------------------------------------


def _error(text: str, signals=None) -> SpecSyntaxError:
    with pytest.raises(SpecSyntaxError) as info:
        parse_spec(text, signals)
    return info.value


@pytest.mark.parametrize(
    ("text", "column", "words"),
    [
        ("", 1, "empty specification"),
        ("   ", 4, "empty specification"),
        ("x > 0 y", 7, "expected an operator or the end"),
        ("x > 0)", 6, "expected an operator or the end"),
        ("(x > 0", 7, "expected ')'"),
        ("x >", 4, "expected a formula or an expression"),
        ("always[3:1] x > 0", 8, "is empty"),
        ("always[-1:1] x > 0", 8, "non-negative"),
        ("always[0:-1] x > 0", 10, "non-negative"),
        ("always[0;1] x > 0", 9, "';'"),
        ("always[0:1 x > 0", 12, "expected ']'"),
        ("always[a:1] x > 0", 8, "expected a bound"),
        ("always[0:1e999] x > 0", 10, "too large"),
        ("x < y < z", 7, "comparisons do not chain"),
        ("(x < y) < z", 1, "is a formula"),
        ("(x > 0 and y > 0) + 1 > 0", 1, "is a formula"),
        ("always x", 8, "is an arithmetic expression"),
        ("eventually[0:1] (x + 1)", 17, "is an arithmetic expression"),
        ("x > 0 until y", 13, "is an arithmetic expression"),
        ("x and y > 0", 1, "is an arithmetic expression"),
        ("not abs(x)", 5, "is an arithmetic expression"),
        ("x + 1", 1, "is an arithmetic expression"),
        ("-(x > 0)", 2, "is a formula"),
        ("abs(x > 0) > 1", 5, "is a formula"),
        ("x / 2 > 0", 3, "division"),
        ("x = 2", 3, "single '='"),
        ("x > 0; y > 0", 6, "';'"),
        ("x > 0 ## y", 7, "unexpected character '#'"),
        ('"abc > 0', 1, "unterminated"),
        ('"" > 0', 1, "empty quoted name"),
        ("historically x > 0", 1, "'historically' (an rtamt operator)"),
        ("x > 0 iff y > 0", 7, "'iff'"),
        ("G(x > 0)", 1, "one-letter operator 'G'"),
        ("and x > 0", 1, "'and' needs a formula on its left"),
        ("-> x > 0", 1, "'implies' needs a formula on its left"),
        ("until x > 0", 1, "'until' needs a formula on its left"),
        ("always[0:1](x > 0) and", 23, "expected a formula or an expression"),
    ],
)
def test_errors_point_at_a_column(text: str, column: int, words: str) -> None:
    err = _error(text)
    assert err.column == column, str(err)
    assert words in err.reason, err.reason
    assert isinstance(err, SpecError) and isinstance(err, ValueError)
    assert isinstance(err, BimanualError) and err.code is ErrorCode.SPEC
    lines = str(err).split("\n")
    assert lines[0] == f"{err.reason} at column {column}"
    assert lines[1] == f"  {text}"
    assert lines[2] == "  " + " " * (column - 1) + "^"


def test_unknown_signals_name_close_matches_at_their_column() -> None:
    known = ["e_rel", "push_L_N", "push_R_N", "mode_L", "rolling-pin_f_int", "t"]
    err = _error("push_L_N > 0 and always[0:2](e_rell < 0.002)", known)
    assert err.column == 30
    assert err.reason == "unknown signal 'e_rell'; close matches: 'e_rel'"
    err = _error('"rolling-pin_f_in" > 0', known)
    assert err.column == 1 and "'rolling-pin_f_int'" in err.reason
    err = _error("push_X_N > 0", known)
    assert "'push_L_N'" in err.reason and "'push_R_N'" in err.reason
    assert _error("zzz > 0", known).reason == "unknown signal 'zzz'"
    # the same text parses without the names, and with them when they are known
    assert parse_spec("zzz > 0") == gt(Signal("zzz"))
    assert parse_spec("e_rel < 1", {"e_rel": None}.keys()) == Compare(
        "<", Signal("e_rel"), Const(1)
    )


def test_deep_nesting_is_refused_not_a_recursion_error() -> None:
    deep = "not " * (MAX_NESTING + 5) + "x > 0"
    assert "nested deeper" in _error(deep).reason
    fine = "not " * (MAX_NESTING - 2) + "x > 0"
    assert isinstance(parse_spec(fine), Not)


def test_text_that_is_not_a_string_is_a_spec_error() -> None:
    with pytest.raises(SpecError, match="is text"):
        parse_spec(3)  # type: ignore[arg-type]


def test_parses_are_cached() -> None:
    text = "always[0:1](cached_signal > 0)"
    assert parse_spec(text) is parse_spec(text)
    assert parse_spec(text, ["cached_signal"]) is parse_spec(text)


# --- values ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("build", "words"),
    [
        (lambda: Always(3, 1, X), "is empty"),
        (lambda: Always(-1, 1, X), ">= 0"),
        (lambda: Eventually(1, None, X), "starts at 0"),
        (lambda: Until(0, float("inf"), X, Y), "finite"),
        (lambda: Until(0, True, X, Y), "is a number"),
        (lambda: Const(float("nan")), "finite"),
        (lambda: Const("1"), "is a number"),
        (lambda: Signal(""), "non-empty"),
        (lambda: Compare("=", x, y), "one of"),
        (lambda: Compare("<", X, y), "not the formula 'x > 0'"),
        (lambda: BinOp("/", x, y), "one of"),
        (lambda: BinOp("+", x, X), "not the formula"),
        (lambda: Not(x), "not the arithmetic expression 'x'"),
        (lambda: And((X,)), "at least two"),
        (lambda: Or(X), "tuple of formulas"),
        (lambda: Implies(X, "y > 0"), "takes formulas"),
        (lambda: Abs(X), "not the formula"),
    ],
)
def test_constructors_check_their_arguments(build, words: str) -> None:
    with pytest.raises(SpecError, match=words):
        build()


def test_text_and_signals() -> None:
    f = parse_spec("always((push_L_N > 0 or push_R_N > 0) or (e_rel < 0.03))")
    assert f.text == "always ((push_L_N > 0 or push_R_N > 0) or e_rel < 0.03)"
    assert str(f) == f.text
    assert f.signals == {"push_L_N", "push_R_N", "e_rel"}
    assert parse_spec("true").signals == frozenset()
    g = parse_spec("always(mode_L > 1.5 implies eventually[0:2](mode_L < 1.5))")
    assert g.text == "always (mode_L > 1.5 implies eventually[0:2] (mode_L < 1.5))"
    assert g.signals == {"mode_L"}
    assert parse_spec("x - y + 1 > 0").text == "(x - y) + 1 > 0"
    assert parse_spec("x - (y + 1) > 0").text == "x - (y + 1) > 0"
    assert parse_spec("x * (y * z) > 0").text == "x * (y * z) > 0"
    assert parse_spec("-(x + 1) * -y > -(2)").text == "-(x + 1) * -y > -(2)"
    assert parse_spec("eventually[0:500ms] x > 0").text == "eventually[0:0.5] (x > 0)"
    assert parse_spec("not not true").text == "not not true"


_NAMES = ["x", "y_1", "rolling-pin_f_int", "until", 'q"uo\\te', "G"]


@settings(max_examples=300, deadline=None)
@given(formulas(_NAMES, max_depth=3, expression_depth=2))
def test_the_text_reads_back_to_an_equal_value(f) -> None:
    assert parse_spec(f.text) == f
    assert parse_spec(f.text, f.signals) == f
    assert f.signals <= set(_NAMES)


@settings(max_examples=100, deadline=None)
@given(expressions(_NAMES, max_depth=3), st.sampled_from(["<", "!=="]))
def test_expressions_read_back(e, op) -> None:
    f = Compare(op, e, Const(0))
    assert parse_spec(f.text) == f
