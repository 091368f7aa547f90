"""The robustness of an STL formula over a sampled run, vectorised with numpy.

A trace is a time column ``t`` [s] (1-D, finite, strictly increasing; uniform 1 ms
sampling in practice, with float drift) and a mapping of signal names to 1-D float arrays
of the same length. Everything is evaluated at the samples (discrete time, as rtamt's
offline discrete-time monitor does).

Semantics
---------
``rho(f, i)`` is the robustness of ``f`` at sample ``i``; a run satisfies ``f`` iff
``rho(f, 0) >= 0`` (:func:`robustness`; :func:`robustness_signal` gives ``rho`` at every
sample):

================================  ==========================================================
formula                           ``rho`` at sample ``i``
================================  ==========================================================
``l < r``, ``l <= r``             ``r - l`` (strict and non-strict alike, as in rtamt)
``l > r``, ``l >= r``             ``l - r``
``l == r``                        ``-|l - r|`` (rtamt's: at best 0, so it holds only where
                                  the sides are equal)
``l !== r``                       ``|l - r|``
``true``, ``false``               ``+inf``, ``-inf``
``not f``                         ``-rho(f)``
``f and g``, ``f or g``           the minimum, the maximum
``f implies g``                   ``max(-rho(f), rho(g))``
``always[a:b] f``                 min of ``rho(f, j)`` over the window ``W(i)``; +inf if
                                  ``W(i)`` is empty
``eventually[a:b] f``             max over ``W(i)``; -inf if it is empty
``f until[a:b] g``                max over ``j`` in ``W(i)`` of ``min(rho(g, j), rho(f, k)
                                  for i <= k < j)``; -inf if ``W(i)`` is empty
================================  ==========================================================

The window ``W(i)`` holds the samples ``j >= i`` with ``t[i] + a - tol <= t[j] <= t[i] + b +
tol`` (computed as written, in float64), where ``tol`` is half the sampling period (the
median step of ``t``): float drift in ``t`` (``7.1950000000007375``) never drops a
boundary sample, and a bound between two samples takes the samples within half a
period of it. Without bounds the window is every sample from ``i`` to the end of the run.
Windows are cut at the end of the run: a window that runs past the last sample holds the
samples it has (none: ``always`` is +inf, ``eventually`` and ``until`` are -inf).

``until`` takes rtamt's convention: ``f`` must hold from ``i`` up to, *not including*, the
sample ``j`` where ``g`` holds (``f until g`` holds at once where ``g`` does). rtamt's
offline discrete-time monitor (0.4.10) computes the same values at every sample of a
uniform trace whose bounds are multiples of the period, the end of the run included (it
also cuts windows there); the differences are that rtamt counts samples and ignores the
time column (here the times decide, so a non-uniform trace is read as sampled), and that
it refuses bounds that are not multiples of its period. The tests compare the two.

First violation
---------------
:func:`first_violation` is ``None`` when the run satisfies the formula, else the time at
which the run is first seen to break it, defined on the formula with its negations pushed
inward (``not always f`` is read as ``eventually not f`` and so on); for a formula broken
at sample ``i``:

* an atom (comparison, ``false``): ``t[i]``;
* ``and``: the earliest first violation among the children broken at ``i``;
* ``or``: the latest among the children (all broken); ``f implies g`` is
  ``(not f) or g``, so the later of the moments ``f`` is seen to hold and ``g`` to
  break: ``g``'s first violation when ``f`` is a present-time condition;
* ``always[a:b] f``: the earliest ``j`` in ``W(i)`` where ``f`` is broken, then ``f``'s
  first violation at ``j``;
* ``eventually[a:b] f``: the last sample at or before the end of the window (the end of
  the run when the window runs past it): the time by which it is known to have failed;
* ``f until[a:b] g``: the last sample of the window, or, when ``f`` breaks at an earlier
  sample ``k`` (first such ``k >= i``), the earlier of that and ``f``'s first violation at
  ``k`` (no later ``j`` can then rescue the ``until``);
* negated: ``not (f until g)`` broken means the ``until`` holds; its first violation is
  the first violation of ``not g`` at the first sample ``j`` that witnesses the
  ``until``.

The recursion carries the sample index, so the keyword ``index`` asks about any sample.

Speed
-----
Every operator is a few numpy passes over the samples, with no loop over samples in
Python. Comparisons and connectives are elementwise. A window's sample offsets are checked
in O(n) against the definition: when they are constant (a uniform trace, drift and all),
``always``/``eventually`` use the van Herk / Gil-Werman sliding minimum (blockwise prefix
and suffix ``minimum.accumulate`` over a padded reshaped array, O(n) whatever the window),
else the window bounds come from ``searchsorted`` and a sparse table answers the range
queries (O(n log w) for windows of w samples). Unbounded operators are one reversed
``accumulate``. The unbounded ``until`` composes the maps ``x -> max(g_j, min(f_j, x))``
(closed under composition: ``(F, G)`` with ``F`` a minimum of ``f`` and ``G`` the until
over a stretch) in a parallel suffix scan of log2(n) doubling steps; the bounded one is,
exactly, ``min(H(i), U(lo_i), M(i))`` with ``U`` the unbounded until, ``M`` the maximum of
``g`` over the window and ``H`` the minimum of ``f`` before it opens (see
``_Window.until``). Common subformulas are evaluated once per call (memoised by value).

Measured on 10,000 samples (1 ms): 0.3 to 0.7 ms per formula for ``always[1.5:3.5](e_rel <
0.002)``, a two-clause ``always``, ``always(mode_L > 1.5 implies eventually[0:2](mode_L <
1.5))`` and bounded and unbounded ``until`` (of which about 0.1 ms validates the trace and
takes the median step), against 0.14 to 5.5 s for rtamt 0.4.10's offline monitor.
:func:`robustness` and :func:`first_violation` each evaluate the formula (a caller wanting
both pays twice).

Examples
--------
>>> import numpy as np
>>> t = np.arange(8) * 0.001
>>> x = np.array([3.0, 1, 4, 1, 5, 9, 2, 6])
>>> robustness_signal("always[0.001:0.002](x > 2)", t, {"x": x})
array([-1., -1., -1.,  3.,  0.,  0.,  4., inf])
>>> robustness("eventually(x > 8)", t, {"x": x}), first_violation("always(x > 0.5)", t, {"x": x})
(1.0, None)
>>> first_violation("always(x > 1.5)", t, {"x": x})
0.001
>>> first_violation("eventually[0:0.002](x > 8)", t, {"x": x})
0.002
>>> try:
...     robustness("always(e_rel < 1)", t, {"x": x, "e_rel_L": x})
... except SpecError as exc:
...     print(exc)
unknown signal 'e_rel'; close matches: 'e_rel_L' at column 8
  always(e_rel < 1)
         ^
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from functools import reduce

import numpy as np

from sim.stl.parse import parse_spec
from sim.stl.syntax import (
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

__all__ = ["first_violation", "robustness", "robustness_signal"]

_INF = np.inf


def robustness(formula: Formula | str, t: np.ndarray, signals: Mapping[str, np.ndarray]) -> float:
    """The robustness of ``formula`` at the start of the run (sample 0): the run satisfies
    it iff the value is >= 0. ``formula`` may be text (parsed with the trace's names)."""
    run = _Run(formula, t, signals)
    return float(run.rho(run.formula)[0])


def robustness_signal(
    formula: Formula | str, t: np.ndarray, signals: Mapping[str, np.ndarray]
) -> np.ndarray:
    """The robustness of ``formula`` at every sample (a new float array like ``t``)."""
    run = _Run(formula, t, signals)
    return run.rho(run.formula).copy()


def first_violation(
    formula: Formula | str,
    t: np.ndarray,
    signals: Mapping[str, np.ndarray],
    *,
    index: int = 0,
) -> float | None:
    """``None`` when the run satisfies ``formula`` at sample ``index`` (robustness >= 0),
    else the time at which it is first seen to break it (see the module docstring)."""
    run = _Run(formula, t, signals)
    if isinstance(index, bool) or not isinstance(index, int | np.integer):
        raise SpecError(f"first_violation: index is a sample number, not {index!r}")
    i = int(index)
    if not 0 <= i < run.n:
        raise SpecError(f"first_violation: index {i} is not a sample of the run (0..{run.n - 1})")
    if run.rho(run.formula)[i] >= 0:
        return None
    return run.first_violation(run.formula, i, True)


# --- the trace -------------------------------------------------------------------------


def _times(t: object) -> tuple[np.ndarray, float]:
    """The time column as floats, and the tolerance: half the median step."""
    try:
        out = np.asarray(t, dtype=float)
    except (TypeError, ValueError) as exc:
        raise SpecError(f"the time column is not numeric: {exc}") from None
    if out.ndim != 1 or out.size == 0:
        raise SpecError(f"the time column is a non-empty 1-D array, not of shape {out.shape}")
    if not np.isfinite(out).all():
        raise SpecError("the time column holds non-finite values")
    if out.size == 1:
        return out, 0.0
    steps = np.diff(out)
    increasing = steps > 0
    if not increasing.all():
        k = int(np.argmin(increasing))
        raise SpecError(
            f"the time column is not strictly increasing: t[{k}] = {float(out[k])!r}, "
            f"t[{k + 1}] = {float(out[k + 1])!r}"
        )
    return out, 0.5 * float(np.median(steps))


class _Run:
    """One evaluation: the trace, the memo of every node's robustness, the windows."""

    def __init__(
        self, formula: Formula | str, t: np.ndarray, signals: Mapping[str, np.ndarray]
    ) -> None:
        if not isinstance(signals, Mapping):
            raise SpecError(
                f"signals is a mapping of names to arrays, not {type(signals).__name__}"
            )
        if isinstance(formula, str):
            formula = parse_spec(formula, signals.keys())
        elif not isinstance(formula, Formula):
            raise SpecError(f"a specification is a Formula or text, not {formula!r}")
        self.formula = formula
        self.t, self.tol = _times(t)
        self.n = n = self.t.size
        self.values: dict[str, np.ndarray] = {}
        for name in sorted(formula.signals):
            self.values[name] = self._signal(name, signals)
        self.memo: dict[Formula, np.ndarray] = {}
        self.windows: dict[tuple[float, float], _Window] = {}
        self.ar = np.arange(n)

    def _signal(self, name: str, signals: Mapping[str, np.ndarray]) -> np.ndarray:
        if name not in signals:
            known = sorted(str(k) for k in signals)
            close = difflib.get_close_matches(name, known, n=3)
            hint = f"; close matches: {', '.join(map(repr, close))}" if close else ""
            shown = ", ".join(map(repr, known[:20])) + (" ..." if len(known) > 20 else "")
            raise SpecError(f"the trace has no signal {name!r}{hint} (it has {shown})")
        try:
            arr = np.asarray(signals[name], dtype=float)
        except (TypeError, ValueError) as exc:
            raise SpecError(f"signal {name!r} is not numeric: {exc}") from None
        if arr.shape != (self.n,):
            raise SpecError(
                f"signal {name!r} has shape {arr.shape}; the time column has {self.n} samples"
            )
        finite = np.isfinite(arr)
        if not finite.all():
            k = int(np.argmin(finite))
            raise SpecError(
                f"signal {name!r} is not finite at t = {float(self.t[k])!r} (sample {k}): "
                f"{float(arr[k])!r}"
            )
        return arr

    # --- expressions and robustness -----------------------------------------------

    def value(self, e: Expr) -> np.ndarray | float:
        if isinstance(e, Signal):
            return self.values[e.name]
        if isinstance(e, Const):
            return e.value
        if isinstance(e, Neg):
            return -self.value(e.child)
        if isinstance(e, Abs):
            return abs(self.value(e.child))
        if isinstance(e, BinOp):
            left, right = self.value(e.left), self.value(e.right)
            if e.op == "+":
                return left + right
            if e.op == "-":
                return left - right
            return left * right
        raise SpecError(f"not an expression: {e!r}")  # pragma: no cover - checked nodes

    def rho(self, f: Formula) -> np.ndarray:
        out = self.memo.get(f)
        if out is None:
            out = self._rho(f)
            self.memo[f] = out
        return out

    def _rho(self, f: Formula) -> np.ndarray:
        if isinstance(f, Compare):
            left, right = self.value(f.left), self.value(f.right)
            if f.op in ("<", "<="):
                r = right - left
            elif f.op in (">", ">="):
                r = left - right
            elif f.op == "==":
                r = -abs(left - right)
            else:
                r = abs(left - right)
            if isinstance(r, np.ndarray):
                return r
            return np.full(self.n, float(r))
        if isinstance(f, TrueF):
            return np.full(self.n, _INF)
        if isinstance(f, FalseF):
            return np.full(self.n, -_INF)
        if isinstance(f, Not):
            return -self.rho(f.child)
        if isinstance(f, And):
            return reduce(np.minimum, [self.rho(c) for c in f.children])
        if isinstance(f, Or):
            return reduce(np.maximum, [self.rho(c) for c in f.children])
        if isinstance(f, Implies):
            return np.maximum(-self.rho(f.left), self.rho(f.right))
        if isinstance(f, Always | Eventually):
            x = self.rho(f.child)
            ufunc, fill = (np.minimum, _INF) if isinstance(f, Always) else (np.maximum, -_INF)
            if f.b is None:
                return ufunc.accumulate(x[::-1])[::-1]
            return self.window(f.a, f.b).reduce(x, ufunc, fill)
        if isinstance(f, Until):
            left, right = self.rho(f.left), self.rho(f.right)
            if f.b is None:
                return _until_unbounded(left, right)
            return self.window(f.a, f.b).until(left, right)
        raise SpecError(f"not a formula: {f!r}")  # pragma: no cover - checked nodes

    def window(self, a: float, b: float) -> _Window:
        key = (a, b)
        w = self.windows.get(key)
        if w is None:
            w = self.windows[key] = _Window(self.t, self.ar, a, b, self.tol)
        return w

    def bounds(self, f: Always | Eventually | Until, i: int) -> tuple[int, int]:
        """The first and last sample of ``W(i)``."""
        if f.b is None:
            return i, self.n - 1
        return self.window(f.a, f.b).bounds(i)

    # --- first violation ---------------------------------------------------------------

    def first_violation(self, f: Formula, i: int, positive: bool) -> float:
        """When ``f`` (``positive``) or ``not f`` is seen broken; it is broken at ``i``."""
        sign = 1.0 if positive else -1.0
        if isinstance(f, Compare | TrueF | FalseF):
            return float(self.t[i])
        if isinstance(f, Not):
            return self.first_violation(f.child, i, not positive)
        if isinstance(f, And | Or):
            if isinstance(f, And) == positive:  # a conjunction: the earliest broken child
                return min(
                    self.first_violation(c, i, positive)
                    for c in f.children
                    if sign * self.rho(c)[i] < 0
                )
            return max(self.first_violation(c, i, positive) for c in f.children)
        if isinstance(f, Implies):
            if positive:  # (not l) or r: both broken
                return max(
                    self.first_violation(f.left, i, False),
                    self.first_violation(f.right, i, True),
                )
            # l and not r: the earliest broken one
            times = []
            if self.rho(f.left)[i] < 0:
                times.append(self.first_violation(f.left, i, True))
            if self.rho(f.right)[i] > 0:
                times.append(self.first_violation(f.right, i, False))
            return min(times)
        if isinstance(f, Always | Eventually):
            lo, hi = self.bounds(f, i)
            if isinstance(f, Always) == positive:  # a box: the first broken sample
                x = sign * self.rho(f.child)[lo : hi + 1]
                j = lo + int(np.argmax(x < 0))
                return self.first_violation(f.child, j, positive)
            return float(self.t[hi])  # a diamond: known failed at the end of its window
        if isinstance(f, Until):
            lo, hi = self.bounds(f, i)
            left = self.rho(f.left)
            if positive:
                broken = left[i:hi] < 0
                end = float(self.t[hi])
                if broken.any():
                    k = i + int(np.argmax(broken))
                    return min(end, self.first_violation(f.left, k, True))
                return end
            # the until holds: the first witness j, then not g's first violation there
            prefix = np.minimum.accumulate(left[i : hi + 1])
            held = np.concatenate(([_INF], prefix[:-1]))[lo - i :]  # f on [i, j)
            x = np.minimum(self.rho(f.right)[lo : hi + 1], held)
            j = lo + int(np.argmax(x > 0))
            return self.first_violation(f.right, j, False)
        raise SpecError(f"not a formula: {f!r}")  # pragma: no cover - checked nodes


# --- windows ---------------------------------------------------------------------------


class _Window:
    """``W(i) = [lo[i], hi[i]]`` for every sample, and the operators over it."""

    def __init__(self, t: np.ndarray, ar: np.ndarray, a: float, b: float, tol: float) -> None:
        n = t.size
        self.n, self.ar = n, ar
        first = t + (a - tol)  # W(i) holds the samples j >= i with first[i] <= t[j] <= last[i]
        last = t + (b + tol)
        self.offsets = _offsets(t, first, last)
        if self.offsets is None:
            self.lo = np.maximum(np.searchsorted(t, first, side="left"), ar)
            self.hi = np.searchsorted(t, last, side="right") - 1

    def bounds(self, i: int) -> tuple[int, int]:
        """The first and last sample of ``W(i)`` (empty when first > last)."""
        if self.offsets is not None:
            p, q = self.offsets
            return min(i + p, self.n), min(i + q, self.n - 1)
        return int(self.lo[i]), int(self.hi[i])

    def reduce(self, x: np.ndarray, ufunc: np.ufunc, fill: float) -> np.ndarray:
        """``ufunc`` (minimum or maximum) of ``x`` over every window; ``fill`` if empty."""
        if self.offsets is not None:
            p, q = self.offsets
            if q < p:
                return np.full(self.n, fill)
            return _sliding(x, p, q - p + 1, ufunc, fill)
        maxlen = int((self.hi - self.lo).max()) + 1
        return _SparseTable(x, ufunc, fill, maxlen).query(self.lo, self.hi)

    def until(self, left: np.ndarray, right: np.ndarray) -> np.ndarray:
        """``left until right`` over the windows, as ``min(H(i), U(lo_i), M(i))``: ``H`` the
        minimum of ``left`` over ``[i, lo_i)`` (it must hold before the window opens),
        ``U`` the unbounded until and ``M`` the maximum of ``right`` over ``W(i)``. (Over
        ``[s, e]``, ``max_j min(g_j, min f[s:j])`` equals ``min(max_{j >= s} min(g_j, min
        f[s:j]), max g[s:e+1])``: a witness past ``e`` has a longer ``f`` prefix than the
        best ``g`` of the window, so it cannot beat that one. Only min and max: exact.)"""
        n = self.n
        unbounded = _until_unbounded(left, right)
        out = self.reduce(right, np.maximum, -_INF)  # -inf where W(i) is empty
        if self.offsets is not None:
            p = self.offsets[0]
            at_lo = np.full(n, -_INF)
            at_lo[: max(n - p, 0)] = unbounded[p:]
            held = _sliding(left, 0, p, np.minimum, _INF) if p > 0 else None
        else:
            lo = self.lo
            at_lo = unbounded[np.minimum(lo, n - 1)]
            gap = int((lo - self.ar).max())
            held = None
            if gap > 0:
                held = _SparseTable(left, np.minimum, _INF, gap).query(self.ar, lo - 1)
        np.minimum(out, at_lo, out=out)
        if held is not None:
            np.minimum(out, held, out=out)
        return out


def _offsets(t: np.ndarray, first: np.ndarray, last: np.ndarray) -> tuple[int, int] | None:
    """``(p, q)`` when every window is ``[i + p, i + q]`` cut at the end (a uniform trace),
    checked exactly against the definition in O(n); else ``None``."""
    n = t.size
    p = int(np.searchsorted(t, first[0], side="left"))
    q = int(np.searchsorted(t, last[0], side="right")) - 1
    # lo_i = i + p: t[i+p] >= first[i] > t[i+p-1] (p = 0: t[i] >= first[i]); past the end,
    # no sample is late enough (first[] increases: check the first such i)
    m = n - p
    if p == 0:
        if not (t >= first).all():
            return None
    elif m > 0 and not ((t[p:] >= first[:m]).all() and (t[p - 1 : n - 1] < first[:m]).all()):
        return None
    if 0 <= m < n and not t[-1] < first[m]:
        return None
    # hi_i = i + q: t[i+q] <= last[i] < t[i+q+1]; past the end, the last sample is in
    k = n - q
    if not (t[q:] <= last[:k]).all() or (k > 1 and not (t[q + 1 :] > last[: k - 1]).all()):
        return None
    if q > 0 and not t[-1] <= last[k]:
        return None
    return p, q


def _sliding(x: np.ndarray, p: int, w: int, ufunc: np.ufunc, fill: float) -> np.ndarray:
    """``out[i] = ufunc(x[i+p : i+p+w])`` cut at the end of ``x`` (``fill`` when empty):
    the van Herk / Gil-Werman algorithm, O(n) for any ``w``."""
    n = x.size
    out = np.full(n, fill)
    m = n - p
    if m <= 0:
        return out
    if w == 1:
        out[:m] = x[p:]
        return out
    blocks = -(-(m + w - 1) // w)
    padded = np.full(blocks * w, fill)
    padded[:m] = x[p:]
    y = padded.reshape(blocks, w)
    prefix = ufunc.accumulate(y, axis=1).ravel()
    suffix = ufunc.accumulate(y[:, ::-1], axis=1)[:, ::-1].ravel()
    out[:m] = ufunc(suffix[:m], prefix[w - 1 : w - 1 + m])
    return out


def _log2(length: np.ndarray) -> np.ndarray:
    """``floor(log2(length))`` for integers >= 1, exactly."""
    return np.frexp(length.astype(float))[1] - 1


class _SparseTable:
    """Range minimum (or maximum) queries in O(1) after an O(n log n) build."""

    def __init__(self, x: np.ndarray, ufunc: np.ufunc, fill: float, maxlen: int) -> None:
        self.ufunc, self.fill = ufunc, fill
        n = x.size
        levels = [x]
        h = 1
        while 2 * h <= min(n, maxlen):
            prev = levels[-1]
            nxt = np.full(n, fill)
            nxt[: n - h] = ufunc(prev[: n - h], prev[h:])
            levels.append(nxt)
            h *= 2
        self.table = np.stack(levels)

    def query(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        valid = lo <= hi
        length = np.where(valid, hi - lo + 1, 1)
        k = _log2(length)
        start = np.where(valid, lo, 0)
        end = np.where(valid, hi, 0) - (1 << k) + 1
        out = self.ufunc(self.table[k, start], self.table[k, np.maximum(end, 0)])
        return np.where(valid, out, self.fill)


def _until_unbounded(f: np.ndarray, g: np.ndarray) -> np.ndarray:
    """``f until g`` over the rest of the run: ``out[i] = max(g[i], min(f[i], out[i+1]))``
    from the end, as a parallel suffix scan (log2(n) doubling steps)."""
    n = f.size
    F, G = f.copy(), g.copy()
    h = 1
    while h < n:
        Gs = np.full(n, -_INF)
        Gs[: n - h] = G[h:]
        G = np.maximum(G, np.minimum(F, Gs))
        Fs = np.full(n, _INF)
        Fs[: n - h] = F[h:]
        F = np.minimum(F, Fs)
        h *= 2
    return G
