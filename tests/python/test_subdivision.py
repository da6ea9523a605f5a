"""Adaptive subdivision at shadow boundaries (paper 4, issue 5): a square occluder casts a
hard shadow from a point light onto a coarse floor. With subdivision the shadow edge sits
where the geometry puts it and is sharper, and the error against the analytic answer drops;
a scene without shadow boundaries refines nothing."""
import numpy as np

import radbake_core as rb
from scenes import grid, locate

H_LIGHT, H_OCC, HALF_OCC, I, RHO = 2.0, 1.0, 0.3, 10.0, 0.5
EDGE = HALF_OCC * H_LIGHT / (H_LIGHT - H_OCC)  # shadow edge on the floor: x = 0.6 m


def scene(with_occluder=True):
    s = rb.Scene()
    P, T = grid(2.0, 2)  # 8 triangles of 2 m: a coarse floor
    floor = s.add_mesh(P, T, reflectance=RHO)
    if with_occluder:
        Po, To = grid(HALF_OCC, 1, z=H_OCC, down=True)
        s.add_mesh(Po, To, reflectance=0.0)
    s.add_point_light((0, 0, H_LIGHT), I)
    return s, floor, P, T


def analytic(xy):
    r2 = (xy ** 2).sum(1)
    lit = np.max(np.abs(xy), axis=1) > EDGE
    return np.where(lit, RHO * I * H_LIGHT / (H_LIGHT ** 2 + r2) ** 1.5, 0.0)


def profile(result, floor, P, T, xs):
    xy = np.column_stack([xs, np.full_like(xs, 0.013)])
    tri, bary = locate(P, T, xy)
    return result.sample(floor, tri, bary)[:, 0], analytic(xy)


def crossing(xs, values, level):
    i = int(np.nonzero(values >= level)[0][0])  # first point from the centre outwards
    return xs[i - 1] + (level - values[i - 1]) / (values[i] - values[i - 1]) * (xs[i] - xs[i - 1])


def test_subdivision_sharpens_the_shadow_edge():
    s, floor, P, T = scene()
    base = rb.Settings(max_iterations=3, tile_size=16, subdivision_levels=0)
    coarse = rb.bake(s, base)
    fine = rb.bake(s, rb.Settings(max_iterations=3, tile_size=16, subdivision_levels=2))
    st = fine.stats
    print(f"refined {st['refined_triangles']} of {st['triangles']} triangles, level {st['max_level']}, "
          f"subdivision {st['seconds']['subdivision']:.2f} s of {st['seconds']['solve']:.2f} s")
    assert st["refined_triangles"] > 0 and st["max_level"] == 2
    assert st["effects"]["adaptive_subdivision"]["on"]
    assert set(fine.tile_sizes(floor)) <= {16, 32, 64} and 64 in set(fine.tile_sizes(floor))
    xs = np.linspace(0.3, 0.9, 241)
    results = {}
    for name, r in (("coarse", coarse), ("fine", fine)):
        got, want = profile(r, floor, P, T, xs)
        lit_level = want[-1]
        x10, x50, x90 = (crossing(xs, got, f * lit_level) for f in (0.1, 0.5, 0.9))
        err = float(np.sqrt(np.mean((got - want) ** 2)) / lit_level)
        results[name] = (x50, x90 - x10, err)
        print(f"{name}: edge at {x50:.4f} m (exact {EDGE}), 10-90% width {100 * (x90 - x10):.2f} cm, "
              f"RMS error {100 * err:.2f}% of the lit value")
    texel_fine = 2.83 / 61  # longest edge over the refined tile's inner texels (m)
    # Edge position within 1.5 refined texels and sharper than without subdivision.
    assert abs(results["fine"][0] - EDGE) < 1.5 * texel_fine
    assert results["fine"][1] < 0.6 * results["coarse"][1]
    assert results["fine"][2] < 0.7 * results["coarse"][2]


def test_no_shadow_boundary_no_subdivision():
    s, floor, P, T = scene(with_occluder=False)
    r = rb.bake(s, rb.Settings(max_iterations=3, tile_size=16, subdivision_levels=2))
    assert r.stats["refined_triangles"] == 0
    assert set(r.tile_sizes(floor)) == {16}
    assert not r.stats["effects"]["adaptive_subdivision"]["on"]
    assert "nothing subdivided" in r.stats["effects"]["adaptive_subdivision"]["reason"]


def test_refined_triangles_shoot_from_blocks_of_the_same_size():
    """Subdivision refines receivers, not shooters: a refined floor shoots its reflected
    light from as many blocks as before (stats["shooter_elements"] equal; shooting from 4x
    the blocks per level made the Cornell room's solve 4.5x slower), and what reaches the
    occluder's underside stays finite, positive and below the direct light's bound."""
    counts = []
    for levels in (0, 2):
        s, floor, P, T = scene()
        r = rb.bake(s, rb.Settings(tile_size=8, max_iterations=9, subdivision_levels=levels))
        counts.append(r.stats["shooter_elements"])
        under = r.sample_irradiance(1, np.array([0, 1]), np.full((2, 2), 1 / 3))[:, 0]
        # Bound: the floor's radiosity is at most rho * I / H^2 (under the light), and a
        # point's form factors sum to at most 1.
        assert np.all(np.isfinite(under)) and np.all(under > 0)
        assert np.all(under <= RHO * I / H_LIGHT ** 2)
        if levels:
            assert r.stats["refined_triangles"] > 0
    assert counts[0] == counts[1], counts


def test_a_tile_at_the_cap_is_not_refined():
    """Settings.refine_max_tile (the Balanced preset's 64): refinement doubles a triangle's
    whole tile, so at a texel density a big triangle crossed by one shadow edge gained 4x its
    texels (the street at 32 texels/m: 4.3 M -> 12.1 M elements). The same floor at 16 and at
    64 texels: the 16-texel tiles still refine and sharpen the edge; the 64-texel ones, already
    finer than a refined 16-texel tile, stay, and the report says why."""
    s, floor, P, T = scene()
    for tile, cap, refined in ((16, 64, True), (64, 64, False), (64, 0, True)):
        r = rb.bake(s, rb.Settings(max_iterations=3, tile_size=tile, subdivision_levels=1, refine_max_tile=cap))
        st = r.stats
        reason = st["effects"]["adaptive_subdivision"]["reason"]
        print(f"tile {tile}, cap {cap}: {st['refined_triangles']} refined, {st['refine_capped']} capped, "
              f"{st['elements']} elements: {reason}")
        assert (st["refined_triangles"] > 0) == refined
        sizes = set(r.tile_sizes(floor))
        assert max(sizes) <= max(cap, tile) if cap else max(sizes) == 2 * tile
        if not refined:
            assert st["refine_capped"] > 0 and "refine_max_tile = 64" in reason
            # Unrefined 64-texel tiles resolve the edge as finely as refined 32-texel ones would.
            xs = np.linspace(0.3, 0.9, 241)
            got, want = profile(r, floor, P, T, xs)
            assert abs(crossing(xs, got, 0.5 * want[-1]) - EDGE) < 1.5 * 2.83 / 61
    try:
        rb.Settings(refine_max_tile=-1)
    except ValueError as e:
        assert "refine_max_tile" in str(e)
    else:
        raise AssertionError("refine_max_tile=-1 was accepted")
