"""User-supplied masks: ``subdiv.scheme("custom", mask=...)``.

A mask may be given as a :class:`~subdiv.mask.Mask`, as coefficients plus a
start index, as an even and an odd rule, or as text (see
:func:`parse_mask_text`), which is what the CLI's ``--mask`` passes on.
"""

from __future__ import annotations

import re

from ..errors import MaskError, ParameterError
from ..mask import Mask
from ..registry import SchemeSpec, register
from ..scheme import Param

_MAX_TEXT = 10_000
_MAX_COEFFS = 1_000


def _numbers(text: str) -> list:
    items = [t for t in re.split(r"[,\s]+", text.strip()) if t]
    if not items:
        raise MaskError(f"mask is empty: {text!r}")
    if len(items) > _MAX_COEFFS:
        raise MaskError(f"mask has {len(items)} coefficients; at most {_MAX_COEFFS} are supported")
    return items


def _with_index(part: str, what: str):
    body, sep, idx = part.partition("@")
    items = _numbers(body)
    if not sep:
        return items, None
    try:
        return items, int(idx.strip())
    except ValueError:
        raise MaskError(f"{what} index after '@' must be an integer, got {idx.strip()!r}") from None


def parse_mask_text(text: str) -> Mask:
    """Parse a mask typed by a user.

    Two forms are accepted:

    * ``"c0, c1, ..., cn @ start"``: the coefficients ``a_start..`` (commas
      or spaces); without ``@ start`` the mask is centred,
      ``start = -(n // 2)``.
    * ``"even: e0 e1 @ e_off; odd: o0 o1 @ o_off"``: the two rules of SPEC
      section 1, ``p_{2i} = sum e_m p_{i+e_off+m}``.

    Examples
    --------
    >>> parse_mask_text("1/4, 3/4, 3/4, 1/4 @ -1")
    Mask(['1/4', '3/4', '3/4', '1/4'], start=-1)
    >>> parse_mask_text("even: 1/4 3/4 @ -1; odd: 3/4 1/4 @ 0")
    Mask(['1/4', '3/4', '3/4', '1/4'], start=-1)
    """
    if not isinstance(text, str):
        raise MaskError(f"mask text must be a string, got {type(text).__name__}")
    if len(text) > _MAX_TEXT:
        raise MaskError(f"mask text too long ({len(text)} characters, at most {_MAX_TEXT})")
    if ":" in text:
        rules = {}
        for part in text.split(";"):
            if not part.strip():
                continue
            key, sep, rest = part.partition(":")
            key = key.strip().lower()
            if not sep or key not in ("even", "odd"):
                raise MaskError(f"expected 'even: ... ; odd: ...', got {part.strip()!r}")
            if key in rules:
                raise MaskError(f"the {key} rule is given twice")
            items, off = _with_index(rest, f"{key} rule")
            rules[key] = (items, 0 if off is None else off)
        if set(rules) != {"even", "odd"}:
            raise MaskError("a mask given by rules needs both an 'even:' and an 'odd:' rule")
        (e, eo), (o, oo) = rules["even"], rules["odd"]
        return Mask.from_rules(e, eo, o, oo)
    items, start = _with_index(text, "start")
    return Mask(items, -((len(items) - 1) // 2) if start is None else start)


def custom_mask(mask=None, coeffs=None, start=None, even=None, even_offset=0, odd=None, odd_offset=0) -> Mask:
    """Build a user mask from one of the accepted forms (see module doc).

    Exactly one of ``mask`` (a Mask or mask text), ``coeffs`` (with
    ``start``, default: centred) or the pair ``even`` / ``odd`` (with their
    offsets, SPEC section 1) must be given.

    Examples
    --------
    The linear B-spline three ways:

    >>> custom_mask(coeffs=["1/2", 1, "1/2"])
    Mask(['1/2', '1', '1/2'], start=-1)
    >>> custom_mask(even=[1], odd=["1/2", "1/2"]) == custom_mask(coeffs=["1/2", 1, "1/2"], start=-1)
    True
    >>> custom_mask()
    Traceback (most recent call last):
        ...
    subdiv.errors.ParameterError: custom scheme needs exactly one of: mask, coeffs (+ start), even + odd rules
    """
    given = [mask is not None, coeffs is not None, even is not None or odd is not None]
    if sum(given) != 1:
        raise ParameterError("custom scheme needs exactly one of: mask, coeffs (+ start), even + odd rules")
    if mask is not None:
        if isinstance(mask, Mask):
            return mask
        if isinstance(mask, str):
            return parse_mask_text(mask)
        raise ParameterError(f"mask must be a Mask or mask text, got {type(mask).__name__}")
    if coeffs is not None:
        if isinstance(coeffs, str):
            coeffs = _numbers(coeffs)
        try:
            coeffs = list(coeffs)
        except TypeError:
            raise ParameterError(f"coeffs must be a sequence of numbers or text, got "
                                 f"{type(coeffs).__name__}") from None
        if start is None:
            start = -((len(coeffs) - 1) // 2)
        return Mask(coeffs, _as_int(start, "start"))
    if even is None or odd is None:
        raise ParameterError("custom scheme by rules needs both 'even' and 'odd'")
    try:
        even = _numbers(even) if isinstance(even, str) else list(even)
        odd = _numbers(odd) if isinstance(odd, str) else list(odd)
    except TypeError:
        raise ParameterError("even and odd rules must be sequences of numbers or text") from None
    return Mask.from_rules(even, _as_int(even_offset, "even_offset"), odd, _as_int(odd_offset, "odd_offset"))


def _as_int(v, name):
    try:
        if isinstance(v, bool) or int(v) != float(v):
            raise ValueError
        return int(v)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"{name} must be an integer, got {v!r}") from None


register(SchemeSpec(
    name="custom",
    build=custom_mask,
    params=(Param("mask", "raw", None, "mask text or Mask (see parse_mask_text)"),
            Param("coeffs", "raw", None, "coefficients a_start, a_start+1, ..."),
            Param("start", "raw", None, "index of the first coefficient"),
            Param("even", "raw", None, "even rule coefficients"),
            Param("even_offset", "raw", 0, "even rule offset e0"),
            Param("odd", "raw", None, "odd rule coefficients"),
            Param("odd_offset", "raw", 0, "odd rule offset o0")),
    summary="a user-supplied mask",
))
