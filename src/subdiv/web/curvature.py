"""Discrete curvature of a refined polygon, for the playground's curvature comb.

The comb is a drawing aid, not a proof: the exact smoothness statements come
from :mod:`subdiv.analysis`.  At each vertex we use the Menger curvature, the
inverse radius of the circle through the vertex and its two neighbours,
``k = 2 cross(b - a, c - b) / (|b - a| |c - b| |c - a|)``.  It is exact for
points on a circle and converges to the curve's curvature as the polygon is
refined, which is what a comb on a densely refined curve needs.
"""

from __future__ import annotations

import numpy as np

from ..errors import PointsError

__all__ = ["menger_curvature"]


def menger_curvature(points, closed: bool) -> list:
    """Signed discrete curvature at each vertex of a planar polygon.

    Parameters
    ----------
    points : array_like, shape (n, 2)
    closed : bool
        If True the polygon wraps around; otherwise the two end vertices,
        which have only one neighbour, get ``None``.

    Returns
    -------
    list of float or None
        Positive where the polygon turns counter-clockwise (x right, y up);
        0 where three consecutive points are collinear or coincide.

    References
    ----------
    K. Menger, "Untersuchungen ueber allgemeine Metrik", Math. Ann. 100 (1928).

    Examples
    --------
    Points on a circle of radius 2 have curvature 1/2:

    >>> menger_curvature([[2, 0], [0, 2], [-2, 0], [0, -2]], closed=True)
    [0.5, 0.5, 0.5, 0.5]
    """
    P = np.asarray(points, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 2:
        raise PointsError(f"curvature needs planar points of shape (n, 2), got shape {P.shape}")
    n = len(P)
    if n < 3:
        return [None] * n if not closed else [0.0] * n
    # Curvature scales as 1/length: compute on points scaled to their bounding box so that
    # huge coordinates cannot overflow the products, then scale back.
    scale = float(np.max(np.abs(P))) or 1.0
    Q = P / scale
    a, c = np.roll(Q, 1, axis=0), np.roll(Q, -1, axis=0)
    ab, bc, ac = Q - a, c - Q, c - a
    cross = ab[:, 0] * bc[:, 1] - ab[:, 1] * bc[:, 0]
    denom = np.linalg.norm(ab, axis=1) * np.linalg.norm(bc, axis=1) * np.linalg.norm(ac, axis=1)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
        k = np.where(denom > 0, 2 * cross / np.where(denom > 0, denom, 1), 0.0) / scale
    out = [float(x) if np.isfinite(x) else None for x in k]
    if not closed:
        out[0] = out[-1] = None
    return out
