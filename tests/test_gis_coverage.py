"""smooth_coverage: shared edges smoothed once, no gaps, no overlaps (3x3 grid with wavy shared edges)."""

import numpy as np
import pytest

pytest.importorskip("shapely")
from shapely import union_all  # noqa: E402
from shapely.geometry import Polygon, box  # noqa: E402

from subdiv.errors import ParameterError  # noqa: E402
from subdiv.gis import GeometryError, smooth, smooth_coverage  # noqa: E402
from subdiv.gis.topology import find_nodes  # noqa: E402


def wavy_grid(n=3, inner=4, jitter=0.05, seed=0):
    """n x n unit cells; interior edges carry `inner` jittered vertices, outer edges straight ones."""
    rng = np.random.default_rng(seed)
    edges = {}

    def edge(a, b):
        key = (a, b) if a < b else (b, a)
        if key not in edges:
            (x0, y0), (x1, y1) = key
            t = np.linspace(0, 1, inner + 2)[1:-1]
            pts = np.column_stack([x0 + t * (x1 - x0), y0 + t * (y1 - y0)])
            outer = (x0 == x1 and x0 in (0, n)) or (y0 == y1 and y0 in (0, n))
            if not outer:
                normal = np.array([y1 - y0, x0 - x1], float)
                pts = pts + rng.uniform(-jitter, jitter, (inner, 1)) * normal
            edges[key] = [key[0], *map(tuple, pts), key[1]]
        pts = edges[key]
        return pts if key == (a, b) else pts[::-1]

    cells = []
    for j in range(n):
        for i in range(n):
            c = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
            ring = []
            for a, b in zip(c, c[1:] + c[:1]):
                ring += edge(a, b)[:-1]
            cells.append(Polygon(ring))
    return cells


def test_grid_is_a_clean_coverage_to_start_with():
    cells = wavy_grid()
    assert union_all(cells).area == pytest.approx(9, abs=1e-12)
    assert sum(c.area for c in cells) == pytest.approx(9, abs=1e-12)


@pytest.mark.parametrize("scheme", ["tan4", "bspline", "dlg"])
def test_grid_coverage_has_no_gaps_or_overlaps(scheme):
    cells = wavy_grid()
    out = smooth_coverage(cells, scheme, levels=4, corners=80)
    assert len(out) == 9 and all(g.is_valid for g in out)
    union = union_all(out)
    # outer corners are kept and outer arcs are straight, so the union is still the 3x3 square
    assert union.geom_type == "Polygon" and len(union.interiors) == 0
    assert union.area == pytest.approx(9, abs=1e-9)
    assert sum(g.area for g in out) == pytest.approx(9, abs=1e-9)  # no overlaps, no gaps
    for i in range(9):
        for j in range(i + 1, 9):
            assert out[i].intersection(out[j]).area == pytest.approx(0, abs=1e-12)
    # shared arcs are identical: neighbours 0 and 1 share the boundary x ~ 1 between y = 0 and y = 1
    shared = out[0].intersection(out[1])
    assert shared.length > 1.0 and shared.geom_type in ("LineString", "MultiLineString")
    assert len(out[4].exterior.coords) > 8 * len(cells[4].exterior.coords)  # really smoothed


def test_smoothing_cells_one_by_one_would_open_gaps():
    # the failure mode smooth_coverage exists for; shows the test above can fail
    cells = wavy_grid()
    one_by_one = [smooth(c, "tan4", levels=4, corners=80) for c in cells]
    assert abs(sum(g.area for g in one_by_one) - union_all(one_by_one).area) > 1e-4 or \
        union_all(one_by_one).area < 9 - 1e-4


def test_nodes_of_the_grid():
    cells = wavy_grid(inner=0)
    rings = [[tuple(p) for p in np.asarray(c.exterior.coords)[:-1]] for c in cells]
    nodes = find_nodes(rings)
    # interior crossings (degree 4) and boundary T-junctions (degree 3); not the 4 outer corners
    expect = {(i, j) for i in range(4) for j in range(4)} - {(0, 0), (3, 0), (0, 3), (3, 3)}
    assert nodes == {(float(x), float(y)) for x, y in expect}


def test_island_without_nodes_is_a_closed_ring_and_order_is_kept():
    a, b, lone = box(0, 0, 1, 1), box(1, 0, 2, 1), box(5, 5, 6, 6)
    out = smooth_coverage([lone, a, b], "chaikin", levels=3)
    alone = smooth(lone, "chaikin", levels=3)
    assert out[0].equals_exact(alone, 0)
    assert out[1].intersection(out[2]).length == pytest.approx(1.0)


def test_holes_and_multipolygons_in_a_coverage():
    rng = np.random.default_rng(1)
    t = np.linspace(0, 2 * np.pi, 9, endpoint=False)
    r = 1 + 0.3 * rng.random(9)
    ring = np.column_stack([r * np.cos(t) + 2.1234567, r * np.sin(t) + 2.7654321])
    outer = Polygon([(0, 0), (5, 0), (5, 5), (0, 5)], [ring])
    inner = Polygon(np.roll(ring, -3, axis=0)[::-1])  # same ring, other start, other direction
    far = box(10, 10, 11, 11).union(box(12, 10, 13, 11))
    out = smooth_coverage([outer, inner, far], "tan4", levels=3)
    assert out[2].geom_type == "MultiPolygon"
    assert out[0].interiors[0].equals(out[1].exterior)  # the hole is the island's boundary
    hole, island = (set(map(tuple, np.asarray(r.coords))) for r in (out[0].interiors[0], out[1].exterior))
    assert hole == island  # bit for bit, though shapely runs holes and shells in opposite directions
    assert (out[0].area + out[1].area) == pytest.approx(union_all(out[:2]).area, abs=1e-9)


def test_coverage_bad_input():
    with pytest.raises(GeometryError, match="polygon 1: expected a Polygon or MultiPolygon, got LineString"):
        from shapely.geometry import LineString

        smooth_coverage([box(0, 0, 1, 1), LineString([(0, 0), (1, 1)])])
    with pytest.raises(GeometryError, match=r"polygon 0: input Polygon is invalid"):
        smooth_coverage([Polygon([(0, 0), (2, 2), (2, 0), (0, 2)])])
    with pytest.raises(ParameterError, match="preserve_area cannot be used with a coverage"):
        smooth_coverage([box(0, 0, 1, 1)], preserve_area=True)
    with pytest.raises(ParameterError, match="coverage corners must be an angle in degrees, got \\[0\\]"):
        smooth_coverage([box(0, 0, 1, 1)], corners=[0])
