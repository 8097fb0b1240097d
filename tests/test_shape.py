"""Theorems 5 and 6 of seed 000 for scheme (5): exact checks, verification by refinement, probes.

Expected values come from the paper's formulas (the bounds as roots of the
quadratics in its proofs, the difference rules (7), (8), (10), (11)), from data
constructed in the tests with prescribed ratios, and from one refinement step
written out by hand with Fractions.
"""

import itertools
import math
from fractions import Fraction as F

import numpy as np
import pytest

import subdiv
from subdiv.errors import MaskError, ParameterError, PointsError
from subdiv.mask import Mask
from subdiv.scheme import Scheme
from subdiv.shape import (CONVEX_RATIO_BOUND, MONOTONE_RATIO_BOUND, check_convex, check_monotone,
                          difference_mask, invariant_ratio_bound, probe, ratio_bound_exceeded,
                          verify_convex, verify_monotone)

# Paper's odd/even rules of scheme (5) on p_{i-1..i+2}, typed from seed 000 eq. (5).
EVEN = [F(-7, 608), F(455, 608), F(175, 608), F(-15, 608)]
ODD = EVEN[::-1]


def data_from_ratios(ratios, first=F(1), x=None):
    """Increasing data whose consecutive differences have the given ratios q_i = D_{i+1}/D_i."""
    D = [first]
    for q in ratios:
        D.append(D[-1] * q)
    f = [F(0)]
    for d in D:
        f.append(f[-1] + d)
    x = list(range(len(f))) if x is None else x
    return x, f


def convex_from_ratios(ratios, first=F(1)):
    """Equally spaced data whose second differences have ratios r_i = d_{i+1}/d_i."""
    d = [first]
    for r in ratios:
        d.append(d[-1] * r)
    f, slope = [F(0), F(0)], F(0)
    for v in d:
        slope += v
        f.append(f[-1] + slope)
    return list(range(len(f))), f


# -- the bounds -----------------------------------------------------------------------------

def test_bounds_are_the_roots_of_the_papers_quadratics():
    # Theorem 5: u = (129 + sqrt 17121)/30 is the positive root of 15u^2 - 129u - 8.
    u = MONOTONE_RATIO_BOUND
    assert abs(15 * u * u - 129 * u - 8) < 1e-10 and u > 1
    # Theorem 6: lambda = (72 + sqrt 4839)/23 is the larger root of 23 l^2 - 144 l + 15.
    lam = CONVEX_RATIO_BOUND
    assert abs(23 * lam * lam - 144 * lam + 15) < 1e-10 and lam > 1


def test_exact_bound_comparison_is_exact_at_the_boundary():
    surd = (129, 17121, 30)
    # A rational just either side of the irrational bound, found from the decimal expansion.
    below, above = F(8661574639, 10 ** 9), F(8661574640, 10 ** 9)
    assert not ratio_bound_exceeded(below, surd)
    assert ratio_bound_exceeded(above, surd)
    assert not ratio_bound_exceeded(F(1), surd) and not ratio_bound_exceeded(F(-100), surd)


def _invariant_by_paper_rules(U, kind):
    """The invariance of the proofs, checked exactly at every corner with the paper's difference rules."""
    for c in itertools.product([U, 1 / U], repeat=3):
        D = [F(1)]
        for r in c:
            D.append(D[-1] * r)
        if kind == "mono":   # eq. (7), (8): D_{2i}, D_{2i+1}, D_{2i+2} from D_{i-1..i+2}
            new = [8 * D[0] + 288 * D[1] + 8 * D[2], -15 * D[0] + 167 * D[1] + 167 * D[2] - 15 * D[3],
                   8 * D[1] + 288 * D[2] + 8 * D[3]]
        else:                # eq. (10), (11), and (10) shifted by one
            new = [-15 * D[0] + 144 * D[1] + 23 * D[2], 23 * D[1] + 144 * D[2] - 15 * D[3],
                   -15 * D[1] + 144 * D[2] + 23 * D[3]]
        for a, b in zip(new, new[1:]):
            if a <= 0 or b <= 0 or not (1 / U <= b / a <= U):
                return False
    return True


def test_invariant_bound_monotone_equals_papers_bound():
    # Proposition 1's invariant set is sharp: exact corner checks either side of the bound.
    assert _invariant_by_paper_rules(F(866, 100), "mono")
    assert not _invariant_by_paper_rules(F(867, 100), "mono")
    got = invariant_ratio_bound(subdiv.scheme("tan4").mask(), 1)
    assert got == pytest.approx(MONOTONE_RATIO_BOUND, rel=1e-9)


def test_invariant_bound_convex_is_larger_than_papers_bound():
    # The paper's lambda ~ 6.155 is safe but not sharp: the ratio set stays invariant up to
    # (53 + 2 sqrt 646)/15, the root > 1 of 15 U^2 - 106 U + 15 (from r_{2i+1} on geometric d).
    sharp = (53 + 2 * math.sqrt(646)) / 15
    assert _invariant_by_paper_rules(F(692, 100), "conv")
    assert not _invariant_by_paper_rules(F(693, 100), "conv")
    got = invariant_ratio_bound(subdiv.scheme("tan4").mask(), 2)
    assert got == pytest.approx(sharp, rel=1e-9)
    assert got > CONVEX_RATIO_BOUND


def test_difference_masks_match_the_papers_rules():
    m = subdiv.scheme("tan4").mask()
    d1 = difference_mask(m, 1)
    # D-rules (7), (8): 608 D_{2i} = 2 (8, 288, 8) D and 608 D_{2i+1} = 2 (-15, 167, 167, -15) D
    # for divided differences (factor 2 per order); interleaved they form this mask.
    assert [c * 304 for c in d1.coeffs] == [-15, 8, 167, 288, 167, 8, -15]
    d2 = difference_mask(m, 2)
    assert [c * 152 for c in d2.coeffs] == [-15, 23, 144, 144, 23, -15]
    with pytest.raises(MaskError, match=r"not divisible by \(1\+z\)\^1"):
        difference_mask(Mask([1, 1, 1], 0), 1)


# -- Theorem 5 checks -----------------------------------------------------------------------

def test_monotone_accepts_data_inside_the_bound():
    q = F(866, 100)
    x, f = data_from_ratios([q, 1 / q, q, 1, 1 / q, F(3), F(1, 2)])
    c = check_monotone(x, f)
    assert c.applicable and c.holds and c.shape == "increasing"
    assert c.ratio == q and c.spacing_ratio == 1 and c.worst_index == 0
    assert "condition holds" in c.reason
    # decreasing: the same data negated
    c = check_monotone(x, [-v for v in f])
    assert c.holds and c.shape == "decreasing" and c.ratio == q


def test_monotone_rejects_data_outside_the_bound():
    q = F(867, 100)
    x, f = data_from_ratios([2, q, F(1, 3)])  # Q^0 = q at i = 1
    c = check_monotone(x, f)
    assert c.applicable and not c.holds and not c
    assert c.ratio == q and c.worst_index == 1
    assert c.reason.startswith("condition fails: Q^0 = 8.67 exceeds the ratio bound 8.66157 at i = 1")


def test_monotone_spacing_ratio_x0():
    _, f = data_from_ratios([1, 1, 1, 1])
    x = [0, 1, 2, 12, 13, 14]  # spacing ratio 10
    c = check_monotone(x, f)
    assert not c.holds and c.spacing_ratio == 10
    assert "X^0 = 10 (x spacing ratio) exceeds the ratio bound" in c.reason and "at i = 1" in c.reason
    x = [0, 1, 2, F(26, 3), F(29, 3), F(32, 3)]
    assert check_monotone(x, f).holds  # spacing ratio 20/3 < bound


def test_monotone_not_applicable_names_the_index():
    x = list(range(12))
    f = [0, 1, 2, 3, 4, 5, 6, 7, 6, 9, 10, 11]  # f_8 < f_7
    c = check_monotone(x, f)
    assert not c.applicable and not c.holds
    assert c.reason == "condition not applicable: data not strictly monotone at i = 7 (f_7 = 7, f_8 = 6)"
    c = check_monotone([0, 1, 1, 2], [0, 1, 2, 3])
    assert c.reason == "condition not applicable: x not strictly increasing at i = 1 (x_1 = 1, x_2 = 1)"
    assert "at i = 0" in check_monotone([0, 1, 2], [1, 1, 2]).reason  # flat is not strict


def test_monotone_accepts_points_array_and_floats_exactly():
    P = np.array([[0.0, 0.0], [1.0, 0.1], [2.0, 0.3], [3.0, 0.6]])
    c = check_monotone(P)
    # exact binary values: D = 0.1, 0.2, 0.3 as floats; ratios computed exactly from them
    D = [F(0.1) - F(0.0), F(0.3) - F(0.1), F(0.6) - F(0.3)]
    assert c.ratio == max(D[1] / D[0], D[2] / D[1])
    assert c.holds


@pytest.mark.parametrize("bad, msg", [
    ([[0, 1], [1, np.nan], [2, 3]], "point 1 has a NaN or infinite value"),
    ([[0, 1, 2], [1, 2, 3], [2, 3, 4]], r"shape \(n, 2\), got shape \(3, 3\)"),
    ([[0, 1], [1, 2]], "need at least 3 data points"),
    ("abc", "not a string"),
])
def test_monotone_malformed_input(bad, msg):
    with pytest.raises(PointsError, match=msg):
        check_monotone(bad)


def test_x_and_f_length_mismatch():
    with pytest.raises(PointsError, match=r"different lengths \(3 and 4\)"):
        check_monotone([0, 1, 2], [0, 1, 2, 3])


# -- Theorem 6 checks -----------------------------------------------------------------------

def test_convex_accepts_data_inside_the_bound():
    r = F(615, 100)  # below (72 + sqrt 4839)/23 = 6.1549...
    x, f = convex_from_ratios([r, 1 / r, 1, F(2), 1 / r])
    c = check_convex(x, f)
    assert c.applicable and c.holds and c.shape == "convex" and c.ratio == r
    c = check_convex(x, [-v for v in f])
    assert c.holds and c.shape == "concave"


def test_convex_rejects_data_outside_the_bound():
    r = F(616, 100)
    x, f = convex_from_ratios([1, 1, 1 / r, 1])  # R^0 = r between d_3 and d_4
    c = check_convex(x, f)
    assert c.applicable and not c.holds and c.ratio == r
    assert c.reason.startswith("condition fails: R^0 = 6.16 exceeds the ratio bound 6.15491 at i = 3")


def test_convex_unequal_spacing_is_reported():
    c = check_convex([0, 1, 2, F(7, 2), 5], [4, 1, 0, 1, 4])
    assert not c.applicable
    assert c.reason == ("condition not applicable: x not equally spaced at i = 2 "
                        "(x_3 - x_2 = 3/2, but x_1 - x_0 = 1)")
    # float x from linspace counts as equally spaced despite rounding
    x = np.linspace(0.0, 0.7, 8)
    assert check_convex(x, x ** 2).holds
    assert not check_convex(x * np.array([1, 1, 1, 1, 1, 1, 1, 1.001]), x ** 2).applicable


def test_convex_not_applicable_names_the_index():
    x = list(range(8))
    f = [9, 4, 1, 0, 1, 3, 5, 8]  # second difference zero at i = 5
    c = check_convex(x, f)
    assert c.reason == ("condition not applicable: data not strictly convex or concave at i = 5 "
                        "(second difference f_4 - 2 f_5 + f_6 = 0)")
    assert not check_convex(x, [0, 1, 0, 1, 0, 1, 0, 1]).applicable
    with pytest.raises(PointsError, match="need at least 4 data points"):
        check_convex([0, 1, 2], [0, 1, 4])


def test_to_dict_is_json_friendly():
    import json

    d = check_convex(list(range(5)), [4, 1, 0, 1, 4]).to_dict()
    assert json.loads(json.dumps(d))["holds"] is True and d["ratio_bound_text"] == "(72 + sqrt(4839))/23"


# -- verification by refinement -------------------------------------------------------------

def _pts(x, f):
    return np.array([[float(a), float(b)] for a, b in zip(x, f)])


def test_verify_monotone_inside_bound_keeps_shape_every_level():
    q = F(8)
    x, f = data_from_ratios([q, 1 / q] * 6)
    assert check_monotone(x, f).holds
    v = verify_monotone(_pts(x, f), levels=6)
    assert v.preserved and v.failure == "" and len(v.levels) == 7
    # Proposition 1: every level's ratios stay within the bound used.
    assert all(lv.ratio <= 8 + 1e-9 for lv in v.levels)
    assert v.levels[0].ratio == pytest.approx(8)


def test_verify_convex_inside_bound_keeps_shape_every_level():
    x, f = convex_from_ratios([F(6), F(1, 6)] * 5)
    assert check_convex(x, f).holds
    v = verify_convex(_pts(x, f), levels=6)
    assert v.preserved and v.shape == "convex"
    assert all(lv.ratio <= 6 + 1e-6 for lv in v.levels)


def _one_step_trim(f):
    """One step of scheme (5) on open data, outputs whose stencil is inside, by hand."""
    out = []
    for i in range(1, len(f) - 2):
        out.append(sum(c * f[i - 1 + m] for m, c in enumerate(EVEN)))
        out.append(sum(c * f[i - 1 + m] for m, c in enumerate(ODD)))
    return out


def test_verify_finds_loss_outside_bound_at_the_hand_computed_index():
    # A difference spike of ratio 12 on both sides: (8) is negative at once, D = (12, 1, 1, 12).
    D = [F(1), 12, 1, 1, 12, 1, 1, 12, 1]
    f = [F(0)]
    for d in D:
        f.append(f[-1] + d)
    x = list(range(len(f)))
    g = _one_step_trim(f)
    drops = [i for i in range(len(g) - 1) if g[i + 1] <= g[i]]
    assert drops, "hand computation should show a decrease"
    v = verify_monotone(_pts(x, f), levels=3)
    assert not v.preserved
    assert v.failure.startswith(f"level 1: f not strictly monotone at i = {drops[0]} ")
    assert not check_monotone(x, f).holds


def test_verify_detects_a_deliberately_broken_scheme():
    # Scheme (5) with a typo in one weight (-40 for -7, compensated so rules still sum to 1).
    even = [F(-40, 608), F(488, 608), F(175, 608), F(-15, 608)]
    broken = Scheme.stationary_from("broken", {}, Mask.from_rules(even, -1, even[::-1], -1))
    x, f = data_from_ratios([F(8), F(1, 8)] * 5)
    assert verify_monotone(_pts(x, f), levels=4).preserved
    v = verify_monotone(_pts(x, f), scheme=broken, levels=4)
    assert not v.preserved and v.scheme == "broken"
    # independent check: one hand step with the broken rules does produce a decrease
    g = []
    for i in range(1, len(f) - 2):
        g.append(sum(c * f[i - 1 + m] for m, c in enumerate(even)))
        g.append(sum(c * f[i - 1 + m] for m, c in enumerate(even[::-1])))
    assert any(b <= a for a, b in zip(g, g[1:]))
    assert v.failure.startswith("level 1: f not strictly monotone")
    # convexity too: the broken scheme loses it on convex data that scheme (5) keeps
    x, f = convex_from_ratios([F(6), F(1, 6)] * 5)
    assert verify_convex(_pts(x, f), levels=4).preserved
    assert not verify_convex(_pts(x, f), scheme=broken, levels=4).preserved


def test_verify_bad_input():
    with pytest.raises(PointsError, match="need at least 4 points"):
        verify_convex([[0, 0], [1, 1], [2, 4]])
    with pytest.raises(PointsError, match="point 0 has a NaN"):
        verify_monotone([[np.inf, 0], [1, 1], [2, 4]])
    with pytest.raises(subdiv.LevelsError):
        verify_monotone([[0, 0], [1, 1], [2, 4]], levels=-1)
    with pytest.raises(subdiv.UnknownSchemeError):
        verify_monotone([[0, 0], [1, 1], [2, 4]], scheme="nope")


# -- probes ---------------------------------------------------------------------------------

def test_probe_inside_bounds_finds_no_loss():
    r = probe("monotone", MONOTONE_RATIO_BOUND * 0.999, period=6, levels=6, random=50)
    assert r["tried"] > 50 and r["lost"] == 0
    r = probe("convex", CONVEX_RATIO_BOUND, period=6, levels=6, random=50)
    assert r["lost"] == 0 and r["max_ratio"] <= CONVEX_RATIO_BOUND * (1 + 1e-9)


def test_probe_far_outside_finds_loss_and_the_data_really_lose():
    r = probe("monotone", 12.0, period=6, levels=3, random=0)
    assert r["lost"] > 0 and r["first"]["level"] == 1
    D = [F(v) for v in r["first"]["values"]]
    # periodic D refined by the paper's rules (7), (8): some new difference is <= 0
    n = len(D)
    new = []
    for i in range(n):
        a, b, c, d = (D[(i + k) % n] for k in (-1, 0, 1, 2))
        new += [8 * a + 288 * b + 8 * c, -15 * a + 167 * b + 167 * c - 15 * d]
    assert min(new) <= 0


def test_probe_bad_kind():
    with pytest.raises(ParameterError, match="kind must be 'monotone' or 'convex', got 'round'"):
        probe("round", 2.0)


def test_convex_not_applicable_when_x_goes_back():
    # x_2 < x_1: the spacing test must not run first and report "not equally spaced" instead.
    c = check_convex([0, 2, 1, 3], [1, 0, 0, 1])
    assert not c.applicable and not c.holds
    assert c.reason == "condition not applicable: x not strictly increasing at i = 1 (x_1 = 2, x_2 = 1)"


@pytest.mark.parametrize("bad", [3, None])
def test_verify_refuses_what_is_neither_scheme_nor_name(bad):
    # It used to fail as AttributeError ('int' object has no attribute 'refine') deep inside.
    with pytest.raises(ParameterError, match=f"expected a Scheme or a scheme name, got {type(bad).__name__}"):
        subdiv.shape.verify_monotone([[0, 0], [1, 1], [2, 3], [3, 4]], scheme=bad)


def test_difference_mask_names_the_first_missing_factor():
    # (1+z)^2 = 1 + 2z + z^2 divides once more than (1+z): asking for order 3 fails at the third factor.
    two = Mask([F(1, 2), 1, F(1, 2)], -1)  # the linear B-spline, symbol (1+z)^2 / (2z)
    assert difference_mask(two, 2) == Mask([2], 1)  # (2z/(1+z))^2 (1+z)^2/(2z) = 2z
    with pytest.raises(MaskError, match=r"not divisible by \(1\+z\)\^3: the scheme has no order-3"):
        difference_mask(two, 3)
