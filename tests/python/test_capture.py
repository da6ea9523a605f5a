"""Open scenes (issue 10): shooters are ranked by the unshot power that will land on the
scene (capture), and a parallel light's map is as fine as the elements it lights."""
import numpy as np

import radbake_core as rb
from scenes import grid, locate

LUM = np.array([0.3, 0.59, 0.11])


def _plates():
    """Two equal plates lit equally by a lamp between them; only A has something above it
    (a black ceiling): B's reflected light all goes into the empty sky. B is added first,
    so a tie in unshot power would go to B."""
    scene = rb.Scene()
    Pb, Tb = grid(0.5, 2, center=(2.0, 0.0))
    b = scene.add_mesh(Pb, Tb, reflectance=0.5, name="B (open)")
    Pa, Ta = grid(0.5, 2, center=(-2.0, 0.0))
    a = scene.add_mesh(Pa, Ta, reflectance=0.5, name="A (covered)")
    Pc, Tc = grid(1.5, 2, z=2.0, down=True, center=(-2.0, 0.0))
    scene.add_mesh(Pc, Tc, reflectance=0.0, name="ceiling")
    scene.add_point_light((0.0, 0.0, 1.0), 20.0)
    return scene, a, b, (Pa, Ta), (Pb, Tb)


def _mean_irradiance(r, mid, mesh):
    xs = np.linspace(-0.45, 0.45, 7)
    cx = mesh[0][:, 0].mean()
    pts = np.array([(cx + x, y) for x in xs for y in xs])
    tri, bary = locate(*mesh, pts)
    return float(np.mean(r.sample_irradiance(mid, tri, bary) @ LUM))


def test_covered_plate_shoots_before_the_open_one_and_the_open_one_still_counts():
    scene, a, b, mesh_a, mesh_b = _plates()
    solver = rb.Solver(scene, rb.Settings(shooter_clusters=True, max_iterations=200, target_convergence=0.9999))
    solver.step(1)                                  # the lamp
    r = solver.snapshot()
    ea, eb = _mean_irradiance(r, a, mesh_a), _mean_irradiance(r, b, mesh_b)
    assert abs(ea / eb - 1.0) < 0.02, (ea, eb)      # equal light, equal unshot power
    order = []
    while solver.step(1):
        order.append(solver.progress["last_shooter"][0])
    order.append(solver.progress["last_shooter"][0])
    assert order[0] == a, order                     # the plate whose light lands goes first
    assert b in order                               # the open plate's power is still shot:
    stats = solver.result().stats                   # convergence counts all unshot power
    assert stats["stop_reason"] == "converged" and stats["shot_fraction"] >= 0.9999


def test_sun_map_follows_the_element_size_in_a_large_scene():
    """A 1 m square occluder 1 m over a finely meshed 4 x 4 m floor, and the scene's bounds
    stretched to ~40 m by a far marker: a map of the hemisphere maps' 512 texels would be
    8 cm wide there and move the shadow's outline by up to one texel (±16% of its area).
    The mean irradiance over the floor window must be the exact (1 - shadow share) E cos."""
    scene = rb.Scene()
    P, T = grid(2.0, 8)
    floor = scene.add_mesh(P, T, reflectance=0.0)
    Po, To = grid(0.5, 1, z=1.0, down=True, center=(0.13, -0.07))
    scene.add_mesh(Po, To, reflectance=0.0)
    marker = np.array([[30.0, 25.0, 0.0], [30.2, 25.0, 0.0], [30.0, 25.2, 0.0]])
    scene.add_mesh(marker, np.array([[0, 1, 2]]), reflectance=0.0)
    d = np.array([0.11, -0.07, -1.0])
    d /= np.linalg.norm(d)
    scene.add_directional_light(tuple(d), (1000.0,) * 3)
    solver = rb.Solver(scene, rb.Settings(tile_size=16, max_iterations=1))
    solver.step(1)
    r = solver.snapshot()
    assert r.stats["sun_map_resolution"] >= 2048
    # The shadow: the occluder's square moved along the sun by 1 m of height.
    shift = -d[:2] / d[2] * -1.0
    xs = (np.arange(80) + 0.5) / 80 * 3.6 - 1.8     # a window well inside the floor
    X, Y = np.meshgrid(xs, xs)
    pts = np.stack([X.ravel(), Y.ravel()], 1)
    tri, bary = locate(P, T, pts)
    e = r.sample_irradiance(floor, tri, bary) @ LUM
    inside = (np.abs(pts[:, 0] - 0.13 - shift[0]) < 0.5) & (np.abs(pts[:, 1] + 0.07 - shift[1]) < 0.5)
    want = 1000.0 * -d[2] * (1.0 - inside.mean())
    assert abs(e.mean() / want - 1.0) < 0.02, (e.mean(), want)
