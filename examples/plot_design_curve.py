"""
Design a curve
==============

A handful of control points, three schemes, the same polygon: the interpolating
DLG four-point scheme passes through the points, the approximating scheme (5) of
Tan, Wang & Shi and the cubic B-spline cut the corners.
"""

import matplotlib.pyplot as plt
import numpy as np

import subdiv

P = np.array([[0, 0], [1, 2], [3, 2.4], [4.5, 0.8], [6, 2.2], [7, 0]], float)

fig, ax = plt.subplots(figsize=(7, 3.5))
ax.plot(*P.T, "o--", color="0.6", label="control polygon")
for name in ["dlg", "tan4", "bspline"]:
    curve = subdiv.scheme(name).refine(P, levels=6, closed=False)
    ax.plot(*curve.T, label=name)
ax.set_xlabel("x")
ax.set_ylabel("y")
ax.set_aspect("equal")
ax.legend()
ax.set_title("open curve, ends fixed by reflection")

# %%
# The same points as a closed polygon:
fig, ax = plt.subplots(figsize=(5, 4))
ax.plot(*np.vstack([P, P[:1]]).T, "o--", color="0.6", label="control polygon")
for name in ["dlg", "tan4", "bspline"]:
    c = subdiv.scheme(name).refine(P, levels=6)
    ax.plot(*np.vstack([c, c[:1]]).T, label=name)
ax.set_aspect("equal")
ax.legend()
ax.set_xlabel("x")
ax.set_ylabel("y")
