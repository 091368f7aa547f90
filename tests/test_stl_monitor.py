"""The STL robustness monitor of sim.stl against a definitional evaluator, rtamt, the
dualities of the operators, and its half-sample tolerance of time drift."""

from __future__ import annotations

import re
from functools import lru_cache

import numpy as np
import pytest
from hypothesis import HealthCheck, given, reject, settings
from hypothesis import strategies as st

from sim.stl import (
    Always,
    And,
    Compare,
    Eventually,
    FalseF,
    Formula,
    Implies,
    Not,
    Or,
    SpecError,
    SpecSyntaxError,
    TrueF,
    Until,
    first_violation,
    horizon,
    parse_spec,
    robustness,
    robustness_signal,
)
from sim.stl.monitor import _Window
from sim.stl.strategies import formulas
from sim.stl.syntax import Abs, BinOp, Const, Expr, Neg, Signal

# --- the definitional evaluator: loops over samples, straight from the semantics -------


class Naive:
    def __init__(self, t: np.ndarray, signals: dict[str, np.ndarray]) -> None:
        self.t = t
        self.n = len(t)
        self.sig = signals
        self.tol = 0.5 * float(np.median(np.diff(t))) if self.n > 1 else 0.0
        self.rho = lru_cache(maxsize=None)(self._rho)

    def window(self, i: int, a: float, b: float | None) -> list[int]:
        t = self.t
        if b is None:
            return list(range(i, self.n))
        return [
            j for j in range(i, self.n) if t[i] + (a - self.tol) <= t[j] <= t[i] + (b + self.tol)
        ]

    def last(self, i: int, b: float | None) -> int:
        """The last sample at or before the end of the window."""
        if b is None:
            return self.n - 1
        return max(j for j in range(i, self.n) if self.t[j] <= self.t[i] + (b + self.tol))

    def value(self, e: Expr, i: int) -> float:
        if isinstance(e, Signal):
            return self.sig[e.name][i]
        if isinstance(e, Const):
            return e.value
        if isinstance(e, Neg):
            return -self.value(e.child, i)
        if isinstance(e, Abs):
            return abs(self.value(e.child, i))
        assert isinstance(e, BinOp)
        left, right = self.value(e.left, i), self.value(e.right, i)
        return {"+": left + right, "-": left - right, "*": left * right}[e.op]

    def _rho(self, f: Formula, i: int) -> float:
        if isinstance(f, Compare):
            left, right = self.value(f.left, i), self.value(f.right, i)
            return {
                "<": right - left,
                "<=": right - left,
                ">": left - right,
                ">=": left - right,
                "==": -abs(left - right),
                "!==": abs(left - right),
            }[f.op]
        if isinstance(f, TrueF):
            return np.inf
        if isinstance(f, FalseF):
            return -np.inf
        if isinstance(f, Not):
            return -self.rho(f.child, i)
        if isinstance(f, And):
            return min(self.rho(c, i) for c in f.children)
        if isinstance(f, Or):
            return max(self.rho(c, i) for c in f.children)
        if isinstance(f, Implies):
            return max(-self.rho(f.left, i), self.rho(f.right, i))
        if isinstance(f, Always):
            return min((self.rho(f.child, j) for j in self.window(i, f.a, f.b)), default=np.inf)
        if isinstance(f, Eventually):
            return max((self.rho(f.child, j) for j in self.window(i, f.a, f.b)), default=-np.inf)
        assert isinstance(f, Until)
        return max(
            (
                min(
                    self.rho(f.right, j),
                    min((self.rho(f.left, k) for k in range(i, j)), default=np.inf),
                )
                for j in self.window(i, f.a, f.b)
            ),
            default=-np.inf,
        )

    def first_violation(self, f: Formula, i: int, positive: bool = True) -> float:
        s = 1 if positive else -1
        if isinstance(f, Compare | TrueF | FalseF):
            return self.t[i]
        if isinstance(f, Not):
            return self.first_violation(f.child, i, not positive)
        conj = (isinstance(f, And) and positive) or (isinstance(f, Or) and not positive)
        if conj:
            return min(
                self.first_violation(c, i, positive) for c in f.children if s * self.rho(c, i) < 0
            )
        if isinstance(f, And | Or):
            return max(self.first_violation(c, i, positive) for c in f.children)
        if isinstance(f, Implies):
            if positive:
                return max(
                    self.first_violation(f.left, i, False), self.first_violation(f.right, i, True)
                )
            times = []
            if self.rho(f.left, i) < 0:
                times.append(self.first_violation(f.left, i, True))
            if self.rho(f.right, i) > 0:
                times.append(self.first_violation(f.right, i, False))
            return min(times)
        box = (isinstance(f, Always) and positive) or (isinstance(f, Eventually) and not positive)
        if box:
            j = next(j for j in self.window(i, f.a, f.b) if s * self.rho(f.child, j) < 0)
            return self.first_violation(f.child, j, positive)
        if isinstance(f, Always | Eventually):
            return self.t[self.last(i, f.b)]
        assert isinstance(f, Until)
        hi = self.last(i, f.b)
        if positive:
            ks = [k for k in range(i, hi) if self.rho(f.left, k) < 0]
            if ks:
                return min(self.t[hi], self.first_violation(f.left, ks[0], True))
            return self.t[hi]
        for j in self.window(i, f.a, f.b):
            held = min((self.rho(f.left, k) for k in range(i, j)), default=np.inf)
            if min(self.rho(f.right, j), held) > 0:
                return self.first_violation(f.right, j, False)
        raise AssertionError("no witness")


# --- random traces ---------------------------------------------------------------------

SIGNALS = ["x", "y"]


def _signals(draw, n: int, values) -> dict[str, np.ndarray]:
    """``n`` samples of every signal of :data:`SIGNALS`, drawn from ``values``."""
    return {
        k: np.array(draw(st.lists(values, min_size=n, max_size=n)), dtype=float) for k in SIGNALS
    }


@st.composite
def traces(draw, max_n: int = 9):
    n = draw(st.integers(1, max_n))
    start = draw(st.sampled_from([0.0, 7.195]))
    if draw(st.booleans()):
        steps = np.full(n, draw(st.sampled_from([0.25, 0.5, 1.0])))
    else:
        steps = np.array(draw(st.lists(st.floats(0.05, 1.0), min_size=n, max_size=n)))
    t = start + np.concatenate(([0.0], np.cumsum(steps[:-1])))
    values = st.one_of(st.integers(-3, 3).map(float), st.floats(-5, 5, width=32))
    return t, _signals(draw, n, values)


BOUNDS = st.integers(0, 12).map(lambda k: k / 4)
CONSTANTS = st.sampled_from([0.0, 1.0, -1.0, 0.5, 2.5])
FORMULAS = formulas(SIGNALS, max_depth=3, bounds=BOUNDS, constants=CONSTANTS)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(traces(), FORMULAS)
def test_robustness_and_first_violation_follow_the_definitions(trace, f) -> None:
    t, sig = trace
    naive = Naive(t, sig)
    want = np.array([naive.rho(f, i) for i in range(len(t))])
    got = robustness_signal(f, t, sig)
    np.testing.assert_array_equal(got, want)
    assert robustness(f, t, sig) == want[0]
    for i in range(len(t)):
        fv = first_violation(f, t, sig, index=i)
        if want[i] >= 0:
            assert fv is None
        else:
            assert fv == naive.first_violation(f, i), (i, f.text)


# --- rtamt --------------------------------------------------------------------------------


def _ms(text: str) -> str:
    """Interval bounds in whole milliseconds (rtamt wants multiples of its period)."""

    def repl(m: re.Match[str]) -> str:
        a, b = (round(float(v) * 1000) for v in m.groups())
        return f"[{a}ms:{b}ms]"

    return re.sub(r"\[([0-9.e+-]+):([0-9.e+-]+)\]", repl, text)


def _rtamt(text: str, t: np.ndarray, sig: dict[str, np.ndarray]) -> np.ndarray:
    rtamt = pytest.importorskip("rtamt")
    spec = rtamt.StlDiscreteTimeOfflineSpecification()
    for k in sig:
        spec.declare_var(k, "float")
    spec.set_sampling_period(1, "ms", 0.1)
    spec.spec = _ms(text)
    try:
        spec.parse()
    except rtamt.RTAMTException as exc:
        # rtamt's parser gives up on some comparisons with a subtraction on one side
        # (``x < y - 0.0``: "Attempting full context"), which its grammar and ours read;
        # such a formula tells nothing about the monitors, so the example is dropped
        if "Attempting full context" not in str(exc):
            raise
        reject()
    out = spec.evaluate(
        {"time": [float(v) for v in t], **{k: [float(v) for v in a] for k, a in sig.items()}}
    )
    return np.array([r for _, r in out], dtype=float)


# rtamt reads neither true/false, nor unary minus of a non-constant, nor ``x - -1``
RTAMT_FORMULAS = formulas(
    SIGNALS,
    max_depth=3,
    bounds=st.integers(0, 6).map(lambda k: k / 1000),
    constants=st.sampled_from([0.0, 1.0, 0.5, 2.0]),
    truth_constants=False,
    unary_minus=False,
)


@st.composite
def uniform_traces(draw, max_n: int = 20):
    n = draw(st.integers(2, max_n))  # rtamt 0.4.10 fails on a single sample
    t = np.arange(n) * 0.001
    values = st.integers(-3, 3).map(float)
    return t, _signals(draw, n, values)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(uniform_traces(), RTAMT_FORMULAS)
def test_robustness_is_rtamts_offline_discrete_time_robustness(trace, f) -> None:
    t, sig = trace
    np.testing.assert_array_equal(robustness_signal(f, t, sig), _rtamt(f.text, t, sig))


def test_the_examples_of_the_issue_agree_with_rtamt_on_a_long_trace() -> None:
    t, sig = _run(2000)
    for text in [
        "always[0.5:0.7](e_rel < 0.002)",
        "always((push_L_N > 0 or push_R_N > 0) or (e_rel < 0.03))",
        "always(mode_L > 1.5 implies eventually[0:0.2](mode_L < 1.5))",
        "(e_rel < 0.02) until[0:0.03] (push_L_N > 0.5)",
        "(e_rel < 0.02) until (push_L_N > 2)",
    ]:
        np.testing.assert_array_equal(robustness_signal(text, t, sig), _rtamt(text, t, sig))


# --- dualities ----------------------------------------------------------------------------


@settings(max_examples=150, deadline=None)
@given(traces(), formulas(SIGNALS, max_depth=2, bounds=BOUNDS, constants=CONSTANTS), FORMULAS)
def test_the_dualities(trace, f, g) -> None:
    t, sig = trace

    def rho(h):
        return robustness_signal(h, t, sig)

    for a, b in [(0.0, None), (0.5, 1.5), (0.0, 0.0)]:
        always, eventually = Always(a, b, f), Eventually(a, b, f)
        np.testing.assert_array_equal(rho(Not(Always(a, b, Not(f)))), rho(eventually))
        np.testing.assert_array_equal(rho(Not(Eventually(a, b, Not(f)))), rho(always))
        np.testing.assert_array_equal(rho(Until(a, b, TrueF(), f)), rho(eventually))
        np.testing.assert_array_equal(rho(Not(Until(a, b, TrueF(), Not(f)))), rho(always))
        # until at least needs its right side somewhere in the window
        assert (rho(Until(a, b, g, f)) <= rho(eventually)).all()
    np.testing.assert_array_equal(rho(Not(And((f, g)))), rho(Or((Not(f), Not(g)))))
    np.testing.assert_array_equal(rho(Implies(f, g)), rho(Or((Not(f), g))))
    np.testing.assert_array_equal(rho(Not(Not(f))), rho(f))
    np.testing.assert_array_equal(rho(Always(0, None, f)), rho(Not(Eventually(0, None, Not(f)))))
    satisfied = robustness(f, t, sig) >= 0
    assert (first_violation(f, t, sig) is None) == satisfied


# --- time: the half-sample tolerance -----------------------------------------------------


def test_float_drift_in_t_never_drops_a_boundary_sample() -> None:
    n = 10_000
    exact = np.arange(n) * 0.001
    drift = np.cumsum(np.full(n, 0.001)) - 0.001  # t += dt, as a simulation loop does
    assert np.abs(drift - exact).max() > 1e-13 and drift[7195] != 7.195
    _, sig = _run(n)
    for text in [
        "always[1.5:3.5](e_rel < 0.002)",
        "eventually[0.001:0.001](push_L_N > 1)",
        "always(mode_L > 1.5 implies eventually[0:2](mode_L < 1.5))",
        "(e_rel < 0.02) until[0.25:0.5] (push_L_N > 0.5)",
    ]:
        np.testing.assert_array_equal(
            robustness_signal(text, drift, sig), robustness_signal(text, exact, sig)
        )


def test_a_sample_within_half_a_period_of_a_bound_counts() -> None:
    # steps 1, 1, 1, 1, 1.4, 0.6, 1.6, 0.4: the median step is 1, so the tolerance is 0.5
    t = np.array([0.0, 1, 2, 3, 4, 5.4, 6, 7.6, 8])
    x = np.ones(9)
    x[5] = x[7] = -1.0  # broken at t = 5.4 and 7.6
    sig = {"x": x}
    rho = robustness_signal("always[0:5](x > 0)", t, sig)
    assert rho[0] == -1  # 5.4 is 0.4 past t + 5
    assert robustness_signal("always[0:1](x > 0)", t, sig)[6] == 1  # 7.6 is 0.6 past t + 1
    assert robustness_signal("always[1:1](x > 0)", t, sig)[4] == -1  # 5.4 is 0.4 past 4 + 1
    assert robustness_signal("always[2.1:2.1](x > 0)", t, sig)[4] == 1  # 5.4 is 0.7 before 6.1
    assert first_violation("always[0:5](x > 0)", t, sig) == 5.4
    assert first_violation("eventually[0:1](x < 0)", t, sig) == 1.0


# --- the fast paths against a reference on longer traces --------------------------------


def _reference(
    kind: str, f: np.ndarray, g: np.ndarray, t: np.ndarray, a: float, b: float
) -> np.ndarray:
    n = t.size
    tol = 0.5 * float(np.median(np.diff(t)))
    lo = np.maximum(np.searchsorted(t, t + (a - tol), "left"), np.arange(n))
    hi = np.searchsorted(t, t + (b + tol), "right") - 1
    out = np.empty(n)
    for i in range(n):
        if lo[i] > hi[i]:
            out[i] = np.inf if kind == "always" else -np.inf
        elif kind == "always":
            out[i] = f[lo[i] : hi[i] + 1].min()
        elif kind == "eventually":
            out[i] = f[lo[i] : hi[i] + 1].max()
        else:
            held = np.concatenate(([np.inf], np.minimum.accumulate(f[i : hi[i] + 1])[:-1]))
            out[i] = np.minimum(g[lo[i] : hi[i] + 1], held[lo[i] - i :]).max()
    return out


@pytest.mark.parametrize("uniform", [True, False])
@pytest.mark.parametrize(
    ("a", "b"), [(0.0, 0.0), (0.0, 0.3), (0.05, 0.8), (0.299, 0.3), (1.9, 2.5)]
)
def test_the_window_algorithms_on_a_longer_trace(uniform: bool, a: float, b: float) -> None:
    rng = np.random.default_rng(7)
    n = 2500
    t = np.arange(n) * 0.001
    if not uniform:
        t = t + rng.uniform(-0.0003, 0.0003, n)
    f, g = rng.normal(size=n), rng.normal(size=n) - 1.0
    w = _Window(t, np.arange(n), a, b, 0.5 * float(np.median(np.diff(t))))
    assert (w.offsets is not None) == uniform
    np.testing.assert_array_equal(
        w.reduce(f, np.minimum, np.inf), _reference("always", f, g, t, a, b)
    )
    np.testing.assert_array_equal(
        w.reduce(f, np.maximum, -np.inf), _reference("eventually", f, g, t, a, b)
    )
    np.testing.assert_array_equal(w.until(f, g), _reference("until", f, g, t, a, b))


def test_unbounded_until_on_a_longer_trace() -> None:
    rng = np.random.default_rng(3)
    n = 3000
    t = np.arange(n) * 0.001
    sig = {"x": rng.normal(size=n), "y": rng.normal(size=n) - 1.5}
    got = robustness_signal("x > -2 until y > 0", t, sig)
    f, g = sig["x"] + 2, sig["y"]
    want = np.empty(n)
    nxt = -np.inf
    for i in range(n - 1, -1, -1):  # rtamt's recursion
        nxt = want[i] = max(g[i], min(f[i], nxt))
    np.testing.assert_array_equal(got, want)


# --- the examples of the issue, and speed ------------------------------------------------


def _run(n: int) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """A trace like a simulation's: 1 ms samples, a decaying error, pushes, modes."""
    rng = np.random.default_rng(11)
    t = np.arange(n) * 0.001
    e_rel = 0.03 * np.exp(-t) + 0.001 * rng.random(n)
    push_l = np.where((t % 2) < 1, 1.0 + rng.random(n), 0.0)
    push_r = np.where((t % 3) < 1, 1.0, 0.0)
    mode = np.where((t % 2.5) < 1.2, 2.0, 1.0)
    return t, {"e_rel": e_rel, "push_L_N": push_l, "push_R_N": push_r, "mode_L": mode}


def test_first_violations_of_the_issue_examples() -> None:
    t = np.arange(0, 5.0005, 0.001)
    e_rel = np.where((t > 2.0) & (t < 2.2), 0.01, 0.001)
    sig = {"e_rel": e_rel, "mode_L": np.where(t > 3, 2.0, 1.0)}
    assert first_violation("always[1.5:3.5](e_rel < 0.002)", t, sig) == pytest.approx(2.001)
    assert first_violation("always[0:1.5](e_rel < 0.002)", t, sig) is None
    # eventually fails at the end of its window; implies: when the consequent fails
    assert first_violation("eventually[1:2](e_rel > 0.005)", t, sig) == pytest.approx(2.0)
    spec = "always(mode_L > 1.5 implies eventually[0:1](mode_L < 1.5))"
    assert first_violation(spec, t, sig) == pytest.approx(4.001)
    assert robustness(spec, t, sig) == -0.5
    # until: the end of the window, or where its left side breaks first
    assert first_violation("(e_rel < 0.002) until[0:4] (mode_L > 5)", t, sig) == pytest.approx(
        2.001
    )
    assert first_violation("(e_rel < 0.002) until[0:1] (mode_L > 5)", t, sig) == pytest.approx(1.0)
    assert first_violation("not ((e_rel < 0.002) until (mode_L > 1.5))", t, sig) is None
    assert first_violation("not ((e_rel < 0.02) until (mode_L > 1.5))", t, sig) == pytest.approx(
        3.001
    )


# --- errors -------------------------------------------------------------------------------


def test_a_missing_signal_is_named_with_the_known_ones() -> None:
    t = np.arange(3) * 0.001
    sig = {"e_rel": np.zeros(3), "push_L_N": np.zeros(3)}
    with pytest.raises(SpecError) as info:
        robustness(parse_spec("e_rell < 1"), t, sig)
    msg = str(info.value)
    assert "no signal 'e_rell'" in msg and "close matches: 'e_rel'" in msg and "'push_L_N'" in msg
    with pytest.raises(SpecSyntaxError) as syn:  # text is parsed with the trace's names
        robustness("e_rell < 1", t, sig)
    assert syn.value.column == 1


@pytest.mark.parametrize(
    ("t", "x", "words"),
    [
        ([], [], "non-empty"),
        ([[0.0, 1.0]], [0.0, 1.0], "1-D"),
        ([0.0, 0.0, 1.0], [1.0, 2.0, 3.0], "strictly increasing"),
        ([0.0, np.nan], [1.0, 2.0], "non-finite"),
        (["a", "b"], [1.0, 2.0], "not numeric"),
        ([0.0, 1.0], [1.0, 2.0, 3.0], "has shape (3,)"),
        ([0.0, 1.0], [1.0, np.inf], "not finite at t = 1.0"),
        ([0.0, 1.0], ["a", "b"], "not numeric"),
    ],
)
def test_bad_traces_are_spec_errors(t, x, words: str) -> None:
    with pytest.raises(SpecError) as info:
        robustness(parse_spec("x > 0"), t, {"x": x})
    assert words in str(info.value)


def test_bad_arguments_are_spec_errors() -> None:
    t, sig = np.arange(3.0), {"x": np.ones(3)}
    with pytest.raises(SpecError, match="index 3"):
        first_violation("x > 0", t, sig, index=3)
    with pytest.raises(SpecError, match="sample number"):
        first_violation("x > 0", t, sig, index=1.0)  # type: ignore[arg-type]
    with pytest.raises(SpecError, match="mapping"):
        robustness("x > 0", t, [("x", np.ones(3))])  # type: ignore[arg-type]
    with pytest.raises(SpecError, match="a Formula or text"):
        robustness(Signal("x"), t, sig)  # type: ignore[arg-type]


def test_a_single_sample_and_constant_formulas() -> None:
    t, sig = np.array([0.0]), {"x": np.array([2.0])}
    assert robustness("always[1:2](x > 0)", t, sig) == np.inf
    assert robustness("eventually[0:2](x > 0)", t, sig) == 2.0
    assert robustness("x > 0 until[1:2] true", t, sig) == -np.inf
    assert first_violation("x > 0 until[1:2] true", t, sig) == 0.0
    t3 = np.arange(3.0)
    np.testing.assert_array_equal(robustness_signal("true and 1 < 2", t3, {}), [1.0, 1.0, 1.0])
    np.testing.assert_array_equal(robustness_signal("false", t3, {}), [-np.inf] * 3)
    assert first_violation("always(false)", t3, {}) == 0.0


@st.composite
def sampled_runs(draw, max_n: int = 16):
    """Uniformly sampled runs (as a simulation's trace is), of a few samples."""
    n = draw(st.integers(2, max_n))
    step = draw(st.sampled_from([0.25, 0.5]))
    t = draw(st.sampled_from([0.0, 7.195])) + np.arange(n) * step
    values = st.one_of(st.integers(-3, 3).map(float), st.floats(-5, 5, width=32))
    return t, _signals(draw, n, values)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sampled_runs(), FORMULAS)
def test_samples_after_the_horizon_do_not_change_the_robustness(trace, f) -> None:
    """What lets a falsification stop each run just after its spec's horizon: cut a
    uniformly sampled run one period past the horizon, and the robustness stays."""
    t, sig = trace
    h = horizon(f)
    step = t[1] - t[0]
    keep = max(2, int(np.searchsorted(t, t[0] + h + step, side="right")))
    if not np.isfinite(h) or keep >= len(t):
        return
    head = {k: v[:keep] for k, v in sig.items()}
    assert robustness(f, t[:keep], head) == robustness(f, t, sig)


@pytest.mark.parametrize(
    ("text", "h"),
    [
        ("x < 1", 0.0),
        ("always(x < 1)", np.inf),
        ("always[0:4](x < 1)", 4.0),
        ("eventually[1:2] always[0:3](x < 1)", 5.0),
        ("(x < 1) until[0:2] always[0:1](y > 0)", 3.0),
        ("not always[0:2](x < 1) and (y < 2)", 2.0),
        ("(x < 1) until (y > 0)", np.inf),
    ],
)
def test_the_horizon_of_a_formula(text: str, h: float) -> None:
    assert horizon(parse_spec(text, SIGNALS)) == h
