"""Limit points and tangents of a closed curve at dyadic parameters, in O(levels) work each.

Level-``k`` point ``i`` sits at parameter ``(i - C_k) / 2^k`` with
``C_k = c (2^k - 1)`` (``c`` the mask centre; see docs/conventions.md), so a
parameter ``t`` sits at position ``x_k = t 2^k + C_k`` of level ``k``.  A window
of ``N`` consecutive points around ``x_k`` determines the window around
``x_{k+1} = 2 x_k + c``: each step is one of two small ``N x N`` matrices,
chosen by the alignment of ``x_k`` (three matrices).  Once ``t 2^k`` is an integer the alignment
is that of the fixed point and the step is always the same local subdivision
matrix ``S``; the limit is then ``l0 . window`` and the tangent
``2^k l1 . window`` with ``l0``, ``l1`` the left eigenvectors of ``S`` for the
eigenvalues 1 and 1/2 (Doo & Sabin 1978; Reif & Peters, *Subdivision
Surfaces*, 2008, ch. 4).  The step matrices come from the mask by the same
impulse response the fused tables use.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from ..errors import ParameterError, PointsError
from .fused import impulse_response
from .validate import as_points

__all__ = ["limit_points"]

MAX_BITS = 40  # parameters t = a / 2^K with K <= 40 (exact index arithmetic in int64)


class _LocalPlan:
    def __init__(self, scheme):
        from . import steps_for

        mask = scheme.mask(0)
        self.a, self.s = impulse_response(steps_for(scheme, 1))
        e = self.s + len(self.a) - 1
        self.c_floor, self.c_half = divmod(self.s + e, 2)        # c = c_floor + c_half / 2
        w = e - self.s
        self.H = H = (w + 1) // 2 + 1
        self.N = N = 2 * H + 2
        # delta = start_{k+1} - 2 start_k = c_floor + floor(2 f_k + c_half/2) + H,
        # and 2 f_k + c_half/2 lies in [0, 2.5): three possible steps
        self.deltas = tuple(self.c_floor + H + b for b in range(3))
        self.M = [self._matrix(dl) for dl in self.deltas]
        f_star_num = self.c_half  # fixed alignment f* = frac(-c): 0 (primal) or 1/2 (dual)
        self.x_rel = H + Fraction(f_star_num, 2)
        S = self.M[1 if self._delta_bit(Fraction(f_star_num, 2)) else 0]
        self.l0, self.l1 = _left_eigenvectors(S, self.x_rel, N, mask)

    def _delta_bit(self, f: Fraction) -> int:
        return math.floor(2 * f + Fraction(self.c_half, 2))

    def _matrix(self, delta: int) -> np.ndarray:
        """New window ``r`` from old window ``m``: ``a[delta + r - 2m]``; checks the window is closed."""
        N, M = self.N, np.zeros((self.N, self.N))
        for r in range(N):
            for m in range(-N, 2 * N):
                idx = delta + r - 2 * m - self.s
                if 0 <= idx < len(self.a) and self.a[idx] != 0:
                    if not 0 <= m < N:
                        raise AssertionError("local window is not invariant")
                    M[r, m] = self.a[idx]
        return M


def _left_eigenvectors(S, x_rel, N, mask):
    vals, vecs = np.linalg.eig(S.T)
    order = np.argsort(-np.abs(vals))
    lam = vals[order]
    if not (abs(lam[0] - 1) < 1e-9 and abs(lam[1]) < 1 - 1e-9):
        raise ParameterError(f"mask {mask!r} does not converge (local subdivision matrix has "
                             f"eigenvalues {np.round(lam[:3], 6).tolist()}): no limit to evaluate")
    l0 = np.real(vecs[:, order[0]])
    l0 = l0 / l0.sum()
    l1 = None
    if abs(lam[1] - 0.5) < 1e-9 and abs(lam[2]) < 0.5 - 1e-9:
        v = np.real(vecs[:, order[1]])
        l1 = v / (v @ (np.arange(N) - float(x_rel)))
    return l0, l1


def _dyadic(params) -> list:
    """Parameters as exact dyadic Fractions ``a / 2^K`` (``K <= MAX_BITS``)."""
    if isinstance(params, (int, float, Fraction, np.floating, np.integer)):
        params = [params]
    out = []
    for t in list(params):
        if isinstance(t, (bool, np.bool_)) or not isinstance(t, (int, float, Fraction, np.floating, np.integer)):
            raise ParameterError(f"parameters must be numbers, got {t!r}")
        if isinstance(t, (float, np.floating)) and not math.isfinite(t):
            raise ParameterError(f"parameter {t!r} is not finite")
        f = Fraction(float(t)) if isinstance(t, (float, np.floating)) else Fraction(t)
        if f.denominator & (f.denominator - 1) or f.denominator > 2 ** MAX_BITS:
            raise ParameterError(f"parameter {t!r} is not dyadic with at most {MAX_BITS} binary digits "
                                 f"(denominator {f.denominator})")
        out.append(f)
    return out


def limit_points(points, scheme, params, derivative: bool = False):
    """Limit points (and tangents) of the closed curve of ``points`` at dyadic parameters.

    Parameters
    ----------
    points : array_like, shape (n, d) or (n,)
        Control points of a closed polygon; ``P_j`` has parameter ``j``.
    scheme : Scheme
        A stationary, convergent scheme.
    params : number or sequence of numbers
        Dyadic parameters ``a / 2^K`` (``K <= 40``; floats such as 0.375 are
        fine), taken modulo ``n``.
    derivative : bool
        Also return ``d/dt`` of the limit curve (needs a C^1 scheme whose local
        subdivision matrix has subdominant eigenvalue 1/2).

    Returns
    -------
    ndarray (m, d), or a pair of them with ``derivative=True``.

    Notes
    -----
    Work per parameter is ``O(K N^2 d)`` with ``N`` about the mask width:
    ``K + 1`` local steps and one eigenvector stencil, vectorised over
    parameters.  Points agree with deep refinement to rounding; tangents are
    differences of level-``K`` points scaled by ``2^K``, so their rounding
    error grows like ``eps 2^K |P|`` (about 1e-10 at ``K = 20``).

    Examples
    --------
    Cubic B-spline at a control point: ``(P_{j-1} + 4 P_j + P_{j+1}) / 6``.

    >>> import subdiv
    >>> sq = [[0., 0.], [6., 0.], [6., 6.], [0., 6.]]
    >>> limit_points(sq, subdiv.scheme("bspline"), [1]).round(12)
    array([[5., 1.]])
    """
    if not getattr(scheme, "stationary", True):
        raise ParameterError(f"limit evaluation needs a stationary scheme; {scheme.name!r} changes its mask "
                             "with the level (refine to a high level instead)")
    P, flat = as_points(points)
    n, d = P.shape
    plan = _plan_of(scheme)
    if n < plan.N // 2:
        raise PointsError(f"too few points: limit evaluation with scheme {scheme.name!r} needs at least "
                          f"{plan.N // 2} points, got {n}")
    if derivative and plan.l1 is None:
        raise ParameterError(f"scheme {scheme.name!r} has no simple subdominant eigenvalue 1/2: "
                             "its tangents are not given by an eigenvector stencil")
    ts = _dyadic(params)
    value = np.empty((len(ts), d))
    tangent = np.empty((len(ts), d)) if derivative else None
    bits = np.array([f.denominator.bit_length() - 1 for f in ts], dtype=np.int64)
    # each parameter runs only as many levels as it has binary digits: extra
    # levels would not change the point but would amplify rounding in tangents
    for K in np.unique(bits).tolist():
        sel = np.flatnonzero(bits == K)
        v, t = _evaluate(plan, P, [ts[i] for i in sel], K, derivative)
        value[sel] = v
        if derivative:
            tangent[sel] = t
    if flat:
        value = value[:, 0]
        tangent = tangent[:, 0] if derivative else None
    return (value, tangent) if derivative else value


def _evaluate(plan, P, ts, K: int, derivative: bool) -> tuple:
    n = len(P)
    a = [int(f * 2 ** K) for f in ts]
    base = [x >> K for x in a]                                   # floor(t)
    F = np.array([(x - (b << K)) * 2 for x, b in zip(a, base)], dtype=np.int64)  # f_0 * 2^(K+1)
    start = np.array([b % n for b in base], dtype=np.int64) - plan.H
    win = P[(start[:, None] + np.arange(plan.N)) % n]            # (m, N, d)
    one = 1 << (K + 1)
    for _ in range(K + 1):
        num = 2 * F + plan.c_half * (1 << K)                     # (2 f + c_half/2) * 2^(K+1)
        bit = num // one
        F = num - bit * one
        new = np.empty_like(win)
        for b, M in enumerate(plan.M):
            sel = bit == b
            if sel.any():
                new[sel] = M @ win[sel]
        win = new
    value = np.einsum("m,pmd->pd", plan.l0, win)
    tangent = np.einsum("m,pmd->pd", plan.l1, win) * float(2 ** (K + 1)) if derivative else None
    return value, tangent


_PLANS = {}


def _plan_of(scheme) -> _LocalPlan:
    key = scheme.mask(0)
    p = _PLANS.get(key)
    if p is None:
        p = _PLANS[key] = _LocalPlan(scheme)
    return p
