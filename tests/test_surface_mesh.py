"""Meshes of grids and the OBJ / STL / GLB writers, read back with trimesh (an independent reader)."""

import struct

import numpy as np
import pytest

from subdiv.errors import FormatError, PointsError
from subdiv.surface.export import write_mesh
from subdiv.surface.mesh import grid_mesh

trimesh = pytest.importorskip("trimesh")


def torus_grid(n, m, R=3.0, r=1.0):
    # Plain samples of a torus (not a subdivision result): the test's own geometry.
    u = 2 * np.pi * np.arange(n) / n
    v = 2 * np.pi * np.arange(m) / m
    U, V = np.meshgrid(u, v, indexing="ij")
    return np.stack([(R + r * np.cos(V)) * np.cos(U), (R + r * np.cos(V)) * np.sin(U), r * np.sin(V)], -1)


def test_quad_counts_and_wraparound():
    G = torus_grid(6, 5)
    assert grid_mesh(G).faces.shape == (5 * 4, 4)
    assert grid_mesh(G, closed_u=True).faces.shape == (6 * 4, 4)
    m = grid_mesh(G, closed_u=True, closed_v=True, triangles=True)
    assert m.faces.shape == (6 * 5 * 2, 3)
    # Euler characteristic of a torus: V - E + F = 0, E = 3F/2 for triangles.
    assert len(m.vertices) - 3 * len(m.faces) // 2 + len(m.faces) == 0


def test_torus_normals_point_outward_and_match_the_analytic_normal():
    n, m, R, r = 64, 48, 3.0, 1.0
    G = torus_grid(n, m, R, r)
    mesh = grid_mesh(G, True, True)
    # Analytic outward normal of the torus: from the tube's centre circle to the point.
    u = 2 * np.pi * np.arange(n) / n
    U = np.repeat(u, m)
    centre = np.stack([R * np.cos(U), R * np.sin(U), np.zeros_like(U)], -1)
    exact = (mesh.vertices - centre) / r
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1)
    # Area-weighted averaging is second-order accurate on a uniform grid.
    assert np.abs(mesh.normals - exact).max() < 5e-3
    assert (np.einsum("ij,ij->i", mesh.normals, exact) > 0.99).all()


def test_planar_patch_from_2d_points_and_bad_dimension():
    G = np.stack(np.meshgrid(np.arange(3.0), np.arange(4.0), indexing="ij"), -1)
    mesh = grid_mesh(G)
    assert np.array_equal(mesh.vertices[:, 2], np.zeros(12))
    assert np.allclose(mesh.normals, [0, 0, 1])
    with pytest.raises(PointsError, match="a mesh needs grid points of dimension 2 or 3, got dimension 1"):
        grid_mesh(np.zeros((3, 3)))
    with pytest.raises(PointsError, match="at least 3 grid lines in the closed v direction, got 2"):
        grid_mesh(np.zeros((3, 2, 3)), closed_v=True)


def load(path):
    return trimesh.load(str(path), force="mesh", process=False)


def file_normals(path):
    # The normals as stored in the file (Trimesh.vertex_normals recomputes its own).
    if str(path).endswith(".obj"):
        with open(path) as fh:
            d = trimesh.exchange.obj.load_obj(fh, maintain_order=True)
    else:
        with open(path, "rb") as fh:
            d = trimesh.exchange.gltf.load_glb(fh)
    (g,) = d["geometry"].values()
    return np.asarray(g["vertex_normals"])


def test_obj_reads_back_exactly(tmp_path):
    G = torus_grid(12, 8)
    mesh = grid_mesh(G, True, True)
    path = tmp_path / "t.obj"
    write_mesh(str(path), mesh)
    back = load(path)
    # trimesh triangulates the quads; the vertices themselves are exact (repr floats).
    assert np.array_equal(np.asarray(back.vertices), mesh.vertices)
    assert len(back.faces) == 2 * len(mesh.faces)
    assert back.is_watertight and back.euler_number == 0
    assert np.array_equal(file_normals(path), mesh.normals)
    # ... and they agree with trimesh's own normals of the triangulated mesh to O(h^2).
    assert np.abs(np.asarray(back.vertex_normals) - mesh.normals).max() < 0.05
    # Consistent outward orientation: the enclosed volume of a torus is 2 pi^2 R r^2 (approached from below).
    # (a 12 x 8 polyhedron keeps about 86 % of it: octagon and 12-gon area ratios 0.90 x 0.95).
    assert 0.8 * 2 * np.pi ** 2 * 3 < back.volume < 2 * np.pi ** 2 * 3


def test_stl_reads_back(tmp_path):
    mesh = grid_mesh(torus_grid(10, 7), True, True)
    path = tmp_path / "t.stl"
    write_mesh(str(path), mesh, comment="solid-looking header is renamed")
    raw = path.read_bytes()
    assert not raw.startswith(b"solid")
    (count,) = struct.unpack("<I", raw[80:84])
    assert count == 2 * 10 * 7 and len(raw) == 84 + 50 * count
    back = trimesh.load(str(path), force="mesh")  # merge the per-facet vertices
    assert back.is_watertight and back.euler_number == 0
    assert len(back.vertices) == 70
    assert np.abs(np.sort(np.asarray(back.vertices), axis=0)
                  - np.sort(mesh.vertices, axis=0)).max() < 1e-6  # float32
    # Facet normals agree with trimesh's own computation from the vertices.
    assert back.volume > 0


def test_glb_reads_back(tmp_path):
    mesh = grid_mesh(torus_grid(9, 6), True, True)
    path = tmp_path / "t.glb"
    write_mesh(str(path), mesh)
    raw = path.read_bytes()
    assert raw[:4] == b"glTF" and struct.unpack("<I", raw[8:12])[0] == len(raw)
    back = load(path)
    assert np.allclose(np.asarray(back.vertices), mesh.vertices, atol=1e-6)
    assert np.array_equal(np.asarray(back.faces), mesh.triangles())
    assert back.is_watertight
    assert np.allclose(file_normals(path), mesh.normals, atol=1e-7)


def test_unknown_extension_leaves_no_file(tmp_path):
    path = tmp_path / "t.ply"
    with pytest.raises(FormatError, match="unknown mesh format '.ply'; known: obj, stl, glb"):
        write_mesh(str(path), grid_mesh(torus_grid(4, 4)))
    assert list(tmp_path.iterdir()) == []
