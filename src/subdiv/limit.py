"""Points and tangents of the limit curve at dyadic parameters, without full refinement.

For a stationary scheme with mask ``a_start..a_end`` the limit curve is
``f(t) = sum_m p_m phi(t - m + c)`` (engine parametrisation, control point
``m`` at ``t = m``, ``c = (start + end)/2``; docs/conventions.md).  A dyadic
``t`` with ``s = 2^K (t + c)`` an integer gives

    f(t) = sum_i p^K_i phi(s - i),    f'(t) = 2^K sum_i p^K_i phi'(s - i),

with only ``W = end - start + 1`` level-K points ``p^K_i`` involved.  They are
computed from ``W`` level-(K-1) points by one of two ``W x W`` matrices, and so
on down to level 0: ``O(K W^2 d)`` work per parameter, vectorised over all
parameters.  ``phi`` and ``phi'`` at integers are the exact eigenvectors of
:mod:`subdiv.analysis.eigen` (no refinement, no truncation).  Every float is a
dyadic rational, so any float parameter works (K <= 60).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from .errors import ParameterError, PointsError

__all__ = ["evaluate", "limit_points", "basic_limit_function"]

MAX_LEVEL = 60


def _scheme(scheme):
    from .registry import as_scheme

    s = as_scheme(scheme)
    if not s.stationary:
        raise ParameterError(f"limit evaluation needs a stationary scheme; {s.name!r} is non-stationary")
    return s


def _dyadic(t):
    try:
        f = Fraction(t)
    except (TypeError, ValueError):
        raise ParameterError(f"parameter is not a finite number: {t!r}") from None
    d = f.denominator
    if d & (d - 1):
        raise ParameterError(f"parameter {t} is not a dyadic rational (denominator {d})")
    return f, d.bit_length() - 1


def _stencils(mask, derivative: bool):
    from .analysis.eigen import integer_values
    from .analysis.laurent import Laurent
    from .analysis.report import analyze_mask

    info = analyze_mask(mask)
    need = 1 if derivative else 0
    if info["continuity"] < need:
        what = "tangents need a C^1 scheme" if derivative else "the limit curve is not proven to exist"
        raise ParameterError(f"{what}: the analysis proves continuity C^{info['continuity']} only"
                             if info["continuity"] >= 0 else f"{what}: convergence is not proven")
    a = Laurent.of_mask(mask)
    out = []
    for d in (0, 1) if derivative else (0,):
        vals = integer_values(a, d)
        out.append(np.array([float(vals.get(mask.end - r, 0)) for r in range(mask.end - mask.start + 1)]))
    return out


def evaluate(points, scheme, t, closed: bool = True, derivative: bool = False):
    """Limit-curve points (and tangents) at dyadic parameters in O(levels) work each.

    Parameters
    ----------
    points : array_like, shape (n, d) or (n,)
        Control points; control point ``m`` sits at parameter ``t = m``.
    scheme : Scheme or str
        A stationary scheme whose convergence (C^1 for tangents) the analysis proves.
    t : float, Fraction or array_like
        Parameters; each must be a dyadic rational (every float is).  Closed
        curves are periodic with period ``n``.
    closed : bool
        Closed polygon (periodic) or open polyline.  Open curves are the
        scheme's own limit (no boundary rule): a parameter whose stencil reaches
        beyond the polyline is refused.
    derivative : bool
        Also return ``f'(t)`` (per unit parameter).

    Returns
    -------
    ndarray, or (ndarray, ndarray) with ``derivative=True``

    Examples
    --------
    Cubic B-spline on a square: the limit at a control point is
    ``(p_{j-1} + 4 p_j + p_{j+1})/6``.

    >>> evaluate([[0, 0], [6, 0], [6, 6], [0, 6]], "bspline", [0, 0.5])
    array([[1. , 1. ],
           [3. , 0.25]])
    """
    from .engine.validate import as_points

    s = _scheme(scheme)
    if not isinstance(closed, (bool, np.bool_)):
        raise PointsError(f"closed must be True or False, got {closed!r}")
    P, flat = as_points(points)
    n, dim = P.shape
    mask = s.mask()
    start, end = mask.start, mask.end
    W = end - start + 1
    if closed and n < 3:
        raise PointsError(f"too few points: a closed curve needs at least 3 points, got {n}")
    stencils = _stencils(mask, derivative)
    scalar = np.ndim(t) == 0
    ts = [t] if scalar else list(np.asarray(t, dtype=object).ravel())
    if not ts:
        empty = np.zeros((0, dim)) if not flat else np.zeros(0)
        return (empty, empty.copy()) if derivative else empty
    c2 = start + end  # 2c
    fr = [_dyadic(x) for x in ts]
    K = max(max(k for _, k in fr), 1 if c2 % 2 else 0)
    if K > MAX_LEVEL:
        raise ParameterError(f"parameters need {K} dyadic levels; at most {MAX_LEVEL} are supported")
    s_int = [int(f * 2 ** K + Fraction(c2, 2) * 2 ** K) for f, _ in fr]  # 2^K (t + c), exact
    lo = [[si - end for si in s_int]]
    for _ in range(K):
        lo.append([-((end - x) // 2) for x in lo[-1]])  # ceil((x - end)/2)
    lo = lo[::-1]  # lo[k] is the first index of the level-k window
    base = np.array(lo[0], dtype=np.int64)[:, None] + np.arange(W)[None, :]
    if closed:
        base = base % n
    elif base.min() < 0 or base.max() >= n:
        bad = next(i for i in range(len(ts)) if base[i].min() < 0 or base[i].max() >= n)
        raise PointsError(f"parameter {ts[bad]} of an open curve needs control points "
                          f"{lo[0][bad]}..{lo[0][bad] + W - 1}; the polyline has 0..{n - 1} "
                          f"(use closed=True or a parameter further from the ends)")
    X = P[base]  # (m, W, d)
    a = np.array([float(mask[i]) for i in range(start - 2 * W, end + 2 * W + 1)])

    def coef(k):
        return a[k - (start - 2 * W)]

    # Window step matrices for delta = lo_k - 2 lo_{k-1} in {end - 1, end}.
    r = np.arange(W)[:, None]
    q = np.arange(W)[None, :]
    M = {dl: np.vectorize(coef)(dl + r - 2 * q) for dl in (end - 1, end)}
    for k in range(1, K + 1):
        # Python ints: lo[k] reaches 2^K * t, beyond int64 for large K and t.
        delta = np.array([x - 2 * y for x, y in zip(lo[k], lo[k - 1])])
        Ms = np.where(delta[:, None, None] == end, M[end][None], M[end - 1][None])
        X = np.einsum("mrq,mqd->mrd", Ms, X)
    val = np.einsum("r,mrd->md", stencils[0], X)
    out = [val]
    if derivative:
        out.append(np.einsum("r,mrd->md", stencils[1], X) * 2.0 ** K)
    res = []
    for v in out:
        if flat:
            v = v[:, 0]
        res.append(v[0] if scalar else v.reshape(np.shape(t) + v.shape[1:]))
    return (res[0], res[1]) if derivative else res[0]


def limit_points(points, scheme, closed: bool = True, derivative: bool = False):
    """Limit positions (and tangents) of the control points themselves (``t = 0..n-1``).

    Examples
    --------
    >>> limit_points([[0, 0], [6, 0], [6, 6], [0, 6]], "bspline")
    array([[1., 1.],
           [5., 1.],
           [5., 5.],
           [1., 5.]])
    """
    from .engine.validate import as_points

    P, _ = as_points(points)
    return evaluate(points, scheme, np.arange(len(P)), closed=closed, derivative=derivative)


def basic_limit_function(scheme, levels: int = 8, limit: bool = True):
    """Samples ``(t, phi(t))`` of the basic limit function, from the engine on a unit impulse.

    The impulse sits at parameter 0 of a closed polygon wide enough that the
    support does not wrap.  With ``limit=True`` the exact limit-position
    stencil is applied to the level-``levels`` points, so the values are the
    limit function itself at the dyadic parameters (not level-K points).

    Returns
    -------
    t, values : ndarray
        Parameters in ``[lo, hi]`` of the support (engine parametrisation,
        see :func:`subdiv.analysis.support.support`) and the values there.

    Examples
    --------
    >>> t, phi = basic_limit_function("bspline", levels=2)
    >>> float(phi[t == 0][0]), float(phi[t == 1][0])
    (0.6666666666666666, 0.16666666666666666)
    """
    from .analysis.eigen import limit_stencils
    from .analysis.laurent import Laurent
    from .engine.validate import as_levels

    s = _scheme(scheme)
    levels = as_levels(levels)
    mask = s.mask()
    width = mask.end - mask.start
    n = 2 * width + 8
    j0 = n // 2
    p = np.zeros(n)
    p[j0] = 1.0
    out = s.refine(p, levels=levels, closed=True)
    N = len(out)
    c = Fraction(mask.start + mask.end, 2)
    t = (np.arange(N) - float(c) * (2 ** levels - 1)) / 2 ** levels - j0
    if limit:
        _stencils(mask, False)  # refuses schemes whose convergence is not proven
        pos, _ = limit_stencils(Laurent.of_mask(mask))
        out = sum(float(w) * np.roll(out, -r) for r, w in pos.items())
    keep = (t >= -width / 2 - 1e-12) & (t <= width / 2 + 1e-12)
    return t[keep], out[keep]
