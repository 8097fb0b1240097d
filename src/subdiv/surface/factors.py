"""How much one level of a closed scheme shrinks a circle, measured with the engine.

For a scheme that reproduces circles (Siddiqi-Younis with the alpha of the
polygon), refining the vertices ``e^{i j theta}`` of a regular polygon gives
``lambda_k e^{i (j theta/2 + phase)}``: the new polygon is regular again and
its radius is ``|lambda_k|`` times the old one.  A constant polygon is
multiplied by ``sigma_k``, the sum of the level's weights (1 unless the raw
weights are used).  Both factors are read off the engine applied to a few
points of a unit arc at the level's own spacing, so they are the factors of
exactly the arithmetic that refines the user's grid, for any number of
levels, in O(levels) work -- no 2^k-point polygon is ever built.

:mod:`subdiv.conics` has the closed form of the normalised scheme's factor;
this measurement is what the designs use for the raw weights, which have
none there, and the tests compare the two.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError

__all__ = ["level_factors", "circle_factors"]

_ARC_POINTS = 11  # enough for one complete stencil of any five-point-wide rule, with margin
_LIMIT_LEVELS = 60  # factor - 1 = O(4^-k): below rounding long before this


def level_factors(scheme, sides: int, level: int) -> tuple:
    """``(lambda_k, sigma_k)``: circle and constant factors of one step from ``level``.

    The level-``level`` polygon of a regular ``sides``-gon has
    ``sides * 2**level`` vertices; only an arc of it is refined here.

    Examples
    --------
    The hexagon's first step against the closed form ``(1 + 2 cos t) / (3 cos(t/2))``
    at ``t = pi/3``, i.e. ``4 / (3 sqrt 3)``:

    >>> import math, subdiv
    >>> s = subdiv.scheme("siddiqi-younis", alpha=math.pi / 6)
    >>> lam, sigma = level_factors(s, 6, 0)
    >>> abs(lam - 4 / (3 * math.sqrt(3))) < 1e-14, abs(sigma - 1) < 1e-14
    (True, True)
    """
    theta = 2 * np.pi / (sides * 2.0 ** level)
    t = theta * np.arange(_ARC_POINTS)
    arc = np.stack([np.cos(t), np.sin(t)], axis=1)
    out = scheme.refine(arc, 1, closed=False, boundary="trim", first_level=level)
    radius = np.hypot(out[:, 0], out[:, 1])
    spread = float(radius.max() - radius.min())
    if spread > 1e-9 * float(radius.mean()):
        raise ParameterError(f"scheme {scheme.name!r} does not map a regular {sides}-gon to a regular "
                             f"polygon (radius spread {spread:.2e} at level {level}); exact circles need "
                             f"siddiqi-younis with alpha = pi/{sides}")
    const = scheme.refine(np.ones((_ARC_POINTS, 1)), 1, closed=False, boundary="trim", first_level=level)
    return float(radius.mean()), float(const.mean())


def circle_factors(scheme, sides: int, levels=None) -> tuple:
    """Products of :func:`level_factors` over ``levels`` steps (``None``: the limit).

    Returns ``(radius_factor, constant_factor)``: a regular ``sides``-gon of
    circumradius ``rho`` about centre ``c`` refines to points on the circle of
    radius ``rho * radius_factor`` about ``c * constant_factor``.

    Examples
    --------
    >>> import math, subdiv
    >>> s = subdiv.scheme("siddiqi-younis", alpha=math.pi / 6)
    >>> f, c = circle_factors(s, 6, 1)
    >>> round(f, 12), c
    (0.76980035892, 1.0)
    """
    if levels is not None:
        f = c = 1.0
        for k in range(levels):
            lam, sig = level_factors(scheme, sides, k)
            f, c = f * lam, c * sig
        return f, c
    f = c = 1.0
    for k in range(_LIMIT_LEVELS):
        lam, sig = level_factors(scheme, sides, k)
        f, c = f * lam, c * sig
        if abs(lam - 1) < 1e-17 and abs(sig - 1) < 1e-17:
            break
    return f, c
