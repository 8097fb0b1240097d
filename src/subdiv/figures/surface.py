"""Demo-report figure: the exact torus from the trigonometric scheme, and how exact it is."""

from __future__ import annotations

import os

import numpy as np

R, r = 3.0, 1.0
SIDES = (10, 6)
DRAW_STRIDE = 2


def _torus_samples(n, m):
    u, v = np.meshgrid(2 * np.pi * np.arange(n) / n, 2 * np.pi * np.arange(m) / m, indexing="ij")
    return np.stack([(R + r * np.cos(v)) * np.cos(u), (R + r * np.cos(v)) * np.sin(u), r * np.sin(v)], -1)


def _closed(G):
    # Repeat the seam for drawing only (plot_surface needs closed lines listed twice).
    G = np.concatenate([G, G[:1]], axis=0)
    return np.concatenate([G, G[:, :1]], axis=1)


def figure_torus(outdir: str) -> list:
    """Draw the torus figure into ``outdir``; returns the PNG and SVG paths.

    Left: the 10 x 6 control grid designed by
    :func:`subdiv.surface.revolution.torus` and its 4-level refinement,
    shaded by the outward normal.  Right: largest distance to the exact
    torus after each level for the level-compensated design, the design for
    the limit surface, and plain samples of the torus used as control points
    (1..7 levels).

    Examples
    --------
    >>> import tempfile
    >>> [p.rsplit(".", 1)[1] for p in figure_torus(tempfile.mkdtemp())]  # doctest: +SKIP
    ['png', 'svg']
    """
    from ..surface import refine
    from ..surface.mesh import grid_mesh
    from ..surface.revolution import torus, torus_distance, trig_scheme
    from .common import new_figure, save_figure

    design = torus(R, r, SIDES, levels=4)
    G = design.refine()
    normals = grid_mesh(G, True, True).normals.reshape(G.shape)
    light = np.array([0.4, -0.5, 0.77])
    shade = np.clip(normals @ (light / np.linalg.norm(light)), 0, 1)

    fig, axes = new_figure(2, 1, size=(5.2, 4.4))
    axes[0, 0].remove()
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    import matplotlib.cm as cm

    # Every second refined point is drawn (80 x 48 faces): at this size it looks the same as all
    # 160 x 96, and the 3-D polygon sort was most of the demo's time.  The surface is rasterised
    # inside the SVG so that file stays small; the red control net stays vector.
    S = _closed(G)[::DRAW_STRIDE, ::DRAW_STRIDE]
    colours = cm.viridis(0.25 + 0.7 * _closed(shade)[::DRAW_STRIDE, ::DRAW_STRIDE])
    ax.plot_surface(S[..., 0], S[..., 1], S[..., 2], facecolors=colours, rstride=1, cstride=1,
                    linewidth=0, antialiased=False, shade=False, rasterized=True)
    C = _closed(design.grid)
    ax.plot_wireframe(C[..., 0], C[..., 1], C[..., 2], color="tab:red", linewidth=0.7)
    ax.scatter(*design.grid.reshape(-1, 3).T, color="tab:red", s=4)
    ax.set_box_aspect((1, 1, 0.45))
    lim = (R + r) * 1.1
    ax.set(xlim=(-lim, lim), ylim=(-lim, lim), zlim=(-lim * 0.45, lim * 0.45))
    ax.set_axis_off()
    ax.view_init(elev=32, azim=-60)
    ax.set_title(f"torus R={R:g}, r={r:g}: {SIDES[0]}x{SIDES[1]} control grid (red),\n"
                 f"4 levels of Siddiqi-Younis, alpha = pi/N per direction", fontsize=9)

    ax2 = axes[0, 1]
    levels = np.arange(1, 8)
    samples = _torus_samples(*SIDES)
    s_u, s_v = trig_scheme(SIDES[0]), trig_scheme(SIDES[1])
    limit = torus(R, r, SIDES, levels=None)
    exact, lim_err, naive = [], [], []
    for k in levels:
        exact.append(torus_distance(torus(R, r, SIDES, levels=int(k)).refine(), R, r).max())
        lim_err.append(torus_distance(limit.refine(int(k)), R, r).max())
        naive.append(torus_distance(refine(samples, int(k), s_u, s_v, True, True), R, r).max())
    floor = 1e-17  # exact zeros cannot be drawn on a log axis
    ax2.semilogy(levels, np.maximum(exact, floor), "o-", label="design for the levels applied")
    ax2.semilogy(levels, lim_err, "s-", label="design for the limit surface")
    ax2.semilogy(levels, naive, "^-", label="torus samples as control points")
    ax2.axhline(1e-10, color="grey", linestyle=":", linewidth=1)
    ax2.text(levels[0], 2e-10, "1e-10 target", ha="left", fontsize=8, color="grey")
    ax2.set(xlabel="levels", ylabel="max distance to the exact torus", ylim=(1e-17, 10))
    ax2.grid(True, which="major", alpha=0.3)
    ax2.legend(fontsize=8, loc="center right", bbox_to_anchor=(1.0, 0.5))
    ax2.set_title("exactness of the refined points", fontsize=9)
    return save_figure(fig, os.path.join(outdir, "surface_torus"))
