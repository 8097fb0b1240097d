"""Plain numpy refinement, level by level: the oracle the fast kernel is tested against.

Every boundary mode is the same three moves: extend the polygon (periodically,
by point reflection, or not at all), apply the complete-stencil step to the
extended polygon, and keep the outputs that belong to the curve.
"""

from __future__ import annotations

import numpy as np

from .plan import Step, reflect_schedule


def apply_step(P: np.ndarray, step: Step, lo: int, hi: int) -> np.ndarray:
    """Outputs ``lo..hi`` of one step on ``P`` (shape (n, d)); all stencils must be inside ``P``.

    Examples
    --------
    Chaikin on one edge ``0 -> 4``: the quarter points 1 and 3.

    >>> from subdiv.mask import Mask
    >>> chaikin = Step.of(Mask(["1/4", "3/4", "3/4", "1/4"], start=-1))
    >>> apply_step(np.array([[0.0], [4.0]]), chaikin, 1, 2).ravel()
    array([1., 3.])
    """
    count = hi - lo + 1
    out = np.empty((count,) + P.shape[1:], dtype=np.float64)
    for parity, rule, off in ((0, step.even, step.even_offset), (1, step.odd, step.odd_offset)):
        first = lo + ((parity - lo) % 2)  # first output index of this parity
        if first > hi:
            continue
        q0 = (first - parity) // 2
        nq = (hi - first) // 2 + 1
        dst = out[first - lo::2]
        if len(rule) == 0:
            dst[...] = 0.0
            continue
        base = q0 + off
        acc = rule[0] * P[base:base + nq]
        for m in range(1, len(rule)):
            acc += rule[m] * P[base + m:base + m + nq]
        dst[...] = acc
    return out


def step_closed(P: np.ndarray, step: Step) -> np.ndarray:
    """One step on a closed polygon: ``2n`` outputs, output 0 belonging to ``p_0``.

    Examples
    --------
    Output 0 of Chaikin on a square is ``(p_-1 + 3 p_0)/4 = (p_3 + 3 p_0)/4``:

    >>> from subdiv.mask import Mask
    >>> chaikin = Step.of(Mask(["1/4", "3/4", "3/4", "1/4"], start=-1))
    >>> step_closed(np.array([[0.0, 0], [4, 0], [4, 4], [0, 4]]), chaikin)[:2]
    array([[0., 1.],
           [1., 0.]])
    """
    n = len(P)
    g = step.reach()
    ext = P[np.arange(-g, n + g) % n]
    return apply_step(ext, step, 2 * g, 2 * g + 2 * n - 1)


def step_trim(P: np.ndarray, step: Step) -> np.ndarray:
    """One step on an open polygon keeping only outputs whose stencil is inside it.

    Examples
    --------
    >>> from subdiv.mask import Mask
    >>> chaikin = Step.of(Mask(["1/4", "3/4", "3/4", "1/4"], start=-1))
    >>> step_trim(np.array([[0.0], [4.0], [8.0], [12.0]]), chaikin).ravel()
    array([ 1.,  3.,  5.,  7.,  9., 11.])
    """
    lo, hi = step.trim_range(len(P))
    return apply_step(P, step, lo, hi)


def _mirror_source(j: int, n: int, left_on_grid: bool, right_on_grid: bool) -> tuple:
    """Express ghost ``j`` of an ``n``-point grid through point reflections at the two anchors.

    Returns ``(sign, a, b, src)`` with ``X_j = sign * X_src + a * A + b * B``.
    The left anchor sits on point 0 (``left_on_grid``) or half a spacing
    before it; likewise on the right.
    """
    sign, a, b = 1, 0, 0
    while not 0 <= j < n:
        if j < 0:
            j = -j if left_on_grid else -1 - j
            a += 2 * sign
        else:
            j = 2 * (n - 1) - j if right_on_grid else 2 * n - 1 - j
            b += 2 * sign
        sign = -sign
    return sign, a, b, j


def reflect_extend(Q: np.ndarray, g: int, A, B, left_on_grid: bool, right_on_grid: bool) -> np.ndarray:
    """``Q`` with ``g`` ghost points on each side, ``X(-t) = 2A - X(t)`` about each anchor.

    Examples
    --------
    >>> Q = np.array([[0.0], [1.0], [2.0]])
    >>> reflect_extend(Q, 1, Q[0], Q[-1], True, True).ravel()
    array([-1.,  0.,  1.,  2.,  3.])
    """
    n = len(Q)
    ext = np.empty((n + 2 * g,) + Q.shape[1:])
    ext[g:g + n] = Q
    for j in list(range(-g, 0)) + list(range(n, n + g)):
        sign, a, b, src = _mirror_source(j, n, left_on_grid, right_on_grid)
        ext[j + g] = sign * Q[src] + a * A + b * B
    return ext


def refine_reflect(P: np.ndarray, steps) -> np.ndarray:
    """Open curve whose ends are fixed by point reflection through the end vertices.

    The polygon is extended to a bi-infinite one that is point-symmetric about
    ``P_0`` at parameter 0 and about ``P_{n-1}`` at parameter ``n-1``; for a
    symmetric scheme every level keeps that symmetry, so ghosts of level k are
    reflections of level-k points through the original end vertices.  Outputs
    with parameter in ``[0, n-1]`` are kept; the ends are exactly ``P_0`` and
    ``P_{n-1}`` (appended where the grid of a dual scheme has no point there).
    Linear data is reproduced exactly.

    Examples
    --------
    >>> import subdiv
    >>> dlg = Step.of(subdiv.scheme("dlg").mask())
    >>> refine_reflect(np.array([[0.0, 0], [1, 1], [2, 2]]), [dlg]).tolist()
    [[0.0, 0.0], [0.5, 0.5], [1.0, 1.0], [1.5, 1.5], [2.0, 2.0]]
    """
    A, B = P[0].copy(), P[-1].copy()
    plans, _ = reflect_schedule(len(P), steps)
    Q = P.copy()
    for st, pl in zip(steps, plans):
        g = st.reach()
        ext = reflect_extend(Q, g, A, B, pl.left_on, pl.right_on)
        Q = apply_step(ext, st, pl.lo + 2 * g, pl.hi + 2 * g)
        if pl.pin_left:
            Q[0] = A
        if pl.pin_right:
            Q[-1] = B
    if not plans:
        return Q
    parts = ([] if plans[-1].pin_left else [A[None]]) + [Q] + ([] if plans[-1].pin_right else [B[None]])
    return np.concatenate(parts) if len(parts) > 1 else Q


STEPS = {"closed": step_closed, "trim": step_trim}


def refine(P: np.ndarray, steps, mode: str) -> np.ndarray:
    """Apply ``steps`` (a list of :class:`Step`) to validated points ``P``.

    ``mode`` is ``"closed"``, ``"trim"`` or ``"reflect"``; the points are
    not checked (the public entry points validate them once).  Overflow to
    inf/NaN is not warned about here: every caller in the engine checks the
    output once (``subdiv.engine._check_finite``) and raises a clear error.

    Examples
    --------
    >>> from subdiv.mask import Mask
    >>> chaikin = Step.of(Mask(["1/4", "3/4", "3/4", "1/4"], start=-1))
    >>> refine(np.array([[0.0], [4.0]]), [chaikin, chaikin], "trim").ravel()
    array([1.5, 2.5])
    """
    with np.errstate(over="ignore", invalid="ignore"):
        if mode == "reflect":
            return refine_reflect(P, steps)
        fn = STEPS[mode]
        for st in steps:
            P = fn(P, st)
        return P
