"""Asymptotic equivalence of a non-stationary scheme to a stationary one.

Dyn & Levin (1995), quoted as Theorem 2.4 of seed 001: if ``S_a`` is C^m,
the masks ``a^k`` have the support of ``a`` and
``sum_k 2^{mk} ||S_{a^k} - S_a||_inf < infinity``, the non-stationary scheme is
C^m too.  Here ``||S_b||_inf = max(sum_i |b_{2i}|, sum_i |b_{2i+1}|)``.  The
series is estimated from its first terms: if ``e_k = ||S_{a^k} - S_a||``
decays like ``q^k`` the terms behave like ``(2^m q)^k``, summable iff
``2^m q < 1``; the observed ``q`` is the geometric mean of the last ratios.
The masks of transcendental schemes are floats, so this is a numerical
estimate and is labelled as such.
"""

from __future__ import annotations

import math

from ..errors import ParameterError

__all__ = ["difference_norm", "asymptotic_equivalence"]


def difference_norm(mk, a) -> float:
    """``||S_{mk} - S_a||_inf`` of two masks (float)."""
    lo, hi = min(mk.start, a.start), max(mk.end, a.end)
    sums = [0.0, 0.0]
    for i in range(lo, hi + 1):
        sums[i % 2] += abs(float(mk[i]) - float(a[i]))
    return max(sums)


def asymptotic_equivalence(scheme, stationary_mask, m: int, levels: int = 12) -> dict:
    """Estimate ``sum_k 2^{mk} ||S_{a^k} - S_a||_inf`` and the rate of ``||S_{a^k} - S_a||``.

    Parameters
    ----------
    scheme : Scheme
        The non-stationary scheme (``scheme.mask(k)`` is ``a^k``).
    stationary_mask : Mask
        The stationary mask ``a`` it should tend to.
    m : int
        Smoothness order in the weight ``2^{mk}``.
    levels : int
        Number of levels ``k = 0..levels-1`` evaluated.

    Returns
    -------
    dict
        ``norms`` (e_k), ``terms`` (2^{mk} e_k), ``partial_sum``, ``rate``
        (observed e_{k+1}/e_k), ``order`` (-log2 rate), ``summable``
        (2^m rate < 1) and ``estimate`` (partial sum plus a geometric tail).

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> from subdiv import Mask, Scheme
    >>> a = Mask(["1/8", "1/2", "3/4", "1/2", "1/8"], -2)
    >>> d = Mask([1, 0, -1, 0, 0], -2)  # keeps the sum rules
    >>> s = Scheme("x", {}, lambda k: Mask([a[i] + F(1, 4 ** k) * d[i] for i in range(-2, 3)], -2),
    ...            stationary=False)
    >>> r = asymptotic_equivalence(s, a, m=1, levels=8)
    >>> round(r["rate"], 12), r["summable"]
    (0.25, True)
    """
    if isinstance(m, bool) or not isinstance(m, int) or m < 0:
        raise ParameterError(f"m must be a non-negative integer, got {m!r}")
    if isinstance(levels, bool) or not isinstance(levels, int) or levels < 2:
        raise ParameterError(f"levels must be an integer >= 2, got {levels!r}")
    same_support = all((scheme.mask(k).start, scheme.mask(k).end) == (stationary_mask.start, stationary_mask.end)
                       for k in range(levels))
    norms = [difference_norm(scheme.mask(k), stationary_mask) for k in range(levels)]
    terms = [2.0 ** (m * k) * e for k, e in enumerate(norms)]
    # Ratios below rounding level say nothing; use the last few reliable ones.
    usable = [(norms[k + 1] / norms[k]) for k in range(levels - 1) if norms[k] > 1e-13 and norms[k + 1] > 1e-13]
    tail = usable[-3:]
    rate = math.exp(sum(math.log(q) for q in tail) / len(tail)) if tail else 0.0
    q = 2.0 ** m * rate
    partial = sum(terms)
    summable = q < 1
    estimate = partial + (terms[-1] * q / (1 - q) if summable else math.inf)
    return {"m": m, "levels": levels, "same_support": same_support, "norms": norms, "terms": terms,
            "partial_sum": partial, "rate": rate, "order": (-math.log2(rate) if rate > 0 else math.inf),
            "summable": summable, "estimate": estimate, "arithmetic": "float",
            "note": f"terms behave like (2^{m} * {rate:.6g})^k = {q:.6g}^k"}
