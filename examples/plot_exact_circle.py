"""
Make an exact circle
====================

The non-stationary scheme of Siddiqi & Younis reproduces the trigonometric
functions :math:`\\cos 2x, \\sin 2x`, so with the right ``alpha`` a regular
N-gon refines to an exact circle, not an approximation of one.
:mod:`subdiv.conics` picks that ``alpha`` (``pi/N``), computes how much the
circle shrinks (the limit radius over the circumradius, a convergent infinite
product) and builds the polygon whose refined curve is a *given* circle or
ellipse.
"""

import math

import matplotlib.pyplot as plt
import numpy as np

import subdiv
from subdiv import conics

# %%
# The paper's hexagon: ``alpha = pi/6``. Its limit circle has radius
# ``F`` times the circumradius:
N = 6
print("alpha = pi/%d = %.15f" % (N, conics.circle_alpha(N)))
print("radius factor of the limit circle F = %.15f" % conics.radius_factor(N))

# %%
# Refine the unit hexagon and compare with the stationary Siddiqi-Ahmad
# scheme (the limit of the trigonometric masks as the level grows). The
# spread of the distances to the centre measures how far the refined points
# are from *some* circle.
P = conics.regular_polygon(N)
sy = conics.conic_scheme(N)
sa = subdiv.scheme("siddiqi-ahmad")
levels = np.arange(1, 13)
spread = {"siddiqi-younis, alpha = pi/6": [], "siddiqi-ahmad (stationary)": []}
for k in levels:
    for label, s in zip(spread, (sy, sa)):
        r = np.hypot(*s.refine(P, int(k)).T)
        spread[label].append(r.max() - r.min())
for label, values in spread.items():
    print(f"{label:32s} spread after 12 levels: {values[-1]:.2e}")

# %%
# Exactness to rounding, level by level (:func:`subdiv.conics.reproduction_errors`):
# ``off_level_circle`` is the distance of the refined points from the circle
# predicted in closed form for that level, ``to_limit`` how far that circle
# still is from the limit circle (convergence at the rate ``4^-k``, not an
# error of reproduction).
rows = conics.reproduction_errors(N, 12)
for r in rows[::3]:
    print("level %2d  %6d points  spread %.1e  off its circle %.1e  to the limit %.1e"
          % (r["level"], r["points"], r["spread"], r["off_level_circle"], r["to_limit"]))

# %%
# Designing for the level a program stops at: with ``level=k`` the polygon is
# scaled so that the points after ``k`` steps lie on the unit circle itself.
# The paper's Table 1 reports errors of about ``1e-3``; here the radius error
# is at rounding for every ``k``.
designed = [np.abs(np.hypot(*sy.refine(conics.circle_polygon(N, level=int(k)), int(k)).T) - 1).max()
            for k in levels]
print("max radius error, polygon designed for level k:", ", ".join(f"{e:.0e}" for e in designed))

fig, ax = plt.subplots(figsize=(9.5, 4))
ax.semilogy(levels, np.maximum(designed, 1e-17), "^-", label="designed for level k: |r - 1|")
for label, values in spread.items():
    ax.semilogy(levels, np.maximum(values, 1e-17), "o-", label=label + ": radius spread")
ax.semilogy(levels, [r["to_limit"] for r in rows], "s--", label="level-k circle vs limit circle")
ax.semilogy(levels, 4.0 ** -levels, ":", color="0.5", label="4^-k")
ax.axhline(np.finfo(float).eps, color="k", lw=0.8)
ax.annotate("machine epsilon", (1, np.finfo(float).eps), textcoords="offset points", xytext=(0, 4))
ax.set_xlabel("level k")
ax.set_ylabel("distance (unit hexagon)")
ax.set_title("a hexagon refined by Siddiqi-Younis is a circle to rounding")
ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.02, 0.5))
fig.tight_layout()

# %%
# (After one step every symmetric dual scheme maps a regular polygon to
# points at one common radius, by symmetry; from the second step on, only the
# trigonometric scheme keeps them on a circle.)
#
# The inverse problem
# -------------------
# :func:`subdiv.conics.circle_polygon` and :func:`subdiv.conics.ellipse_polygon`
# return the control polygon whose limit (or whose level-``k`` points, with
# ``level=k``) is a given conic; here the points after 10 levels lie on an ellipse
# with semi-axes 3 and 1, centred at (1, 2) and rotated by 30 degrees.
rot = math.radians(30)
E = conics.ellipse_polygon(N, (3.0, 1.0), center=(1.0, 2.0), rotation=rot, level=10)
Q = sy.refine(E, 10)
c, s = math.cos(rot), math.sin(rot)
u = (c * (Q[:, 0] - 1) + s * (Q[:, 1] - 2)) / 3.0
v = (-s * (Q[:, 0] - 1) + c * (Q[:, 1] - 2)) / 1.0
print("max |(x/a)^2 + (y/b)^2 - 1| after 10 levels: %.1e" % np.abs(u ** 2 + v ** 2 - 1).max())

t = np.linspace(0, 2 * math.pi, 400)
fig, ax = plt.subplots(figsize=(6, 4))
ax.plot(*np.vstack([E, E[:1]]).T, "o--", color="0.6", label="designed control hexagon")
ax.plot(1 + 3 * c * np.cos(t) - s * np.sin(t), 2 + 3 * s * np.cos(t) + c * np.sin(t), color="C1", lw=4,
        alpha=0.4, label="target ellipse")
ax.plot(*Q.T, ".", ms=1.5, color="C0", label="10 levels of siddiqi-younis")
ax.set_aspect("equal")
ax.legend(fontsize=8, loc="lower right")
ax.set_title("the polygon whose limit is a given ellipse")
fig.tight_layout()
