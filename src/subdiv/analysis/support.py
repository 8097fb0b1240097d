"""Support, symmetry and interpolation of a mask, read off its coefficients.

The basic limit function (limit of the data ``delta_0`` placed at parameter 0)
is supported on ``[start - c, end - c]`` with ``c = (start + end)/2`` in the
engine's parametrisation (docs/conventions.md); in the refinable-function
convention ``phi(x) = sum a_i phi(2x - i)`` that is ``[start, end]``.
"""

from __future__ import annotations

from fractions import Fraction

from .laurent import Laurent

__all__ = ["support", "is_symmetric", "is_interpolating"]


def support(a: Laurent) -> tuple:
    """``(lo, hi)`` of the basic limit function, centred on its control point.

    Examples
    --------
    >>> support(Laurent([1, 4, 6, 4, 1], -2))        # cubic B-spline
    (Fraction(-2, 1), Fraction(2, 1))
    """
    half = Fraction(a.end - a.start, 2)
    return -half, half


def is_symmetric(a: Laurent) -> bool:
    """True if ``a_{c + j} = a_{c - j}`` about the centre ``c`` of the mask."""
    return a.coeffs == a.coeffs[::-1]


def is_interpolating(a: Laurent) -> bool:
    """True if the old points are kept: some ``a_{2k} = 1`` and every other even ``a_{2i} = 0``.

    Examples
    --------
    >>> from subdiv.catalog.dlg import dlg_mask
    >>> is_interpolating(Laurent.of_mask(dlg_mask()))
    True
    """
    even = [(i, c) for i, c in a.items() if i % 2 == 0 and c != 0]
    return len(even) == 1 and even[0][1] == 1
