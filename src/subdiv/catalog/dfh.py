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
    """Even rule ``(-7, 105, 35, -5)/128`` on ``p_{i-1..i+2}``, odd rule mirrored.

    References
    ----------
    N. Dyn, M. S. Floater, K. Hormann, "A C^2 four-point subdivision scheme
    with fourth order accuracy and its extensions" (2005).

    Examples
    --------
    With ``a_{-2(e0+m)} = e_m`` (``e0 = -1``) the even rule lands on
    ``a_2, a_0, a_-2, a_-4`` and the mirrored odd rule on ``a_3, a_1, a_-1, a_-3``:

    >>> dfh_mask()
    Mask(['-5/128', '-7/128', '35/128', '105/128', '105/128', '35/128', '-7/128', '-5/128'], start=-4)
    """
    return Mask.from_rules(EVEN, -1, EVEN[::-1], -1)


register(SchemeSpec(
    name="dfh",
    build=dfh_mask,
    summary="Dyn-Floater-Hormann C^2 four-point approximating scheme (reproduces cubics)",
    reference="Dyn, Floater & Hormann (2005), ref. [7] of Tan, Wang & Shi (2017)",
))
