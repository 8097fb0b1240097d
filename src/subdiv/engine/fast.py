"""Fast refinement: fused polyphase stages run by the compiled kernel, many curves per call.

Closed curves are periodic convolutions, so every output comes from the fused
tables of :mod:`.fused`.  Open curves (``"reflect"`` and ``"trim"``) differ from
that only near the ends: a final point whose dependency cone stays strictly
inside the parameter interval ``(0, n-1)`` never sees a ghost point or a pinned
end, so it equals the plain product-mask convolution of the control points.
The few points near each end are a fixed linear map of the first (last)
``window`` control points, independent of ``n``; that map is obtained by
running the reference engine once on the identity matrix (each column a unit
impulse), so the boundary rules exist in exactly one place.  Curves too short
to have an interior use the same trick on the whole curve.

All functions here trust their input: :mod:`subdiv.engine` validates once.
Curves are passed packed, one flat ``(rows, d)`` buffer plus start rows and
lengths, so a batch of 100 000 polylines costs a handful of numpy calls and
kernel calls, not a Python loop.
"""

from __future__ import annotations

import math
import warnings
from fractions import Fraction

import numpy as np

from . import reference
from .fused import matrix_table, stages

try:
    from . import _kernel
except ImportError as exc:  # a build without a C compiler; see backend()
    _kernel = None
    _IMPORT_ERROR = f"{type(exc).__name__}: {exc}"
else:
    _IMPORT_ERROR = ""

__all__ = ["backend", "ClosedPlan", "OpenPlan"]

_MATRIX_MAX = 1 << 18  # largest whole-curve matrix (entries) kept for short open curves
_warned = False


def backend() -> str:
    """``"compiled"`` if the C kernel is in use, else ``"reference"`` (slow numpy fallback).

    Examples
    --------
    >>> backend()
    'compiled'
    """
    return "compiled" if _kernel is not None else "reference"


def warn_fallback() -> None:
    """Warn once per process that refinement runs on the slow reference path."""
    global _warned
    if not _warned:
        _warned = True
        warnings.warn("subdiv: the compiled kernel subdiv.engine._kernel could not be imported "
                      f"({_IMPORT_ERROR}); refining with the numpy reference engine, which is "
                      "10-50x slower. Reinstall subdiv with a C compiler available.",
                      RuntimeWarning, stacklevel=4)


def _starts(counts: np.ndarray) -> np.ndarray:
    s = np.zeros(len(counts), dtype=np.int64)
    np.cumsum(counts[:-1], out=s[1:])
    return s


def _ranges(starts: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Concatenation of ``arange(s, s + c)`` for every pair, without a Python loop."""
    total = int(counts.sum())
    base = np.repeat(starts - _starts(counts), counts)
    return base + np.arange(total)


def _segs(xb, nq, orow) -> np.ndarray:
    """Segment table of the kernel: rows (first input row, blocks, first output row)."""
    return np.ascontiguousarray(np.stack([xb, nq, orow], axis=1), dtype=np.int64)


_VECTOR_DIMS = 4  # the kernel has register-blocked loops for d = 1..4


def _run(table, X, segs, dst) -> None:
    d = X.shape[1]
    if d <= _VECTOR_DIMS:
        _kernel.polyphase(X, d, table.interleaved(d), table.P, segs, dst)
        return
    # Wider points: one coordinate at a time through the d = 1 loop (the
    # strided copies cost less than a scalar kernel would).  The column is
    # copied out first because the segments may cover only part of dst.
    for c in range(d):
        col = np.ascontiguousarray(dst[:, c])
        _kernel.polyphase(np.ascontiguousarray(X[:, c]), 1, table.interleaved(1), table.P, segs, col)
        dst[:, c] = col


class ClosedPlan:
    """Periodic refinement: every stage is a wrap-around polyphase convolution."""

    def __init__(self, steps):
        self.tables = stages(steps)
        self._one = {}

    def run_one(self, X, out) -> None:
        """One curve: the per-call work is a gather, a kernel call per stage and no allocation
        beyond the (small) wrapped copies of the inputs of each stage."""
        n = len(X)
        plan = self._one.get(n)
        if plan is None:
            plan, m = [], n
            for t in self.tables:
                idx = np.arange(t.off, t.off + m + t.taps - 1) % m
                plan.append((t, idx, np.array([[0, m, 0]], dtype=np.int64)))
                m *= t.P
            if len(self._one) > 64:  # the per-length cache only serves repeated sizes
                self._one.clear()
            self._one[n] = plan
        last = len(plan) - 1
        for k, (t, idx, segs) in enumerate(plan):
            dst = out if k == last else np.empty((len(X) * t.P, X.shape[1]))
            _run(t, X[idx], segs, dst)
            X = dst

    def run(self, X, starts, ns, out, out_starts) -> None:
        d = X.shape[1]
        for k, t in enumerate(self.tables):
            E = ns + (t.taps - 1)
            if len(ns) == 1:
                n, s = int(ns[0]), int(starts[0])
                idx = s + np.arange(t.off, t.off + int(E[0])) % n
                ext_starts = np.zeros(1, dtype=np.int64)
            else:
                ext_starts = _starts(E)
                local = np.arange(int(E.sum())) - np.repeat(ext_starts, E)
                idx = np.repeat(starts, E) + (local + t.off) % np.repeat(ns, E)
            ext = X[idx]
            if k == len(self.tables) - 1:
                dst, dst_starts = out, out_starts
            else:
                dst_starts = _starts(ns * t.P)
                dst = np.empty((int(ns.sum()) * t.P, d))
            _run(t, ext, _segs(ext_starts, ns, dst_starts), dst)
            X, starts, ns = dst, dst_starts, ns * t.P


def _width(st) -> int:
    """``end - start`` of the step's mask, from its two rules."""
    idx = []
    for parity, rule, off in ((0, st.even, st.even_offset), (1, st.odd, st.odd_offset)):
        if len(rule):
            idx += [parity - 2 * off, parity - 2 * (off + len(rule) - 1)]
    return max(idx) - min(idx)


class OpenPlan:
    """Open curve: fused interior plus end blocks taken from the reference run on unit impulses."""

    def __init__(self, steps, mode: str):
        self.steps, self.mode = steps, mode
        self.tables = stages(steps)
        L = len(steps)
        # Radius (in control-point spacings) of the set of control points a final
        # point depends on: level k reads +-(end-start)/4 of its spacing 2^-k.
        R = sum(Fraction(_width(st), 4) / 2 ** k for k, st in enumerate(steps))
        # +2: one spacing for the strict inequality, one for rounding the final
        # stage to whole phase blocks and intermediate stages to whole taps.
        self.margin = M = math.ceil(R) + 2
        self.window = W = 2 * M + 2
        t0, self.app = self._first_parameter(W)
        c2 = sum(st.centre2 << (L - 1 - k) for k, st in enumerate(steps))  # 2 x centre of product mask
        # final index f of product-mask output i: Q[f - app] sits at t0 + (f - app)/2^L
        # and output i at (i - c2/2)/2^L, so f = i - shift + app.
        shift = t0 * 2 ** L + Fraction(c2, 2)
        if shift.denominator != 1:
            raise AssertionError(f"fractional index shift {shift}")
        self.shift = int(shift)
        self.c2 = c2
        P = self.tables[-1].P
        i_a = math.ceil(Fraction(M * 2 ** L) + Fraction(c2, 2))
        self.q_lo = -(-i_a // P)
        self.f_left = self.q_lo * P - self.shift + self.app
        probe = reference.refine(np.eye(W), steps, mode)
        self.k_right = len(probe) - self._f_right(W)
        if self.f_left < 0 or self.k_right < 0 or self.f_left + self.k_right > len(probe):
            raise AssertionError("end blocks overlap on the probe window")
        # Shortest curve with an interior split: the windows must fit (then each
        # end block is out of reach of the other end, see docs/performance.md)
        # and the interior run must not be negative.
        n = W
        while self._q_hi(n) < self.q_lo - 1:
            n += 1
        self.n_split = n
        self.left = matrix_table(probe[:self.f_left])
        self.right = matrix_table(probe[len(probe) - self.k_right:])
        self._matrices = {}

    def _first_parameter(self, n: int) -> tuple:
        """Parameter of the first computed point of the last level, and 1 if P_0 is prepended."""
        from .plan import reflect_schedule

        t0, h, count = Fraction(0), Fraction(1), n
        if self.mode == "reflect":
            plans, _ = reflect_schedule(n, self.steps)
            los = [pl.lo for pl in plans]
            app = int(not plans[-1].pin_left)
        else:
            los = []
            for st in self.steps:
                lo, hi = st.trim_range(count)
                los.append(lo)
                count = hi - lo + 1
            app = 0
        for st, lo in zip(self.steps, los):
            t0 += h * (lo - Fraction(st.centre2, 2)) / 2
            h /= 2
        return t0, app

    def _q_hi(self, n):
        L, P = len(self.steps), self.tables[-1].P
        i_b = (n - 1 - self.margin) * 2 ** L + self.c2 // 2   # floor((n-1-M) 2^L + c2/2)
        return (i_b + 1) // P - 1

    def _f_right(self, n):
        return (self._q_hi(n) + 1) * self.tables[-1].P - self.shift + self.app

    def matrix(self, n: int):
        """Whole-curve linear map of a short curve (``n < n_split``) as a table, or None if too big."""
        if n not in self._matrices:
            M = reference.refine(np.eye(n), self.steps, self.mode)
            self._matrices[n] = matrix_table(M) if M.size <= _MATRIX_MAX else None
        return self._matrices[n]

    def run(self, X, starts, ns, out, out_starts, counts) -> None:
        """Curves with ``ns >= n_split``: interior by the kernel, ends by the end blocks."""
        d = X.shape[1]
        X0, starts0 = X, starts
        a = np.zeros(len(ns), dtype=np.int64)     # absolute index of row `starts` of X
        b = ns - 1                                 # last absolute index available
        for t in self.tables[:-1]:
            qa, qb = a - t.off, b - t.off - (t.taps - 1)
            nq = qb - qa + 1
            dst_starts = _starts(nq * t.P)
            dst = np.empty((int(nq.sum()) * t.P, d))
            _run(t, X, _segs(starts + (qa + t.off - a), nq, dst_starts), dst)
            X, starts, a, b = dst, dst_starts, qa * t.P, (qb + 1) * t.P - 1
        t = self.tables[-1]
        q_hi = self._q_hi(ns)
        if np.any(self.q_lo + t.off < a) or np.any(q_hi + t.off + t.taps - 1 > b):
            raise AssertionError("interior stencil outside the computed data")
        segs = _segs(starts + (self.q_lo + t.off - a), q_hi - self.q_lo + 1, out_starts + self.f_left)
        _run(t, X, segs, out)
        _apply_block(self.left, X0, starts0, out, out_starts)
        _apply_block(self.right, X0, starts0 + ns - self.window, out, out_starts + counts - self.k_right)

    def run_short(self, X, starts, ns, out, out_starts) -> np.ndarray:
        """Curves with ``ns < n_split``, grouped by length.

        Returns the indices of curves whose whole-curve matrix would be too big
        (many levels); the caller refines those with the reference engine.
        """
        left = []
        for n in np.unique(ns):
            sel = np.flatnonzero(ns == n)
            M = self.matrix(int(n))
            if M is None:
                left.append(sel)
            else:
                _apply_block(M, X, starts[sel], out, out_starts[sel])
        return np.concatenate(left) if left else np.zeros(0, dtype=np.int64)


def _apply_block(table, X, win_starts, out, out_starts) -> None:
    """``out[out_starts + r] = sum_m M[r, m] X[win_starts + m]`` for every curve, one kernel call."""
    if table.P and len(win_starts):
        _run(table, X, _segs(win_starts, np.ones_like(win_starts), out_starts), out)
