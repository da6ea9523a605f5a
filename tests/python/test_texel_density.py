"""Texel density (issue 5): tiles sized per triangle from its longest edge instead of one
size for all (the paper's stated future work). The error estimate a user can act on, once
here too, is test_estimated_error.py."""
import numpy as np
import pytest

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


def test_a_mesh_density_overrides_the_settings_for_that_mesh_only():
    """Issue 13: the add-on's per-object scale and override reach the core as a mesh's own
    texels_per_metre; the other meshes keep the Settings' tiles, and stats say the range."""
    scene = rb.Scene()
    P, T = grid(2.0, 2)                      # 2 m quads: longest edge 2.83 m
    fixed = scene.add_mesh(P, T, reflectance=0.5)
    Pd, Td = grid(2.0, 2, center=(5.0, 0.0))
    dense = scene.add_mesh(Pd, Td, reflectance=0.5, texels_per_metre=40.0)
    scene.add_point_light((0, 0, 1.0), 10.0)
    r = rb.bake(scene, rb.Settings(max_iterations=1, tile_size=16, max_tile_size=1024))
    assert set(r.tile_sizes(fixed)) == {16}
    assert set(r.tile_sizes(dense)) == {128}  # 2.83 m x 40 + 3 = 116 -> 128
    lo, mid, hi = r.stats["texel_size_m"]
    assert hi == pytest.approx(2.0 / 13.0, rel=1e-3)   # a 2 m leg over the 16-tile's 13 inner texels
    assert lo == pytest.approx(2.0 / 125.0, rel=1e-3)  # and over the 128-tile's 125
    td = r.stats["effects"]["texel_density"]
    assert td["on"] and "1 meshes at their own texels/m" in td["reason"], td
    with pytest.raises(ValueError, match="texels_per_metre"):
        scene.add_mesh(P, T, texels_per_metre=-1.0)


def test_uniform_tiles_by_default():
    scene = rb.Scene()
    P, T = grid(1.0, 2)
    mid = scene.add_mesh(P, T, reflectance=0.5)
    scene.add_point_light((0, 0, 1.0), 1.0)
    result = rb.bake(scene, rb.Settings(max_iterations=1, tile_size=16))
    assert set(result.tile_sizes(mid)) == {16}
    assert not result.stats["effects"]["texel_density"]["on"]


def _normal_mapped_quad(scene, size_px):
    P = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    T = np.array([[0, 1, 2], [0, 2, 3]])
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    texcoords = uv[T]
    tangents = np.tile([1.0, 0.0, 0.0, 1.0], (2, 3, 1))
    flat = np.tile([0.5, 0.5, 1.0], (size_px, size_px, 1))  # a flat map: (0, 0, 1)
    return scene.add_mesh(P, T, reflectance=0.5, texcoords=texcoords, tangents=tangents, normal_map=flat)


def test_tiles_follow_the_normal_map_resolution():
    """Paper 3.3: the radiosity texture should match the normal map's resolution. A 32 px map
    spends 512 texels on each half of the quad: tile edge sqrt(2*512) + 3 = 35 -> 64."""
    scene = rb.Scene()
    mapped = _normal_mapped_quad(scene, 32)
    P, T = grid(1.0, 1, z=0.5, center=(5.0, 0.0))
    plain = scene.add_mesh(P, T, reflectance=0.5)
    scene.add_point_light((0, 0, 1.0), 1.0)
    on = rb.bake(scene, rb.Settings(max_iterations=1, tile_size=16, match_normal_maps=True))
    assert set(on.tile_sizes(mapped)) == {64} and set(on.tile_sizes(plain)) == {16}
    assert on.stats["effects"]["normal_map_resolution"]["on"]
    off = rb.bake(scene, rb.Settings(max_iterations=1, tile_size=16))
    assert set(off.tile_sizes(mapped)) == {16}
    assert not off.stats["effects"]["normal_map_resolution"]["on"]
    # The same lighting (a flat map), sampled finer: closer to the point-light closed form.
    tri = np.array([0, 1, 0, 1])
    bary = np.array([[0.2, 0.3], [0.3, 0.2], [0.5, 0.25], [0.1, 0.6]])
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float)[np.array([[0, 1, 2], [0, 2, 3]])[tri]]
    xy = corners[:, 0] * (1 - bary.sum(1))[:, None] + corners[:, 1] * bary[:, :1] + corners[:, 2] * bary[:, 1:]
    want = 0.5 / (1.0 + (xy ** 2).sum(1)) ** 1.5
    fine, coarse = on.sample(mapped, tri, bary)[:, 0], off.sample(mapped, tri, bary)[:, 0]
    assert np.max(np.abs(fine / want - 1)) < 0.005
    assert np.max(np.abs(coarse / want - 1)) < 0.03
    assert np.max(np.abs(fine / want - 1)) < np.max(np.abs(coarse / want - 1))


def test_subdivision_without_shadow_boundaries_changes_nothing():
    """The planner's promise: enabling an effect a scene does not call for leaves the answer
    as it was (float noise only)."""
    scene = rb.Scene()
    P, T = box((-1, -1, 0), (1, 1, 2), 2)
    scene.add_mesh(P, T, reflectance=0.5)
    scene.add_point_light((0.1, 0.2, 1.0), 5.0)
    plain = rb.bake(scene, rb.Settings(max_iterations=20, tile_size=16))
    sub = rb.bake(scene, rb.Settings(max_iterations=20, tile_size=16, subdivision_levels=2))
    assert sub.stats["refined_triangles"] == 0
    for p, q in zip(plain.pages, sub.pages):
        assert np.allclose(p, q, rtol=1e-5, atol=1e-7)


def test_a_mesh_can_keep_its_own_small_tile():
    # An emissive square lamp (the add-on's sphere lamps do this) with tile_size 8 in a tile
    # 32 scene: its triangles get 8-texel tiles and shoot from one block each, the floor
    # keeps 32, and the floor's light is the same within the few % that fewer emitter
    # blocks cost (the lamp is unoccluded: its usual blocks give the same answer).
    def bake(lamp_tile):
        scene = rb.Scene()
        P, T = grid(2.0, 4)
        floor = scene.add_mesh(P, T, reflectance=0.5)
        Pl, Tl = grid(0.25, 2, z=1.0, down=True)
        lamp = scene.add_mesh(Pl, Tl, reflectance=0.0, emission=(20.0, 20.0, 20.0),
                              tile_size=lamp_tile)
        r = rb.bake(scene, rb.Settings(tile_size=32, shoot_level=3, target_convergence=0.999))
        return r, floor, lamp
    small, floor, lamp = bake(8)
    usual, _, _ = bake(0)
    assert set(small.tile_sizes(lamp)) == {8} and set(small.tile_sizes(floor)) == {32}
    assert set(usual.tile_sizes(lamp)) == {32}
    xy = np.random.default_rng(5).uniform(-1.8, 1.8, (400, 2))
    tri, bary = locate(*grid(2.0, 4), xy)
    a, b = small.sample(floor, tri, bary)[:, 0], usual.sample(floor, tri, bary)[:, 0]
    diff = abs(a.mean() / b.mean() - 1.0)
    print(f"floor mean with an 8-texel lamp vs 32: {diff:.4f}; shots "
          f"{small.stats['shooter_elements']} vs {usual.stats['shooter_elements']}")
    assert diff < 0.02
    assert small.stats["shooter_elements"] < usual.stats["shooter_elements"]
    P, T = grid(0.25, 1)
    for bad in (3, 2, 6, 8192):
        with pytest.raises(ValueError, match="tile_size"):
            rb.Scene().add_mesh(P, T, tile_size=bad)


def test_density_refines_receivers_not_shots():
    # At 40 texels/m the demo room's tiles are 32 and 64 texels; a 64-texel tile shoots from
    # as many blocks per row as a uniform 32-texel one (4 at shoot level 3), not 8: the shots
    # stay those of uniform tile 32 while the finer receivers keep the error.
    from stability_helpers import demo_room_error
    scene, rms = demo_room_error()
    uniform = rb.bake(scene, rb.Settings(tile_size=32, shoot_level=3, target_convergence=0.9))
    dense = rb.bake(scene, rb.Settings(texels_per_metre=40.0, max_tile_size=128, shoot_level=3,
                                       target_convergence=0.9))
    sizes = np.unique(np.concatenate([dense.tile_sizes(m) for m in range(3)]))
    a, b = uniform.stats["shooter_elements"], dense.stats["shooter_elements"]
    print(f"tiles {sizes}: block shots {b} vs uniform 32 {a}; RMS {100 * rms(dense):.2f}% vs "
          f"{100 * rms(uniform):.2f}%")
    assert 64 in sizes
    assert b <= 1.15 * a and rms(dense) <= rms(uniform) + 0.005
