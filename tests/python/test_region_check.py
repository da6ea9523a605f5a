"""The region check at the target convergence (Settings.region_check, core/region_error.h).

A shot fraction bounds the light still unshot, not where it lands. In a sun-lit house on a
40 m ground (open_house.py, 11 k triangles) the interior holds under 1% of the power: a bake
stopped at Balanced's 98% left its floor and ceiling 12% and 21% dark while the global
estimate said 0.2%. Each shooter cluster now gathers what the clusters its probe rays reach
still hold; at the target, where the worst regions (2% of the lit area) are further off than
4 x (1 - target), the target is raised. A closed room, where the shot fraction already
speaks for every region, must stop where it did."""
import numpy as np

import open_house
import radbake_core as rb
import scenes

LUM = np.array([0.3, 0.59, 0.11])
HOUSE = dict(tile_size=8, shoot_level=3, max_iterations=100000)
REFERENCE_SMALL = 0.99995  # the 1 350-triangle house converged (11 s)


def _interior(scene, tri, bary, ceiling, plane=None, **settings):
    """Floor and ceiling means (and a work plane's, where given: (mesh, tri, bary))."""
    r = rb.bake(scene, rb.Settings(**HOUSE, **settings))
    e = r.sample_irradiance(0, tri, bary) @ LUM
    means = [e[~ceiling].mean(), e[ceiling].mean()]
    if plane:
        means.append((r.sample_irradiance(*plane) @ LUM).mean())
    return np.array(means), r.stats


def _work_plane(scene):
    """A 9.2 x 7.2 m calculation surface 0.8 m above the house's floor (it never shoots, but a
    lighting designer reads it): (mesh, sample triangles, barycentrics)."""
    P, T = scenes.grid(1.0, 12)
    P = np.asarray(P, float)
    P[:, 0], P[:, 1], P[:, 2] = 5.0 + 4.6 * P[:, 0], 4.0 + 3.6 * P[:, 1], 0.8
    mesh = scene.add_mesh(P, T, reflectance=0.0, calculation_surface=True, name="work plane")
    rng = np.random.default_rng(3)
    return mesh, rng.integers(0, len(T), 300), rng.dirichlet((2, 2, 2), 300)[:, 1:]


def test_an_interior_that_holds_little_of_the_power_is_baked_to_the_target():
    ms = open_house.meshes(1.6)
    tri, bary, ceiling = open_house.sample_points(ms[0])
    scene = open_house.add_to(rb, ms)
    plane = _work_plane(scene)
    truth, _ = _interior(scene, tri, bary, ceiling, plane, target_convergence=0.99995, region_check=False)
    off, s_off = _interior(scene, tri, bary, ceiling, plane, target_convergence=0.98, region_check=False)
    on, s_on = _interior(scene, tri, bary, ceiling, plane, target_convergence=0.98)
    e_off, e_on = np.abs(off / truth - 1), np.abs(on / truth - 1)
    print(f"unchecked: {s_off['iterations']} iterations, {100 * s_off['shot_fraction']:.2f}% shot, floor / "
          f"ceiling / work plane {100 * e_off[0]:.1f}% / {100 * e_off[1]:.1f}% / {100 * e_off[2]:.1f}% off, region estimate "
          f"{100 * s_off['region_error']:.1f}%, global {100 * s_off['estimated_error']:.2f}%")
    print(f"checked: {s_on['iterations']} iterations, {100 * s_on['shot_fraction']:.3f}% shot (target raised "
          f"to {100 * s_on['shot_target']:.3f}%), {100 * e_on[0]:.1f}% / {100 * e_on[1]:.1f}% / {100 * e_on[2]:.1f}% off, region "
          f"estimate {100 * s_on['region_error']:.1f}%; checks {s_on['region_checks']}")
    assert s_on["clusters"] > 0
    # Without the check the shot fraction hides the interior, and only the region estimate sees it.
    assert e_off.max() > 0.1 and s_off["estimated_error"] < 0.01
    assert s_off["region_error"] > e_off.max()  # it errs on the safe side
    # With it the interior is within 4% of the converged bake (measured 0.9% / 1.6%, the work
    # plane, which never shoots but is checked, 1.2%; unchecked 13%).
    assert e_off[2] > 0.1 and e_on.max() < 0.04
    on_plane = [r for r in s_on["regions"] if abs(r[4] - 0.8) < 1e-4]  # (error, lit area, x, y, z)
    assert len(on_plane) >= 100 and all(r[1] > 0 for r in on_plane)
    assert s_on["shot_target"] > 0.999 and s_on["shot_fraction"] >= s_on["shot_target"]
    assert 0.0 < s_on["region_error"] < 0.1 and s_on["region_error"] > 0.5 * e_on.max()
    # The first check ran where the unchecked bake stopped: the GPU's sums per cluster give
    # the error the result's own read-back of every element gives.
    # (Within 1e-6 and 1e-3: under load llvmpipe's float atomics add in another order.)
    first = s_on["region_checks"][0]
    assert abs(first[0] - s_off["shot_fraction"]) < 1e-6, (first, s_off["shot_fraction"])
    assert abs(first[1] - s_off["region_error"]) < 1e-3 * s_off["region_error"], (first, s_off["region_error"])
    # Each check after a raise finds the interior nearer.
    errors = [e for _, e in s_on["region_checks"]]
    assert errors[-1] < 0.3 * errors[0]


def test_a_closed_room_stops_where_it_did():
    """The box room of the scaling bench with clusters: at 98% shot its worst regions read
    within the allowance, so the bake stops there, checked once, with the same lightmaps."""
    scene = scenes.add_meshes(rb, scenes.box_grid_room(10, 1))
    settings = dict(tile_size=8, shoot_level=3, shooter_clusters=True, target_convergence=0.98, max_iterations=100000)
    on = rb.bake(scene, rb.Settings(**settings))
    off = rb.bake(scene, rb.Settings(region_check=False, **settings))
    s = on.stats
    print(f"{s['iterations']} iterations, checks {s['region_checks']}, region estimate {100 * s['region_error']:.1f}%, "
          f"global {100 * s['estimated_error']:.1f}%")
    assert s["clusters"] > 0
    assert len(s["region_checks"]) == 1 and s["shot_target"] == 0.98, s["region_checks"]
    assert 0.0 < s["region_checks"][0][1] <= 4 * (1 - 0.98)
    assert abs(s["region_checks"][0][1] - s["region_error"]) < 1e-3 * s["region_error"], s["region_checks"]
    # The same shots: on an idle machine the same iterations and lightmaps bit for bit; under
    # load llvmpipe's float atomics add in another order (measured 2e-7), which can move a
    # near tie in the shot order.
    assert abs(s["iterations"] - off.stats["iterations"]) <= 0.005 * s["iterations"], (s["iterations"],
                                                                                    off.stats["iterations"])
    assert not s["effects"]["region_check"]["on"] and "within the 8% allowed" in s["effects"]["region_check"]["reason"]
    a = np.concatenate([np.asarray(p)[..., :3].ravel() for p in on.pages])
    b = np.concatenate([np.asarray(p)[..., :3].ravel() for p in off.pages])
    assert np.abs(a - b).sum() <= 1e-3 * np.abs(b).sum()


def test_a_small_house_without_cluster_shots_is_checked_too():
    """Under 2 000 triangles every triangle shoots on its own, but the clusters are still built
    and probed for the check: the same house at 1 350 triangles, stopped at 98% unchecked,
    had its ceiling 72% dark."""
    ms = open_house.meshes(0.5)
    tri, bary, ceiling = open_house.sample_points(ms[0])
    scene = open_house.add_to(rb, ms)
    truth, _ = _interior(scene, tri, bary, ceiling, target_convergence=REFERENCE_SMALL, region_check=False)
    off, s_off = _interior(scene, tri, bary, ceiling, target_convergence=0.98, region_check=False)
    on, s_on = _interior(scene, tri, bary, ceiling, target_convergence=0.98)
    e_off, e_on = off / truth - 1, on / truth - 1
    print(f"{s_on['triangles']} triangles: unchecked floor / ceiling {100 * e_off[0]:+.1f}% / {100 * e_off[1]:+.1f}%, "
          f"checked {100 * e_on[0]:+.1f}% / {100 * e_on[1]:+.1f}% ({s_on['iterations']} iterations, "
          f"{s_off['iterations']} unchecked); {s_on['effects']['region_check']['reason']}")
    assert s_on["triangles"] < 2000 and s_on["clusters"] == 0 and s_on["cluster_shots"] == 0
    assert len(s_on["regions"]) > 10 and s_off["regions"] == []
    assert e_off[1] < -0.5
    assert np.abs(e_on).max() < 0.05
    eff = s_on["effects"]["region_check"]
    assert eff["on"] and "target raised to" in eff["reason"]
    assert not s_off["effects"]["region_check"]["on"] and "region_check = False" in s_off["effects"]["region_check"]["reason"]


def _report():
    import importlib.util
    import os
    path = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "addon",
                        "report.py")
    spec = importlib.util.spec_from_file_location("radbake_report", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_progress_says_why_the_bake_goes_on_past_the_target():
    """While the check holds the house's bake past 98%, Solver.progress carries the raised
    target and the worst regions' estimate, and the add-on's status line says it; the
    report at the end names the worst regions' estimate beside the mean one."""
    import time
    report = _report()
    scene = open_house.add_to(rb, open_house.meshes(1.6))
    solver = rb.Solver(scene, rb.Settings(**HOUSE, target_convergence=0.98))
    solver.start()
    held = []
    while True:
        p = solver.progress
        if p["shot_target"] > 0.98 and not p["done"]:
            held.append(p)
        if p["done"]:
            break
        time.sleep(0.005)
    s = solver.result().stats
    assert held, "no poll saw the raised target"
    p = held[-1]
    assert 0.98 < p["shot_target"] <= s["shot_target"] and p["region_error"] > 4 * (1 - 0.98)
    line = report.progress_line(p)
    print(line)
    assert f"going on to {100 * p['shot_target']:.2f}%" in line and "worst-lit regions" in line
    assert "going on" not in report.progress_line(dict(p, done=True))
    text = report._error_text(dict(estimated_error=0.0018, region_error=0.58))
    assert "0.2% of the lit surfaces' mean radiosity, 58% in the worst-lit regions" in text and "raise" in text
    assert "worst-lit" not in report._error_text(dict(estimated_error=0.02, region_error=0.03))
