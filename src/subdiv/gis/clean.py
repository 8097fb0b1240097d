"""Degenerate input: repeated consecutive points and closing duplicates.

Subdivision itself is happy with collinear runs and two-point lines (every
scheme reproduces straight lines), but a zero-length segment makes turning
angles and vertex normals undefined, so repeated points are dropped first.
"""

from __future__ import annotations

import numpy as np

from ..engine.validate import as_points


def clean(coords, closed: bool):
    """Drop repeated consecutive points (and, if closed, the closing duplicates).

    Returns
    -------
    points : ndarray (m, d)
    index : ndarray (n,) of int
        ``index[i]`` is the row of ``points`` that input vertex ``i`` became,
        so vertex indices given by the user can be mapped.

    Examples
    --------
    >>> pts, idx = clean([[0, 0], [0, 0], [1, 0], [1, 1], [0, 0]], closed=True)
    >>> pts.tolist(), idx.tolist()
    ([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], [0, 0, 1, 2, 0])
    """
    P, _ = as_points(coords)
    if P.ndim == 1:  # pragma: no cover - as_points returns (n, d)
        P = P.reshape(-1, 1)
    same = np.all(P[1:] == P[:-1], axis=1)
    keep = np.concatenate(([True], ~same))
    index = np.cumsum(keep) - 1
    Q = P[keep]
    if closed:
        m = len(Q)
        while m > 1 and np.all(Q[m - 1] == Q[0]):
            m -= 1
        index = np.where(index >= m, 0, index)
        Q = Q[:m]
    return Q, index
