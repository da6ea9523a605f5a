"""A Result holds the answer per element; its atlas pages are made when read (issue 10,
memory: holding every page cost 32 bytes per page texel, 3-5 texels per element). Checked:
the page images agree with result.sample and with each other (B = ρ H on a surface that
emits nothing), a page sequence indexes like a list, and result() hands out one shared
Result and frees the engine."""
import gc

import numpy as np
import pytest

import radbake_core as rb
from scenes import grid

RHO = 0.5


def _bake(**kw):
    scene = rb.Scene()
    P, T = grid(1.0, 3)
    floor = scene.add_mesh(P, T, reflectance=RHO)
    P2, T2 = grid(0.5, 2, z=0.0, center=(3.0, 0.0))
    other = scene.add_mesh(P2, T2, reflectance=RHO)
    scene.add_point_light((0.2, 0.1, 0.8), 3.0)
    return rb.bake(scene, rb.Settings(tile_size=16, max_iterations=1, **kw)), (floor, other)


def test_page_sequence_indexes_like_a_list():
    result, _ = _bake()
    pages = result.pages
    assert len(pages) == 2 and len(result.irradiance_pages) == 2
    a, b = pages[0], pages[-1]
    assert a.shape[2] == 4 and a.dtype == np.float32
    np.testing.assert_array_equal(b, pages[1])
    np.testing.assert_array_equal(a, result.page(0))
    np.testing.assert_array_equal(result.irradiance_pages[1], result.page(1, irradiance=True))
    with pytest.raises(IndexError):
        pages[2]
    assert len(list(pages)) == 2  # iteration stops at the end


@pytest.mark.parametrize("ambient", [False, True])
def test_radiosity_page_is_rho_times_irradiance_page(ambient):
    # Nothing emits: B = ρ H per element, and the display ambient term is ρ A on B and A on
    # H, so the pages (dilated texels included: a mean is linear) keep B = ρ H exactly.
    result, _ = _bake(ambient=ambient)
    for k in range(len(result.pages)):
        b, h = result.pages[k], result.irradiance_pages[k]
        shown = b[..., 3] > 0
        assert shown.sum() > 100
        np.testing.assert_array_equal(shown, h[..., 3] > 0)
        np.testing.assert_allclose(b[shown, :3], RHO * h[shown, :3], rtol=1e-6, atol=1e-7)
        assert np.all(b[~shown] == 0.0)
        assert b[shown, 0].max() > 0.01  # lit (the second mesh is 3 m from the lamp)


def test_sample_at_texel_centres_reads_the_page_texels():
    result, meshes = _bake()
    for mesh in meshes:
        uvs = result.uvs(mesh)  # (T, 3, 2) in [0, 1]
        page = result.page_of(mesh)
        tris, bary, want = [], [], []
        for t in range(len(uvs)):
            img = result.pages[int(page[t])]
            size = img.shape[0]
            q = uvs[t] * size
            e1, e2 = q[1] - q[0], q[2] - q[0]
            det = e1[0] * e2[1] - e1[1] * e2[0]
            lo, hi = np.floor(q.min(0)).astype(int), np.ceil(q.max(0)).astype(int)
            for y in range(lo[1], hi[1]):
                for x in range(lo[0], hi[0]):
                    d = np.array([x + 0.5, y + 0.5]) - q[0]
                    u = (d[0] * e2[1] - d[1] * e2[0]) / det
                    v = (e1[0] * d[1] - e1[1] * d[0]) / det
                    if min(u, v, 1 - u - v) > 1e-3:
                        tris.append(t)
                        bary.append((u, v))
                        want.append(img[y, x, :3])
        got = result.sample(mesh, np.array(tris), np.array(bary))
        assert len(tris) > 200
        np.testing.assert_allclose(got, np.array(want), rtol=1e-4, atol=1e-6)


def test_result_is_shared_and_the_engine_freed():
    scene = rb.Scene()
    P, T = grid(1.0, 2)
    scene.add_mesh(P, T, reflectance=RHO)
    scene.add_point_light((0, 0, 1), 2.0)
    solver = rb.Solver(scene, rb.Settings(max_iterations=3))
    first = solver.result()
    assert solver.result() is first  # one Result, not a copy per call
    assert solver.snapshot() is first
    assert solver.step(1) is False  # done: nothing left that would need the freed engine
    before = first.pages[0].copy()
    del solver
    gc.collect()
    np.testing.assert_array_equal(first.pages[0], before)  # the Result outlives its Solver
    assert first.stats["iterations"] >= 1
