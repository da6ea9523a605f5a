"""The texel density that fits a scene into an element budget (core/density_fit.h; issue 10:
the paper's fixed tiles give a 50 k-triangle scene 24 M elements): the fitted density's
atlas has at most the budget and one 2% finer has more; the solver bakes it with that many
elements; small triangles' tiles bottom out at min_tile_size, where the fit says so."""
import numpy as np
import pytest

import radbake_core as rb
from scenes import add_meshes, box_grid_room


def room(split=3):
    return add_meshes(rb, box_grid_room(10, split))  # 2 930 triangles at split 3


def _count(scene, **kw):
    return rb.estimate_memory(scene, rb.Settings(max_tile_size=1024, **kw))["elements"]


def test_a_scene_within_the_budget_keeps_its_tiles():
    s = room()
    fixed = _count(s, tile_size=16, shoot_level=2)
    fit = rb.fit_texel_density(s, rb.Settings(tile_size=16, shoot_level=2, max_tile_size=1024), fixed)
    assert fit["texels_per_metre"] == 0.0 and fit["elements"] == fixed == fit["unfitted_elements"]


def test_the_fitted_density_is_the_highest_within_the_budget():
    s = room()
    st = rb.Settings(tile_size=32, shoot_level=3, max_tile_size=1024)
    fixed = _count(s, tile_size=32, shoot_level=3)
    budget = fixed // 6
    fit = rb.fit_texel_density(s, st, budget)
    d = fit["texels_per_metre"]
    print(f"{fixed} elements at 32-texel tiles; budget {budget}: {d:.2f} texels/m, {fit['elements']}")
    assert fit["unfitted_elements"] == fixed and not fit["at_floor"]
    # The count is the memory estimate's at that density (the same atlas)...
    assert fit["elements"] == _count(s, tile_size=32, shoot_level=3, texels_per_metre=d) <= budget
    # ...and the highest: a density 2% finer is over the budget.
    assert _count(s, tile_size=32, shoot_level=3, texels_per_metre=1.02 * d) > budget
    # The solver bakes that atlas: as many elements as counted, within the texels dropped
    # for a zero clipped area (test_memory_estimate).
    got = rb.bake(s, rb.Settings(tile_size=32, shoot_level=3, max_tile_size=1024, texels_per_metre=d,
                                 max_iterations=1, subdivision_levels=0)).stats["elements"]
    assert 0.95 * fit["elements"] <= got <= fit["elements"]


def test_below_the_smallest_tiles_the_fit_keeps_them_all_smallest():
    s = room()
    st = rb.Settings(tile_size=32, shoot_level=3, max_tile_size=1024, min_tile_size=8)
    floor = _count(s, tile_size=32, shoot_level=3, texels_per_metre=1e-3)
    assert floor == 2930 * 21  # every triangle's 8-texel tile: (8-1)(8-2)/2 elements
    fit = rb.fit_texel_density(s, st, floor // 2)
    assert fit["at_floor"] and fit["elements"] == floor
    # The highest density at which every tile is still the smallest.
    assert _count(s, tile_size=32, shoot_level=3, texels_per_metre=1.02 * fit["texels_per_metre"]) > floor


def test_a_density_already_set_is_kept_and_bad_budgets_are_refused():
    s = room()
    st = rb.Settings(tile_size=32, shoot_level=3, max_tile_size=1024, texels_per_metre=40.0)
    assert rb.fit_texel_density(s, st, 1000)["texels_per_metre"] == 0.0
    with pytest.raises(ValueError, match="max_elements"):
        rb.fit_texel_density(s, st, 0)
