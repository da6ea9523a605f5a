"""Re-shots one level coarser (Settings.coarse_reshots, issue 10).

A triangle's first shot keeps the usual blocks; later, smaller shots of reflected light go
out from blocks of twice the edge. Checked against the CPU reference in the demo room:
the coarse re-shots cost far fewer block shots and stay as close to the reference as the
fine ones (within 0.5 points of RMS; measured 3.68% against 3.78% at these points, where the
6x6 reference itself is ~0.5% from a 10x10 one), with the same energy balance within 0.5%
(measured 1.0133 against 1.0119). The shot cache (which replays re-shots at the usual
level) and merged blocks are off here: this is the path of scenes too large for the cache."""
import radbake_core as rb
from stability_helpers import demo_room_error, energy_balance


def test_coarse_reshots_cost_fewer_shots_for_the_same_answer():
    scene, error = demo_room_error()
    runs = {}
    for coarse in (False, True):
        r = rb.bake(scene, rb.Settings(tile_size=16, visibility_resolution=256, target_convergence=0.99,
                                       coarse_reshots=coarse, shot_cache_mb=0, merge_tolerance=0.0))
        rms = error(r)
        runs[coarse] = (rms, r.stats)
        print(f"coarse_reshots={coarse}: RMS {100 * rms:.2f}%, {r.stats['shooter_elements']} block shots, "
              f"{r.stats['coarse_reshots']} coarse, {r.stats['iterations']} iterations, "
              f"balance {energy_balance(r.stats):.5f}")
    (fine, fs), (coarse, cs) = runs[False], runs[True]
    assert fs["coarse_reshots"] == 0 and cs["coarse_reshots"] > 0
    assert cs["shooter_elements"] < 0.7 * fs["shooter_elements"]
    assert coarse < fine + 0.005 and coarse < 0.05
    assert abs(energy_balance(cs) - energy_balance(fs)) < 5e-3
