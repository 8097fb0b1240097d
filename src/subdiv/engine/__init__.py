"""The refinement engine: applies a scheme's masks to control points.

Public entry points validate their input once (points, levels, boundary,
output size) and hand trusted arrays to a kernel.  :mod:`.reference` is the
plain numpy kernel and the oracle of the tests.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..errors import PointsError
from ..limits import check_output_size
from .plan import BOUNDARIES, Step, reflect_schedule
from . import reference
from .validate import as_levels, as_points

__all__ = ["refine", "refine_many", "output_count", "min_points", "BOUNDARIES", "Step"]

DEFAULT_BOUNDARY = "reflect"
_MIN_CLOSED = 3


@lru_cache(maxsize=512)
def _step_of(mask) -> Step:
    return Step.of(mask)


def steps_for(scheme, levels: int, first_level: int = 0) -> list:
    """The :class:`Step` of each level applied."""
    return [_step_of(m) for m in scheme.masks(levels, first_level)]


def _mode(closed: bool, boundary) -> str:
    if not isinstance(closed, (bool, np.bool_)):
        raise PointsError(f"closed must be True or False, got {closed!r}")
    if closed:
        return "closed"
    boundary = DEFAULT_BOUNDARY if boundary is None else boundary
    if boundary not in BOUNDARIES:
        raise PointsError(f"unknown boundary {boundary!r}; valid boundaries: {', '.join(BOUNDARIES)}")
    return boundary


def _counts(n: int, steps, mode: str) -> list:
    if mode == "reflect":
        return [n, reflect_schedule(n, steps)[1]] if n >= 2 else [n]
    counts = [n]
    for st in steps:
        if mode == "closed":
            n = 2 * n
        else:
            n = st.trim_count(n)
        counts.append(n)
        if n < 2 and mode != "closed":
            break
    return counts


def min_points(scheme, levels: int = 1, closed: bool = True, boundary=None, first_level: int = 0) -> int:
    """Fewest control points the scheme accepts for these settings."""
    mode = _mode(closed, boundary)
    steps = steps_for(scheme, as_levels(levels), first_level)
    if mode == "closed":
        return max([_MIN_CLOSED] + [max(len(s.even), len(s.odd)) for s in steps])
    if mode == "reflect":
        return 2
    n = 2
    while min(_counts(n, steps, mode)) < 2:
        n += 1
    return n


def output_count(n: int, scheme, levels: int, closed: bool = True, boundary=None, first_level: int = 0) -> int:
    """Number of points ``refine`` returns for ``n`` control points (no allocation).

    Closed curves double: ``n * 2**levels``.  Open curves with ``"reflect"``
    get ``2n - 1`` (primal) or ``2n`` (dual) per level; ``"trim"`` loses the
    stencil's reach at each end.
    """
    mode = _mode(closed, boundary)
    levels = as_levels(levels)
    return _counts(n, steps_for(scheme, levels, first_level), mode)[-1]


def _prepare(points, scheme, levels, closed, boundary, first_level):
    P, flat = as_points(points)
    levels = as_levels(levels)
    mode = _mode(closed, boundary)
    n = len(P)
    need = min_points(scheme, levels, closed, boundary, first_level) if levels else 1
    if n < need:
        kind = "a closed curve" if mode == "closed" else f"an open curve (boundary={mode!r})"
        raise PointsError(f"too few points: {kind} refined {levels} time(s) with scheme "
                          f"{scheme.name!r} needs at least {need} points, got {n}")
    if mode == "closed" and levels:
        count = n << levels
    else:
        count = _counts(n, steps_for(scheme, levels, first_level), mode)[-1] if levels else n
    check_output_size(count, P.shape[1])
    return P, flat, mode, count


def refine(points, scheme, levels: int = 1, closed: bool = True, boundary=None, first_level: int = 0, out=None):
    """Refine ``points`` with ``scheme`` ``levels`` times; see :meth:`subdiv.Scheme.refine`."""
    P, flat, mode, count = _prepare(points, scheme, levels, closed, boundary, first_level)
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported just below
        result = reference.refine(P, steps_for(scheme, levels, first_level), mode) if levels else P.copy()
    if levels and not np.isfinite(result).all():  # inputs are finite, so this is float64 overflow
        raise PointsError("refined coordinates overflow float64; scale the control points "
                          "(or the mask) down")
    if flat:
        result = result.reshape(-1)
    if out is not None:
        if not isinstance(out, np.ndarray) or out.dtype != np.float64 or out.shape != result.shape:
            raise PointsError(f"out must be a float64 array of shape {result.shape}, got "
                              f"{getattr(out, 'dtype', type(out).__name__)} {getattr(out, 'shape', '')}")
        out[...] = result
        return out
    return result


def refine_many(curves, scheme, levels: int = 1, closed: bool = True, boundary=None, first_level: int = 0) -> list:
    """Refine each curve of a list with the same settings; returns a list of arrays.

    Errors name the index of the offending curve.
    """
    if isinstance(curves, np.ndarray) and curves.ndim == 3:
        curves = list(curves)
    results = []
    for k, c in enumerate(curves):
        try:
            results.append(refine(c, scheme, levels, closed, boundary, first_level))
        except PointsError as exc:
            raise type(exc)(f"curve {k}: {exc}") from exc
    return results
