"""With Settings.emitter_blocks_cap (the "fast" preset) an area lamp of many triangles shoots
about its emitter-block budget (issue 10), coarser than the usual blocks where those would
be more: the add-on's disc lamp (addon/export/area_shapes.py, 24 triangles) on 16-texel
tiles at shoot level 2 shoots 10 blocks per triangle without it, 240 maps and gathers over
every element for a 64-block budget (the street sample at 32 texels/m: 90 of its 320 s).
Its light stays right: a uniform emitter's block is exact near it at any size (the block's
polygon form factor), and 64 blocks still resolve the penumbra, if less smoothly."""
import numpy as np
import radbake_core as rb

import scenes

area_shapes = scenes.addon_module("export", "area_shapes.py")

LUM = np.array([0.2126, 0.7152, 0.0722])
H, R, M = 1.0, 0.25, 10.0  # the disc's height, radius and exitance (W/m²)


def _scene(occluder):
    """A 0.5 m disc lamp 1 m above a black 4 m floor (direct light only), optionally over a
    black 0.5 m square at 0.5 m whose shadow's penumbra crosses the floor."""
    scene = rb.Scene()
    P, T = scenes.grid(2.0, 8)
    floor = scene.add_mesh(P, T, reflectance=0.0, name="floor")
    p, t, _ = area_shapes.shape_triangles('DISK', 2 * R, 2 * R)
    scene.add_mesh(p + [0.0, 0.0, H], t, reflectance=0.0, emission=M, name="disc lamp")  # faces -Z
    if occluder:
        Q, U = scenes.grid(0.25, 1, z=0.5, center=(0.45, 0.0))
        scene.add_mesh(Q, U, reflectance=0.0, name="occluder")
        scene.add_mesh(Q, U[:, ::-1], reflectance=0.0, name="occluder below")
    return scene, P, T, floor


def _floor_points(P, T):
    xy = np.random.default_rng(3).uniform(-1.9, 1.9, (1500, 2))
    return (xy,) + tuple(scenes.locate(P, T, xy))


def _bake(scene, blocks, cap=True):
    return rb.bake(scene, rb.Settings(tile_size=16, shoot_level=2, emitter_blocks=blocks, emitter_blocks_cap=cap,
                                      target_convergence=0.999))


def _shots(r):
    return r.stats["shooter_elements"] - r.stats["emitter_probes"]


def test_a_disc_lamp_shoots_its_budget_and_lights_the_floor_as_a_disc():
    scene, P, T, floor = _scene(occluder=False)
    xy, tri, bary = _floor_points(P, T)
    budget = _bake(scene, 64)
    usual = _bake(scene, 64, cap=False)
    # 3 of a triangle's 2x2 blocks hold it: 72 for 64, where the usual 4x4 give 10 each.
    assert _shots(budget) == 72 and _shots(usual) == 240, (_shots(budget), _shots(usual))
    assert _shots(_bake(scene, 0)) == 240 and rb.Settings().emitter_blocks_cap is False
    # Irradiance under a Lambertian disc of exitance M at height H, a from its axis.
    a2 = (xy ** 2).sum(axis=1)
    disc = M * 0.5 * (1.0 - (H * H + a2 - R * R) / np.sqrt((H * H + a2 + R * R) ** 2 - 4.0 * a2 * R * R))
    for r in (budget, usual):
        e = r.sample_irradiance(floor, tri, bary) @ LUM
        assert abs(np.mean(e / disc) - 1.0) < 0.003
        assert np.percentile(np.abs(e / disc - 1.0), 95) < 0.02
    # Unoccluded: the two block sizes give the same light, texel for texel.
    e64, e0 = (r.sample_irradiance(floor, tri, bary) @ LUM for r in (budget, usual))
    assert np.max(np.abs(e64 - e0)) < 0.01 * e0.max()


def test_the_budget_still_resolves_a_disc_lamps_penumbra():
    scene, P, T, floor = _scene(occluder=True)
    xy, tri, bary = _floor_points(P, T)
    ref = rb.reference_solve(scene, subdivisions=4, source_samples=16).sample_irradiance(floor, tri, bary) @ LUM
    penumbra = (np.abs(xy[:, 0] - 0.9) < 0.6) & (np.abs(xy[:, 1]) < 0.9)
    assert penumbra.sum() > 150
    errors = {}
    for blocks, cap in ((64, True), (64, False), (256, True)):
        r = _bake(scene, blocks, cap)
        e = r.sample_irradiance(floor, tri, bary) @ LUM
        errors[blocks, cap] = (_shots(r), np.sqrt(np.mean((e[penumbra] - ref[penumbra]) ** 2)) / ref.max())
    print(f"disc lamp penumbra, (block shots, RMS of the floor's peak) by (budget, cap): {errors}")
    assert errors[64, True][0] == 72 and errors[64, False][0] == 240 and errors[256, True][0] > 8 * 72
    # Fewer blocks, a coarser penumbra: within 1% of the peak, and finer with more blocks.
    assert all(err < 0.01 for _, err in errors.values())
    assert errors[256, True][1] < errors[64, True][1]


def test_the_sphere_lamp_shoots_one_block_per_face_at_fast_tiles_with_the_cap():
    # The add-on's sphere lamp (80 faces on 8-texel tiles, 0.8 blocks each) at shoot level 2:
    # 2x2 blocks per face without the cap, one with it (the bus's four headlights: 1 280 -> 320).
    sl = scenes.addon_module("export", "sphere_lamps.py")
    shots = {}
    for cap in (False, True):
        scene = rb.Scene()
        P, T = scenes.grid(2.0, 8)
        scene.add_mesh(P, T, reflectance=0.0)
        p, t, exitance = sl.sphere_mesh((0.1, -0.2, 1.5), 0.1, (10.0, 10.0, 10.0))
        scene.add_mesh(p, t, reflectance=0.0, emission=exitance, tile_size=sl.TILE)
        shots[cap] = _shots(rb.bake(scene, rb.Settings(tile_size=16, shoot_level=2, emitter_blocks_cap=cap,
                                                       target_convergence=0.999)))
    assert shots == {False: 320, True: 80}, shots
