"""Wavefront OBJ text: ``v``, ``vn`` and ``f v//vn`` lines.

Coordinates are written with ``repr`` (shortest round-trip form), so an OBJ
file carries the float64 points exactly -- the exact-torus guarantee
survives the file.  OBJ allows quads; they are kept unless the mesh was
triangulated.
"""

from __future__ import annotations

import io

from .mesh import Mesh


def encode_obj(mesh: Mesh, comment: str = "") -> str:
    """The OBJ text of ``mesh`` (1-based indices, one normal per vertex).

    Examples
    --------
    >>> from subdiv.surface.mesh import grid_mesh
    >>> print(encode_obj(grid_mesh([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]])), end="")
    # subdiv surface: 4 vertices, 1 faces
    v 0.0 0.0 0.0
    v 0.0 1.0 0.0
    v 1.0 0.0 0.0
    v 1.0 1.0 0.0
    vn 0.0 0.0 1.0
    vn 0.0 0.0 1.0
    vn 0.0 0.0 1.0
    vn 0.0 0.0 1.0
    f 1//1 3//3 4//4 2//2
    """
    out = io.StringIO()
    out.write(f"# subdiv surface: {len(mesh.vertices)} vertices, {len(mesh.faces)} faces\n")
    for line in comment.splitlines():
        out.write(f"# {line}\n")
    # Formatting dominates the cost; one repr per float and %-joins are the fastest pure-Python way.
    for tag, arr in (("v", mesh.vertices), ("vn", mesh.normals)):
        it = iter(list(map(repr, arr.ravel().tolist())))
        out.write("".join([f"{tag} %s %s %s\n" % xyz for xyz in zip(it, it, it)]))
    k = mesh.faces.shape[1]
    it = iter(list(map(str, (mesh.faces + 1).ravel().tolist())))
    line = "f " + " ".join(["%s//%s"] * k) + "\n"
    out.write("".join([line % tuple(x for x in face for _ in (0, 1)) for face in zip(*[it] * k)]))
    return out.getvalue()
