"""Binary STL: an 80-byte header, a triangle count, 50 bytes per triangle.

STL stores float32 coordinates and one facet normal per triangle (no
vertex normals, no shared vertices); that is the format, so STL output is
accurate to float32 (about 1e-7 relative).  Use OBJ for exact coordinates.
"""

from __future__ import annotations

import numpy as np

from .mesh import Mesh, check_float32

_RECORD = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])


def facet_normals(V: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Unit normals of triangles (zero for degenerate ones, as STL readers expect).

    Examples
    --------
    A counter-clockwise triangle in the xy plane faces +z; a repeated vertex has no normal:

    >>> V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> facet_normals(V, np.array([[0, 1, 2], [0, 0, 1]]))
    array([[0., 0., 1.],
           [0., 0., 0.]])
    """
    p = V[tris]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    length = np.linalg.norm(n, axis=1)
    ok = length > 0
    n[ok] /= length[ok, None]
    return n


def encode_stl(mesh: Mesh, header: str = "subdiv surface") -> bytes:
    """Binary STL bytes of ``mesh`` (quads are split into triangles).

    Examples
    --------
    >>> from subdiv.surface.mesh import grid_mesh
    >>> data = encode_stl(grid_mesh([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]]))
    >>> len(data), int.from_bytes(data[80:84], "little")
    (184, 2)
    """
    check_float32(mesh, "STL")
    tris = mesh.triangles()
    rec = np.zeros(len(tris), dtype=_RECORD)
    rec["normal"] = facet_normals(mesh.vertices, tris)
    rec["v"] = mesh.vertices[tris]
    head = header.encode("ascii", "replace")[:80].ljust(80, b" ")
    if head.lower().startswith(b"solid"):  # would make readers take it for ASCII STL
        head = (b"binary " + head)[:80]
    return head + np.uint32(len(tris)).tobytes() + rec.tobytes()
