"""The effect planner (issue 5): for each effect, a scene that needs it turns it on, one that
does not turns it off, and every decision carries a reason (shown in Blender's report)."""
import numpy as np

import radbake_core as rb
from scenes import grid

PHOT = "blend_samples/museum_wallwasher.ldt"  # the repository's own: a user's clone has no ../shared


def plane(scene, **kw):
    P, T = grid(1.0, 2)
    return scene.add_mesh(P, T, **kw)


def effects(scene, **settings):
    stats = rb.bake(scene, rb.Settings(max_iterations=3, tile_size=8, **settings)).stats
    eff = stats["effects"]
    assert all(isinstance(e["reason"], str) and e["reason"] for e in eff.values())
    return eff


def base():
    s = rb.Scene()
    plane(s, reflectance=0.5)
    s.add_point_light((0, 0, 1), 1.0)
    return s


def test_every_effect_on_when_needed_and_off_when_not():
    import os
    here = os.path.dirname(__file__)
    off = effects(base())
    for name in ("emissive_meshes", "light_distribution_textures", "directional_lights",
                 "normal_mapping", "albedo_textures", "adaptive_subdivision", "texel_density",
                 "normal_map_resolution", "ambient_term", "single_channel", "shot_normalisation",
                 "shooter_clusters", "batched_selection"):
        assert not off[name]["on"], name
    assert off["point_lights"]["on"]

    s = base()
    plane(s, reflectance=0.0, emission=1.0)
    assert effects(s)["emissive_meshes"]["on"]

    s = rb.Scene()
    plane(s, reflectance=0.5)
    s.add_luminaire((0, 0, 1), rb.load_photometry(os.path.join(here, "..", "..", PHOT)))
    e = effects(s)
    assert e["light_distribution_textures"]["on"] and not e["point_lights"]["on"]

    s = base()
    s.add_directional_light((0, 0, -1), (1, 1, 1))
    assert effects(s)["directional_lights"]["on"]

    s = rb.Scene()
    uv = np.zeros((8, 3, 2))
    plane(s, reflectance=0.5, texcoords=uv, albedo_texture=np.full((2, 2, 3), 0.5))
    s.add_point_light((0, 0, 1), 1.0)
    assert effects(s)["albedo_textures"]["on"]

    s = rb.Scene()
    plane(s, reflectance=0.5, texcoords=uv, tangents=np.tile([1.0, 0, 0, 1], (8, 3, 1)),
          normal_map=np.tile([0.5, 0.5, 1.0], (4, 4, 1)))
    s.add_point_light((0, 0, 1), 1.0)
    e = effects(s, match_normal_maps=True)
    assert e["normal_mapping"]["on"] and e["normal_map_resolution"]["on"]

    assert effects(base(), texels_per_metre=10.0)["texel_density"]["on"]
    assert effects(base(), ambient=True)["ambient_term"]["on"]
    assert "grey" in off["single_channel"]["reason"]
    s = rb.Scene()
    plane(s, reflectance=(0.7, 0.2, 0.1))
    s.add_point_light((0, 0, 1), 1.0)
    assert "coloured" in effects(s)["single_channel"]["reason"]


def test_shot_normalisation_follows_reflectance():
    """Shot normalisation is on where reflectance would multiply per-shot errors (area-
    weighted mean >= 0.85) and off below; normalize_shots=True/False overrides the planner."""
    def scene(rho):
        s = rb.Scene()
        plane(s, reflectance=rho)
        s.add_point_light((0, 0, 1), 1.0)
        return s
    assert not effects(scene(0.84))["shot_normalisation"]["on"]
    e = effects(scene(0.95))["shot_normalisation"]
    assert e["on"] and "0.950" in e["reason"]
    assert not effects(scene(0.95), normalize_shots=False)["shot_normalisation"]["on"]
    assert effects(scene(0.5), normalize_shots=True)["shot_normalisation"]["on"]
    assert rb.Settings().normalize_shots is None and rb.Settings(normalize_shots=True).normalize_shots
