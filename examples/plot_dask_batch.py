"""
Batch on a Dask cluster
=======================

:func:`subdiv.batch.smooth_batch` smooths every feature of a large file
(GeoJSON-lines, CSV with WKT, GeoParquet) on a Dask cluster, reading and
writing one chunk at a time, so memory stays bounded whatever the file size.
Every feature goes through :func:`subdiv.gis.smooth`, so the batch gives the
same coordinates as the direct call; a feature that fails is reported with
its index and the others complete. Needs the ``dask`` and ``gis`` extras.

On a real cluster pass the scheduler's address
(``smooth_batch(src, dst, scheduler="tcp://host:8786")`` or
``subdiv batch ... --scheduler tcp://host:8786`` on the command line). To
keep this page quick to build, the example runs an in-process cluster
(``processes=False``: threads instead of worker processes), which exercises
the same chunked, streaming code path.
"""

import json
import math
import os
import tempfile

import matplotlib.pyplot as plt
import numpy as np
from distributed import Client
from shapely.geometry import shape

from subdiv.batch import smooth_batch
from subdiv.gis import smooth

# %%
# A small input file: 200 random "contour" rings and one broken feature
# (a ring with two vertices cannot be smoothed).
rng = np.random.default_rng(7)
work = tempfile.mkdtemp(prefix="subdiv-batch-")
src, dst = os.path.join(work, "contours.geojsonl"), os.path.join(work, "smooth.geojsonl")
with open(src, "w") as f:
    for i in range(200):
        t = np.linspace(0, 2 * math.pi, 9, endpoint=False)
        r = 1 + 0.3 * rng.random(9)
        ring = np.column_stack([(i % 10) * 3 + r * np.cos(t), (i // 10) * 3 + r * np.sin(t)]).round(3).tolist()
        geom = {"type": "Polygon", "coordinates": [ring + ring[:1]]}
        f.write(json.dumps({"type": "Feature", "properties": {"id": i}, "geometry": geom}) + "\n")
    f.write(json.dumps({"type": "Feature", "properties": {"id": "broken"},
                        "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [0, 0]]]}}) + "\n")

# %%
# Run the batch; the failure is reported, not raised.
with Client(processes=False, n_workers=2, threads_per_worker=1, dashboard_address=None) as client:
    report = smooth_batch(src, dst, "tan4", 3, client=client, chunk_size=32, max_in_flight=4)
print(f"{report.total} features, {report.ok} smoothed, failed: {report.failed}")

# %%
# The output keeps the input order and properties, and every feature equals
# the direct call of :func:`subdiv.gis.smooth`:
with open(src) as f:
    inputs = [json.loads(line) for line in f]
with open(dst) as f:
    outputs = [json.loads(line) for line in f]
direct = smooth(shape(inputs[0]["geometry"]), "tan4", 3)
print("first output id:", outputs[0]["properties"]["id"], "- same as the direct call:",
      shape(outputs[0]["geometry"]).equals_exact(direct, 1e-12))

fig, ax = plt.subplots(figsize=(7, 4.4))
for a, b in zip(inputs[:60], outputs[:60]):
    ax.plot(*shape(a["geometry"]).exterior.xy, "o-", color="0.6", lw=0.8, ms=2)
    ax.plot(*shape(b["geometry"]).exterior.xy, color="C0", lw=1)
ax.set_aspect("equal")
ax.set_title("first 60 of 200 features, input (grey) and smoothed batch output")
fig.tight_layout()
