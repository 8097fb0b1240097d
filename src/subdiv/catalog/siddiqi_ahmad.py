"""Siddiqi-Ahmad stationary five-point approximating scheme.

It is the h -> 0 limit of the Siddiqi-Younis trigonometric scheme.
Reference: S. S. Siddiqi, N. Ahmad, eq. (3.3) of Siddiqi & Younis (seed 001).
"""

from fractions import Fraction as F

from ..mask import Mask
from ..registry import SchemeSpec, register

EVEN = (F(27, 2048), F(499, 1536), F(1723, 3072), F(155, 1536), F(1, 6144))


def siddiqi_ahmad_mask() -> Mask:
    """Even rule on ``p_{i-2..i+2}`` as in SPEC, odd rule mirrored.

    References
    ----------
    S. S. Siddiqi, N. Ahmad; eq. (3.3) of S. S. Siddiqi, M. Younis, "A five-point
    C^4 non-stationary subdivision scheme".

    Examples
    --------
    Each rule sums to 1 (over 6144: ``81 + 1996 + 3446 + 620 + 1``):

    >>> m = siddiqi_ahmad_mask()
    >>> m.start, m.end, m.rule_sums()
    (-4, 5, (Fraction(1, 1), Fraction(1, 1)))
    """
    return Mask.from_rules(EVEN, -2, EVEN[::-1], -2)


register(SchemeSpec(
    name="siddiqi-ahmad",
    build=siddiqi_ahmad_mask,
    summary="Siddiqi-Ahmad stationary five-point approximating scheme",
    reference="Siddiqi & Ahmad; eq. (3.3) of Siddiqi & Younis",
))
