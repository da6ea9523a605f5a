"""What the add-on's sphere lamp (addon/export/sphere_lamps.py: 80 emissive triangles on
8-texel tiles) costs and lights in the core (issue 10). Its emitter blocks are spread over
its triangles (0.8 each for the default 64), so each triangle shoots one block: rounding
that share up split every triangle into 2x2 blocks, ~360 maps and gathers over every element
for one lamp. Each of those shots gathers only the elements in front of its triangle and
above their horizon (receiver_cull.comp); the light they add up to is a point lamp's where
no occluder is in the way."""
import numpy as np
import radbake_core as rb

import scenes
from scenes import grid, locate

sl = scenes.addon_module("export", "sphere_lamps.py")

LAMP, I = (0.1, -0.2, 1.5), 10.0


def _bake(radius):
    scene = rb.Scene()
    P, T = grid(2.0, 8)
    floor = scene.add_mesh(P, T, reflectance=0.0)
    Q, U = grid(0.2, 1, center=(0.2, 0.0))  # a black 0.4 m square 0.6 m up: the lamp casts a shadow
    scene.add_mesh(Q + [0.0, 0.0, 0.6], U[:, ::-1], reflectance=0.0)
    scene.add_mesh(Q + [0.0, 0.0, 0.6], U, reflectance=0.0)
    if radius == 0.0:
        scene.add_point_light(LAMP, I)
    else:
        p, t, exitance = sl.sphere_mesh(LAMP, radius, (I, I, I))
        scene.add_mesh(p, t, reflectance=0.0, emission=exitance, tile_size=sl.TILE)
    r = rb.bake(scene, rb.Settings(tile_size=32, shoot_level=3, target_convergence=0.999))
    xy = np.random.default_rng(11).uniform(-1.9, 1.9, (2000, 2))
    tri, bary = locate(P, T, xy)
    return r.sample_irradiance(floor, tri, bary)[:, 1], r.stats, xy


def test_sphere_lamp_shoots_one_block_per_triangle_and_lights_like_its_point():
    e_point, _, xy = _bake(0.0)
    e_sphere, st, _ = _bake(0.1)
    shots = st["shooter_elements"] - st["emitter_probes"]
    # Away from the shadow and its penumbra (the occluder's square widened by 0.4 m).
    open_floor = (np.abs(xy[:, 0] - 0.2) > 0.6) | (np.abs(xy[:, 1]) > 0.6)
    lit = open_floor & (e_point > 0.05 * e_point.max())
    ratio = e_sphere[lit] / e_point[lit]
    print(f"sphere lamp: {shots:.0f} block shots ({st['emitter_probes']} probes), unshadowed floor "
          f"sphere/point mean {ratio.mean():.4f}, per point worst {np.abs(ratio - 1).max():.4f} over {lit.sum()} points")
    assert shots == 80
    assert lit.sum() > 1000
    assert abs(ratio.mean() - 1.0) < 0.01
    assert np.abs(ratio - 1.0).max() < 0.03
    # Under the occluder the sphere casts a shadow, too: its light there is a fraction.
    under = (np.abs(xy[:, 0] - 0.2) < 0.05) & (np.abs(xy[:, 1]) < 0.05)
    assert under.any() and e_sphere[under].max() < 0.2 * np.median(e_sphere[lit])
