"""Shooter clusters (issue 10): nearly coplanar triangles of one grid cell shoot as one
normalised element once their power is spread. Checked by physics: a closed room keeps its
energy balance, the clustered solve agrees with the per-triangle one, and the planner turns
clusters on only for scenes large enough to need them."""
import numpy as np
import pytest

import radbake_core as rb
import scenes

LUM = np.array([0.3, 0.59, 0.11])
SPLIT = 8  # demo room faces split 8 x 8: 0.25 m quads, 818 triangles; 0.5 m cluster cells


def room_points(split, count=300, seed=3):
    rng = np.random.default_rng(seed)
    st = np.column_stack([rng.integers(0, 6, count), rng.uniform(0.05, 0.95, count),
                          rng.uniform(0.05, 0.95, count)])
    return scenes.box_face_points((-1, -1, 0), (1, 1, 2), split, st), st


def room_difference(a, b, st):
    """Two solves of the demo room (split SPLIT) at the (face, s, t) points st: the RMS
    relative difference of a from b at b's lit points, and a / b - 1 of each face's mean."""
    tri, bary = scenes.box_face_points((-1, -1, 0), (1, 1, 2), SPLIT, st)
    la, lb = a.sample(0, tri, bary) @ LUM, b.sample(0, tri, bary) @ LUM
    lit = lb > 0.05 * lb.max()
    rms = float(np.sqrt(np.mean((la[lit] / lb[lit] - 1.0) ** 2)))
    faces = [la[st[:, 0] == f].mean() / lb[st[:, 0] == f].mean() - 1.0 for f in range(6)]
    return rms, faces


def bake(clusters, split=SPLIT, **kw):
    scene, _ = scenes.demo_room(rb, split)
    cfg = dict(tile_size=8, target_convergence=0.95, max_iterations=100000, cluster_cells=4)
    cfg.update(kw)
    return rb.bake(scene, rb.Settings(shooter_clusters=clusters, **cfg))


@pytest.fixture(scope="module")
def pair():
    return bake(True), bake(False)


def test_cluster_shots_keep_a_closed_room_in_balance(pair):
    """Absorbed + unshot = emitted in a closed room within the 2% of the per-triangle solve
    (measured 0.989 clustered, 1.012 per triangle): every cluster shot is normalised to the
    hemisphere its map shows covered."""
    for r in pair:
        s = r.stats
        balance = (s["absorbed_power"] + s["unshot_power"]) / s["emitted_power"]
        assert abs(balance - 1.0) < 0.02, balance
    s = pair[0].stats
    assert s["clusters"] > 0 and s["cluster_shots"] > 0.5 * s["iterations"]
    assert pair[1].stats["clusters"] == 0 and pair[1].stats["cluster_shots"] == 0


def test_clustered_solve_agrees_with_per_triangle_shots(pair):
    """Same room, same convergence: clustered radiosity within 3% RMS of the per-triangle
    solve at lit points of every room face, per-face means within 2%, in under a third of
    the iterations. Measured (2026-12-24): 2.1% RMS, faces -0.7 ... -1.5%, 288 against 1971
    iterations, each solve's estimated remaining error 3.4% (the unshot 5% lies differently
    in the two; the per-triangle solve also gains ~1% in balance, see above). Until batches
    of cluster shots stopped at the target they overshot it (95.2%, 294 iterations: faces
    within 1.4%). With one disc per cluster shot (before its sub-discs, atlas/cluster_frame.h)
    4.5% RMS and the ceiling +2.7%, the polygon of its outline 2.6% and the ceiling -3.8%."""
    on, off = pair
    rms, faces = room_difference(on, off, room_points(SPLIT)[1])
    assert rms < 0.03, rms
    for f, d in enumerate(faces):
        assert abs(d) < 0.02, (f, d)
    # And within what each solve says it has still to gather.
    assert max(abs(d) for d in faces) < min(on.stats["estimated_error"], off.stats["estimated_error"])
    assert on.stats["iterations"] < off.stats["iterations"] / 3


def test_a_cluster_shot_never_starts_inside_an_object():
    """The box room of the scaling bench (1 394 triangles): a floor cluster's shot point, the
    lit element nearest its power's centroid, can lie under a box (lit through the contact
    edge); its map then shows the box's inside, and normalised to that coverage the shot
    delivered half of what it should. Such shots start again from the cluster's brightest
    element: the closed room keeps its light (measured 1.004; without the second point
    0.996, 0.994 at 99%)."""
    scene = scenes.add_meshes(rb, scenes.box_grid_room(10, 1))
    s = rb.bake(scene, rb.Settings(tile_size=8, shoot_level=3, shooter_clusters=True, target_convergence=0.95,
                                   max_iterations=100000)).stats
    assert s["buried_cluster_points"] > 0
    balance = (s["absorbed_power"] + s["unshot_power"]) / s["emitted_power"]
    assert 0.998 < balance < 1.01, balance


def test_cluster_and_one_block_shots_wait_on_no_read_back():
    """Issue 10, a loop that does not stall on read-backs: on a hardware GPU each one waits
    until the GPU is idle, and the GPU then waits while the CPU issues the next shot. A
    cluster shot (shooter, ShotView, map, cull, gather, normalisation, the buried-point test,
    apply, zeroing) and a triangle shot of one block (tile 8 at shoot level 3, as every
    triangle of the scaling bench; no shot cache, as there) are queued on the GPU without
    one; what waits is the selection after a batch of cluster shots (one wait, shared by the
    batch) or after a triangle shot. Stepped one iteration at a time, each step's new waits
    are counted. Measured: 100 cluster steps, 94 with none, 0.06 on average, at most 1; 75
    triangle steps, 73 with one (the selection), 2 with 3 (the lamp's emissive triangles:
    their emitter probe and blocks). Before: cluster steps 2 waits each (the shooter, the
    back-face share) and the selection, triangle steps 2 (their blocks, the selection)."""
    scene = scenes.add_meshes(rb, scenes.box_grid_room(10, 1))
    solver = rb.Solver(scene, rb.Settings(tile_size=8, shoot_level=3, shooter_clusters=True, shot_cache_mb=0,
                                          target_convergence=0.99, max_iterations=100000))
    prev = solver.snapshot().stats
    cluster, triangle = [], []
    while len(cluster) < 100 and solver.step(1):
        s = solver.snapshot().stats
        waits = s["readbacks"] - prev["readbacks"]
        (cluster if s["cluster_shots"] > prev["cluster_shots"] else triangle).append(waits)
        prev = s
    print(f"{len(cluster)} cluster steps: {cluster.count(0)} without a wait, mean {np.mean(cluster):.2f}, "
          f"max {max(cluster)}; {len(triangle)} triangle steps: waits {np.bincount(triangle).tolist()}")
    assert len(cluster) == 100 and len(triangle) > 20
    assert max(cluster) <= 1
    assert np.mean(cluster) < 0.5
    assert cluster.count(0) > len(cluster) // 2
    assert np.mean(np.array(triangle) <= 1) > 0.9   # the selection only


def test_planner_turns_clusters_on_for_large_scenes():
    def eff(scene, **kw):
        return rb.bake(scene, rb.Settings(tile_size=4, shoot_level=2, max_iterations=1, **kw)).stats

    small = rb.Scene()
    P, T = scenes.grid(1.0, 31)           # 1922 triangles: below the threshold
    small.add_mesh(P, T, reflectance=0.5)
    small.add_point_light((0, 0, 1), 1.0)
    s = eff(small)
    assert not s["effects"]["shooter_clusters"]["on"] and s["clusters"] == 0
    assert "1922 triangles" in s["effects"]["shooter_clusters"]["reason"]
    large = rb.Scene()
    P, T = scenes.grid(1.0, 32)           # 2048 triangles
    large.add_mesh(P, T, reflectance=0.5)
    large.add_point_light((0, 0, 1), 1.0)
    s = eff(large)
    assert s["effects"]["shooter_clusters"]["on"] and 0 < s["clusters"] < 2048
    assert not eff(large, shooter_clusters=False)["effects"]["shooter_clusters"]["on"]
    assert eff(small, shooter_clusters=True)["effects"]["shooter_clusters"]["on"]
    # One cell: a coplanar grid is one cluster.
    assert eff(large, cluster_cells=1)["clusters"] == 1


def test_cluster_settings_are_validated():
    with pytest.raises(ValueError, match="shooter_clusters must be None .* True or False"):
        rb.Settings(shooter_clusters="yes")
    with pytest.raises(ValueError, match="cluster_cells must be in"):
        rb.Settings(cluster_cells=0)
    assert rb.Settings().shooter_clusters is None and rb.Settings(shooter_clusters=False).shooter_clusters is False


def test_snapshot_between_steps_and_phase_times():
    """snapshot() shows the solve so far without ending it; convergence never falls; the
    engine's per-phase seconds add up to no more than the solve and post-process took."""
    solver = rb.Solver(scenes.demo_room(rb, 4)[0],
                       rb.Settings(tile_size=8, shooter_clusters=True, cluster_cells=2, max_iterations=100000))
    solver.step(3)
    first = solver.snapshot()
    solver.step(20)
    second = solver.snapshot()
    assert not solver.done
    assert 0 < first.stats["shot_fraction"] < second.stats["shot_fraction"] < 1
    assert second.stats["iterations"] == 23
    final = solver.result()
    assert final.stats["shot_fraction"] >= second.stats["shot_fraction"]
    (tri, bary), _ = room_points(4, 50)
    assert np.all(np.isfinite(second.sample(0, tri, bary)))
    ph = final.stats["seconds"]["gpu_phases"]
    assert set(ph) == {"map", "gather", "normalise", "select", "shooters", "post", "replay"}
    assert ph["map"] > 0 and ph["gather"] > 0 and ph["select"] > 0 and ph["normalise"] > 0
    total = final.stats["seconds"]["solve"] + final.stats["seconds"]["post"] + final.stats["seconds"]["setup"]
    assert sum(ph.values()) <= total * 1.05 + 0.05, (ph, total)
    running = rb.Solver(scenes.demo_room(rb, 4)[0], rb.Settings(tile_size=8, max_iterations=100000))
    running.start()  # marks the solver running before it returns
    with pytest.raises(ValueError, match="snapshot: the solver is running"):
        running.snapshot()
    running.cancel()
    assert running.wait(60)
