"""Shooter clusters split near what they light (atlas/cluster_probe.h, issue 10).

A cluster shot is one disc from one point beyond a few cluster radii (sub-discs nearer,
atlas/cluster_frame.h), and its light comes from one map. A floor lit
by a lamp lights a wall beside it with its reflected light alone; with large clusters
(2 cells along the scene) the wall's lower part, within a radius of the floor's clusters,
gets that light as if from each cluster's centre. Split near the wall, the clusters must
agree with the CPU reference (exact visibility, quadrature form factors) far better."""
import numpy as np

import radbake_core as rb
from scenes import grid, locate

LUM = np.array([0.3, 0.59, 0.11])
RHO_WALL = 0.05        # nearly black (its light back onto the floor is negligible), so the
                       # CPU reference's radiosity gives the wall's irradiance as B / rho


def _scene():
    scene = rb.Scene()
    P, T = grid(2.0, 24)                                   # 4 x 4 m floor, 1152 triangles
    scene.add_mesh(P, T, reflectance=0.7, name="floor")
    Pw, Tw = grid(1.0, 8)                                  # a 2 x 2 m wall at x = 2, facing -x
    Pw = np.stack([np.full(len(Pw), 2.0), Pw[:, 0], Pw[:, 1] + 1.0], 1)
    wall = scene.add_mesh(Pw, Tw[:, [0, 2, 1]], reflectance=RHO_WALL, name="wall")
    # A lamp high above, behind the wall's plane: the floor is lit evenly, the wall only by
    # what the floor reflects.
    scene.add_point_light((2.5, 0.0, 6.0), 400.0)
    return scene, wall, Pw, Tw[:, [0, 2, 1]]


def _points(Pw, Tw):
    ys, zs = np.meshgrid(np.linspace(-0.9, 0.9, 7), np.linspace(0.2, 1.0, 5))
    return locate(Pw[:, 1:], Tw, np.stack([ys.ravel(), zs.ravel()], 1))   # the wall's lower half


def test_split_clusters_match_the_reference_near_a_wall():
    scene, wall, Pw, Tw = _scene()
    tri, bary = _points(Pw, Tw)
    truth = rb.reference_solve(scene, subdivisions=2, source_samples=4).sample(wall, tri, bary) @ LUM / RHO_WALL
    err, stats = {}, {}
    for cells, splits in ((2, 0), (2, 3), (8, 0), (8, 3)):
        r = rb.bake(scene, rb.Settings(tile_size=8, shoot_level=3, target_convergence=0.999, shooter_clusters=True,
                                       cluster_cells=cells, cluster_splits=splits))
        e = r.sample_irradiance(wall, tri, bary) @ LUM
        err[cells, splits] = float(np.sqrt(np.mean((e / truth - 1.0) ** 2)))
        stats[cells, splits] = (r.stats["clusters"], r.stats["cluster_splits"])
    print("wall RMS against the CPU reference (cells, splits): error, (clusters, splits)",
          {k: (round(v, 3), stats[k]) for k, v in err.items()})
    assert stats[2, 0][1] == 0 and stats[2, 3][1] > 0 and stats[2, 3][0] > stats[2, 0][0]
    # Measured: 2 cells unsplit 6.4%, split 2.3%; 8 cells 1.9%, split 1.9%. Before the lamp
    # shot's ray test (gather.comp ray_blocked) 4.9%, 1.6%, 1.7%, 1.6%: the floor's last
    # centimetre at the wall's foot, in the wall's shadow, took 7.7 of the open floor's
    # 10.7 W/m² through it (the reference and the analytic shadow: none), and that leak
    # offset part of what the shots give the wall's foot too little (its lowest row, 0.2 m
    # up: -9.5% before, -13% now, unsplit). Sub-discs as wide as their cells (before they
    # took the area their power is spread over): 6.0%, 2.2%, 2.1%, 1.8% (leak included); one
    # disc per cluster shot also near it (before the sub-discs, atlas/cluster_frame.h): 31%,
    # 4.0%, 3.5%, 2.4%.
    assert err[2, 0] < 0.07
    assert err[2, 3] < 0.7 * err[2, 0] and err[2, 3] < 0.03
    assert err[8, 0] < 0.025 and err[8, 3] < 0.025
