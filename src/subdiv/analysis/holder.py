"""Bounds on the Hoelder exponent of the basic limit function (floating point).

Write ``a(z) = ((1+z)/2)^N r(z)`` with ``N`` maximal.  Then the Hoelder
exponent is ``alpha = N - log2 rho`` where ``rho`` is the joint spectral
radius of the two matrices ``(T_e)_{ij} = r_{2i - j + e}`` (Rioul 1992;
Daubechies & Lagarias 1992).  Two computable bounds bracket ``rho``:

* ``rho <= ||S_r^L||_inf^(1/L)`` (the L-step norm; computed exactly and
  only then rounded), giving the **lower** bound ``alpha >= N - log2(.)``;
* ``rho >= max |eig(T_{e_1} ... T_{e_L})|^(1/L)`` over all words of length
  ``L``, giving the **upper** bound ``alpha <= N - log2(.)``.

The upper bound uses floating-point eigenvalues (numpy) and is reported as a
float with that caveat; both bounds tighten as L grows.
"""

from __future__ import annotations

import math
from itertools import product

from .laurent import Laurent
from .smoothness import step_norms

__all__ = ["holder_bounds"]

_MAX_MATRIX = 64  # beyond this the 2^L eigenvalue problems cost seconds


def _remove_factors(a: Laurent):
    N, r = 0, a
    while True:
        try:
            q = r.divide_one_plus_z()
        except Exception:
            return N, r
        if q.is_zero():
            return N, r
        r, N = q * 2, N + 1


def holder_bounds(a: Laurent, L: int = 6) -> dict:
    """Lower and upper bounds on the Hoelder exponent (float, see module notes).

    Examples
    --------
    The cubic B-spline is C^2 with Lipschitz second derivative: exponent 3.

    >>> from subdiv.catalog.bspline import bspline_mask
    >>> b = holder_bounds(Laurent.of_mask(bspline_mask(3)))
    >>> round(b["lower"], 12), round(b["upper"], 12)
    (3.0, 3.0)
    """
    import numpy as np

    N, r = _remove_factors(a)
    if N == 0:
        return {"lower": None, "upper": None, "N": 0, "L": L, "arithmetic": "float",
                "note": "a(-1) != 0: no convergence, no Hoelder exponent"}
    best = min(float(v) ** (1.0 / k) for k, v in step_norms(r, L)) if r.coeffs else 0.0
    lower = N - math.log2(best) if best > 0 else None
    K = max(len(r.coeffs) - 1, 1)
    rf = [float(c) for c in r.coeffs]

    def coef(k):
        return rf[k] if 0 <= k < len(rf) else 0.0

    if K > _MAX_MATRIX:
        return {"lower": lower, "upper": None, "N": N, "L": L, "arithmetic": "float",
                "note": f"upper bound skipped: {K} x {K} matrices (more than {_MAX_MATRIX})"}
    T = [np.array([[coef(2 * i - j + e) for j in range(K)] for i in range(K)]) for e in (0, 1)]
    rho = 0.0
    for length in range(1, L + 1 if K <= 24 else min(L, 3) + 1):
        for word in product((0, 1), repeat=length):
            M = np.eye(K)
            for e in word:
                M = M @ T[e]
            rho = max(rho, float(np.max(np.abs(np.linalg.eigvals(M)))) ** (1.0 / length))
    upper = N - math.log2(rho) if rho > 0 else None
    return {"lower": lower, "upper": upper, "N": N, "L": L, "arithmetic": "float",
            "note": "alpha >= N - log2 ||S_r^L||^(1/L) (norm exact, then rounded); "
                    "alpha <= N - log2 max spectral radius of products of length <= L (float eigenvalues)"}
