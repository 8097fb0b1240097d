"""
Turn a profile into an exact surface of revolution
==================================================

A designer sketches half of a vase as a handful of control points ``(rho, z)``:
distance from the axis and height. :func:`subdiv.surface.revolution.revolve`
builds a control grid whose refinement is the surface swept by the *refined*
profile. Around the axis it uses the Siddiqi–Younis scheme with
``alpha = pi/N``, which reproduces circles, so every ring of the refined mesh
is an exact circle, not a polygon that only approaches one. This is what the
playground's "Surface of revolution" panel calls.
"""

import matplotlib.pyplot as plt
import numpy as np

import subdiv
from subdiv.surface.mesh import grid_mesh
from subdiv.surface.revolution import revolve

# %%
# The profile: an open polyline of seven points, refined along its length with
# scheme (5) of Tan, Wang & Shi (``tan4``), ends kept by the default ``reflect``
# boundary.
profile = np.array([[1.0, 0.0], [2.2, 0.4], [2.6, 1.6], [1.4, 2.8], [1.0, 3.8], [1.5, 4.6], [1.7, 5.0]])
along = subdiv.scheme("tan4")
design = revolve(profile, sides=12, levels=4, scheme_v=along, closed_v=False)
G = design.refine()
print("control grid", design.grid.shape, "-> refined grid", G.shape)

# %%
# How exact are the rings? Refine the profile on its own with the curve engine
# (a second computation) and compare every grid point with the circle through
# its profile point: radius ``rho'`` around the axis at height ``z'``.
Q = along.refine(profile, 4, closed=False)
radius_error = np.abs(np.hypot(G[..., 0], G[..., 1]) - Q[None, :, 0]).max()
height_error = np.abs(G[..., 2] - Q[None, :, 1]).max()
print(f"largest radius error {radius_error:.1e}, largest height error {height_error:.1e}")

# %%
# Draw the mesh, the refined profile, and the control profile in the plane
# ``y = 0``. :func:`subdiv.surface.mesh.grid_mesh` gives the faces (an OBJ,
# STL or glTF file is one call away with :mod:`subdiv.surface.export`).
mesh = grid_mesh(G, closed_u=True, closed_v=False)
print(len(mesh.vertices), "vertices,", len(mesh.faces), "quads")

fig = plt.figure(figsize=(9, 4.5))
ax = fig.add_subplot(1, 2, 1)
ax.plot(profile[:, 0], profile[:, 1], "o:", color="0.4", label="control profile")
ax.plot(Q[:, 0], Q[:, 1], color="C0", label="refined profile (tan4, 4 levels)")
ax.axvline(0, color="C3", lw=1, ls="--", label="axis")
ax.set_aspect("equal")
ax.set_xlabel("rho (distance from the axis)")
ax.set_ylabel("z")
ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), fontsize=8)
ax3 = fig.add_subplot(1, 2, 2, projection="3d")
Gc = np.concatenate([G, G[:1]])  # repeat the first ring: the plot closes around the axis
ax3.plot_surface(Gc[..., 0], Gc[..., 1], Gc[..., 2], color="C0", alpha=0.35, linewidth=0.2, edgecolor="C0",
                 rstride=2, cstride=2)
ax3.set_box_aspect((1, 1, 1.1))
ax3.set_title("rings are exact circles", fontsize=10)
ax3.set_axis_off()
fig.tight_layout()
plt.show()
