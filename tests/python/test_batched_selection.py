"""Batched selection (issue 10, Settings.batched_selection, gpu/selection_batch.h): one
reduction over every element picks up to 16 shooters within 1/4 of the best's unshot power,
which shoot before the next reduction. A queued shooter shoots its unshot power as it is
when its turn comes, so a batch changes only the order of the shots: the light converges to
the same answer, from fewer reductions. The planner turns it on with shooter clusters and
from 2^20 elements (the street at 32 texels/m: 4.3 M elements, 0.1 s per reduction)."""
import numpy as np
import radbake_core as rb

import scenes


def _bake(batched, **kw):
    s = rb.Settings(tile_size=8, shoot_level=3, batched_selection=batched, shooter_clusters=False, **kw)
    return rb.bake(scenes.lit_quad_box(rb), s)


def test_batches_take_fewer_reductions_for_the_same_light():
    one = _bake(False, target_convergence=0.9, max_iterations=5000)
    batched = _bake(True, target_convergence=0.9, max_iterations=5000)
    so, sb = one.stats, batched.stats
    assert so["effects"]["batched_selection"]["on"] is False and sb["effects"]["batched_selection"]["on"]
    # One reduction per shot, and one more at the start.
    assert so["selections"] == so["iterations"] + 1
    print(f"to 90%: {so['iterations']} iterations, {so['selections']} reductions; batched "
          f"{sb['iterations']} iterations, {sb['selections']} reductions")
    assert sb["selections"] < 0.25 * sb["iterations"]
    # The order changes, the solution does not: about the same shots (a batch ends where its
    # shots could reach the target), the same mean, every texel within 2% of the room's mean
    # (the unshot 10% lies differently).
    assert abs(sb["iterations"] - so["iterations"]) <= 0.02 * so["iterations"]
    a, b = one.pages[0], batched.pages[0]
    used = a[..., :3].sum(axis=-1) > 0
    mean = a[used][:, :3].mean()
    assert abs(b[used][:, :3].mean() / mean - 1.0) < 0.005
    assert np.abs(b[used][:, :3] - a[used][:, :3]).max() < 0.02 * mean
    # Energy: a closed room absorbs what was emitted except what is still unshot.
    for st in (so, sb):
        assert st["stop_reason"] == "converged"
        assert abs(st["absorbed_power"] + st["unshot_power"] - st["emitted_power"]) < 1e-3 * st["emitted_power"], st


def test_the_planner_batches_with_clusters_and_from_a_million_elements():
    def eff(scene, **kw):
        return rb.bake(scene, rb.Settings(max_iterations=1, **kw)).stats["effects"]["batched_selection"]

    small = scenes.lit_quad_box(rb)
    off = eff(small, tile_size=8)
    assert not off["on"] and "own reduction" in off["reason"]
    assert eff(small, tile_size=8, batched_selection=True)["on"]
    clustered = eff(small, tile_size=8, shooter_clusters=True)
    assert clustered["on"] and "clusters" in clustered["reason"]
    assert not eff(small, tile_size=8, shooter_clusters=True, batched_selection=False)["on"]
    # Four triangles at 1024-texel tiles: 2.1 M elements.
    quads = rb.Scene()
    P, T = scenes.grid(1.0, 1)
    quads.add_mesh(P, T, reflectance=0.5)
    quads.add_mesh(P + np.array([0.0, 0.0, 2.0]), T[:, ::-1], reflectance=0.5)
    quads.add_point_light((0, 0, 1), 1.0)
    many = eff(quads, tile_size=1024, shoot_level=6)
    assert many["on"] and "elements" in many["reason"], many
    assert rb.Settings().batched_selection is None
