"""Huge but finite coordinates give finite outputs (normals, curvature), never NaN."""

import math

import numpy as np


def test_huge_torus_has_finite_normals(cli, tmp_path):
    out = tmp_path / "t.obj"
    r = cli("torus", "--major", "1e308", "--minor", "1e307", "--sides", "8", "6", "--levels", "2", "-o", out)
    assert r.returncode == 0, r.stderr
    normals = [list(map(float, line.split()[1:])) for line in out.read_text().splitlines() if line.startswith("vn ")]
    assert normals and all(math.isfinite(v) for n in normals for v in n)
    assert np.allclose(np.linalg.norm(np.array(normals), axis=1), 1.0)


def test_curvature_of_huge_circle():
    from subdiv.web.curvature import menger_curvature

    R = 1e300
    t = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    k = menger_curvature(np.stack([R * np.cos(t), R * np.sin(t)], axis=1), closed=True)
    assert all(math.isclose(x, 1 / R, rel_tol=1e-9) for x in k)
