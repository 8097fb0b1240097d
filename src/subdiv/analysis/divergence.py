"""A cheap necessary condition for convergence, used to refuse divergent parameters.

If a scheme converges to continuous limits, the local subdivision matrices
``(T_e)_{nj} = a_{2n - j + e}`` (``n, j = start..end-1``, ``e = 0, 1``) must
have the eigenvalue 1 and every other eigenvalue strictly inside the unit
circle: repeated subdivision near the dyadic point fixed by ``T_e`` is
``T_e^k`` applied to the local control points, and it must tend to a rank-one
map onto constants.  An eigenvalue with ``|lambda| > 1`` therefore proves
divergence.  Eigenvalues are computed in floating point with a margin of
``1e-9``, so a parameter is refused only when divergence is certain; borderline
cases (an eigenvalue of modulus exactly 1) are let through.
"""

from __future__ import annotations

import sys

import numpy as np

from ..numbers import is_exact

__all__ = ["divergence_witness"]

MARGIN = 1e-9


def divergence_witness(mask):
    """``None``, or a message naming an eigenvalue that proves the scheme diverges.

    Examples
    --------
    >>> from subdiv.catalog.dlg import dlg_mask
    >>> divergence_witness(dlg_mask()) is None
    True
    >>> print(divergence_witness(dlg_mask(1)))
    the local subdivision matrix has an eigenvalue of modulus 2 > 1
    """
    even, odd = mask.rule_sums()
    tol = MARGIN
    if not all(is_exact(c) for c in mask.coeffs):
        # float coefficients: a sum of huge terms (DLG with w = 1e20) cancels to
        # rounding noise, which is no evidence about the sum rules themselves
        tol = max(MARGIN, 8 * sys.float_info.epsilon * sum(abs(float(c)) for c in mask.coeffs))
    if abs(float(even) - 1) > tol or abs(float(odd) - 1) > tol:
        return f"the sum rules fail (even sum {even}, odd sum {odd})"
    s, e = mask.start, mask.end
    if e - s < 1:
        return None
    for eps in (0, 1):
        try:
            T = np.array([[float(mask[2 * n - j + eps]) for j in range(s, e)] for n in range(s, e)])
        except OverflowError:
            return None  # beyond float64: the engine reports that itself, more usefully
        if not np.isfinite(T).all():
            return None
        ev = np.abs(np.linalg.eigvals(T))
        ev = np.delete(ev, np.argmin(np.abs(ev - 1)))  # the eigenvalue 1 of the constants
        if ev.size and ev.max() > 1 + MARGIN:
            return f"the local subdivision matrix has an eigenvalue of modulus {ev.max():.6g} > 1"
    return None
