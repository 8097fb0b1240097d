"""Coverages: adjacent polygons whose shared boundaries are smoothed once.

Smoothing each polygon on its own moves a shared edge twice, differently,
which opens gaps and slivers.  Instead the rings are cut into *arcs* at the
*nodes* of the coverage graph (vertices with other than two distinct
neighbours, i.e. where three or more polygons meet or a boundary leaves a
shared edge, plus kept corners); each distinct arc is smoothed once as an open
curve with fixed ends and every ring is reassembled from its arcs.  A ring
without nodes (an island, a free hole) is smoothed as a closed ring, once for
the hole and the island that fills it.

Shared boundaries must share their vertices exactly (``shapely.set_precision``
or ``shapely.node`` prepare data that does not).
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from ..errors import ParameterError
from .clean import clean
from .corners import turning_angles
from .curves import resolve_scheme, smooth_coords
from .errors import GeometryError
from .validity import check_input, check_output


def _rings_of(poly):
    return [poly.exterior, *poly.interiors]


def _parts(g):
    return list(g.geoms) if g.geom_type == "MultiPolygon" else [g]


def find_nodes(rings, corners=None) -> set:
    """Vertex keys (coordinate tuples) that end arcs.

    ``rings`` are lists of coordinate tuples without the closing repeat.
    """
    neighbours = defaultdict(set)
    for r in rings:
        for i, v in enumerate(r):
            neighbours[v].add(r[i - 1])
            neighbours[v].add(r[(i + 1) % len(r)])
    nodes = {v for v, nb in neighbours.items() if len(nb) != 2}
    if corners is not None:
        for r in rings:
            ang = turning_angles(np.array(r), closed=True)
            nodes.update(v for v, a in zip(r, ang) if a > corners)
    return nodes


def smooth_coverage(polygons, scheme="tan4", levels: int = 4, corners=None, max_segment=None,
                    preserve_area: bool = False, **params) -> list:
    """Smooth a polygon coverage so that shared boundaries stay identical.

    Parameters
    ----------
    polygons : sequence of shapely Polygon or MultiPolygon
        Adjacent polygons (districts, parcels ...); shared boundaries must
        have the same vertices in both polygons.
    scheme, levels, max_segment, **params
        As for :func:`subdiv.gis.smooth`; ``max_segment`` chooses the levels
        arc by arc.
    corners : float, optional
        Turning angle (degrees) above which a vertex is kept; a vertex that
        is a corner of any ring is kept in all.
    preserve_area : bool
        Not available: an area offset would move shared arcs differently for
        the two neighbours.  Use :func:`subdiv.gis.area_change` to measure.

    Returns
    -------
    list of shapely geometries, in the order given.

    Raises
    ------
    GeometryError
        Invalid input, or smoothed polygons that are invalid or overlap.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> a, b = smooth_coverage([box(0, 0, 1, 1), box(1, 0, 2, 1)], "chaikin", levels=2)
    >>> round(a.intersection(b).length, 12), a.overlaps(b)
    (1.0, False)
    """
    from shapely import geometry as sg
    from shapely.strtree import STRtree

    if preserve_area:
        raise ParameterError("preserve_area cannot be used with a coverage: offsetting a shared arc would "
                             "open gaps; measure the change with subdiv.gis.area_change instead")
    if corners is not None and (isinstance(corners, bool) or not isinstance(corners, (int, float))):
        raise ParameterError(f"coverage corners must be an angle in degrees, got {corners!r}")
    if corners is not None and not 0 <= corners < 180:
        raise ParameterError(f"corners angle must be in [0, 180) degrees, got {corners!r}")
    s = resolve_scheme(scheme, params)
    polygons = list(polygons)
    rings = []  # (polygon index, part index, ring index, vertex keys)
    for k, g in enumerate(polygons):
        if not hasattr(g, "geom_type") or g.geom_type not in ("Polygon", "MultiPolygon"):
            raise GeometryError(f"polygon {k}: expected a Polygon or MultiPolygon, got "
                                f"{getattr(g, 'geom_type', type(g).__name__)}")
        check_input(g, f"polygon {k}: ")
        if g.is_empty:
            continue
        for j, part in enumerate(_parts(g)):
            for m, ring in enumerate(_rings_of(part)):
                P, _ = clean(np.asarray(ring.coords), closed=True)
                rings.append((k, j, m, [tuple(p) for p in P]))
    nodes = find_nodes([r[3] for r in rings], corners)
    arcs: dict = {}

    def arc_points(keys):
        keys = tuple(keys)
        canon = min(keys, keys[::-1])
        if canon not in arcs:
            arcs[canon] = smooth_coords(np.array(canon), s, levels, closed=False, max_segment=max_segment)
        out = arcs[canon]
        return out if canon == keys else out[::-1]

    def ring_points(keys):
        # A hole and the island filling it are the same ring, possibly started elsewhere and run
        # the other way: smooth one canonical copy so both get bit-identical coordinates.
        i0 = keys.index(min(keys))
        fwd = tuple(keys[i0:] + keys[:i0])
        bwd = (fwd[0],) + fwd[:0:-1]
        canon = min(fwd, bwd)
        if canon not in rings_done:
            rings_done[canon] = smooth_coords(np.array(canon), s, levels, closed=True, max_segment=max_segment)
        out = rings_done[canon]
        return out if canon == fwd else out[::-1]

    rings_done: dict = {}
    done = defaultdict(dict)
    for k, j, m, keys in rings:
        at = [i for i, v in enumerate(keys) if v in nodes]
        if not at:
            R = ring_points(keys)
        else:
            rolled = keys[at[0]:] + keys[:at[0]] + [keys[at[0]]]
            cuts = [i - at[0] for i in at] + [len(keys)]
            pieces = [arc_points(rolled[a:b + 1]) for a, b in zip(cuts, cuts[1:])]
            R = np.vstack([pieces[0]] + [p[1:] for p in pieces[1:]])[:-1]
        done[k][(j, m)] = np.vstack([R, R[:1]])
    out = []
    for k, g in enumerate(polygons):
        if g.is_empty:
            out.append(g)
            continue
        parts = []
        for j, part in enumerate(_parts(g)):
            n_holes = len(part.interiors)
            parts.append(sg.Polygon(done[k][(j, 0)], [done[k][(j, m)] for m in range(1, n_holes + 1)]))
        res = sg.MultiPolygon(parts) if g.geom_type == "MultiPolygon" else parts[0]
        check_output(res, f"polygon {k}: ")
        out.append(res)
    tree = STRtree(out)
    for i, g in enumerate(out):
        for j in tree.query(g, predicate="overlaps"):
            if j > i:
                raise GeometryError(f"polygons {i} and {int(j)} overlap after smoothing; use fewer levels or "
                                    f"an interpolating scheme such as dlg")
    return out
