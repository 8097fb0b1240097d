"""Analysis of the Siddiqi-Younis scheme: rate, asymptotic equivalence, symmetry, support.

The refinement oracle here is the definition p^{k+1}_i = sum_j a^k_{i-2j} p^k_j
on dictionaries (no engine); rates come from the exact h^2 coefficients.
"""

import math

import numpy as np
import pytest

import subdiv
from subdiv.trig import weight_defects, weight_series


def refine_dict(p, mask):
    out = {}
    for j, v in p.items():
        for i, a in mask.items():
            out[i + 2 * j] = out.get(i + 2 * j, 0.0) + float(a) * v
    return out


def basic_limit_values(scheme, levels):
    p = {0: 1.0}
    for k in range(levels):
        p = refine_dict(p, scheme.mask(k))
    return p


@pytest.mark.parametrize("alpha", ["pi/12", "pi/6", "1.2"])
def test_basic_limit_function_is_symmetric_with_support_minus4_5(alpha):
    s = subdiv.scheme("siddiqi-younis", alpha=alpha)
    K = 6
    p = basic_limit_values(s, K)
    nz = [i for i, v in p.items() if abs(v) > 0]
    lo, hi = min(nz), max(nz)
    # support of level K: (2^K - 1) [start, end] with the mask on [-4, 5]
    assert (lo, hi) == (-4 * (2 ** K - 1), 5 * (2 ** K - 1))
    # at parameter x = i / 2^K the support tends to [-4, 5]; the paper's [-5, 4] is its mirror
    assert (lo / 2 ** K, hi / 2 ** K) == pytest.approx((-4 * (1 - 2 ** -K), 5 * (1 - 2 ** -K)))
    # symmetric about the centre 1/2 of the mask: p_{lo + m} = p_{hi - m}
    vals = np.array([p[i] for i in range(lo, hi + 1)])
    assert np.allclose(vals, vals[::-1], atol=1e-15)
    # the engine agrees with the definition (closed polygon long enough to hold the support)
    n = 24
    delta = np.zeros((n, 1))
    delta[0, 0] = 1.0
    eng = s.refine(delta, K)[:, 0]
    want = np.zeros(n * 2 ** K)
    for i, v in p.items():
        want[i % len(want)] += v
    assert np.allclose(eng, want, atol=1e-15)


def test_paper_support_is_the_mirror_image():
    # the paper lists a^k(z) from z^-5 to z^4: our mask reversed (z -> 1/z)
    m = subdiv.scheme("siddiqi-younis", alpha="pi/6").mask(0)
    assert (m.start, m.end) == (-4, 5)
    assert (-m.end, -m.start) == (-5, 4)


def test_weight_rate_is_four_to_the_minus_k():
    for alpha in (0.3, math.pi / 6, 1.2):
        d = [np.abs(weight_defects(alpha, k)).sum() for k in range(4, 40)]
        assert np.allclose(np.array(d[:-1]) / np.array(d[1:]), 4, rtol=2e-3)
        # constant: sum_i |c_i1| alpha^2 4^-k from the exact series
        c1 = sum(abs(float(row[1])) for row in weight_series(2))
        assert d[-1] / (alpha / 2 ** 39) ** 2 == pytest.approx(c1, rel=1e-6)


def test_asymptotic_equivalence_with_the_analysis_package():
    from subdiv.analysis.nonstationary import asymptotic_equivalence, difference_norm

    s = subdiv.scheme("siddiqi-younis", alpha="pi/6")
    sa = subdiv.scheme("siddiqi-ahmad").mask()
    for m, summable in ((0, True), (1, True), (3, False), (4, False)):
        r = asymptotic_equivalence(s, sa, m, levels=14)
        assert r["same_support"] and r["summable"] is summable
        assert r["rate"] == pytest.approx(0.25, rel=1e-3)
    # m = 2 is the borderline: terms tend to a constant (2^2 * 1/4 = 1), so the series diverges;
    # a float rate estimate cannot decide it, so only the term behaviour is checked
    r = asymptotic_equivalence(s, sa, 2, levels=14)
    assert np.allclose(r["terms"][6:], r["terms"][-1], rtol=1e-3)
    # the norms are sum_i |eta_i^k - eta_i| (each rule holds every weight once)
    for k in (0, 3, 9):
        assert difference_norm(s.mask(k), sa) == pytest.approx(np.abs(weight_defects(math.pi / 6, k)).sum(),
                                                               rel=1e-9)


def test_the_papers_theorem_4_1_series_diverges():
    """The paper sums 2^{3k} ||S_{b^k} - S_b|| with b^k = 2 a^k / (1 + z): its terms grow like 2^k."""
    s = subdiv.scheme("siddiqi-younis", alpha="pi/6")
    sa = subdiv.scheme("siddiqi-ahmad").mask()

    def b_of(mask):
        a = [float(mask[i]) for i in range(mask.start, mask.end + 1)]
        b = []
        for c in a[:-1]:  # synthetic division of 2 a(z) by (1 + z)
            b.append(2 * c - (b[-1] if b else 0.0))
        return np.array(b)

    bsa = b_of(sa)
    norms = []
    for k in range(4, 16):
        d = b_of(s.mask(k)) - bsa
        norms.append(max(np.abs(d[0::2]).sum(), np.abs(d[1::2]).sum()))
    terms = [2 ** (3 * k) * e for k, e in zip(range(4, 16), norms)]
    ratios = np.array(terms[1:]) / np.array(terms[:-1])
    assert np.allclose(ratios, 2, rtol=1e-2)


def test_analyze_reports_siddiqi_younis():
    r = subdiv.analyze("siddiqi-younis", alpha="pi/6", levels=2)
    asym = r.to_dict()["asymptotic_equivalence"]
    assert asym["stationary_mask"]["coefficients"][1] == "27/2048"
    assert asym["rate"] == pytest.approx(0.25, rel=1e-3)
