"""Texel density (issue 5): tiles sized per triangle from its longest edge instead of one
size for all (the paper's stated future work), and the error estimate a user can act on."""
import numpy as np

import radbake_core as rb
from scenes import box, grid, locate


def test_tiles_follow_triangle_size_and_stay_accurate():
    scene = rb.Scene()
    P, T = grid(4.0, 4)                      # 2 m quads: big triangles
    big = scene.add_mesh(P, T, reflectance=0.5)
    Ps, Ts = grid(0.1, 1, center=(6.0, 0.0))  # one 0.2 m quad far off to the side
    small = scene.add_mesh(Ps, Ts, reflectance=0.5)
    scene.add_point_light((0, 0, 1.0), 10.0)
    settings = rb.Settings(max_iterations=1, texels_per_metre=24.0, min_tile_size=8, max_tile_size=128)
    result = rb.bake(scene, settings)
    sizes_big, sizes_small = result.tile_sizes(big), result.tile_sizes(small)
    # longest edge 2.83 m x 24 + 3 border = 71 -> 128;  0.28 m x 24 + 3 = 9.8 -> 16
    assert set(sizes_big) == {128} and set(sizes_small) == {16}
    assert result.stats["effects"]["texel_density"]["on"]
    xy = np.random.default_rng(4).uniform(-2.5, 2.5, (300, 2))
    tri, bary = locate(P, T, xy)
    got = result.sample(big, tri, bary)[:, 0]
    want = 0.5 * 10.0 / (1.0 + (xy ** 2).sum(1)) ** 1.5
    err = float(np.sqrt(np.mean((got / want - 1) ** 2)))
    print(f"texel density: point light RMS {100 * err:.3f}%")
    assert err < 0.01  # the same 1% as the uniform-tile point-light test


def test_uniform_tiles_by_default():
    scene = rb.Scene()
    P, T = grid(1.0, 2)
    mid = scene.add_mesh(P, T, reflectance=0.5)
    scene.add_point_light((0, 0, 1.0), 1.0)
    result = rb.bake(scene, rb.Settings(max_iterations=1, tile_size=16))
    assert set(result.tile_sizes(mid)) == {16}
    assert not result.stats["effects"]["texel_density"]["on"]


def test_estimated_error_tracks_the_real_shortfall():
    """Furnace cube stopped early: B must reach E/(1-ρ); the solver's own estimate of the
    missing radiosity (ambient term) must match the real shortfall within a third of it
    and fall as the solve goes on."""
    e, rho = 1.0, 0.5
    scene = rb.Scene()
    P, T = box((-1, -1, -1), (1, 1, 1), 2)
    mid = scene.add_mesh(P, T, reflectance=rho, emission=e)
    rng = np.random.default_rng(8)
    tri = rng.integers(0, len(T), 300)
    bary = rng.dirichlet((2, 2, 2), 300)[:, 1:]
    estimates = []
    for n in (10, 40):
        r = rb.bake(scene, rb.Settings(max_iterations=n, target_convergence=1.0))
        mean = r.sample(mid, tri, bary)[:, 0].mean()
        real = (e / (1 - rho) - mean) / mean
        est = r.stats["estimated_error"]
        print(f"after {n} iterations: real shortfall {100 * real:.2f}%, estimate {100 * est:.2f}%")
        assert real > 0 and abs(est - real) < real / 3
        estimates.append(est)
    assert estimates[1] < estimates[0]
