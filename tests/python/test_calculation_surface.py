"""Calculation surfaces (issue 15, core/scene.h): a work plane receives light like any
surface, but casts no shadow and does not bounce, so the rest of a bake is the same with it
or without it, and its irradiance is the light that arrives at it."""
import numpy as np
import pytest

import radbake_core as rb
from scenes import demo_room, grid, locate

LUM = np.array([0.3, 0.59, 0.11])
SETTINGS = dict(tile_size=8, target_convergence=0.99, ambient=False)  # no display term inside the block


def _centroids(n):
    return np.arange(n), np.full((n, 2), 1.0 / 3.0)


def _work_plane(scene, half=0.8, z=0.75, n=8):
    P, T = grid(half, n, z=z)
    return scene.add_mesh(P, T, reflectance=0.8, name="work plane", calculation_surface=True), P, T


def _room_values(r, ids, counts):
    out = []
    for name, mesh in ids.items():
        tri, bary = _centroids(counts[name])
        out.append(r.sample_irradiance(mesh, tri, bary) @ LUM)
        out.append(r.sample(mesh, tri, bary) @ LUM)
    return np.concatenate(out)


@pytest.mark.parametrize("clusters", [False, True])
def test_a_work_plane_neither_shadows_nor_brightens_the_room(clusters):
    """Demo room (ceiling emitter, a block on the floor), with and without a 1.6 m work plane
    at 0.75 m: every triangle of the room, the block and the lamp within 0.1%; per-triangle
    shots and clustered ones (its triangles must not join the floor's clusters), every shot
    normalised (the plane is left out of each shot's energy check)."""
    settings = rb.Settings(shooter_clusters=clusters, cluster_cells=4, normalize_shots=True, **SETTINGS)
    base, ids = demo_room(rb)
    counts = {"room": 6 * 2 * 16, "lamp": 2, "block": 6 * 2 * 4}
    without = rb.bake(base, settings)
    scene, ids2 = demo_room(rb)
    plane, P, T = _work_plane(scene)
    with_plane = rb.bake(scene, settings)
    assert ids2 == ids
    a, b = _room_values(without, ids, counts), _room_values(with_plane, ids, counts)
    lit = a > 1e-3 * a.max()
    rel = np.abs(b[lit] / a[lit] - 1.0)
    print(f"clusters={clusters}: largest change {rel.max():.2e} over {lit.sum()} values; "
          f"shots {without.stats['iterations']} / {with_plane.stats['iterations']}")
    assert rel.max() < 1e-3, rel.max()
    assert with_plane.stats["shot_fraction"] == pytest.approx(without.stats["shot_fraction"], abs=1e-4)
    # It received light (the ceiling's lamp and the room's) and reflects none; inside the
    # block (x -0.6..0, y -0.3..0.3, up to 0.9 m), which it passes through, it is dark (its
    # triangles wholly inside: the plane's 0.2 m cells between y -0.2 and 0.2; measured
    # 0.26% of the plane's brightest, what reaches through the block's edges in the maps).
    tri, bary = _centroids(len(T))
    e = with_plane.sample_irradiance(plane, tri, bary) @ LUM
    c = P[T].mean(axis=1)
    inside = (c[:, 0] > -0.6) & (c[:, 0] < 0.0) & (np.abs(c[:, 1]) < 0.2)
    partly = (c[:, 0] > -0.7) & (c[:, 0] < 0.1) & (np.abs(c[:, 1]) < 0.4)
    assert inside.sum() == 12 and e[~partly].min() > 0.2 * e.max() and e[inside].max() < 0.01 * e.max()
    assert np.abs(with_plane.sample(plane, tri, bary)).max() == 0.0


def test_work_plane_illuminance_is_the_inverse_square_law():
    """A 100 cd (W/sr here) point light 2 m above a work plane at 0.75 m over a floor: the
    plane reads E = I cos θ / d² (its underside faces the floor's light, its front only the
    lamp), within 1%; the floor under it is lit as if the plane were not there."""
    scene = rb.Scene()
    Pf, Tf = grid(3.0, 24)
    floor = scene.add_mesh(Pf, Tf, reflectance=0.5, name="floor")
    plane, P, T = _work_plane(scene, half=1.0, z=0.75, n=10)
    lamp = np.array([0.3, -0.2, 2.75])
    scene.add_point_light(tuple(lamp), 100.0)
    r = rb.bake(scene, rb.Settings(tile_size=16, target_convergence=0.999))
    xy = np.stack(np.meshgrid(np.linspace(-0.9, 0.9, 7), np.linspace(-0.9, 0.9, 7)), -1).reshape(-1, 2)
    for mesh, (P_, T_), z in ((plane, (P, T), 0.75), (floor, (Pf, Tf), 0.0)):
        tri, bary = locate(P_, T_, xy)
        e = r.sample_irradiance(mesh, tri, bary) @ LUM
        d = np.stack([xy[:, 0], xy[:, 1], np.full(len(xy), z)], 1) - lamp
        dist = np.linalg.norm(d, axis=1)
        closed = 100.0 * (-d[:, 2] / dist) / dist ** 2
        err = np.abs(e / closed - 1.0)
        print(f"mesh {mesh}: |E / (I cos / d²) - 1| max {err.max():.4f}")
        assert err.max() < 0.01, err.max()


def test_a_calculation_surface_cannot_emit():
    scene = rb.Scene()
    P, T = grid(1.0, 2)
    with pytest.raises(ValueError, match="calculation surface cannot emit"):
        scene.add_mesh(P, T, emission=1.0, calculation_surface=True)
