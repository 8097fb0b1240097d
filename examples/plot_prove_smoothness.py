"""
Prove a scheme is C^k
=====================

:func:`subdiv.analyze` proves smoothness exactly, on the symbol, with
Fractions: it forms the divided-difference schemes
:math:`a^{(n)}(z) = (2z/(1+z))^n a(z)` and looks for the smallest :math:`L`
with :math:`\\|(S_{n+1}/2)^L\\|_\\infty < 1` (Tan, Wang & Shi 2017,
Theorem 3). Every number in the proof table is exact; a failed row says why
it failed, and a failed *sufficient* test is never reported as divergence.
"""

from fractions import Fraction

import matplotlib.pyplot as plt

import subdiv
from subdiv.analysis.regions import region_1d, region_2d

# %%
# The proof for scheme (5) of the paper
# -------------------------------------
# ``tan4`` is the five-point family at ``(u, v) = (1, 0)``.
report = subdiv.analyze("tan4")
print(report.to_markdown())

# %%
# The report is also plain data (``subdiv analyze tan4 --json`` prints the same):
d = report.to_dict()
print("proven C^%d, reproduces degree %d, support %s" % (d["continuity"], d["reproduction_degree"], d["support"]))
for row in d["proof"]:
    print(f"C^{row['order']}: L = {row['L']}, norm = {row['norm']}, passed = {row['passed']}")

# %%
# Any mask can be analysed the same way, for instance a user-typed one. The
# cubic B-spline mask ``(1, 4, 6, 4, 1)/8`` is C^2 (its symbol is
# :math:`(1+z)^4/8`), and the analysis proves exactly that:
bs = subdiv.analyze([Fraction(c, 8) for c in (1, 4, 6, 4, 1)])
print("cubic B-spline: C^%d, generation degree %d" % (bs["continuity"], bs["generation_degree"]))

# %%
# A parameter region
# ------------------
# For the whole family ``tan(u, v)`` the ``L = 1`` test is a finite set of
# linear inequalities in ``(u, v)``, so the region where it proves
# :math:`C^n` is an exact convex polygon. On the line ``u + v = 1`` the
# region for :math:`C^3` is the paper's interval ``-32/329 < v < 576/329``:
line = region_1d("tan", 3, ("u", "v"), line={"u": "1 - v"})
print("C^3 on u + v = 1:", line.kind, [str(x) for x in line.interval])

# %%
# The polygons for :math:`C^0 .. C^3` (inside the box ``[-4, 4]^2``), with
# the named members of the family marked:
fig, ax = plt.subplots(figsize=(6.5, 5))
for n in range(4):
    r = region_2d("tan", n)
    if r.kind != "polygon":
        print(f"C^{n}: {r.kind}")
        continue
    xs, ys = zip(*[(float(x), float(y)) for x, y in r.vertices])
    ax.fill(xs, ys, alpha=0.2, color=f"C{n}", label=f"C^{n} proven (L = 1)")
    ax.plot(xs + xs[:1], ys + ys[:1], lw=1.2, color=f"C{n}")
for name, (u, v) in {"dlg (0, 0)": (0, 0), "tan4 (1, 0)": (1, 0), "cao-tan (0, 1)": (0, 1)}.items():
    ax.plot(u, v, "ko", ms=4)
    ax.annotate(name, (u, v), textcoords="offset points", xytext=(5, 5))
ax.set_xlabel("u")
ax.set_ylabel("v")
ax.set_title("where the L = 1 norm test proves C^n for tan(u, v)")
ax.legend(loc="lower left", fontsize=8)
fig.tight_layout()

# %%
# Membership is exact, so it agrees with the full analysis of a member:
# ``tan4`` lies in the C^3 polygon and the analysis proves C^3 for it.
#
# The regions are only where ``L = 1`` suffices. The DLG scheme ``(0, 0)``
# sits on the *boundary* of the C^1 polygon (its ``L = 1`` norm is exactly 1),
# yet :func:`subdiv.analyze` proves C^1 for it with ``L = 2``; a point outside
# a polygon is "not proven with L = 1", never "not C^n".
print("tan4 in the C^3 region:", region_2d("tan", 3).contains(1, 0))
c1 = region_2d("tan", 1)
dlg = subdiv.analyze("dlg")
print("dlg in the C^1 region (L = 1):", c1.contains(0, 0), "- analyze proves C^%d:" % dlg["continuity"],
      [(f"C^{p['order']}", p["L"], p["norm"]) for p in dlg["proof"]])
