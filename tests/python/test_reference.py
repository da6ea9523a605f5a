"""The CPU reference solver through the Python face (radbake_core.reference_solve).

Analytic answers with their tolerances next to them; the C++ tests (tests/native/
test_reference_*.cpp) cover the rest of the physics.
"""
import math

import numpy as np
import pytest

import radbake_core as rb

PLANE = np.array([[-10, -10, 0], [10, -10, 0], [10, 10, 0], [-10, 10, 0]], dtype=np.float64)
QUAD = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int32)


def locate(positions, triangles, points):
    """Triangle ids and barycentrics (u, v) of points lying on a planar quad mesh."""
    ids, bary = [], []
    for x in points:
        for t, tri in enumerate(triangles):
            p0, p1, p2 = positions[tri]
            m = np.stack([p1 - p0, p2 - p0], axis=1)
            uv, *_ = np.linalg.lstsq(m, np.asarray(x, float) - p0, rcond=None)
            if uv.min() >= -1e-12 and uv.sum() <= 1 + 1e-12:
                ids.append(t)
                bary.append(uv)
                break
        else:
            raise AssertionError(f"{x} not on the mesh")
    return np.array(ids), np.array(bary)


def test_point_light_over_plane():
    # B(x) = ρ I h / (h² + r²)^{3/2}; tolerance 0.1 %.
    rho, intensity, h = 0.5, 100.0, 1.5
    scene = rb.Scene()
    mid = scene.add_mesh(PLANE, QUAD, reflectance=(rho, rho, rho))
    scene.add_point_light((0.0, 0.0, h), intensity)
    sol = rb.reference_solve(scene, subdivisions=2, source_samples=4)
    points = [(r * math.cos(a), r * math.sin(a), 0.0) for r in (0, 0.5, 2, 4) for a in (0.3, 2)]
    ids, bary = locate(PLANE, QUAD, points)
    got = sol.sample(mid, ids, bary)
    assert got.shape == (len(points), 3) and got.dtype == np.float64
    r2 = np.sum(np.asarray(points)[:, :2] ** 2, axis=1)
    want = rho * intensity * h / (h * h + r2) ** 1.5
    np.testing.assert_allclose(got[:, 1], want, rtol=1e-3)
    np.testing.assert_allclose(sol.sample_irradiance(mid, ids, bary)[:, 0] * rho, got[:, 0])
    assert sol.stats["converged"] and sol.stats["elements"] == 8


def test_furnace_cube():
    # Closed cube, all faces E and ρ: B = E/(1-ρ); tolerance 0.5 %.
    e, rho = 2.0, 0.5
    corners = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], float)
    # Quads wound counter-clockwise seen from inside the cube.
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))], np.int64)
    scene = rb.Scene()
    mid = scene.add_mesh(corners, tris, reflectance=(rho,) * 3, emission=(e,) * 3)
    sol = rb.reference_solve(scene, subdivisions=3, source_samples=16)
    ids = np.arange(12)
    bary = np.tile([[0.2, 0.3]], (12, 1))
    np.testing.assert_allclose(sol.sample(mid, ids, bary), e / (1 - rho), rtol=5e-3)
    st = sol.stats
    assert st["residual"] < 1e-9
    assert abs(st["absorbed_power"][0] - st["emitted_power"][0]) < 5e-3 * st["emitted_power"][0]


def test_bad_queries_raise_value_error():
    scene = rb.Scene()
    mid = scene.add_mesh(PLANE, QUAD, reflectance=(0.5, 0.5, 0.5))
    scene.add_point_light((0.0, 0.0, 1.0), 1.0)
    sol = rb.reference_solve(scene, subdivisions=1, source_samples=1)
    with pytest.raises(ValueError, match="mesh_id"):
        sol.sample(mid + 1, [0], [[0.2, 0.2]])
    with pytest.raises(ValueError, match="triangle_ids"):
        sol.sample(mid, [2], [[0.2, 0.2]])
    with pytest.raises(ValueError, match="triangle_ids"):
        sol.sample(mid, [0.5], [[0.2, 0.2]])
    with pytest.raises(ValueError, match="barycentrics"):
        sol.sample(mid, [0], [[math.nan, 0.2]])
    with pytest.raises(ValueError, match="barycentrics"):
        sol.sample(mid, [0, 1], [[0.2, 0.2]])
    with pytest.raises(ValueError, match="subdivisions"):
        rb.reference_solve(scene, subdivisions=0)
