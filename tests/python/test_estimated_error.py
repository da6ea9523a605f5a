"""The remaining-error estimate a bake reports (stats["estimated_error"]): the radiosity still
to arrive on the lit surfaces, relative to their mean, which a user reads to decide whether to
raise the target convergence. Checked against the real shortfall: a furnace's analytic answer
and the CPU reference."""
import numpy as np

import radbake_core as rb
from scenes import box, grid, lidless_box, locate


def test_estimated_error_tracks_the_real_shortfall():
    """Furnace cube stopped early: B must reach E/(1-ρ); the solver's own estimate of the
    missing radiosity (ambient term) must match the real shortfall within a third of it
    and fall as the solve goes on."""
    e, rho = 1.0, 0.5
    scene = rb.Scene()
    P, T = box((-1, -1, -1), (1, 1, 1), 2)
    mid = scene.add_mesh(P, T, reflectance=rho, emission=e)
    rng = np.random.default_rng(8)
    tri = rng.integers(0, len(T), 300)
    bary = rng.dirichlet((2, 2, 2), 300)[:, 1:]
    estimates = []
    for n in (10, 40):
        r = rb.bake(scene, rb.Settings(max_iterations=n, target_convergence=1.0))
        mean = r.sample(mid, tri, bary)[:, 0].mean()
        real = (e / (1 - rho) - mean) / mean
        est = r.stats["estimated_error"]
        print(f"after {n} iterations: real shortfall {100 * real:.2f}%, estimate {100 * est:.2f}%")
        assert real > 0 and abs(est - real) < real / 3
        estimates.append(est)
    assert estimates[1] < estimates[0]


def _stopped_early(box_scene, iterations):
    """Bakes stopped after each number of iterations: (n, the box's mean, its real shortfall
    against the CPU reference, stats)."""
    scene, mid, tri, bary = box_scene
    truth = rb.reference_solve(scene, subdivisions=3, source_samples=4).sample(mid, tri, bary)[:, 0].mean()
    for n in iterations:
        r = rb.bake(scene, rb.Settings(max_iterations=n, target_convergence=1.0, tile_size=16))
        mean = r.sample(mid, tri, bary)[:, 0].mean()
        yield n, mean, (truth - mean) / mean, r.stats


def test_estimated_error_in_open_scenes():
    """Issue 14: the estimate counts only what can still arrive. An open plane under a point
    lamp sends its reflected light to the sky: baked to 90% it is exact, and the estimate
    must say so (the closed-scene formula said 400%). A box without its lid keeps part of
    it: the estimate must follow the real shortfall against the CPU reference."""
    rho, intensity, h = 0.5, 10.0, 1.0
    scene = rb.Scene()
    P, T = grid(2.0, 8)
    mid = scene.add_mesh(P, T, reflectance=rho)
    scene.add_point_light((0, 0, h), intensity)
    xy = np.random.default_rng(1).uniform(-1.8, 1.8, (300, 2))
    tri, bary = locate(P, T, xy)
    truth = rho * intensity * h / (h * h + (xy ** 2).sum(1)) ** 1.5
    r = rb.bake(scene, rb.Settings(target_convergence=0.9, tile_size=16))
    real = abs(r.sample(mid, tri, bary)[:, 0].mean() / truth.mean() - 1)
    st = r.stats
    print(f"open plane at {100 * st['shot_fraction']:.1f}%: capture {st['capture']:.3f}, estimate "
          f"{100 * st['estimated_error']:.2f}%, real {100 * real:.2f}%")
    assert st["shot_fraction"] >= 0.9 and st["capture"] < 0.01 and st["estimated_error"] < 0.01 and real < 0.01

    for n, mean, real, st in _stopped_early(lidless_box(rb, 0.7), (20, 150)):
        print(f"open box after {n} iterations: capture {st['capture']:.3f}, estimate "
              f"{100 * st['estimated_error']:.1f}%, real shortfall {100 * real:.1f}%")
        assert 0.4 < st["capture"] < 0.95 and real > 0
        assert 0.5 * real < st["estimated_error"] < 1.5 * real


def test_estimated_error_is_relative_to_the_lit_surfaces_not_the_lamp():
    """A small bright lamp mesh holds most of the scene's mean radiosity (the street sample: a
    lamp disc and headlights, 5% of the texels at 30x the others' mean). The estimate compared
    the missing light with that mean and said 1.8% where the lit surfaces were 7.3% short at 90%
    shot. It must follow the lit surfaces' own shortfall against the CPU reference."""
    for n, mean, real, st in _stopped_early(lidless_box(rb, 0.3, lamp="mesh", seed=5), (6, 40)):
        print(f"box under a lamp mesh after {n} iterations: mean radiosity {st['mean_radiosity']:.3f} "
              f"(the box {mean:.3f}), estimate {100 * st['estimated_error']:.1f}%, real {100 * real:.1f}%")
        # The lamp's 0.04 m² at 100 W/m² (4 W) outweighs the box's 20 m² (~1.2 W): a mean
        # over all surfaces would put the estimate at a fraction of the real shortfall.
        assert st["mean_radiosity"] > 1.5 * mean and real > 0.005
        assert 0.5 * real < st["estimated_error"] < 1.5 * real
