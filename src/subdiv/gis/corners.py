"""Which vertices are kept as sharp corners: by turning angle or by index."""

from __future__ import annotations

import math
import numbers

import numpy as np

from ..errors import ParameterError


def turning_angles(P, closed: bool):
    """Turning angle in degrees (0 = straight on, 180 = U-turn) at every vertex, in the xy plane.

    Open-line end vertices get 0 (they have no turn).  Z is ignored on purpose:
    elevations are in other units than planimetric coordinates.

    Examples
    --------
    >>> turning_angles([[0, 0], [1, 0], [1, 1], [0, 1]], closed=True).round(6).tolist()
    [90.0, 90.0, 90.0, 90.0]
    """
    P = np.asarray(P, dtype=float)
    xy = P[:, :2] if P.shape[1] >= 2 else np.column_stack([P[:, 0], np.zeros(len(P))])
    n = len(xy)
    out = np.zeros(n)
    if n < 3:
        return out
    a = xy - np.roll(xy, 1, axis=0)   # incoming
    b = np.roll(xy, -1, axis=0) - xy  # outgoing
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = (a * b).sum(axis=1)
    out = np.degrees(np.abs(np.arctan2(cross, dot)))
    if not closed:
        out[0] = out[-1] = 0.0
    return out


def corner_indices(P, closed: bool, corners, index_map=None) -> list:
    """Sorted indices (into the cleaned points ``P``) of the vertices kept as corners.

    ``corners`` is None, an angle threshold in degrees (vertices turning by
    *more* than it are corners), or a sequence of vertex indices of the input
    as given (mapped through ``index_map`` after cleaning; negative indices
    count from the end).
    """
    if corners is None:
        return []
    n = len(P)
    if isinstance(corners, numbers.Real) and not isinstance(corners, bool):
        t = float(corners)
        if not (math.isfinite(t) and 0 <= t < 180):
            raise ParameterError(f"corners angle must be in [0, 180) degrees, got {corners!r}")
        return [int(i) for i in np.flatnonzero(turning_angles(P, closed) > t)]
    if isinstance(corners, (str, bytes)) or not hasattr(corners, "__iter__"):
        raise ParameterError(f"corners must be an angle in degrees or a list of vertex indices, got {corners!r}")
    size = len(index_map) if index_map is not None else n
    out = set()
    for c in corners:
        if isinstance(c, bool) or not isinstance(c, numbers.Integral):
            raise ParameterError(f"corner index must be an integer, got {c!r}")
        c = int(c)
        if not -size <= c < size:
            raise ParameterError(f"corner index {c} out of range for a curve of {size} vertices")
        c %= size
        out.add(int(index_map[c]) if index_map is not None else c)
    return sorted(out)
