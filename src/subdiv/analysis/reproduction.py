"""Polynomial generation and reproduction degrees (Conti & Hormann 2011).

*Generation* of degree d (the limit of polynomial data of degree d is a
polynomial of degree d) holds iff ``(1+z)^{d+1}`` divides ``a(z)``.
*Reproduction* of degree d (the limit *is* the data polynomial) depends on
where the new points are placed.  With output ``i`` at old parameter
``(i - c)/2`` it holds iff, for both parities ``e`` and ``l = 0..d``,

    sum_{m = e mod 2} a_m ((c - m)/2)^l = [l == 0],

i.e. the two rules reproduce the monomials about their own output point.
Conti & Hormann show the only shift that can work is ``c = tau = a'(1)/2``;
for a symmetric mask ``tau`` is the centre of the mask, an integer (primal
scheme) or a half-integer (dual scheme), which is the engine's placement
(docs/conventions.md).

References
----------
C. Conti, K. Hormann, "Polynomial reproduction for univariate subdivision
schemes of any arity", J. Approx. Theory 163 (2011) 413-437.
"""

from __future__ import annotations

from fractions import Fraction

from .laurent import Laurent

__all__ = ["generation_degree", "tau", "reproduction_degree"]

_MAX = 64


def generation_degree(a: Laurent, tol: float = 0) -> int:
    """``m - 1`` for the multiplicity ``m`` of the zero of ``a`` at ``z = -1``.

    Examples
    --------
    >>> generation_degree(Laurent([1, 4, 6, 4, 1], -2) * Fraction(1, 8))
    3
    """
    return a.multiplicity_at_minus_one(_MAX, tol) - 1


def tau(a: Laurent) -> Fraction:
    """Conti-Hormann's shift ``a'(1)/2`` (``a(1) = 2`` assumed)."""
    return sum((i * c for i, c in a.items()), Fraction(0)) / 2


def reproduction_degree(a: Laurent, shift=None, tol: float = 0) -> int:
    """Largest d such that the scheme reproduces polynomials of degree <= d.

    Parameters
    ----------
    a : Laurent
        The symbol.
    shift : Fraction, optional
        Parameter placement ``c`` of the outputs; default :func:`tau`.
    tol : float
        Float masks only: moments within ``tol`` count as equal.

    Returns
    -------
    int
        -1 if not even constants are reproduced (sum rules fail).

    Examples
    --------
    The DLG four-point scheme (w = 1/16) reproduces cubics:

    >>> from subdiv.catalog.dlg import dlg_mask
    >>> reproduction_degree(Laurent.of_mask(dlg_mask()))
    3
    """
    c = tau(a) if shift is None else shift
    limit = generation_degree(a, tol)
    d = -1
    for l in range(0, max(limit, -1) + 1):
        for e in (0, 1):
            s = sum((coef * ((c - m) / 2) ** l for m, coef in a.items() if (m - e) % 2 == 0), Fraction(0))
            if abs(s - (1 if l == 0 else 0)) > tol:
                return d
        d = l
    return d
