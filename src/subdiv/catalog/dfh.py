"""Dyn-Floater-Hormann C^2 four-point approximating scheme.

Reference: N. Dyn, M. S. Floater, K. Hormann, "A C^2 four-point subdivision
scheme with fourth order accuracy and its extensions", in Mathematical Methods
for Curves and Surfaces, Tromso 2004 (ref. [7] of Tan, Wang & Shi 2017).
"""

from fractions import Fraction as F

from ..mask import Mask
from ..registry import SchemeSpec, register

EVEN = tuple(F(c, 128) for c in (-7, 105, 35, -5))


def dfh_mask() -> Mask:
    """Even rule ``(-7, 105, 35, -5)/128`` on ``p_{i-1..i+2}``, odd rule mirrored."""
    return Mask.from_rules(EVEN, -1, EVEN[::-1], -1)


register(SchemeSpec(
    name="dfh",
    build=dfh_mask,
    summary="Dyn-Floater-Hormann C^2 four-point approximating scheme (reproduces cubics)",
    reference="Dyn, Floater & Hormann (2005), ref. [7] of Tan, Wang & Shi (2017)",
))
