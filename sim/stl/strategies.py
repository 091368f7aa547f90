"""Hypothesis strategies that generate random STL formulas over a trace's signals, to
property-test a monitor, a controller or a specification.

:func:`formulas` draws formulas whose comparisons read the given signals; ``max_depth``
bounds how deeply operators nest (0: comparisons, ``true`` and ``false`` only), so drawn
formulas stay small. Keyword switches leave out what a test does not want (``true`` and
``false``, unary minus, ``==``/``!==``, temporal operators), and ``bounds`` and
``constants`` are strategies of the interval ends [s] and of the numbers compared.
:func:`expressions` draws the arithmetic expressions alone.

A use, with a run ``t, signals``::

    from hypothesis import given
    from sim.stl import Not, robustness
    from sim.stl.strategies import formulas

    @given(formulas(sorted(signals), max_depth=2))
    def test_negation_flips_the_sign(f):
        assert robustness(Not(f), t, signals) == -robustness(f, t, signals)

Examples
--------
>>> from hypothesis import find
>>> from sim.stl.parse import parse_spec
>>> from sim.stl.syntax import Until
>>> f = find(formulas(["x", "y"]), lambda f: isinstance(f, Until))
>>> isinstance(f, Until), parse_spec(f.text) == f
(True, True)
>>> g = find(formulas(["x"], truth_constants=False), lambda f: len(f.text) > 30)
>>> g.signals <= {"x"}  # only the signals given (a formula may compare constants only)
True
"""

from __future__ import annotations

from collections.abc import Sequence

from hypothesis import strategies as st

from sim.stl.syntax import (
    ARITHMETIC,
    COMPARISONS,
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
)

__all__ = ["expressions", "formulas", "intervals"]

#: Interval ends by default: 0 to 5 s in steps of 0.1 s.
DEFAULT_BOUNDS = st.integers(0, 50).map(lambda k: k / 10)
#: Constants by default: finite floats of moderate size.
DEFAULT_CONSTANTS = st.floats(-100, 100, allow_nan=False, allow_infinity=False)


def _names(signals: Sequence[str]) -> list[str]:
    names = list(signals)
    if not names or not all(isinstance(s, str) and s for s in names):
        raise SpecError(f"strategies need at least one signal name, not {signals!r}")
    return names


def expressions(
    signals: Sequence[str],
    max_depth: int = 2,
    *,
    constants: st.SearchStrategy[float] | None = None,
    unary_minus: bool = True,
) -> st.SearchStrategy[Expr]:
    """Arithmetic expressions over ``signals``: signals and constants, with ``+ - *``,
    ``abs`` and (``unary_minus``) :class:`Neg` nested up to ``max_depth``."""
    names = _names(signals)
    consts = DEFAULT_CONSTANTS if constants is None else constants
    atoms = st.one_of(st.sampled_from(names).map(Signal), consts.map(Const))

    def level(depth: int) -> st.SearchStrategy[Expr]:
        if depth <= 0:
            return atoms
        sub = st.deferred(lambda: level(depth - 1))  # deferred: a short repr
        options = [
            atoms,
            st.builds(BinOp, st.sampled_from(ARITHMETIC), sub, sub),
            sub.map(Abs),
        ]
        if unary_minus:
            options.append(sub.map(Neg))
        return st.one_of(options)

    return level(max_depth)


def intervals(
    bounds: st.SearchStrategy[float] | None = None, *, unbounded: bool = True
) -> st.SearchStrategy[tuple[float, float | None]]:
    """``(a, b)`` with ``0 <= a <= b`` drawn from ``bounds``, or ``(0, None)`` (no bounds)
    when ``unbounded``."""
    ends = DEFAULT_BOUNDS if bounds is None else bounds
    bounded = st.tuples(ends, ends).map(lambda ab: (min(ab), max(ab)))
    return st.one_of(st.just((0.0, None)), bounded) if unbounded else bounded


def formulas(
    signals: Sequence[str],
    max_depth: int = 3,
    *,
    bounds: st.SearchStrategy[float] | None = None,
    constants: st.SearchStrategy[float] | None = None,
    expression_depth: int = 1,
    truth_constants: bool = True,
    unary_minus: bool = True,
    equality: bool = True,
    temporal: bool = True,
    unbounded: bool = True,
) -> st.SearchStrategy[Formula]:
    """Formulas over ``signals`` with operators nested up to ``max_depth``.

    ``bounds`` draws the interval ends in seconds (default 0 to 5 s by 0.1 s),
    ``constants`` the numbers of the expressions; ``expression_depth`` is passed to
    :func:`expressions`. ``truth_constants`` allows ``true``/``false``, ``equality`` the
    comparisons ``==`` and ``!==``, ``temporal`` the temporal operators and ``unbounded``
    their unbounded forms.
    """
    exprs = expressions(signals, expression_depth, constants=constants, unary_minus=unary_minus)
    ops = COMPARISONS if equality else tuple(c for c in COMPARISONS if c not in ("==", "!=="))
    atom_options = [st.builds(Compare, st.sampled_from(ops), exprs, exprs)]
    if truth_constants:
        atom_options.append(st.sampled_from([TrueF(), FalseF()]))
    atoms = st.one_of(atom_options)
    windows = intervals(bounds, unbounded=unbounded)

    def level(depth: int) -> st.SearchStrategy[Formula]:
        if depth <= 0:
            return atoms
        sub = st.deferred(lambda: level(depth - 1))
        children = st.lists(sub, min_size=2, max_size=3).map(tuple)
        options = [
            atoms,
            sub.map(Not),
            children.map(And),
            children.map(Or),
            st.builds(Implies, sub, sub),
        ]
        if temporal:
            options += [
                st.builds(lambda ab, f: Always(ab[0], ab[1], f), windows, sub),
                st.builds(lambda ab, f: Eventually(ab[0], ab[1], f), windows, sub),
                st.builds(lambda ab, f, g: Until(ab[0], ab[1], f, g), windows, sub, sub),
            ]
        return st.one_of(options)

    return level(max_depth)
