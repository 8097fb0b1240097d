"""Trigonometric B-splines and the Siddiqi-Younis weights (seed 001, SPEC sections 2-3).

Expected values come from methods written here: the paper's recurrence
evaluated literally (unscaled, math.sin), the closed forms of the first and
last pieces derived by hand, the explicit formula of the cardinal B-spline,
and mpmath at 50 digits for the deep-level defects.
"""

import math
from fractions import Fraction as F
from math import comb, factorial

import mpmath
import numpy as np
import pytest

import subdiv
from subdiv import ParameterError
from subdiv.catalog.siddiqi_ahmad import EVEN as SA_PAPER
from subdiv.trig import (positive_limit, raw_weight_sum, tspline, tspline_scaled, tspline_sympy,
                         weight_defects, weight_series, weights)


def T_naive(x, h, r):
    """Eq. (3.1) of the paper, literally."""
    if r == 1:
        return 1.0 if 0 <= x < h else 0.0
    return (math.sin(x) * T_naive(x, h, r - 1) + math.sin(r * h - x) * T_naive(x - h, h, r - 1)) / math.sin((r - 1) * h)


def cardinal_bspline(s, r):
    """Order-r cardinal B-spline by its explicit truncated-power formula."""
    if r == 1:
        return 1.0 if 0 <= s < 1 else 0.0
    return sum((-1) ** j * comb(r, j) * max(s - j, 0.0) ** (r - 1) for j in range(r + 1)) / factorial(r - 1)


def sa_weights():
    return [float(c) for c in SA_PAPER]


# -- the splines --------------------------------------------------------------
@pytest.mark.parametrize("r", [1, 2, 3, 4, 5, 6])
@pytest.mark.parametrize("h", [0.05, 0.3, 0.55])
def test_tspline_matches_the_recurrence(r, h):
    if (r - 1) * h >= math.pi:
        pytest.skip("outside the spline's range")
    xs = np.linspace(-0.5 * h, (r + 0.5) * h, 57)
    got = tspline(xs, h, r)
    want = np.array([T_naive(x, h, r) for x in xs])
    assert np.allclose(got, want, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("r", [2, 3, 5])
def test_support_and_symmetry(r):
    h = 0.4
    inside = np.linspace(0.01, r * h - 0.01, 101)
    assert np.all(tspline(inside, h, r) > 0)
    assert np.all(tspline(np.array([-1e-9, -h, r * h, r * h + 0.3]), h, r) == 0)
    assert np.allclose(tspline(inside, h, r), tspline(r * h - inside, h, r), rtol=1e-13)


def test_partition_of_unity_where_it_holds():
    x = np.linspace(0, 1, 13)
    # order 1: exactly one indicator is 1
    assert np.all(sum(tspline(x + 0.3 - j * 0.3, 0.3, 1) for j in range(-5, 6)) == 1)
    # odd orders: constants lie in the spline space, so the shifted sum is a constant,
    # but not 1; order 5 at h = pi/12 on the grid s + 1/4 is the SPEC's 3 - sqrt(3)
    h = math.pi / 12
    for r in (3, 5):
        sums = sum(tspline(x * h + r * h - j * h, h, r) for j in range(-1, 2 * r))
        assert np.ptp(sums) < 1e-14 and abs(sums[0] - 1) > 1e-3
    s5 = sum(tspline(0.25 * h + j * h, h, 5) for j in range(5))
    assert abs(float(s5) - (3 - math.sqrt(3))) < 1e-14
    # even order: constants are not in the space, the sum varies
    sums = sum(tspline(x * h + 4 * h - j * h, h, 4) for j in range(-1, 8))
    assert np.ptp(sums) > 1e-4


@pytest.mark.parametrize("r", [1, 3, 5, 7])
def test_h_to_zero_is_the_cardinal_bspline(r):
    s = np.linspace(-0.5, r + 0.5, 41)
    want = np.array([cardinal_bspline(v, r) for v in s])
    # (the truncated-power reference itself cancels to ~1e-13 near the right end)
    assert np.allclose(tspline_scaled(s, 0.0, r), want, atol=1e-12)
    assert np.allclose(tspline_scaled(s, 1e-9, r), want, atol=1e-12)
    # the scaled form stays finite and accurate where x = s h underflows to tiny numbers
    assert np.allclose(tspline_scaled(s, 1e-200, r), tspline_scaled(s, 0.0, r), rtol=1e-15, atol=0)


def test_sympy_form_is_the_paper_formula():
    import sympy

    expr, x, h = tspline_sympy(5)
    eta0 = sympy.sin(3 * h / 4) ** 4 / (sympy.sin(h) * sympy.sin(2 * h) * sympy.sin(3 * h) * sympy.sin(4 * h))
    assert sympy.simplify(expr.subs(x, 4 * h + h / 4) - eta0) == 0
    for hv in (0.1, 0.6):
        for xv in (0.3, 1.7, 2.5, 4.1):
            assert abs(float(expr.subs({h: hv, x: xv * hv})) - T_naive(xv * hv, hv, 5)) < 1e-13


def test_spline_errors():
    with pytest.raises(ParameterError, match="order must be a positive integer"):
        tspline(0.1, 0.1, 0)
    with pytest.raises(ParameterError, match="finite and >= 0"):
        tspline(0.1, -0.1)
    with pytest.raises(ParameterError, match=r"needs \(order-1\)\*h < pi"):
        tspline(0.1, math.pi / 4)
    with pytest.raises(ParameterError, match="needs h > 0"):
        tspline(0.1, 0.0)
    with pytest.raises(ParameterError, match="must be a number"):
        tspline_scaled(0.1, "wide")


# -- the weights --------------------------------------------------------------
@pytest.mark.parametrize("alpha", [math.pi / 180, math.pi / 20, math.pi / 12, 0.7])
@pytest.mark.parametrize("k", [0, 1, 3])
def test_raw_weights_match_the_closed_forms(alpha, k):
    h = alpha / 2 ** k
    D = math.sin(h) * math.sin(2 * h) * math.sin(3 * h) * math.sin(4 * h)
    w = weights(alpha, k, normalize=False)
    assert w[0] == pytest.approx(math.sin(3 * h / 4) ** 4 / D, rel=1e-13)   # the paper's eta_0
    assert w[4] == pytest.approx(math.sin(h / 4) ** 4 / D, rel=1e-12)       # first piece of T^5
    for i in range(5):
        assert w[i] == pytest.approx(T_naive((4 - i) * h + h / 4, h, 5), rel=1e-12)


@pytest.mark.parametrize("alpha", [0.1, math.pi / 6, 1.2])
def test_normalised_weights_sum_to_one_and_keep_the_ratios(alpha):
    w = weights(alpha)
    assert math.fsum(w) == pytest.approx(1, abs=1e-15)
    raw = [T_naive((4 - i) * alpha + alpha / 4, alpha, 5) if alpha < math.pi / 4 else None for i in range(5)]
    if raw[0] is not None:
        total = math.fsum(raw)
        assert np.allclose(w, [r / total for r in raw], rtol=1e-13)


def test_normalised_weights_exist_past_pi_over_4():
    # raw weights blow up at pi/4; the normalised ones are smooth there
    a, b = weights(math.pi / 4 - 1e-7), weights(math.pi / 4 + 1e-7)
    assert np.allclose(a, b, atol=1e-6) and all(c > 0 for c in a)


def test_weight_series_leading_terms_are_siddiqi_ahmad():
    for normalize in (True, False):
        c = weight_series(4, normalize)
        assert [row[0] for row in c] == list(SA_PAPER)
    # normalised weights sum to 1 for every h, so every higher coefficient sums to 0
    c = weight_series(6, True)
    assert all(sum(row[n] for row in c) == 0 for n in range(1, 6))
    # the raw sum is not 1: its h^2 term is positive
    assert sum(row[1] for row in weight_series(2, False)) > 0


def test_weight_series_matches_the_float_weights():
    for h in (0.01, 0.04, 0.1):
        for normalize in (True, False):
            c = weight_series(14, normalize)
            series = [sum(float(cn) * h ** (2 * n) for n, cn in enumerate(row)) for row in c]
            assert np.allclose(series, weights(h, 0, normalize), rtol=1e-14, atol=0)


@pytest.mark.parametrize("k", [6, 20, 40, 60])
def test_deep_level_defects_are_accurate(k):
    # reference: mpmath, 60 digits, closed forms of eta_0 and eta_4
    mpmath.mp.dps = 60
    alpha = mpmath.mpf(1)
    h = alpha / 2 ** k
    D = mpmath.sin(h) * mpmath.sin(2 * h) * mpmath.sin(3 * h) * mpmath.sin(4 * h)
    want0 = mpmath.sin(3 * h / 4) ** 4 / D - mpmath.mpf(27) / 2048
    want4 = mpmath.sin(h / 4) ** 4 / D - mpmath.mpf(1) / 6144
    d = weight_defects(1.0, k, normalize=False)
    assert d[0] == pytest.approx(float(want0), rel=1e-12)
    assert d[4] == pytest.approx(float(want4), rel=1e-12)


def test_defects_decay_like_four_to_the_minus_k():
    for normalize in (True, False):
        c1 = [float(row[1]) for row in weight_series(2, normalize)]
        for k in (8, 16, 30):
            d, e = weight_defects(0.5, k, normalize), weight_defects(0.5, k + 1, normalize)
            assert np.allclose(np.array(d) / np.array(e), 4, rtol=1e-4)
            # and the constant is the exact h^2 coefficient
            assert np.allclose(np.array(d) / (0.5 / 2 ** k) ** 2, c1, rtol=1e-4)


def test_limits_are_siddiqi_ahmad():
    sa = subdiv.scheme("siddiqi-ahmad").mask()
    # alpha = 0: exactly the exact Siddiqi-Ahmad mask, stationary
    s0 = subdiv.scheme("siddiqi-younis", alpha=0)
    assert s0.stationary and s0.mask(0) == sa and s0.mask(7) == sa and s0.mask(0).is_exact
    # alpha -> 0 and k -> infinity: the floats converge to it
    for alpha, k in ((1e-9, 0), (1e-5, 0), (0.8, 30), (0.3, 64)):
        m = subdiv.scheme("siddiqi-younis", alpha=alpha).mask(k)
        assert (m.start, m.end) == (sa.start, sa.end)
        assert np.allclose(m.to_float(), sa.to_float(), rtol=1e-9, atol=0)


# -- the scheme ---------------------------------------------------------------
def test_mask_layout_follows_spec_rules():
    alpha = math.pi / 12
    w = weights(alpha)
    m = subdiv.scheme("siddiqi-younis", alpha="pi/12").mask(0)
    # SPEC: p_{2i} = sum_m eta_m p_{i-2+m}  =>  a_{4-2m} = eta_m;  p_{2i+1} = sum_m eta_{4-m} p_{i-2+m}
    for i in range(5):
        assert m[4 - 2 * i] == pytest.approx(w[i], rel=1e-15)
        assert m[5 - 2 * i] == pytest.approx(w[4 - i], rel=1e-15)
    assert (m.start, m.end) == (-4, 5)
    assert m.even_rule.offset == -2 and m.odd_rule.offset == -2


def test_per_level_h_halves():
    s = subdiv.scheme("siddiqi-younis", alpha=0.6)
    for k in range(4):
        assert s.mask(k).even_rule.coeffs == pytest.approx(weights(0.6 / 2 ** k, 0), rel=1e-15)
    assert s.mask(3) is s.mask(3)
    # two schemes with the same parameters share masks (cheap, and the engine's step cache hits)
    assert subdiv.scheme("siddiqi-younis", alpha=0.6).mask(2) is s.mask(2)


def test_refinement_is_level_aware():
    s = subdiv.scheme("siddiqi-younis", alpha="pi/7")
    P = np.random.default_rng(1).normal(size=(9, 2))
    two = s.refine(P, 2)
    stepwise = s.refine(s.refine(P, 1), 1, first_level=1)
    assert np.allclose(two, stepwise, atol=1e-14)
    assert not np.allclose(two, s.refine(s.refine(P, 1), 1, first_level=0), atol=1e-6)


def test_raw_weights_scale_about_the_origin():
    # the paper's weights sum to 3 - sqrt(3) at pi/12: a constant polygon is scaled by it
    s = subdiv.scheme("siddiqi-younis", alpha="pi/12", normalize="false")
    P = np.tile([2.0, -1.0], (6, 1))
    out = s.refine(P, 1)
    assert np.allclose(out, np.array([2.0, -1.0]) * (3 - math.sqrt(3)), rtol=1e-14)
    assert raw_weight_sum(math.pi / 12) == pytest.approx(3 - math.sqrt(3), rel=1e-15)
    # normalised: affine invariant, a translated polygon refines to the translated curve
    n = subdiv.scheme("siddiqi-younis", alpha="pi/12")
    Q = np.random.default_rng(2).normal(size=(8, 2))
    assert np.allclose(n.refine(Q + [5, 7], 3), n.refine(Q, 3) + [5, 7], atol=1e-13)
    assert not np.allclose(s.refine(Q + [5, 7], 1), s.refine(Q, 1) + [5, 7], atol=1e-3)


def g(mu, h):
    return h if mu == 0 else (np.exp(mu * h) - 1) / mu


@pytest.mark.parametrize("alpha", [math.pi / 12, math.pi / 8, 0.9])
def test_trigonometric_polynomials_are_generated(alpha):
    """Data from span{1, cos 2x, sin 2x, cos 4x, sin 4x} stays in that span.

    T^5 is a multiple of the exponential B-spline with exponents 0, +-2i, +-4i,
    so (Poisson summation) sum_n e^{i w n h} T^5(x - n h) = K_w e^{i w x} with
    K_w / K_0 = prod_j g(l_j - i w) / prod_j g(l_j), g(m) = (e^{m h} - 1)/m, and the
    rules sample that spline: p_{2i} at x = (i + 9/4) h, p_{2i+1} at (i + 11/4) h.
    """
    h = alpha
    lam = [0, 2j, -2j, 4j, -4j]
    n = 40
    x = np.arange(n) * h
    xf = (np.arange(2 * n) / 2 + 2.25) * h
    rng = np.random.default_rng(3)
    coef = rng.normal(size=5) + 1j * rng.normal(size=5)
    data = sum(c * np.exp(l * x) for c, l in zip(coef, lam))
    s = subdiv.scheme("siddiqi-younis", alpha=alpha)
    out = s.refine(np.column_stack([data.real, data.imag]), 1, closed=False, boundary="trim")
    ref_k0 = np.prod([g(l, h) for l in lam])
    expected = sum(c * np.prod([g(l - w, h) for l in lam]) / ref_k0 * np.exp(w * xf) for c, w in zip(coef, lam))
    exp_pts = np.column_stack([expected.real, expected.imag])
    # locate out[0] among the expected points (the trim offset is the stencil reach)
    offs = [o for o in range(2 * n - len(out) + 1) if np.allclose(exp_pts[o:o + len(out)], out, atol=1e-12)]
    assert len(offs) == 1
    # and a polynomial that is not in the span (x^2) is not generated exactly
    xs = np.column_stack([x ** 2 / n, np.zeros(n)])
    o2 = s.refine(xs, 1, closed=False, boundary="trim")
    fit = np.polyfit(np.arange(len(o2)), o2[:, 0], 2)
    assert np.abs(np.polyval(fit, np.arange(len(o2))) - o2[:, 0]).max() > 1e-9


def test_circle_samples_are_exact_constants_too():
    s = subdiv.scheme("siddiqi-younis", alpha="pi/10")
    assert np.allclose(s.refine(np.ones((10, 1)) * 3.5, 4), 3.5, atol=1e-14)


# -- validation ---------------------------------------------------------------
def test_raw_mode_refuses_vanishing_denominator_and_negative_weights():
    for a in ("pi/4", "pi/3", "1.0"):
        with pytest.raises(ParameterError, match=r"outside the range of raw \(normalize=false\).*0 <= alpha < pi/4"):
            subdiv.scheme("siddiqi-younis", alpha=a, normalize=False)
    # just below pi/4 every raw weight is still positive
    w = weights(math.pi / 4 - 1e-6, 0, normalize=False)
    assert all(c > 0 for c in w)


def test_normalised_mode_range_is_where_weights_are_positive():
    top = positive_limit(True)
    assert 0.40 * math.pi < top < 0.401 * math.pi
    below = [T_naive((4 - i) * (top - 1e-7) + (top - 1e-7) / 4, top - 1e-7, 5) for i in range(5)]
    # beyond pi/4 the naive raw values change sign together; the ratios tell positivity
    assert all(b / below[0] > 0 for b in below)
    above = [T_naive((4 - i) * (top + 1e-7) + (top + 1e-7) / 4, top + 1e-7, 5) for i in range(5)]
    assert above[2] / above[0] < 0
    for a in np.linspace(1e-3, top - 1e-6, 60):
        assert all(c > 0 for c in weights(a))
    subdiv.scheme("siddiqi-younis", alpha=top - 1e-9)
    with pytest.raises(ParameterError, match=r"outside the supported range .* 0 <= alpha < 1\.25827.*eta_2 is negative"):
        subdiv.scheme("siddiqi-younis", alpha=top)
    with pytest.raises(ParameterError, match="outside the supported range"):
        subdiv.scheme("siddiqi-younis", alpha="pi/2")


@pytest.mark.parametrize("bad,msg", [("-0.1", "alpha must be >= 0"), ("abc", "not a number"),
                                     ("1/0", "division by zero"), ("inf", "not")])
def test_bad_alpha_messages(bad, msg):
    with pytest.raises(ParameterError, match=msg):
        subdiv.scheme("siddiqi-younis", alpha=bad)


def test_bad_normalize_and_unknown_parameter():
    with pytest.raises(ParameterError, match="'normalize' must be true or false"):
        subdiv.scheme("siddiqi-younis", normalize="maybe")
    with pytest.raises(ParameterError, match="has no parameter 'beta'.*alpha, normalize"):
        subdiv.scheme("siddiqi-younis", beta=1)


def test_weights_level_errors():
    with pytest.raises(ParameterError, match="level must be a non-negative integer"):
        weights(0.5, -1)
    with pytest.raises(ParameterError, match="terms must be an integer"):
        weight_series(0)


def test_cli_accepts_pi_expressions(cli, tmp_path):
    src = tmp_path / "hex.csv"
    src.write_text("\n".join(f"{math.cos(k * math.pi / 3)!r},{math.sin(k * math.pi / 3)!r}" for k in range(6)))
    out = tmp_path / "out.csv"
    r = cli("refine", src, "-o", out, "--scheme", "siddiqi-younis", "--param", "alpha=pi/6", "--levels", "3")
    assert r.returncode == 0, r.stderr
    pts = np.loadtxt(out, delimiter=",")
    rad = np.hypot(*pts.T)
    assert len(pts) == 48 and np.ptp(rad) < 1e-14
    bad = cli("refine", src, "-o", out, "--scheme", "siddiqi-younis", "--param", "alpha=pi/4",
              "--param", "normalize=false", "--levels", "1")
    assert bad.returncode == 1
    assert bad.stderr.startswith("subdiv: error: alpha = 0.785398") and "sin(4h) vanishes" in bad.stderr
    assert bad.stderr.count("\n") == 1
