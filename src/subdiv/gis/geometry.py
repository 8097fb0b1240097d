"""``smooth(geometry)``: every shapely geometry type, smoothed part by part.

Types are kept (a Polygon stays a Polygon), so are Z values and the
coordinate system (none is assumed: coordinates are taken as planar).
Points pass through unchanged (there is nothing to smooth), empty geometries
too.  Polygons are checked before and after (see :mod:`.validity`).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from .curves import resolve_scheme, smooth_coords
from .errors import GeometryError
from .validity import check_input, check_output


def _coords(part):
    return np.asarray(part.coords, dtype=float)


def _ring(coords):
    # shapely rings repeat the first vertex at the end
    return np.vstack([coords, coords[:1]])


def _smooth_geom(g, opts):
    from shapely import geometry as sg

    kind = g.geom_type
    if g.is_empty or kind in ("Point", "MultiPoint"):
        return g
    if kind == "LineString":
        # A line that returns to its start is a loop with no ends to keep: smoothed as a ring.
        if g.is_closed and len(g.coords) >= 4:
            return sg.LineString(_ring(smooth_coords(_coords(g), closed=True, **opts)))
        return sg.LineString(smooth_coords(_coords(g), closed=False, **opts))
    if kind == "LinearRing":
        return sg.LinearRing(_ring(smooth_coords(_coords(g), closed=True, **opts)))
    if kind == "Polygon":
        shell = _ring(smooth_coords(_coords(g.exterior), closed=True, **opts))
        holes = [_ring(smooth_coords(_coords(h), closed=True, **opts)) for h in g.interiors]
        return sg.Polygon(shell, holes)
    if kind == "MultiLineString":
        return sg.MultiLineString([_smooth_geom(p, opts) for p in g.geoms])
    if kind == "MultiPolygon":
        return sg.MultiPolygon([_smooth_geom(p, opts) for p in g.geoms])
    if kind == "GeometryCollection":
        return sg.GeometryCollection([_smooth_geom(p, opts) for p in g.geoms])
    raise GeometryError(f"unsupported geometry type {kind!r}")  # pragma: no cover - shapely has no other


def smooth(geometry, scheme="tan4", levels: int = 4, fixed_ends: bool = True, corners=None,
           preserve_area: bool = False, max_segment=None, vertices=None, **params):
    """Smooth a shapely geometry with a subdivision scheme, keeping its type.

    Parameters
    ----------
    geometry : shapely geometry
        LineString, LinearRing, Polygon (exterior and holes), MultiLineString,
        MultiPolygon, GeometryCollection; Points and empty geometries are
        returned unchanged.  Z values are smoothed along with x and y.
    scheme : str or Scheme
        ``"tan4"`` (approximating, shape preserving, the default), ``"dlg"``
        (interpolating: the result passes through every input vertex),
        ``"bspline"`` / ``"chaikin"`` (approximating) ...
    levels : int
        Subdivision steps (each roughly doubles the vertex count).
    fixed_ends : bool
        Open lines keep their first and last vertex exactly, so multi-part
        lines that meet at their ends stay connected.
    corners : float or list of int, optional
        Keep vertices turning by more than this angle (degrees), or the
        listed vertex indices (of each part), as sharp corners.
    preserve_area : bool
        Offset every ring so that it encloses its original area
        (approximating schemes shrink convex shapes).
    max_segment : float, optional
        Choose the levels per part: the fewest for which no segment is longer.
    vertices : int, optional
        Choose the levels per line or ring: the fewest giving at least this
        many vertices.
    **params
        Scheme parameters, e.g. ``w=1/16`` for ``dlg``.

    Returns
    -------
    shapely geometry of the same type.

    Raises
    ------
    GeometryError
        Invalid input polygon, a ring with fewer than 3 distinct vertices, or
        a result that would be invalid (never returned silently).

    References
    ----------
    J. Tan, J. Wang, Z. Shi, "A five-point binary subdivision scheme ...", 2017
    (the ``tan``/``tan4`` schemes); N. Dyn, D. Levin, J. Gregory, "A 4-point
    interpolatory subdivision scheme for curve design", CAGD 4 (1987).

    Examples
    --------
    >>> from shapely.geometry import LineString
    >>> line = smooth(LineString([(0, 0), (1, 1), (2, 0)]), "dlg", levels=2)
    >>> line.geom_type, len(line.coords), line.coords[0], line.coords[-1]
    ('LineString', 9, (0.0, 0.0), (2.0, 0.0))
    """
    try:
        from shapely.geometry.base import BaseGeometry
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ParameterError("subdiv.gis needs shapely: pip install 'subdiv[gis]'") from exc
    if not isinstance(geometry, BaseGeometry):
        raise GeometryError(f"expected a shapely geometry, got {type(geometry).__name__}")
    opts = dict(scheme=resolve_scheme(scheme, params), levels=levels, fixed_ends=fixed_ends,
                corners=corners, preserve_area=preserve_area, max_segment=max_segment, vertices=vertices)
    check_input(geometry)
    if geometry.geom_type == "GeometryCollection":
        for part in geometry.geoms:
            check_input(part)
    out = _smooth_geom(geometry, opts)
    check_output(out)
    if out.geom_type == "GeometryCollection":
        for i, part in enumerate(out.geoms):
            check_output(part, f"part {i}: ")
    return out


def area_change(before, after) -> float:
    """Relative change of enclosed area, ``(A_after - A_before) / A_before`` (0 for no area).

    >>> from shapely.geometry import box
    >>> area_change(box(0, 0, 2, 2), box(0, 0, 2, 1))
    -0.5
    """
    a0 = before.area
    return 0.0 if a0 == 0 else (after.area - a0) / a0
