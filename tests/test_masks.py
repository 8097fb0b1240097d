"""Every registered mask against SPEC section 2, exactly."""

from fractions import Fraction as F
from math import comb

import pytest

import subdiv
from subdiv import Mask, MaskError, ParameterError, UnknownSchemeError
from oracle import mask_dict


def rules_to_dict(even, e0, odd, o0):
    """SPEC section 1: a_{-2(e0+m)} = e_m, a_{1-2(o0+m)} = o_m (typed independently of Mask)."""
    a = {}
    for m, c in enumerate(even):
        a[-2 * (e0 + m)] = F(c)
    for m, c in enumerate(odd):
        a[1 - 2 * (o0 + m)] = F(c)
    return {k: v for k, v in a.items() if v != 0}


def spec_tan(u, v):
    u, v = F(u), F(v)
    even = [F(9, 256) * v, F(21, 64) * v - F(7, 608) * u, 1 - F(153, 608) * u - F(65, 128) * v,
            F(175, 608) * u + F(9, 64) * v, F(1, 256) * v - F(15, 608) * u]
    odd = [F(1, 256) * v, -F(1, 16) + F(23, 608) * u + F(13, 64) * v, F(9, 16) - F(167, 608) * u - F(9, 128) * v,
           F(9, 16) + F(113, 608) * u - F(15, 64) * v, -F(1, 16) + F(31, 608) * u + F(25, 256) * v]
    return rules_to_dict(even, -2, odd, -2)


@pytest.mark.parametrize("u,v", [(1, 0), (0, 0), (0, 1), ("1/2", "1/2"), ("-3/7", "5/11"), ("0.25", "2")])
def test_tan_mask_matches_spec(u, v):
    assert mask_dict(subdiv.scheme("tan", u=u, v=v).mask()) == spec_tan(F(u), F(v))


def test_tan4_full_mask_by_hand():
    # derived by hand from eq. (5): a_{-4..3} = (-15, -7, 175, 455, 455, 175, -7, -15)/608
    m = subdiv.scheme("tan4").mask()
    assert m.start == -4
    assert m.coeffs == tuple(F(c, 608) for c in (-15, -7, 175, 455, 455, 175, -7, -15))
    assert m.even_rule.offset == -1 and m.even_rule.coeffs == tuple(F(c, 608) for c in (-7, 455, 175, -15))
    assert m.odd_rule.coeffs == tuple(F(c, 608) for c in (-15, 175, 455, -7))
    assert m == subdiv.scheme("tan", u=1, v=0).mask()


def test_special_cases_of_tan():
    assert subdiv.scheme("tan", u=0, v=0).mask() == subdiv.scheme("dlg").mask()
    ct = subdiv.scheme("cao-tan").mask()
    assert ct == subdiv.scheme("tan", u=0, v=1).mask()
    assert ct.coeffs == tuple(F(comb(9, k), 256) for k in range(10))


@pytest.mark.parametrize("w", ["1/16", "0", "1/10", "-1/32"])
def test_dlg(w):
    w = F(w)
    m = subdiv.scheme("dlg", w=w).mask()
    assert mask_dict(m) == rules_to_dict([1], 0, [-w, F(1, 2) + w, F(1, 2) + w, -w], -1)


def test_dfh():
    e = [F(c, 128) for c in (-7, 105, 35, -5)]
    assert mask_dict(subdiv.scheme("dfh").mask()) == rules_to_dict(e, -1, e[::-1], -1)


def test_siddiqi_ahmad():
    e = [F(27, 2048), F(499, 1536), F(1723, 3072), F(155, 1536), F(1, 6144)]
    assert mask_dict(subdiv.scheme("siddiqi-ahmad").mask()) == rules_to_dict(e, -2, e[::-1], -2)


@pytest.mark.parametrize("n", range(0, 11))
def test_bspline_symbol(n):
    m = subdiv.scheme("bspline", degree=n).mask()
    for z in (F(2), F(-3), F(1, 5), F(7, 3)):
        assert m.symbol(z) == (1 + z) ** (n + 1) / 2 ** n * z ** m.start
    assert m.rule_sums() == (1, 1)


def test_chaikin_is_corner_cutting():
    m = subdiv.scheme("chaikin").mask()
    assert mask_dict(m) == rules_to_dict([F(1, 4), F(3, 4)], -1, [F(3, 4), F(1, 4)], 0)


@pytest.mark.parametrize("name", ["tan", "tan4", "dlg", "cao-tan", "dfh", "bspline", "chaikin", "siddiqi-ahmad"])
def test_sum_rules(name):
    m = subdiv.scheme(name).mask()
    even = sum(c for i, c in mask_dict(m).items() if i % 2 == 0)
    odd = sum(c for i, c in mask_dict(m).items() if i % 2)
    assert even == 1 and odd == 1
    assert m.is_exact


def test_symbolic_symbol():
    sympy = pytest.importorskip("sympy")
    z = sympy.Symbol("z")
    expr = subdiv.scheme("bspline").mask().symbol()
    assert sympy.simplify(expr - (1 + z) ** 4 / 8 / z ** 2) == 0


def test_custom_forms_agree():
    a = subdiv.scheme("custom", coeffs=["1/4", "3/4", "3/4", "1/4"], start=-1).mask()
    b = subdiv.scheme("custom", even="1/4 3/4", even_offset=-1, odd="3/4 1/4", odd_offset=0).mask()
    c = subdiv.scheme("custom", mask="1/4, 3/4, 3/4, 1/4 @ -1").mask()
    d = subdiv.scheme("custom", mask="even: 1/4 3/4 @ -1; odd: 3/4 1/4 @ 0").mask()
    assert a == b == c == d == subdiv.scheme("chaikin").mask()


def test_trailing_zeros_are_trimmed():
    assert Mask([0, 0, 1, 2, 0], start=-3) == Mask([1, 2], start=-1)


def test_float_params_give_float_masks_and_strings_stay_exact():
    assert not subdiv.scheme("dlg", w=0.1).mask().is_exact
    assert subdiv.scheme("dlg", w="0.1").mask().coeffs[0] == F(-1, 10)


def test_mask_json():
    assert subdiv.scheme("tan4").mask().to_json()["coefficients"][0] == "-15/608"


@pytest.mark.parametrize("bad,match", [
    ([], "empty"), ([0, 0], "empty"), (["x"], "not a number"), ([float("nan")], "not finite"),
    ([None], "not a number"), ("1,2", "not a string")])
def test_bad_masks(bad, match):
    with pytest.raises(MaskError, match=match):
        Mask(bad)


@pytest.mark.parametrize("text,match", [
    ("", "empty"), ("1 2 @ x", "integer"), ("even: 1; odd", "expected"), ("even: 1 @ 0", "both"),
    ("1, 2, abc", "not a number"), ("even: 1; even: 2; odd: 1", "twice")])
def test_bad_mask_text(text, match):
    with pytest.raises(MaskError, match=match):
        subdiv.scheme("custom", mask=text)


def test_unknown_scheme_lists_known():
    with pytest.raises(UnknownSchemeError, match="unknown scheme 'nope'; known schemes: .*tan4"):
        subdiv.scheme("nope")


@pytest.mark.parametrize("kwargs,match", [
    ({"x": 1}, "has no parameter 'x' \\(parameters: w\\)"),
    ({"w": "abc"}, "not a number"),
    ({"w": "1/0"}, "division by zero"),
    ({"w": float("inf")}, "not a finite"),
    ({"w": True}, "not a number"),
    ({"w": "__import__('os')"}, "not a number")])
def test_bad_params(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        subdiv.scheme("dlg", **kwargs)


def test_bad_degree():
    with pytest.raises(ParameterError, match="integer"):
        subdiv.scheme("bspline", degree="2.5")
    with pytest.raises(ParameterError, match="between 0 and"):
        subdiv.scheme("bspline", degree=-1)


def test_schemes_listing():
    names = {s["name"] for s in subdiv.schemes()}
    assert {"tan", "tan4", "dlg", "cao-tan", "dfh", "bspline", "chaikin", "siddiqi-ahmad", "custom"} <= names
    tan = next(s for s in subdiv.schemes() if s["name"] == "tan")
    assert [p["name"] for p in tan["params"]] == ["u", "v"]


def test_missing_scheme_says_why():
    with pytest.raises(UnknownSchemeError, match="'siddiqi-rehan' is not available: .*never invents a mask"):
        subdiv.scheme("siddiqi-rehan")


def test_symbol_at_an_integer_stays_exact():
    # (1+z)^4/8 * z^-2 at z = 2: 81/32
    assert subdiv.scheme("bspline").mask().symbol(2) == F(81, 32)
