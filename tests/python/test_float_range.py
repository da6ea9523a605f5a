"""Inputs that would take the float32 solve out of range (issue 14) are refused up front,
naming the input and the limit (core/limits.h); inside the limits a bake is finite, and
radiosity in a closed room does not depend on the room's scale (the same exitance gives the
same W/m² whether the room is 2 mm or 2 km across)."""
import numpy as np
import pytest

import radbake_core as rb
import scenes
from stability_helpers import all_pages

SETTINGS = dict(tile_size=8, target_convergence=0.95, visibility_resolution=128)


def _room(k=1.0, emission=40.0):
    scene = rb.Scene()
    P, T = scenes.box((-1, -1, 0), (1, 1, 2), 1)
    scene.add_mesh(np.asarray(P) * k, T, reflectance=0.5)
    Pe, Te = scenes.grid(0.25, 1, z=1.999, down=True)
    scene.add_mesh(np.asarray(Pe) * k, Te, reflectance=0.0, emission=emission)
    return scene


def test_lights_beyond_the_float32_limit_are_refused_with_the_limit():
    P, T = scenes.grid(1.0, 1)
    with pytest.raises(ValueError, match=r"emission\[0\] = 3e\+38 is outside \[0, 1e\+20\].*float32"):
        rb.Scene().add_mesh(P, T, emission=3e38)
    for add in (lambda s: s.add_point_light((0, 0, 1), 3e38),
                lambda s: s.add_spot_light((0, 0, 1), (0, 0, -1), (1.0, 2e20, 1.0), 1.0),
                lambda s: s.add_directional_light((0, 0, -1), 3e38)):
        with pytest.raises(ValueError, match=r"(intensity|irradiance) = .* is above 1e\+20"):
            add(rb.Scene())


@pytest.mark.parametrize("k", [1e-20, 1e-5, 1e7, 1e30])
def test_scenes_of_extreme_scale_are_refused_naming_their_extent(k):
    with pytest.raises(ValueError, match=r"the scene spans .* m; the solve runs in float32 and needs 0.0001 to 1e\+06 m"):
        rb.bake(_room(k), rb.Settings(**SETTINGS))


def test_the_brightest_accepted_light_bakes_finite():
    r = rb.bake(_room(emission=1e20), rb.Settings(**SETTINGS))
    pages = all_pages(r)
    assert np.all(np.isfinite(pages)) and pages.max() > 1e18
    assert np.isfinite(r.stats["mean_radiosity"]) and r.stats["shot_fraction"] >= 0.95


def test_radiosity_does_not_depend_on_the_scale_of_the_room():
    base = all_pages(rb.bake(_room(1.0), rb.Settings(**SETTINGS)))
    for k in (1e-3, 1e3):
        scaled = all_pages(rb.bake(_room(k), rb.Settings(**SETTINGS)))
        assert np.max(np.abs(scaled - base)) < 1e-3 * base.max(), k
