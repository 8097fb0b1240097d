"""How close a limit curve stays to its control polygon, and how it bends.

Seed 000 claims (section 5, Figures 3-4) that scheme (5) gives curves "closer
to the control polygons" than the DFH four-point scheme and the cubic
B-spline.  This module measures that claim on any polygon:

* :func:`hausdorff_to_polygon`: the Hausdorff distance between the limit curve
  (approximated by a fine refinement level) and the control polygon as a
  polyline;
* :func:`max_vertex_distance`: the largest distance from a control point to
  the curve (how far the curve cuts its corners);
* :func:`closeness`: both numbers for several schemes on the same polygon;
* :func:`curvature` and :func:`curvature_comb`: signed curvature of a refined
  curve and the comb (normals scaled by curvature) used to judge fairness.

All distances are point-to-segment distances between polylines, computed in
numpy; the curve is the refined polygon at ``levels`` (default 8), whose
distance to the true limit is ``O(4^-levels)`` for the C^2 and smoother
schemes compared here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .engine.validate import as_levels, as_points
from .errors import PointsError

__all__ = ["hausdorff_to_polygon", "max_vertex_distance", "closeness", "Closeness", "curvature",
           "curvature_comb", "COMPARED_SCHEMES"]

COMPARED_SCHEMES = (("tan4", {}), ("dfh", {}), ("bspline", {"degree": 3}))
"""Scheme (5), Dyn-Floater-Hormann and the cubic B-spline: the comparison of seed 000, Figure 4."""

_CHUNK = 2048  # rows of the point-segment distance matrix computed at once (memory bound)


def _segments(P: np.ndarray, closed: bool):
    Q = np.roll(P, -1, axis=0) if closed else P[1:]
    A = P if closed else P[:-1]
    return A, Q


def _point_polyline_distance(X: np.ndarray, P: np.ndarray, closed: bool) -> np.ndarray:
    """Distance from each row of ``X`` to the polyline through ``P``."""
    if len(P) == 1:
        return np.linalg.norm(X - P[0], axis=1)
    A, B = _segments(P, closed)
    AB = B - A
    L2 = np.einsum("ij,ij->i", AB, AB)
    L2 = np.where(L2 > 0, L2, 1.0)  # repeated vertices: zero-length segment, t = 0 gives the vertex
    out = np.empty(len(X))
    for s in range(0, len(X), _CHUNK):
        Xc = X[s:s + _CHUNK]
        AX = Xc[:, None, :] - A[None, :, :]
        t = np.clip(np.einsum("ijk,jk->ij", AX, AB) / L2, 0.0, 1.0)
        d = AX - t[..., None] * AB[None, :, :]
        out[s:s + _CHUNK] = np.sqrt(np.einsum("ijk,ijk->ij", d, d).min(axis=1))
    return out


def _sample_polyline(P: np.ndarray, closed: bool, per_edge: int) -> np.ndarray:
    A, B = _segments(P, closed)
    t = np.arange(per_edge) / per_edge
    pts = (A[:, None, :] + t[None, :, None] * (B - A)[:, None, :]).reshape(-1, P.shape[1])
    return pts if closed else np.vstack([pts, P[-1:]])


def _check(polygon, curve=None):
    P, _ = as_points(polygon)
    if len(P) < 2:
        raise PointsError(f"a control polygon needs at least 2 points, got {len(P)}")
    if curve is None:
        return P
    C, _ = as_points(curve)
    if C.shape[1] != P.shape[1]:
        raise PointsError(f"curve and polygon have different dimensions ({C.shape[1]} and {P.shape[1]})")
    return P, C


def hausdorff_to_polygon(curve, polygon, closed: bool = True, per_edge: int = 64) -> float:
    """Hausdorff distance between a (finely refined) curve and a control polygon.

    Parameters
    ----------
    curve : array_like, shape (m, d)
        Points of the curve, joined as a polyline (closed if ``closed``).
    polygon : array_like, shape (n, d)
        Control points, joined as a polyline.
    closed : bool
        Whether both polylines are closed.
    per_edge : int
        Each polyline is sampled with this many points per edge for the
        directed distances; the sampled distance is within
        ``edge length / (2 per_edge)`` of the exact one.

    Returns
    -------
    float
        ``max(sup_{c in curve} dist(c, polygon), sup_{p in polygon} dist(p, curve))``.

    Notes
    -----
    Both directed distances are point-to-segment distances, so the vertices
    of either polyline are exact and only the interiors of edges are
    sampled.  Cost: O(m n per_edge) in chunks.

    Examples
    --------
    A unit square and the square shrunk by 1/2 about its centre: the largest
    gap is a corner, ``sqrt(2)/4`` away:

    >>> sq = [[0, 0], [1, 0], [1, 1], [0, 1]]
    >>> inner = [[0.25, 0.25], [0.75, 0.25], [0.75, 0.75], [0.25, 0.75]]
    >>> round(hausdorff_to_polygon(inner, sq), 6) == round(2 ** 0.5 / 4, 6)
    True
    """
    P, C = _check(polygon, curve)
    if per_edge < 1:
        raise PointsError(f"per_edge must be at least 1, got {per_edge}")
    d1 = _point_polyline_distance(_sample_polyline(C, closed, per_edge), P, closed).max()
    d2 = _point_polyline_distance(_sample_polyline(P, closed, per_edge), C, closed).max()
    return float(max(d1, d2))


def max_vertex_distance(curve, polygon, closed: bool = True) -> float:
    """Largest distance from a control point to the curve polyline.

    Examples
    --------
    >>> max_vertex_distance([[0, 1], [2, 1]], [[0, 0], [1, 0], [2, 0]], closed=False)
    1.0
    """
    P, C = _check(polygon, curve)
    return float(_point_polyline_distance(P, C, closed).max())


@dataclass(frozen=True)
class Closeness:
    """Closeness of one scheme's limit curve to one polygon.

    Examples
    --------
    The linear B-spline's limit curve is the polygon itself:

    >>> closeness([[0, 0], [1, 0], [1, 1], [0, 1]], schemes=[("bspline", {"degree": 1})], levels=3)
    [Closeness(scheme='bspline(degree=1)', hausdorff=0.0, max_vertex_distance=0.0)]
    """

    scheme: str
    hausdorff: float
    max_vertex_distance: float

    def to_dict(self) -> dict:
        """The three fields as a dict (JSON-safe).

        Examples
        --------
        >>> Closeness("dfh", 0.25, 0.5).to_dict()
        {'scheme': 'dfh', 'hausdorff': 0.25, 'max_vertex_distance': 0.5}
        """
        return {"scheme": self.scheme, "hausdorff": self.hausdorff, "max_vertex_distance": self.max_vertex_distance}


def _label(name: str, params: dict) -> str:
    return name + ("(" + ", ".join(f"{k}={v}" for k, v in params.items()) + ")" if params else "")


def closeness(polygon, schemes=COMPARED_SCHEMES, levels: int = 8, closed: bool = True) -> list:
    """Hausdorff and vertex distances of several schemes' curves to the same polygon.

    Parameters
    ----------
    polygon : array_like, shape (n, d)
    schemes : sequence of (name, params) pairs
        Default: scheme (5), DFH, cubic B-spline.
    levels : int
        Refinement level standing in for the limit curve.
    closed : bool
        Closed polygon, or open polyline with the engine's default ends.

    Returns
    -------
    list of Closeness

    Examples
    --------
    >>> rows = closeness([[0, 0], [2, 0], [2, 2], [0, 2]], levels=5)
    >>> [r.scheme for r in rows]
    ['tan4', 'dfh', 'bspline(degree=3)']
    >>> rows[0].hausdorff < rows[2].hausdorff
    True
    """
    from .registry import scheme as make

    P = _check(polygon)
    levels = as_levels(levels)
    out = []
    for name, params in schemes:
        C = make(name, **params).refine(P, levels, closed=closed)
        out.append(Closeness(_label(name, params), hausdorff_to_polygon(C, P, closed),
                             max_vertex_distance(C, P, closed)))
    return out


def _derivatives(C: np.ndarray, closed: bool):
    if C.shape[1] != 2:
        raise PointsError(f"curvature needs planar points of shape (m, 2), got shape {C.shape}")
    if len(C) < 3:
        raise PointsError(f"curvature needs at least 3 points, got {len(C)}")
    step = np.diff(np.vstack([C, C[:1]]) if closed else C, axis=0)
    same = np.flatnonzero(~step.any(axis=1))
    if same.size:
        raise PointsError(f"curve has repeated consecutive points at i = {int(same[0])}; "
                          f"curvature is undefined there")
    if closed:
        d1 = (np.roll(C, -1, 0) - np.roll(C, 1, 0)) / 2
        d2 = np.roll(C, -1, 0) - 2 * C + np.roll(C, 1, 0)
    else:
        d1 = np.gradient(C, axis=0)
        d2 = np.gradient(d1, axis=0)
    return d1, d2


def curvature(curve, closed: bool = True) -> np.ndarray:
    """Signed curvature at each point of a densely sampled planar curve.

    Derivatives are central differences in the sample index, so the curve
    should be sampled at a uniform parameter, as refined points are; the
    formula ``(x'y'' - y'x'') / |p'|^3`` does not depend on the parameter's
    speed.  Positive means turning left (counter-clockwise).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    >>> k = curvature(np.c_[3 * np.cos(t), 3 * np.sin(t)])
    >>> bool(np.allclose(k, 1 / 3, rtol=1e-4))
    True
    """
    C, _ = as_points(curve)
    d1, d2 = _derivatives(C, closed)
    speed = np.hypot(d1[:, 0], d1[:, 1])
    if np.any(speed == 0):
        raise PointsError(f"curve turns back on itself at i = {int(np.flatnonzero(speed == 0)[0])} "
                          f"(zero tangent); curvature is undefined there")
    return (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / speed ** 3


def curvature_comb(curve, closed: bool = True, scale: float | None = None) -> tuple:
    """Teeth of a curvature comb: ``(base, tip)`` arrays, ``tip = base - scale * kappa * n``.

    ``n`` is the unit left normal, so teeth point away from the centre of
    curvature (outwards on a convex counter-clockwise curve), as in CAD
    tools.  ``scale`` defaults to a tenth of the bounding-box diagonal
    divided by the largest ``|kappa|``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    >>> base, tip = curvature_comb(np.c_[np.cos(t), np.sin(t)], scale=1.0)
    >>> bool(np.allclose(np.hypot(*tip.T), 2.0, rtol=1e-2))
    True
    """
    C, _ = as_points(curve)
    k = curvature(C, closed)
    d1, _ = _derivatives(C, closed)
    t = d1 / np.hypot(d1[:, 0], d1[:, 1])[:, None]
    n = np.c_[-t[:, 1], t[:, 0]]
    if scale is None:
        diag = float(np.hypot(*(C.max(0) - C.min(0))))
        kmax = float(np.abs(k).max())
        scale = 0.1 * diag / kmax if kmax > 0 else 0.0
    return C, C - scale * k[:, None] * n
