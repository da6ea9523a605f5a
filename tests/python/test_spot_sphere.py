"""A spot lamp with a radius (issue 12): the add-on bakes it as its sphere lamp (an emissive
icosphere, addon/export/sphere_lamps.py) whose emission is masked by the spot's cone
(add_mesh(spot_axis=...)). Far from it, it must light like the point spot of the same
intensity; its power must count only the cone; and an occluder must cast a penumbra where
the point spot casts a hard edge."""
import math

import numpy as np
import pytest

import radbake_core as rb
import scenes
from scenes import grid, locate

sl = scenes.addon_module("export", "sphere_lamps.py")

LAMP = (0.1, -0.2, 1.5)
AXIS = (math.sin(math.radians(15.0)), 0.0, -math.cos(math.radians(15.0)))
SIZE, BLEND, I = math.radians(70.0), 0.3, 10.0


def _scene(radius, occluder=False):
    scene = rb.Scene()
    P, T = grid(2.0, 8)
    plane = scene.add_mesh(P, T, reflectance=0.0)
    if occluder:  # a black 0.4 m square 0.6 m above the floor
        Q, U = grid(0.2, 1, center=(0.2, 0.0))
        scene.add_mesh(Q + [0.0, 0.0, 0.6], U[:, ::-1], reflectance=0.0)
        scene.add_mesh(Q + [0.0, 0.0, 0.6], U, reflectance=0.0)
    if radius == 0.0:
        scene.add_spot_light(LAMP, AXIS, I, SIZE, BLEND, cosine_falloff=False)
    else:
        p, t, exitance = sl.sphere_mesh(LAMP, radius, (I, I, I))
        scene.add_mesh(p, t, reflectance=0.0, emission=exitance, tile_size=sl.TILE, spot_axis=AXIS,
                       spot_size=SIZE, spot_blend=BLEND, spot_cosine_falloff=False)
    return scene, plane, P, T


def _irradiance(scene, plane, P, T, xy):
    r = rb.bake(scene, rb.Settings(tile_size=32, shoot_level=3, target_convergence=0.999))
    tri, bary = locate(P, T, xy)
    return r.sample_irradiance(plane, tri, bary)[:, 1], r.stats


XY = np.random.default_rng(5).uniform(-1.9, 1.9, (2000, 2))


def test_masked_sphere_lights_like_the_point_spot():
    e_point, st_point = _irradiance(*_scene(0.0), XY)
    e_sphere, st_sphere = _irradiance(*_scene(0.05), XY)
    lit = e_point > 0.2 * e_point.max()
    ratio = e_sphere[lit].mean() / e_point[lit].mean()
    per_point = np.abs(e_sphere[lit] / e_point[lit] - 1.0)
    outside = e_point <= 0.0
    print(f"spot sphere r=5 cm vs point spot: mean ratio {ratio:.4f}, per point mean {per_point.mean():.4f} "
          f"max {per_point.max():.4f}; outside the cone sphere max {e_sphere[outside].max():.4g} "
          f"(point peak {e_point.max():.3f}); emitted {st_sphere['emitted_power']:.3f} vs {st_point['emitted_power']:.3f} W")
    assert lit.sum() > 300 and outside.sum() > 100
    assert abs(ratio - 1.0) < 0.01
    assert per_point.mean() < 0.01
    # The cone's edge moves by the sphere's radius at most: nothing well outside it.
    assert e_sphere[outside].max() < 0.05 * e_point.max()
    assert st_sphere["emitted_power"] == pytest.approx(st_point["emitted_power"], rel=0.01)


def test_a_reflecting_mesh_takes_no_emission_profile():
    p, t, exitance = sl.sphere_mesh(LAMP, 0.05, (I, I, I))
    for kwargs in (dict(spot_axis=AXIS), dict(spread=1.0)):
        with pytest.raises(ValueError, match="reflect nothing"):
            rb.Scene().add_mesh(p, t, reflectance=0.5, emission=exitance, **kwargs)


def test_masked_sphere_casts_a_penumbra():
    xy = np.stack([np.linspace(-0.6, 1.2, 400), np.zeros(400)], axis=1)
    free, _ = _irradiance(*_scene(0.3), xy)
    soft, _ = _irradiance(*_scene(0.3, occluder=True), xy)
    hard_free, _ = _irradiance(*_scene(0.0), xy)
    hard, _ = _irradiance(*_scene(0.0, occluder=True), xy)
    lit = (free > 0.3 * free.max()) & (hard_free > 0.3 * hard_free.max())
    share_soft, share_hard = soft[lit] / free[lit], hard[lit] / hard_free[lit]
    partial_soft = ((share_soft > 0.05) & (share_soft < 0.95)).sum()
    partial_hard = ((share_hard > 0.05) & (share_hard < 0.95)).sum()
    print(f"points in the penumbra (5-95%): sphere r=0.3 m {partial_soft}, point {partial_hard}; "
          f"darkest share sphere {share_soft.min():.3f}, point {share_hard.min():.3f}")
    assert partial_soft > 5 * max(partial_hard, 1)
    assert share_hard.min() < 0.01 and share_soft.min() < 0.5


def test_progress_counts_only_the_cone_of_an_unshot_sphere():
    """A sphere face's residual holds its whole Lambertian emission until it shoots, but the
    scene emits only the cone's share: the unshot total counts only that share too. Before,
    the faces' out-of-cone light read as unshot power, more than the scene emitted, and the
    progress said 0% shot until most faces had shot (the street sample's headlights). Over a
    black floor (nothing reflects) the shot fraction after k face shots is the share of the
    cone's power those faces carried: it rises from the first shot, monotonically, to 1."""
    scene, _, _, _ = _scene(0.05)
    solver = rb.Solver(scene, rb.Settings(tile_size=32, shoot_level=3, target_convergence=0.999))
    shot = [solver.progress["convergence"]]
    while not solver.done:
        solver.step(1)
        shot.append(solver.progress["convergence"])
    r = solver.result()
    print(f"spot sphere: shot fraction after 2, 10, 40 face shots {shot[2]:.4f} {shot[10]:.4f} {shot[40]:.4f}, "
          f"{len(shot) - 1} shots")
    assert shot[0] == 0.0 and shot[10] > 0.1  # a face behind the cone adds nothing: 0 after it
    assert all(b >= a - 1e-6 for a, b in zip(shot, shot[1:]))
    assert 0.3 < shot[40] < 0.95  # half the faces: about half the cone's power (the brighter first)
    assert shot[-1] > 0.999 and r.stats["unshot_power"] < 1e-3 * r.stats["emitted_power"]
    # Every face shot: what they emitted inside the cone is what arrived (none reflects).
    assert r.stats["arrived_power"] == pytest.approx(r.stats["emitted_power"], rel=0.01)


def test_the_block_cull_of_a_profile_keeps_what_the_element_cull_keeps():
    """With the receiver hierarchy a shot with an emission profile (a spot's sphere, an area
    lamp's Spread) lists its receivers block by block: a block whose bounding sphere lies
    behind the face's plane or outside the cone is dropped unread (receiver_cull.comp
    BY_COARSE). That may drop only what the per-element cull drops: over a black floor and
    wall (direct light alone: their irradiance pages) with an occluder, a 0.3 m sphere in a 40-degree cone and a
    Spread quad, the pages are those of the same bake without the hierarchy, bit for bit,
    with the cone's and the Spread's edges crossing the blocks (a cull by the blocks'
    centroids alone, without their radius: 597 of 115 275 lit texel channels left dark,
    25 659 different, by up to 2% of the peak)."""
    scene = rb.Scene()
    P, T = grid(2.0, 8)
    scene.add_mesh(P, T, reflectance=0.0)  # the floor
    scene.add_mesh(np.column_stack([P[:, 0], np.full(len(P), 1.9), P[:, 1] + 2.0]), T, reflectance=0.0)  # a wall
    Q, U = grid(0.2, 1, center=(0.2, 0.0))  # a black occluder 0.6 m up
    scene.add_mesh(Q + [0.0, 0.0, 0.6], U[:, ::-1], reflectance=0.0)
    p, t, exitance = sl.sphere_mesh(LAMP, 0.3, (I, I, I))
    scene.add_mesh(p, t, reflectance=0.0, emission=exitance, tile_size=sl.TILE, spot_axis=(0.3, 0.5, -0.8),
                   spot_size=math.radians(40.0), spot_blend=0.1)
    Q, U = grid(0.15, 1, center=(-1.0, -1.0))
    scene.add_mesh(Q + [0.0, 0.0, 1.2], U[:, ::-1], reflectance=0.0, emission=20.0, spread=0.8, tile_size=32)
    pages = {}
    for hierarchy in (True, False):
        r = rb.bake(scene, rb.Settings(tile_size=32, shoot_level=3, target_convergence=0.9999,
                                       receiver_hierarchy=hierarchy))
        assert (r.stats["coarse_receivers"] > 0) == hierarchy
        assert r.stats["stop_reason"] == "converged"
        pages[hierarchy] = [np.asarray(p) for p in r.irradiance_pages]
    lit = sum(int((p[..., :3].sum(axis=-1) > 0).sum()) for p in pages[False])
    dark = sum(int(((p[..., 3] > 0) & (p[..., :3].sum(axis=-1) == 0)).sum()) for p in pages[False])
    print(f"block cull: {lit} lit texels, {dark} unlit texels of the surfaces")
    assert lit > 5000 and dark > 5000  # the cones' edges fall inside the surfaces
    for a, b in zip(pages[True], pages[False]):
        assert np.array_equal(a, b)
