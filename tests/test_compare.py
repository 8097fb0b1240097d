"""Closeness to the control polygon and curvature.

Expected values: closed forms (square corners, cubic B-spline limit points
(P_{i-1} + 4 P_i + P_{i+1})/6, curvature of circles and parabolas) and a second
method in the test (scipy's directed Hausdorff distance on dense samples).
"""

import math

import numpy as np
import pytest
from scipy.spatial.distance import directed_hausdorff

import subdiv
from subdiv.compare import (closeness, curvature, curvature_comb, hausdorff_to_polygon,
                            max_vertex_distance)
from subdiv.errors import PointsError

SQUARE = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], float)


def dense(P, closed, per_edge=400):
    P = np.asarray(P, float)
    Q = np.roll(P, -1, 0) if closed else P[1:]
    A = P if closed else P[:-1]
    t = np.linspace(0, 1, per_edge, endpoint=False)
    pts = (A[:, None] + t[None, :, None] * (Q - A)[:, None]).reshape(-1, P.shape[1])
    return np.vstack([pts, P[-1:]])


def test_hausdorff_matches_scipy_on_dense_samples():
    rng = np.random.default_rng(3)
    for _ in range(5):
        P = rng.normal(size=(6, 2))
        C = P + 0.2 * rng.normal(size=(6, 2))
        a, b = dense(C, True), dense(P, True)
        expected = max(directed_hausdorff(a, b)[0], directed_hausdorff(b, a)[0])
        assert hausdorff_to_polygon(C, P, closed=True) == pytest.approx(expected, abs=5e-3)


def test_hausdorff_closed_forms():
    # Offset segment: every point is exactly h away.
    assert hausdorff_to_polygon([[0, 0.5], [3, 0.5]], [[0, 0], [3, 0]], closed=False) == pytest.approx(0.5)
    assert hausdorff_to_polygon(SQUARE, SQUARE) == 0.0
    # A polygon vertex far from a short curve: the polygon->curve direction dominates.
    assert hausdorff_to_polygon([[0, 0], [1, 0]], [[0, 0], [1, 0], [1, 5]], closed=False) == pytest.approx(5.0)


def test_cubic_bspline_vertex_distance_is_the_limit_point_formula():
    C = subdiv.scheme("bspline", degree=3).refine(SQUARE, 8)
    limit = (SQUARE[-1] + 4 * SQUARE[0] + SQUARE[1]) / 6  # (2/3, 2/3) for the corner at 0
    assert max_vertex_distance(C, SQUARE) == pytest.approx(np.linalg.norm(limit - SQUARE[0]), rel=1e-4)


def test_closeness_rows_and_paper_claim_against_bspline():
    rows = closeness(SQUARE, levels=7)
    assert [r.scheme for r in rows] == ["tan4", "dfh", "bspline(degree=3)"]
    by = {r.scheme: r for r in rows}
    # Square corners: the cubic B-spline's distance is 2 sqrt(2)/3 (limit point above); scheme (5)
    # sits closer, as seed 000 claims for B-splines.
    assert by["bspline(degree=3)"].max_vertex_distance == pytest.approx(2 * math.sqrt(2) / 3, rel=1e-3)
    assert by["tan4"].hausdorff < by["bspline(degree=3)"].hausdorff
    # each Hausdorff distance is at least the vertex distance (a vertex is a polygon point)
    assert all(r.hausdorff >= r.max_vertex_distance - 1e-12 for r in rows)
    assert rows[0].to_dict()["scheme"] == "tan4"


def test_closeness_bad_input():
    with pytest.raises(PointsError, match="at least 2 points"):
        closeness([[0, 0]])
    with pytest.raises(PointsError, match="different dimensions"):
        hausdorff_to_polygon([[0, 0, 0], [1, 1, 1]], SQUARE)
    with pytest.raises(subdiv.UnknownSchemeError):
        closeness(SQUARE, schemes=[("nope", {})])


def test_curvature_of_circle_parabola_and_sign():
    t = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    assert np.allclose(curvature(np.c_[2 * np.cos(t), 2 * np.sin(t)]), 0.5, rtol=1e-5)
    assert np.allclose(curvature(np.c_[2 * np.cos(t), -2 * np.sin(t)]), -0.5, rtol=1e-5)  # clockwise
    x = np.linspace(-1, 1, 2001)
    k = curvature(np.c_[x, x ** 2], closed=False)
    exact = 2 / (1 + 4 * x ** 2) ** 1.5
    assert np.allclose(k[2:-2], exact[2:-2], rtol=1e-4)


def test_curvature_of_refined_regular_polygon_is_nearly_constant():
    n = 8
    t = 2 * np.pi * np.arange(n) / n
    C = subdiv.scheme("tan4").refine(np.c_[np.cos(t), np.sin(t)], 7)
    k = curvature(C)
    r = np.hypot(C[:, 0], C[:, 1])
    # a symmetric scheme on a regular polygon gives a near-circle: curvature ~ 1/radius everywhere
    assert k.min() > 0 and np.ptp(k) / k.mean() < 0.05
    assert k.mean() == pytest.approx(1 / r.mean(), rel=0.02)


def test_curvature_comb_teeth():
    t = np.linspace(0, 2 * np.pi, 256, endpoint=False)
    C = np.c_[np.cos(t), np.sin(t)]
    base, tip = curvature_comb(C, scale=0.5)
    assert np.allclose(base, C)
    assert np.allclose(np.linalg.norm(tip - base, axis=1), 0.5, rtol=1e-3)  # scale * |kappa|
    assert np.all(np.hypot(*tip.T) > 1)  # outward on a counter-clockwise convex curve
    _, tip = curvature_comb(C)
    assert np.linalg.norm(tip - C, axis=1).max() == pytest.approx(0.1 * math.hypot(2, 2), rel=1e-2)


def test_curvature_bad_input():
    with pytest.raises(PointsError, match=r"planar points of shape \(m, 2\)"):
        curvature(np.zeros((5, 3)))
    with pytest.raises(PointsError, match="repeated consecutive points at i = 1"):
        curvature([[0, 0], [1, 0], [1, 0], [2, 0], [3, 1]], closed=False)
    with pytest.raises(PointsError, match="at least 3 points"):
        curvature([[0, 0], [1, 1]])
