"""Uniform sky (Scene.set_sky, Blender's world colour): shot as parallel lights of equal
solid angle.  Open ground receives π L; a roof hides the part of the sky its form factor says;
a closed room receives nothing; the planner reports it only where the sky emits."""
import math

import numpy as np
import pytest

import radbake_core as rb
from scenes import box, grid, locate, parallel_rect_ff

SETTINGS = dict(tile_size=32, shoot_level=3, target_convergence=0.999)


def test_open_ground_receives_pi_times_the_sky_radiance():
    scene = rb.Scene()
    P, T = grid(2.0, 5)
    floor = scene.add_mesh(P, T, reflectance=0.5)
    scene.set_sky((1.0, 0.5, 0.25))
    result = rb.bake(scene, rb.Settings(**SETTINGS))
    xy = np.random.default_rng(1).uniform(-1.9, 1.9, (300, 2))
    e = result.sample(floor, *locate(P, T, xy)) / 0.5
    rel = e / (math.pi * np.array([1.0, 0.5, 0.25])) - 1.0
    print(f"open ground: E / (π L) - 1 mean {rel.mean(axis=0)}, worst {np.abs(rel).max():.4f}")
    assert np.abs(rel).max() < 0.002
    assert result.stats["effects"]["sky_light"]["on"]


def test_a_roof_hides_its_form_factor_of_the_sky():
    # A black 1 m square roof 0.5 m above the ground: E = π L (1 - F_point->roof).
    scene = rb.Scene()
    P, T = grid(1.0, 4)
    floor = scene.add_mesh(P, T, reflectance=0.5)
    for z, down in ((0.5, True), (0.5001, False)):       # both faces: the roof is opaque
        Pr, Tr = grid(0.5, 1, z=z, down=down)
        scene.add_mesh(Pr, Tr, reflectance=0.0)
    scene.set_sky(1.0, directions=512)
    result = rb.bake(scene, rb.Settings(**SETTINGS))
    xy = np.array([[0.0, 0.0], [0.3, 0.1], [0.6, 0.6], [-0.8, 0.2]])
    got = result.sample(floor, *locate(P, T, xy))[:, 0] / 0.5 / math.pi
    want = np.array([1.0 - parallel_rect_ff(x, y, 0.5, -0.5, 0.5, -0.5, 0.5) for x, y in xy])
    print(f"sky kept under a roof: {np.round(got, 4)} vs closed form {np.round(want, 4)}")
    assert np.abs(got / want - 1.0).max() < 0.03


def test_a_closed_room_receives_no_sky():
    scene = rb.Scene()
    P, T = box((-1, -1, 0), (1, 1, 2), n=2, inward=True)
    room = scene.add_mesh(P, T, reflectance=0.5)
    # (The walls are one-sided faces seen from inside: the sky's maps see their backs.)
    scene.add_point_light((0.0, 0.0, 1.0), 1.0)
    dark = rb.bake(scene, rb.Settings(**SETTINGS))
    scene.set_sky(5.0)
    lit = rb.bake(scene, rb.Settings(**SETTINGS))
    a = np.concatenate([lit.page(i)[..., :3].ravel() for i in lit.page_of(room)[:1]])
    b = np.concatenate([dark.page(i)[..., :3].ravel() for i in dark.page_of(room)[:1]])
    open_floor = 0.5 * math.pi * 5.0                     # ρ π L: what open ground would get
    leak = (a.mean() - b.mean()) / open_floor
    print(f"inside the room: with sky {a.mean():.6f}, without {b.mean():.6f}: "
          f"{100 * leak:.3f}% of open ground's sky light leaks in")
    # Texels along the walls still see past the room's silhouette in a few of the maps
    # (0.15% today; 1.9% before empty map texels stopped counting for hidden receivers).
    assert 0.0 <= leak < 0.005
    assert not dark.stats["effects"]["sky_light"]["on"]


def test_bad_sky_is_refused():
    for kwargs, match in ((dict(radiance=-1.0), "radiance"), (dict(radiance=float("nan")), "radiance"),
                          (dict(radiance=1.0, directions=4), "directions")):
        with pytest.raises(ValueError, match=match):
            rb.Scene().set_sky(**kwargs)


def test_a_sky_too_dim_to_show_is_not_shot():
    # Blender's default world (0.05 W/m²/sr) beside a 1 kW lamp: at most ~1% of the light,
    # under the 2% a 98% target leaves, so its 128 directions are skipped and said why.
    def bake(sky):
        scene = rb.Scene()
        P, T = grid(2.0, 4)
        floor = scene.add_mesh(P, T, reflectance=0.5)
        scene.add_point_light((0.0, 0.0, 1.5), 1000.0 / (4 * math.pi))
        if sky:
            scene.set_sky(sky)
        return rb.bake(scene, rb.Settings(tile_size=16, target_convergence=0.98)), floor
    dim, floor = bake(0.05)
    none, _ = bake(0.0)
    bright, _ = bake(20.0)
    eff = dim.stats["effects"]["sky_light"]
    print(eff["reason"], "|", bright.stats["effects"]["sky_light"]["reason"])
    assert not eff["on"] and "at most" in eff["reason"] and "not shot" in eff["reason"]
    assert dim.stats["iterations"] == none.stats["iterations"]
    assert np.array_equal(dim.page(0), none.page(0))
    assert bright.stats["effects"]["sky_light"]["on"]
    assert bright.stats["iterations"] > none.stats["iterations"] + 100
