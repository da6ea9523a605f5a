"""The shot cache (Settings.shot_cache_mb, issue 10) and merged sibling blocks
(Settings.merge_tolerance).

A block's form factors to every element, visibility included, are fixed by the geometry,
so a re-shot that replays its stored row must add exactly what a new map and gather would:
the same answer to float rounding, iteration for iteration, with and without normalisation,
and after a subdivision has renumbered the elements. A budget too small for every row turns
it off and says why. Merging uniform siblings must keep the answer as close to the CPU
reference as the unmerged blocks (demo room: 2.56% RMS both, 426 -> 362 block shots) with
fewer block shots and the same energy balance (1.0127 and 1.0137)."""
import numpy as np
import pytest

import radbake_core as rb
import scenes
from stability_helpers import all_pages, demo_room_error, energy_balance

# Re-shots at the usual level and no merging: the cache is then the only difference.
EXACT = dict(tile_size=16, visibility_resolution=128, target_convergence=0.99, coarse_reshots=False,
             merge_tolerance=0.0)


def _bake(scene, **kw):
    return rb.bake(scene, rb.Settings(**kw))


def _max_rel_diff(a, b):
    pa, pb = all_pages(a), all_pages(b)
    return float(np.max(np.abs(pa - pb)) / np.max(np.abs(pb)))


@pytest.mark.parametrize("normalise", [False, True])
def test_replayed_shots_add_what_a_new_map_and_gather_would(normalise):
    scene, _ = scenes.demo_room(rb, 2)
    cached = _bake(scene, normalize_shots=normalise, **EXACT)
    fresh = _bake(scene, normalize_shots=normalise, shot_cache_mb=0, **EXACT)
    cs, fs = cached.stats, fresh.stats
    assert cs["effects"]["shot_cache"]["on"] and not fs["effects"]["shot_cache"]["on"]
    assert fs["replayed_shots"] == 0 and fs["shot_cache_rows"] == 0
    assert cs["iterations"] == fs["iterations"]
    # Every block shot after the first of its block is a replay: same shots in all.
    assert cs["replayed_shots"] > 0.5 * cs["shooter_elements"]
    assert cs["shooter_elements"] + cs["replayed_shots"] == fs["shooter_elements"]
    assert cs["shot_cache_rows"] == cs["shooter_elements"] - cs["emitter_probes"]  # one row per new block
    assert cs["shot_cache_bytes"] == 4 * cs["elements"] * cs["shot_cache_rows"]
    assert _max_rel_diff(cached, fresh) < 1e-4
    assert abs(energy_balance(cs) - energy_balance(fs)) < 1e-5


def test_a_budget_too_small_turns_the_cache_off_and_says_why():
    scene, _ = scenes.demo_room(rb, 2)
    r = _bake(scene, shot_cache_mb=1, **EXACT)
    effect = r.stats["effects"]["shot_cache"]
    assert not effect["on"] and "> shot_cache_mb = 1" in effect["reason"], effect
    assert r.stats["replayed_shots"] == 0
    on = _bake(scene, **EXACT).stats["effects"]["shot_cache"]
    assert on["on"] and "B of form-factor rows" in on["reason"], on
    tiny = rb.bake(scenes.demo_room(rb, 1)[0], rb.Settings(tile_size=8, max_iterations=3, subdivision_levels=0)).stats
    assert " kB of form-factor rows" in tiny["effects"]["shot_cache"]["reason"], tiny["effects"]["shot_cache"]


def test_subdivision_drops_the_rows_of_the_old_elements():
    # Refinement during the solve (reflecting triangles' first shots look too) renumbers the
    # elements; direct light's refinement comes before the first row is stored.
    scene, _ = scenes.demo_room(rb, 2)
    kw = dict(EXACT, subdivision_levels=1, subdivision_reflected=True)
    cached, fresh = _bake(scene, **kw), _bake(scene, shot_cache_mb=0, **kw)
    assert cached.stats["refined_triangles"] > 0
    assert cached.stats["replayed_shots"] > 0
    assert cached.stats["elements"] == fresh.stats["elements"]
    assert _max_rel_diff(cached, fresh) < 1e-4


def test_merged_blocks_keep_the_answer_with_fewer_shots():
    scene, rms = demo_room_error()
    runs = {}
    for tol in (0.0, 0.1):
        r = _bake(scene, tile_size=16, visibility_resolution=256, target_convergence=0.99, merge_tolerance=tol)
        runs[tol] = (rms(r), r.stats)
        print(f"merge_tolerance={tol}: RMS {100 * runs[tol][0]:.2f}%, {r.stats['shooter_elements']} block shots, "
              f"{r.stats['replayed_shots']} replayed, balance {energy_balance(r.stats):.5f}")
    (fine, fs), (merged, ms) = runs[0.0], runs[0.1]
    assert ms["shooter_elements"] < 0.9 * fs["shooter_elements"]
    assert merged < fine + 0.005 and merged < 0.05
    assert abs(energy_balance(ms) - energy_balance(fs)) < 5e-3


def test_reflected_light_map_resolution():
    assert rb.Settings().reflected_map_resolution == 256  # half of the 512 default
    assert rb.Settings(visibility_resolution=64).reflected_map_resolution == 64  # never below 64
    assert rb.Settings(visibility_resolution=32).reflected_map_resolution == 32  # nor above the map
    assert rb.Settings(reflected_resolution=1024).reflected_map_resolution == 1024
    for bad in (8, 9000, -1):
        with pytest.raises(ValueError, match="reflected_resolution"):
            rb.Settings(reflected_resolution=bad)
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(ValueError, match="merge_tolerance"):
            rb.Settings(merge_tolerance=bad)
    with pytest.raises(ValueError, match="shot_cache_mb"):
        rb.Settings(shot_cache_mb=-1)
