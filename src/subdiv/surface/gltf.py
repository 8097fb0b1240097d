"""glTF 2.0 binary (``.glb``): one mesh, positions, normals and triangle indices.

Layout (glTF 2.0 specification, section "Binary glTF Layout"): a 12-byte
header, a JSON chunk padded with spaces and a BIN chunk padded with zeros,
each to a multiple of 4 bytes.  glTF stores float32 attributes; positions
carry the ``min``/``max`` bounds the specification requires.  Normals are
unit length as required (see :func:`subdiv.surface.mesh.grid_mesh`).
"""

from __future__ import annotations

import json
import struct

import numpy as np

from ..errors import ResourceLimitError
from .mesh import Mesh, check_float32

_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
_FLOAT, _UNSIGNED_INT = 5126, 5125
_MAX_GLB = 2 ** 32 - 1  # the header's length field is a uint32


def _pad(data: bytes, fill: bytes) -> bytes:
    return data + fill * (-len(data) % 4)


def encode_glb(mesh: Mesh, name: str = "subdiv surface") -> bytes:
    """GLB bytes of ``mesh`` (quads are split into triangles).

    Examples
    --------
    >>> from subdiv.surface.mesh import grid_mesh
    >>> data = encode_glb(grid_mesh([[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]]))
    >>> data[:4], int.from_bytes(data[4:8], "little"), len(data) % 4
    (b'glTF', 2, 0)
    """
    check_float32(mesh, "glTF")
    pos = np.ascontiguousarray(mesh.vertices, dtype="<f4")
    nrm = np.ascontiguousarray(mesh.normals, dtype="<f4")
    idx = np.ascontiguousarray(mesh.triangles(), dtype="<u4")
    parts = [pos.tobytes(), nrm.tobytes(), idx.tobytes()]
    offsets = np.cumsum([0] + [len(p) for p in parts[:-1]]).tolist()
    doc = {
        "asset": {"version": "2.0", "generator": "subdiv"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": name}],
        "meshes": [{"name": name, "primitives": [
            {"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "mode": 4}]}],
        "buffers": [{"byteLength": sum(len(p) for p in parts)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": offsets[0], "byteLength": len(parts[0]), "target": _ARRAY_BUFFER},
            {"buffer": 0, "byteOffset": offsets[1], "byteLength": len(parts[1]), "target": _ARRAY_BUFFER},
            {"buffer": 0, "byteOffset": offsets[2], "byteLength": len(parts[2]),
             "target": _ELEMENT_ARRAY_BUFFER},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": _FLOAT, "count": len(pos), "type": "VEC3",
             "min": pos.min(axis=0).astype(float).tolist(), "max": pos.max(axis=0).astype(float).tolist()},
            {"bufferView": 1, "componentType": _FLOAT, "count": len(nrm), "type": "VEC3"},
            {"bufferView": 2, "componentType": _UNSIGNED_INT, "count": int(idx.size), "type": "SCALAR"},
        ],
    }
    js = _pad(json.dumps(doc, separators=(",", ":")).encode("utf-8"), b" ")
    binary = _pad(b"".join(parts), b"\0")
    total = 12 + 8 + len(js) + 8 + len(binary)
    if total > _MAX_GLB:
        raise ResourceLimitError(f"mesh too large for glTF binary ({total:,} bytes > 4 GiB); use fewer levels")
    return (b"glTF" + struct.pack("<II", 2, total)
            + struct.pack("<I", len(js)) + b"JSON" + js
            + struct.pack("<I", len(binary)) + b"BIN\0" + binary)
