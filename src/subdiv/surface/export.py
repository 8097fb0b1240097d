"""Mesh files by extension (``.obj``, ``.stl``, ``.glb``), written atomically."""

from __future__ import annotations

import os

from ..errors import FormatError

MESH_FORMATS = (".obj", ".stl", ".glb")


def encode_mesh(mesh, ext: str, comment: str = ""):
    """The file contents of ``mesh`` in the format of extension ``ext``.

    Examples
    --------
    >>> import numpy as np
    >>> from subdiv.surface.mesh import Mesh
    >>> square = Mesh(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]), np.array([[0, 1, 2, 3]]),
    ...               np.tile([0.0, 0, 1], (4, 1)))
    >>> text = encode_mesh(square, ".obj", "square")
    >>> [line for line in text.splitlines() if line.startswith("f ")]
    ['f 1//1 2//2 3//3 4//4']
    """
    ext = ext.lower()
    if ext == ".obj":
        from .obj import encode_obj

        return encode_obj(mesh, comment)
    if ext == ".stl":
        from .stl import encode_stl

        return encode_stl(mesh, (comment.splitlines() or ["subdiv surface"])[0])
    if ext == ".glb":
        from .gltf import encode_glb

        return encode_glb(mesh)
    raise FormatError(f"unknown mesh format {ext or '(no extension)'!r}; known: "
                      f"{', '.join(e.lstrip('.') for e in MESH_FORMATS)}")


def write_mesh(path: str, mesh, comment: str = "") -> None:
    """Write ``mesh`` to ``path`` in the format of its extension; the file is complete or absent.

    Examples
    --------
    >>> import os, tempfile
    >>> from subdiv.surface.mesh import grid_mesh
    >>> path = os.path.join(tempfile.mkdtemp(), "quad.obj")
    >>> write_mesh(path, grid_mesh([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]]))
    >>> open(path).read().count("\\nv ")
    4
    """
    from ..io.atomic import write_text_atomic

    data = encode_mesh(mesh, os.path.splitext(path)[1], comment)
    write_text_atomic(path, data)
