"""Exact surfaces of revolution: torus, cylinder, elliptic tube; factors checked by an independent derivation."""

import math

import numpy as np
import pytest

import subdiv
from subdiv.errors import ParameterError
from subdiv.surface import refine
from subdiv.surface.factors import circle_factors
from subdiv.surface.revolution import (conic_revolution, cylinder, cylinder_distance, factors, polygon_alpha, revolve, torus,
                                       torus_distance, trig_scheme)

trimesh = pytest.importorskip("trimesh")


def T(r, x, h):
    """Trigonometric B-spline by the recurrence of SPEC section 2, point by point (test's own code)."""
    if r == 1:
        return 1.0 if 0 <= x < h else 0.0
    return (math.sin(x) * T(r - 1, x, h) + math.sin(r * h - x) * T(r - 1, x - h, h)) / math.sin((r - 1) * h)


def factor_by_formula(N, level, normalize):
    """|lambda_k| and sigma_k from the weights: the even rule applied to e^{i j theta}.

    p_{2i} = sum_m eta_m p_{i-2+m} with p_j = e^{i j theta} gives
    e^{i i theta} sum_m eta_m e^{i (m-2) theta}; the modulus of that sum is the
    circle factor, the plain sum the constant factor.
    """
    h = math.pi / N / 2 ** level
    theta = 2 * math.pi / N / 2 ** level
    eta = [T(5, (4 - i) * h + h / 4, h) for i in range(5)]
    s = sum(eta)
    lam = abs(sum(e * complex(math.cos((m - 2) * theta), math.sin((m - 2) * theta)) for m, e in enumerate(eta)))
    return (lam / s, 1.0) if normalize else (lam, s)


@pytest.mark.parametrize("N,normalize", [(5, True), (6, True), (12, True), (7, False), (16, False)])
def test_factors_match_the_weight_formula(N, normalize):
    s = trig_scheme(N, normalize)
    f, c = circle_factors(s, N, 4)
    lam = [factor_by_formula(N, k, normalize) for k in range(4)]
    assert f == pytest.approx(math.prod(x for x, _ in lam), rel=1e-12)
    assert c == pytest.approx(math.prod(y for _, y in lam), rel=1e-12)


@pytest.mark.parametrize("N", [5, 6, 9, 24])
@pytest.mark.parametrize("levels", [0, 3, None])
def test_design_factors_agree_with_the_engine_measurement(N, levels):
    # Two methods for one number: the closed form of subdiv.conics that the
    # designs use (normalised weights) and the engine run on a unit arc.
    closed_form, one = factors(N, levels)
    measured, c = circle_factors(trig_scheme(N), N, levels)
    assert one == 1.0 and c == pytest.approx(1.0, abs=1e-14)
    assert closed_form == pytest.approx(measured, rel=1e-13)
    if levels is not None:
        expected = math.prod(factor_by_formula(N, k, True)[0] for k in range(levels))
        assert closed_form == pytest.approx(expected, rel=1e-12)


def test_hexagon_factor_closed_form():
    # Level 0, N = 6, alpha = pi/6, normalised: the factor of one step from the
    # weights (derived by hand from eta_0 = sin^4(3h/4)/(sin h sin 2h sin 3h sin 4h)
    # and the recurrence) must equal the ratio of the radii of a refined hexagon.
    f, _ = circle_factors(trig_scheme(6), 6, 1)
    t = 2 * np.pi * np.arange(6) / 6
    out = trig_scheme(6).refine(np.stack([np.cos(t), np.sin(t)], 1), 1)
    assert np.allclose(np.hypot(out[:, 0], out[:, 1]), f, rtol=0, atol=1e-15)
    assert f == pytest.approx(factor_by_formula(6, 0, True)[0], rel=1e-13)


@pytest.mark.parametrize("sides,levels,normalize", [((5, 5), 1, True), ((24, 16), 4, True), ((7, 9), 6, True),
                                                    ((8, 6), 5, False), ((6, 12), 0, True)])
def test_torus_points_on_the_exact_torus(sides, levels, normalize):
    R, r = 2.5, 0.75
    d = torus(R, r, sides, levels, normalize)
    g = d.refine()
    assert g.shape == (sides[0] << levels, sides[1] << levels, 3)
    assert torus_distance(g, R, r).max() < 1e-10
    if levels:
        # The control grid itself is not on the torus: the compensation is doing the work.
        assert torus_distance(d.grid, R, r).max() > 1e-2


def test_uncompensated_samples_miss_the_torus():
    # Sampling the torus itself and refining shrinks it: the error the design removes.
    n, m, R, r = 12, 8, 3.0, 1.0
    u, v = np.meshgrid(2 * np.pi * np.arange(n) / n, 2 * np.pi * np.arange(m) / m, indexing="ij")
    G = np.stack([(R + r * np.cos(v)) * np.cos(u), (R + r * np.cos(v)) * np.sin(u), r * np.sin(v)], -1)
    out = refine(G, 3, trig_scheme(n), trig_scheme(m), True, True)
    assert torus_distance(out, R, r).max() > 0.05


def test_limit_design_converges_at_rate_four():
    d = torus(3, 1, (8, 6), None)
    errs = [torus_distance(d.refine(k), 3, 1).max() for k in (3, 5, 7)]
    # Non-stationary weights approach their limit like 4^-k, so do the radii.
    assert 1 / 20 < errs[1] / errs[0] < 1 / 12 and 1 / 20 < errs[2] / errs[1] < 1 / 12
    with pytest.raises(ParameterError, match="needs an explicit number of levels"):
        d.refine()


def test_elliptic_tube_by_revolve():
    # Revolution of an ellipse profile: the affine image of a circle, compensated per direction.
    R, a, b, M, N, K = 4.0, 1.0, 0.5, 9, 10, 3
    sv = trig_scheme(M)
    f_v, c_v = circle_factors(sv, M, K)
    th = 2 * np.pi * np.arange(M) / M
    d = revolve(np.stack([R / c_v + a / f_v * np.cos(th), b / f_v * np.sin(th)], 1), N, K, sv, closed_v=True)
    g = d.refine()
    rho, z = np.hypot(g[..., 0], g[..., 1]), g[..., 2]
    assert np.abs(((rho - R) / a) ** 2 + (z / b) ** 2 - 1).max() < 1e-12


@pytest.mark.parametrize("levels", [2, 5])
def test_tilted_ellipse_revolution(levels):
    c0, a, b, rot = (4.0, -1.0), 1.2, 0.5, 0.7
    g = conic_revolution(c0, (a, b), rot, (9, 8), levels).refine()
    rho, z = np.hypot(g[..., 0], g[..., 1]) - c0[0], g[..., 2] - c0[1]
    u = (math.cos(rot) * rho + math.sin(rot) * z) / a
    v = (-math.sin(rot) * rho + math.cos(rot) * z) / b
    assert np.abs(u ** 2 + v ** 2 - 1).max() < 1e-12
    with pytest.raises(ParameterError, match="the ellipse reaches rho = -0.2 <= 0"):
        conic_revolution((1.0, 0.0), (1.2, 0.5), 0.0)


def test_cylinder_exact_with_pinned_ends():
    d = cylinder(1.5, 4.0, 7, 3, levels=4)
    g = d.refine()
    assert cylinder_distance(g, 1.5).max() < 1e-12
    assert g[:, 0, 2] == pytest.approx(0.0, abs=1e-15) and g[:, -1, 2] == pytest.approx(4.0, abs=1e-14)
    assert (np.diff(g[0, :, 2]) > 0).all()


@pytest.mark.parametrize("call,msg", [
    (lambda: torus(1, 2), "minor radius 2 must be smaller than the major radius 1"),
    (lambda: torus(-1, 0.5), "major radius must be a finite positive number, got -1"),
    (lambda: torus(3, float("nan")), "minor radius must be a finite positive number, got nan"),
    (lambda: torus(3, "x"), "minor radius must be a number, got 'x'"),
    (lambda: torus(3, 1, (4, 8)), "sides around the axis must be at least 5"),
    (lambda: torus(3, 1, (8, 3)), "sides around the tube must be at least 5"),
    (lambda: torus(3, 1, (8.5, 8)), "sides around the axis must be an integer, got 8.5"),
    (lambda: torus(3, 1, 8), "sides must be a pair"),
    (lambda: torus(3, 1, (8, 8), -2), "levels must be a non-negative integer"),
    (lambda: cylinder(1, 1, 8, 1), "rows must be an integer >= 2, got 1"),
    (lambda: revolve([[1, 0, 0]], 8, 1, trig_scheme(8)), "profile must have shape (M, 2)"),
    (lambda: polygon_alpha(2), "sides must be at least 5"),
])
def test_bad_designs(call, msg):
    with pytest.raises(subdiv.SubdivError) as exc:  # ParameterError, LevelsError for levels
        call()
    assert msg in str(exc.value)


def test_factor_refuses_a_scheme_without_circles():
    with pytest.raises(ParameterError, match="scheme 'bspline' does not map a regular 8-gon to a regular polygon"):
        circle_factors(subdiv.scheme("bspline"), 8, 2)


@pytest.mark.parametrize("ext", ["obj", "glb"])
def test_cli_torus_every_point_on_the_torus(cli, tmp_path, ext):
    out, ctl = tmp_path / f"t.{ext}", tmp_path / "c.npy"
    r = cli("torus", "--major", "3", "--minor", "1/2", "--sides", "10", "6", "--levels", "4",
            "--control", str(ctl), "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert "160x96 points, max distance to the exact torus" in r.stderr
    mesh = trimesh.load(str(out), force="mesh", process=False)
    V = np.asarray(mesh.vertices)
    assert len(V) == 160 * 96
    # OBJ keeps float64 exactly; glTF is float32 by specification.
    assert torus_distance(V, 3, 0.5).max() < (1e-10 if ext == "obj" else 1e-6)
    assert mesh.is_watertight and mesh.euler_number == 0
    assert np.load(ctl).shape == (10, 6, 3)


def test_cli_torus_bad_input(cli, tmp_path):
    out = tmp_path / "t.obj"
    for args, msg in [(["--major", "1", "--minor", "2"], "must be smaller than the major radius"),
                      (["--major", "3", "--minor", "1", "--sides", "4", "8"], "sides around the axis must be at least 5"),
                      (["--major", "3", "--minor", "1", "--levels", "30"], "over the cap"),
                      (["--major", "3", "--minor", "1", "--control", str(tmp_path / "c.obj")],
                       "the control grid is written as .json or .npy"),
                      (["--major", "pi", "--minor", "zz"], "zz")]:
        r = cli("torus", *args, "-o", str(out))
        assert r.returncode == 1 and msg in r.stderr and r.stderr.count("\n") == 1, (args, r.stderr)
        assert list(tmp_path.iterdir()) == []
