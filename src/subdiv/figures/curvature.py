"""Curvature plots and curvature combs of scheme (5), DFH and the cubic B-spline on the same polygon.

Curvature exposes what the eye misses in Figure 4: a C^2 curve has a
continuous curvature plot; wiggles in the plot or in the comb are the
fairness defects a designer cares about.
"""

from __future__ import annotations

import os

import numpy as np

from .common import new_figure, save_figure
from .seed000 import _legend_below

__all__ = ["curvature_plot", "curvature_combs", "all_figures"]

LEVELS = 7
_TITLES = {"tan4": "scheme (5)", "dfh": "DFH", "bspline": "cubic B-spline"}


def _curves(polygon):
    from ..compare import COMPARED_SCHEMES
    from ..registry import scheme

    P = np.asarray(polygon, float)
    out = []
    for name, params in COMPARED_SCHEMES:
        s = scheme(name, **params)
        out.append((name, s.refine(P, LEVELS), s.mask()))
    return P, out


def _parameter(mask, count: int, n: int) -> np.ndarray:
    """Old-polygon parameter of each refined point (vertex j at t = j).

    A step puts output ``i`` at ``(i - c)/2`` with ``c`` the mask centre
    (docs/conventions.md); over ``LEVELS`` steps output 0 drifts to
    ``-c (1 - 2^-LEVELS)``, half a vertex for the dual schemes.
    """
    c = (mask.start + mask.end) / 2
    return (np.arange(count) * n / count - c * (1 - 2.0 ** -LEVELS)) % n


def _default_polygon():
    from .seed000 import POLYGONS

    return POLYGONS["arrow"]


def curvature_plot(outdir: str, polygon=None, stem: str = "curvature") -> list:
    """Signed curvature against the curve parameter for the three schemes; returns the paths."""
    from ..compare import curvature

    P, curves = _curves(_default_polygon() if polygon is None else polygon)
    fig, axes = new_figure(1, 1, size=(8.0, 3.8))
    ax = axes[0, 0]
    for k, (name, C, mask) in enumerate(curves):
        t = _parameter(mask, len(C), len(P))
        order = np.argsort(t)
        ax.plot(t[order], curvature(C)[order], color=f"C{k}", lw=1.5, label=_TITLES[name])
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_xlabel("parameter t (control point index)")
    ax.set_ylabel("signed curvature kappa")
    ax.set_xlim(0, len(P))
    ax.set_title("Curvature of the three limit curves (level 7) on the same closed polygon", fontsize=11)
    # Outside the axes: inside, it covered a curvature peak at t = n.
    ax.legend(fontsize=9, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    return save_figure(fig, os.path.join(outdir, stem))


def curvature_combs(outdir: str, polygon=None, stem: str = "curvature_combs") -> list:
    """Curvature combs (one panel per scheme, common scale); returns the paths."""
    from ..compare import curvature, curvature_comb

    P, curves = _curves(_default_polygon() if polygon is None else polygon)
    kmax = max(float(np.abs(curvature(C)).max()) for _, C, _ in curves)
    scale = 0.12 * float(np.hypot(*np.ptp(P, axis=0))) / kmax
    fig, axes = new_figure(3, 1, size=(4.2, 4.2))
    for k, (ax, (name, C, _)) in enumerate(zip(axes[0], curves)):
        base, tip = curvature_comb(C, scale=scale)
        step = max(1, len(C) // 240)
        seg = np.stack([base[::step], tip[::step]], axis=1)
        from matplotlib.collections import LineCollection

        ax.add_collection(LineCollection(seg, colors="0.55", linewidths=0.6, label="comb (scaled curvature)"))
        ends = tip[::step]
        ax.plot(*np.vstack([ends, ends[:1]]).T, color="0.35", lw=0.8)  # closed curve: close the comb's outline
        Pp = np.vstack([P, P[:1]])
        ax.plot(Pp[:, 0], Pp[:, 1], ":o", color="0.7", ms=3, lw=1, label="control polygon")
        Cp = np.vstack([C, C[:1]])
        ax.plot(Cp[:, 0], Cp[:, 1], color=f"C{k}", lw=1.8, label=_TITLES[name])
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_title(f"{_TITLES[name]}: max |kappa| = {np.abs(curvature(C)).max():.2f}", fontsize=10)
    _legend_below(fig, axes, ncol=5)
    fig.suptitle("Curvature combs (same scale in every panel)", fontsize=12, y=1.07)
    return save_figure(fig, os.path.join(outdir, stem))


def all_figures(outdir: str) -> list:
    return curvature_plot(outdir) + curvature_combs(outdir)
