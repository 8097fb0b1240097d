"""Figures 1-4 of seed 000 (Tan, Wang & Shi 2017), redrawn on polygons of our own in the same spirit.

* Figure 1: scheme (4) with (u, v) = (1, 0), (1/2, 1/2), (0, 1) on two polygons.
* Figure 2: scheme (5) on strictly increasing and decreasing data (Theorem 5).
* Figure 3: scheme (5) on strictly convex data (Theorem 6).
* Figure 4: DFH vs scheme (5) vs cubic B-spline on the same polygons.

Each function takes an output directory and returns the written paths
(PNG and SVG via :func:`subdiv.figures.common.save_figure`).  The
control polygon is dotted, the limit curve (refinement level ``LEVELS``) a
full line, as in the paper.

References
----------
J. Tan, B. Wang, J. Shi, Math. Comput. Appl. 22 (2017) 22, section 5.
"""

from __future__ import annotations

import os
from fractions import Fraction as F

import numpy as np

from .common import new_figure, save_figure

__all__ = ["POLYGONS", "MONOTONE_DATA", "CONVEX_DATA", "figure1", "figure2", "figure3", "figure4", "all_figures"]

LEVELS = 7

POLYGONS = {
    "arrow": np.array([[0, 0], [3, 1], [6, 0], [5, 3], [6, 6], [3, 5], [0, 6], [1, 3]], float),
    "wave": np.array([[0, 0], [2, 2.5], [4, 0.5], [6, 3], [8, 0], [8, 5], [5, 6.5], [3, 4], [0, 5.5]], float),
}
"""Closed control polygons of Figures 1 and 4 (our choice: a star-like arrow and a wave)."""

MONOTONE_DATA = {
    # differences 0.2, 1.5, 0.3, 2.0, 0.25, 1.8, 0.4: neighbour ratios between 1/8 and 7.5 (< 8.66)
    "increasing": np.c_[np.arange(8.0), np.cumsum([0, 0.2, 1.5, 0.3, 2.0, 0.25, 1.8, 0.4])],
    "decreasing": np.c_[np.arange(8.0), 6 - np.cumsum([0, 1.6, 0.3, 0.2, 1.2, 0.2, 1.4, 0.3])],
}
"""Strictly monotone data of Figure 2; both satisfy Theorem 5's condition."""


def _convex_from_second_differences(d):
    f, slope = [0.0, 0.0], -sum(d) / 2  # centred so the minimum is mid-way
    f[1] = slope
    for v in d:
        slope += v
        f.append(f[-1] + slope)
    return np.c_[np.arange(len(f), dtype=float), f]


CONVEX_DATA = {
    "parabola-like": _convex_from_second_differences([1, 1.5, 1, 2, 1, 1.5, 1, 2, 1, 1.5, 1, 2]),
    "alternating ratio 6": _convex_from_second_differences([0.3, 1.8] * 6),
    "kink (outside bound)": _convex_from_second_differences([0.1] * 5 + [4] + [0.1] * 6),
}
"""Strictly convex, equally spaced data of Figure 3; the third exceeds Theorem 6's ratio bound."""


def _draw(ax, P, C, closed, label, color="C0"):
    Pp = np.vstack([P, P[:1]]) if closed else P
    Cp = np.vstack([C, C[:1]]) if closed else C
    ax.plot(Pp[:, 0], Pp[:, 1], ":o", color="0.45", ms=3.5, lw=1.2, label="control polygon")
    ax.plot(Cp[:, 0], Cp[:, 1], "-", color=color, lw=1.8, label=label)
    ax.set_xlabel("x")
    ax.set_ylabel("y")


def _legend_below(fig, axes, ncol=2):
    """One legend for the whole figure, under the panels, so no curve is hidden behind it."""
    seen = {}
    for ax in np.ravel(axes):
        for h, lab in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(lab, h)
    fig.tight_layout()
    fig.legend(list(seen.values()), list(seen), loc="upper center", ncol=ncol, fontsize=9, frameon=False,
               bbox_to_anchor=(0.5, 0.0))


def _stem(outdir, name):
    return os.path.join(outdir, name)


def figure1(outdir: str) -> list:
    """Scheme (4) for (u, v) = (1, 0), (1/2, 1/2), (0, 1) on two closed polygons (seed 000, Figure 1)."""
    from ..registry import scheme

    cases = [(F(1), F(0), "C^3"), (F(1, 2), F(1, 2), "C^3"), (F(0), F(1), "C^7")]
    fig, axes = new_figure(3, 2, size=(4.0, 3.8))
    for row, (pname, P) in enumerate(POLYGONS.items()):
        for col, (u, v, smooth) in enumerate(cases):
            C = scheme("tan", u=u, v=v).refine(P, LEVELS)
            ax = axes[row, col]
            _draw(ax, P, C, True, f"limit curve of scheme (4) (level {LEVELS})")
            note = "\nmask not symmetric (the u- and v-parts are centred half a step apart)" if u == v else ""
            ax.set_title(f"({'abcdef'[3 * row + col]}) u = {u}, v = {v} ({smooth}){note}", fontsize=9)
            ax.set_aspect("equal")
    _legend_below(fig, axes)
    fig.suptitle("Scheme (4) of Tan-Wang-Shi on two closed polygons: C^3 and C^7 limit curves", fontsize=12, y=1.03)
    return save_figure(fig, _stem(outdir, "seed000_figure1"))


def figure2(outdir: str) -> list:
    """Scheme (5) on strictly increasing / decreasing data, with Theorem 5's check (seed 000, Figure 2)."""
    from ..registry import scheme
    from ..shape import check_monotone

    fig, axes = new_figure(2, 1, size=(5.0, 4.0))
    for ax, (name, P) in zip(axes[0], MONOTONE_DATA.items()):
        C = scheme("tan4").refine(P, LEVELS, closed=False)
        chk = check_monotone(P)
        _draw(ax, P, C, False, "scheme (5) limit curve")
        ax.set_ylabel("f(x)")
        ax.set_title(f"({'ab'[list(MONOTONE_DATA).index(name)]}) {name}: Q^0 = {float(chk.ratio):.3g}, "
                     f"bound {chk.ratio_bound:.4g}", fontsize=10)
        ax.legend(fontsize=8, loc="upper left" if name == "increasing" else "upper right")
    fig.tight_layout()
    fig.suptitle("Scheme (5) preserves monotonicity (Theorem 5)", fontsize=12, y=1.03)
    return save_figure(fig, _stem(outdir, "seed000_figure2"))


def figure3(outdir: str) -> list:
    """Scheme (5) on strictly convex data, with Theorem 6's check (seed 000, Figure 3).

    Open data are refined with ``boundary="trim"`` (only points the data
    determine): point reflection at the ends would turn convex data concave.
    The lower row shows ``4^k`` times the second differences of the refined
    values (equal x spacing ``2^-k``, so this approximates ``f''``): the data
    are convex exactly where it is positive, which makes a loss of convexity
    visible that the curve itself hides.
    """
    from ..registry import scheme
    from ..shape import check_convex, verify_convex

    fig, axes = new_figure(3, 2, size=(4.2, 3.0), gridspec_kw={"height_ratios": (1.4, 1.0)})
    for k, (name, P) in enumerate(CONVEX_DATA.items()):
        ax, ax2 = axes[0, k], axes[1, k]
        C = scheme("tan4").refine(P, LEVELS, closed=False, boundary="trim")
        chk = check_convex(P)
        ok = verify_convex(P, levels=LEVELS).preserved
        _draw(ax, P, C, False, "scheme (5) limit curve (trimmed ends)")
        ax.set_ylabel("f(x)")
        ax.set_title(f"({'abc'[k]}) {name}\nR^0 = {float(chk.ratio):.3g} "
                     f"({'within' if chk.holds else 'outside'} bound); convex: {'yes' if ok else 'no'}", fontsize=9)
        d2 = np.diff(C[:, 1], 2) * 4.0 ** LEVELS
        x = C[1:-1, 0]
        ax2.plot(x, d2, color="k", lw=1.1, label=f"4^k * second differences of f at level k = {LEVELS}")
        ax2.fill_between(x, d2, 0, where=d2 <= 0, color="C3", alpha=0.5, lw=0, label="not convex (<= 0)")
        ax2.axhline(0, color="0.4", lw=0.8)
        ax2.set_xlim(ax.get_xlim())
        ax2.set_xlabel("x")
        ax2.set_ylabel("4^k second differences")
        ax2.set_title("refined data are convex where this is > 0", fontsize=8)
    _legend_below(fig, axes, ncol=4)
    fig.suptitle("Scheme (5) on strictly convex data: convexity kept inside Theorem 6's bound (a, b), lost outside "
                 "it (c); curve drawn where the data determine it", fontsize=11, y=1.04)
    return save_figure(fig, _stem(outdir, "seed000_figure3"))


def figure4(outdir: str) -> list:
    """DFH vs scheme (5) vs cubic B-spline on the same polygons, with Hausdorff distances (Figure 4)."""
    from ..compare import COMPARED_SCHEMES, hausdorff_to_polygon
    from ..registry import scheme

    order = [COMPARED_SCHEMES[1], COMPARED_SCHEMES[0], COMPARED_SCHEMES[2]]  # the paper's panel order
    titles = {"dfh": "DFH [7] (C^2)", "tan4": "scheme (5) (C^3)", "bspline": "cubic B-spline [8] (C^2)"}
    fig, axes = new_figure(3, 2, size=(4.0, 3.8))
    for row, P in enumerate(POLYGONS.values()):
        for col, (name, params) in enumerate(order):
            C = scheme(name, **params).refine(P, LEVELS)
            h = hausdorff_to_polygon(C, P)
            ax = axes[row, col]
            _draw(ax, P, C, True, titles[name], color=f"C{col}")
            ax.set_title(f"({'abcdef'[3 * row + col]}) {titles[name]}\nHausdorff distance {h:.3f}", fontsize=9)
            ax.set_aspect("equal")
    _legend_below(fig, axes, ncol=4)
    fig.suptitle("DFH vs scheme (5) vs cubic B-spline on the same polygons", fontsize=12, y=1.02)
    return save_figure(fig, _stem(outdir, "seed000_figure4"))


def all_figures(outdir: str) -> list:
    """Write Figures 1-4; returns all paths."""
    return figure1(outdir) + figure2(outdir) + figure3(outdir) + figure4(outdir)
