"""Naive definitions straight from SPEC section 1, used as test oracles.

Deliberately the slowest obvious code: explicit sums over the mask
dictionary, no shared logic with the engine.
"""

from fractions import Fraction


def mask_dict(mask):
    return {mask.start + k: c for k, c in enumerate(mask.coeffs) if c != 0}


def closed_step(points, a):
    """p_new[i] = sum_j a[i - 2j] p[j mod n] for one period (points: list of tuples)."""
    n = len(points)
    d = len(points[0])
    out = []
    for i in range(2 * n):
        acc = [Fraction(0)] * d if isinstance(next(iter(a.values())), Fraction) else [0.0] * d
        for j in range(-4 * n, 5 * n):  # enough periods to cover any mask used in tests
            c = a.get(i - 2 * j)
            if c:
                p = points[j % n]
                acc = [x + c * y for x, y in zip(acc, p)]
        out.append(tuple(acc))
    return out


def open_step_complete(points, a):
    """All outputs of an open polygon whose stencil lies inside it, with their indices."""
    n = len(points)
    lo, hi = min(a), max(a)
    out = {}
    for i in range(lo - 2, 2 * n + hi + 2):
        js = [j for j in range(-n - 10, 2 * n + 10) if (i - 2 * j) in a and a[i - 2 * j] != 0]
        if js and all(0 <= j < n for j in js):
            out[i] = tuple(sum(a[i - 2 * j] * points[j][k] for j in js) for k in range(len(points[0])))
    return out
