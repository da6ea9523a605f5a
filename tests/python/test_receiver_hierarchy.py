"""Receiver hierarchy and emitter blocks (issue 10). Reflected light is gathered once per
2x2-texel block away from its shooter and shared by the block's texels; direct light stays
per texel, and emissive triangles shoot from blocks fine enough for soft penumbrae.
Checked by physics: agreement with the per-texel gather, energy balance, direct light
unchanged, and penumbrae against the CPU reference."""
import numpy as np
import pytest

import radbake_core as rb
import scenes
from test_clusters import LUM, SPLIT, bake, room_difference, room_points


def bake_room(hierarchy, **kw):
    """The clusters tests' demo room (split 8, tile 8, to 95%), per-triangle shots."""
    return bake(False, receiver_hierarchy=hierarchy, **kw)


@pytest.fixture(scope="module")
def pair():
    return bake_room(True), bake_room(False)


def test_hierarchy_agrees_with_the_per_texel_gather(pair):
    """Same room, same convergence: within 2% RMS of the per-texel gather at lit points of
    every room face, per-face means within 1%, the same energy balance within 0.5%, from
    coarse receivers that are 1/4 to 2/3 as many as the elements (tile 8: edge blocks)."""
    on, off = pair
    rms, faces = room_difference(on, off, room_points(SPLIT)[1])
    assert rms < 0.02, rms
    for f, d in enumerate(faces):
        assert abs(d) < 0.01, (f, d)
    bal = [(r.stats["absorbed_power"] + r.stats["unshot_power"]) / r.stats["emitted_power"] for r in pair]
    assert abs(bal[0] - bal[1]) < 0.005, bal
    s = on.stats
    assert s["elements"] / 4 < s["coarse_receivers"] < s["elements"] * 2 / 3
    assert s["coarse_updates"] > 0 and off.stats["coarse_receivers"] == 0 and off.stats["coarse_updates"] == 0


def test_subgroup_lists_hold_the_same_receivers(pair, monkeypatch):
    """receiver_cull.comp compacts its lists by subgroup ballots where the driver has them
    (llvmpipe and NVIDIA's do) and by shared-memory atomics elsewhere. The lists' order may
    differ, what they hold may not: every gather, coarse pass and apply over them gives the
    same pages bit for bit. RADBAKE_NO_SUBGROUPS=1 forces the shared-memory path."""
    on = pair[0]
    monkeypatch.setenv("RADBAKE_NO_SUBGROUPS", "1")
    off = bake_room(True)
    assert on.stats["subgroup_lists"] and not off.stats["subgroup_lists"]
    assert on.stats["coarse_updates"] > 0 and on.stats["iterations"] == off.stats["iterations"]
    for a, b in zip(on.pages, off.pages):
        assert np.array_equal(np.asarray(a), np.asarray(b))


def test_direct_light_keeps_per_texel_resolution():
    """The lamp's two triangles shoot first; after them the hierarchy has not been used, so
    every texel of every page equals the per-texel solve's."""
    on, off = bake_room(True, max_iterations=2), bake_room(False, max_iterations=2)
    assert on.stats["iterations"] == off.stats["iterations"] == 2
    assert on.stats["coarse_updates"] == 0
    for p, q in zip(on.pages, off.pages):
        np.testing.assert_allclose(p, q, rtol=1e-6, atol=1e-7)


def test_near_field_of_a_reflecting_shooter_stays_per_texel(pair):
    """Contact edges (room corners, the box on the floor) are where one value per block
    would show: points within 0.1 m of the room's edges agree with the per-texel gather
    within 4% RMS."""
    on, off = pair
    rng = np.random.default_rng(11)
    st = np.column_stack([rng.integers(0, 6, 400), rng.uniform(0.005, 0.05, 400), rng.uniform(0.05, 0.95, 400)])
    st[::2, 1] = 1 - st[::2, 1]  # both edges of each face
    rms, _ = room_difference(on, off, st)
    assert rms < 0.04, rms


def penumbra_scene():
    """A 1 m² lamp (two triangles) 2 m above a floor, a black 1 m² occluder at 1 m whose
    edge at x = 0.1 casts a penumbra over x in [-0.3, 0.7] on the floor; nothing else
    reflects, so the floor shows the direct light alone."""
    scene = rb.Scene()
    P, T = scenes.grid(2.0, 8)
    floor = scene.add_mesh(P, T, reflectance=0.5, name="floor")
    P, T = scenes.grid(0.5, 1, z=2.0, down=True)
    scene.add_mesh(P, T, reflectance=0.0, emission=10.0, name="lamp")
    P, T = scenes.grid(0.5, 1, z=1.0, center=(0.6, 0.0))
    scene.add_mesh(P, T, reflectance=0.0, name="occluder")
    return scene, P, floor


def test_emitter_blocks_soften_penumbrae_towards_the_reference():
    scene, _, floor = penumbra_scene()
    Pf, Tf = scenes.grid(2.0, 8)
    rng = np.random.default_rng(5)
    xy = np.column_stack([rng.uniform(-0.25, 0.65, 60), rng.uniform(-0.2, 0.2, 60)])
    tri, bary = scenes.locate(Pf, Tf, xy)
    ref = rb.reference_solve(scene, subdivisions=4, source_samples=16).sample(floor, tri, bary) @ LUM
    errors = {}
    for blocks in (0, 64):
        r = rb.bake(scene, rb.Settings(tile_size=16, emitter_blocks=blocks, target_convergence=0.999))
        got = r.sample(floor, tri, bary) @ LUM
        errors[blocks] = np.sqrt(np.mean((got - ref) ** 2)) / ref.max()
    # Two point shooters make two hard shadows; 64 blocks a penumbra.
    assert errors[64] < 0.5 * errors[0] and errors[64] < 0.03, errors


def test_an_unoccluded_area_light_keeps_its_usual_blocks():
    """Emitter blocks only where something shadows the lamp: each lamp triangle is probed
    once from its centre, finds no occluded receiver, and shoots as with emitter_blocks=0
    (the same texels), while the occluded lamp of the penumbra scene is split."""
    case = scenes.emissive_square()
    results = []
    for blocks in (64, 0):
        scene = rb.Scene()
        scene.add_mesh(case["P"], case["T"], reflectance=case["rho"])
        scene.add_mesh(case["Pe"], case["Te"], reflectance=0.0, emission=case["exitance"])
        results.append(rb.bake(scene, rb.Settings(tile_size=32, emitter_blocks=blocks, max_iterations=2)))
    assert results[0].stats["emitter_probes"] == 2 and results[1].stats["emitter_probes"] == 0
    np.testing.assert_allclose(results[0].pages[0], results[1].pages[0], rtol=1e-6, atol=1e-6)
    shadowed = rb.bake(penumbra_scene()[0], rb.Settings(tile_size=16, max_iterations=2))
    assert shadowed.stats["emitter_probes"] == 2
    plain = rb.bake(penumbra_scene()[0], rb.Settings(tile_size=16, max_iterations=2, emitter_blocks=0))
    assert shadowed.stats["shooter_elements"] > 4 * plain.stats["shooter_elements"]


def test_planner_and_settings_of_the_hierarchy():
    def eff(scene, **kw):
        return rb.bake(scene, rb.Settings(tile_size=4, shoot_level=2, max_iterations=1, **kw)).stats

    small, large = rb.Scene(), rb.Scene()
    for sc, n in ((small, 31), (large, 32)):   # 1922 and 2048 triangles
        P, T = scenes.grid(1.0, n)
        sc.add_mesh(P, T, reflectance=0.5)
        sc.add_point_light((0, 0, 1), 1.0)
    s = eff(small)
    assert not s["effects"]["receiver_hierarchy"]["on"] and s["coarse_receivers"] == 0
    s = eff(large)
    assert s["effects"]["receiver_hierarchy"]["on"] and 0 < s["coarse_receivers"] <= s["elements"]
    assert "2x2 texel block" in s["effects"]["receiver_hierarchy"]["reason"]
    assert not eff(large, receiver_hierarchy=False)["effects"]["receiver_hierarchy"]["on"]
    assert eff(small, receiver_hierarchy=True)["coarse_receivers"] > 0


def test_the_hierarchy_comes_on_from_a_million_elements_whatever_the_triangles():
    # A texel density gives a few large triangles millions of elements, each reflected shot
    # a gather over all of them: four triangles at 1024-texel tiles (2 M elements) get the
    # hierarchy, at 512 (a quarter of that, under 2^20) they do not.
    quad = rb.Scene()
    P, T = scenes.grid(1.0, 1)
    quad.add_mesh(P, T, reflectance=0.5)
    quad.add_mesh(P + np.array([0.0, 0.0, 2.0]), T[:, ::-1], reflectance=0.5)   # a ceiling
    quad.add_point_light((0, 0, 1), 1.0)
    for tile, on in ((512, False), (1024, True)):
        s = rb.bake(quad, rb.Settings(tile_size=tile, shoot_level=6, max_iterations=1)).stats
        eff = s["effects"]["receiver_hierarchy"]
        print(f"4 triangles at tile {tile}: {s['elements']} elements, hierarchy {eff['on']}: {eff['reason']}")
        assert eff["on"] == on and (s["coarse_receivers"] > 0) == on
        assert (s["elements"] >= 1 << 20) == on and f"{s['elements']} elements" in eff["reason"]
    with pytest.raises(ValueError, match="receiver_hierarchy must be None"):
        rb.Settings(receiver_hierarchy=1)
    with pytest.raises(ValueError, match="receiver_level must be in"):
        rb.Settings(receiver_level=0)
    with pytest.raises(ValueError, match="emitter_blocks must be in"):
        rb.Settings(emitter_blocks=-1)
    assert rb.Settings().emitter_blocks == 64 and rb.Settings().receiver_hierarchy is None


@pytest.mark.parametrize("level", [0, 1, 3])
def test_fine_shoot_levels_deliver_the_emitters_power(level):
    """1 m² square at 100 W/m², 1 m over a plane: the closed form at every shoot level.
    Per-texel blocks used to deliver 0.22% too little (bias -0.22% at level 0): their
    outlines miss the texels the coverage raster leaves out, whose area the elements share;
    the outline's form factor is now scaled by element area / outline area. The emitter's
    tiles are 16 texels (level 0: 210 per-texel blocks, not 32-texel tiles' 930 at 4x the
    time; bias 1.1e-4 against 2.3e-5, RMS 1.6e-3 against 1.5e-3), the plane's 32."""
    case = scenes.emissive_square()
    scene = rb.Scene()
    plane = scene.add_mesh(case["P"], case["T"], reflectance=case["rho"])
    scene.add_mesh(case["Pe"], case["Te"], reflectance=0.0, emission=case["exitance"], tile_size=16)
    tri, bary, truth = case["tri"], case["bary"], case["truth"]
    r = rb.bake(scene, rb.Settings(tile_size=32, shoot_level=level, emitter_blocks=0, max_iterations=2))
    e = (r.sample(plane, tri, bary) @ LUM) / truth - 1.0
    lit = truth > 0.05 * truth.max()
    assert abs(e[lit].mean()) < 5e-4 and np.sqrt(np.mean(e[lit] ** 2)) < 2e-3, (e[lit].mean(), np.sqrt(np.mean(e[lit] ** 2)))


def _box_scene():
    scene = rb.Scene()
    P, T = scenes.box((-1.0, -1.0, -1.0), (1.0, 1.0, 1.0), 1)
    scene.add_mesh(P, T, reflectance=0.7)
    scene.add_point_light((0.3, -0.2, 0.4), 10.0)
    return scene


def _box_settings(hierarchy, n, **kw):
    return rb.Settings(**{**dict(tile_size=64, shoot_level=3, receiver_hierarchy=hierarchy, shooter_clusters=False,
                                 batched_selection=False, merge_tolerance=0.0, shot_cache_mb=0, max_iterations=n,
                                 target_convergence=0.9999), **kw})


def _box_bake(hierarchy, n, **kw):
    """A closed box of 12 triangles (rho 0.7) lit by a point light, 64-texel tiles shot from
    8x8 blocks (~40 per reflected shot), no shot cache (whose rows take the deferred path),
    n iterations."""
    return rb.bake(_box_scene(), _box_settings(hierarchy, n, **kw))


def test_a_triangles_blocks_hand_on_their_light_once():
    """The coarse receivers sum the light of all of a shooting triangle's blocks and hand the
    sum to their texels once, where the texels are next read (Engine::flush_coarse; before, a
    pass over every texel per block). A closed box of 12 triangles, 64-texel tiles shot from 8x8 blocks
    (~40 per shot), no shot cache (whose rows take the deferred path): each reflected shot
    carries ~1/12 of the light. After 1, 2 and 4 reflected shots the arrived light and the
    energy balance are the per-texel gather's within 0.2% (measured 1.2e-4 and 1.5e-4; the
    last sum not handed on: 10%, a sum handed on twice: 9%), the texels within 2% RMS of the
    mean (0.5-0.9%), and the same shots baked again give the same pages bit for bit."""
    for n in (2, 3, 5):
        on, off = _box_bake(True, n), _box_bake(False, n)
        so, sf = on.stats, off.stats
        assert so["iterations"] == sf["iterations"] == n
        assert so["coarse_updates"] > 0 and sf["coarse_updates"] == 0
        assert abs(so["arrived_power"] / sf["arrived_power"] - 1.0) < 0.002, (n, so["arrived_power"], sf["arrived_power"])
        bal = [(s["absorbed_power"] + s["unshot_power"]) / s["emitted_power"] for s in (so, sf)]
        assert abs(bal[0] - bal[1]) < 0.002, (n, bal)
        a, b = on.pages[0][..., :3], off.pages[0][..., :3]
        used = b.sum(axis=-1) > 0
        d = (a[used] - b[used]) / b[used].mean()
        assert np.sqrt(np.mean(d * d)) < 0.02, (n, np.sqrt(np.mean(d * d)))
    again = _box_bake(True, 5)
    for p, q in zip(on.pages, again.pages):
        assert np.array_equal(p, q)


def test_a_normalised_shot_through_the_hierarchy_keeps_its_power():
    """A normalised shot through the hierarchy (shot_sum_coarse.comp: the coarse receivers'
    factors and, for those too near the shooter, their texels') is scaled to its map's
    coverage like the per-texel one. In the closed box with disc form factors, whose sums
    fall short near the shooter, after the point light and 2 or 5 reflected shots: the
    arrived light is the per-texel normalised gather's within 0.2%, and the energy balance
    within 5e-4 of 1 (measured 9e-5 and -2e-5), where the same shots unnormalised lose
    1.0e-3 and 2.1e-3, which the test checks too. With the coarse receivers left out of the
    sum (scale 1) the balance reads 1.0e-3 off; with half of a list summed (an earlier form
    of the pass) the arrived light read 9.6% high."""
    for n in (3, 6):
        on, off = (_box_bake(h, n, normalize_shots=True, form_factor="disc").stats for h in (True, False))
        raw = _box_bake(True, n, normalize_shots=False, form_factor="disc").stats
        assert on["iterations"] == off["iterations"] == n
        assert on["coarse_updates"] > 0 and off["coarse_updates"] == 0
        assert abs(on["arrived_power"] / off["arrived_power"] - 1.0) < 0.002, (n, on["arrived_power"], off["arrived_power"])
        bal = [(s["absorbed_power"] + s["unshot_power"]) / s["emitted_power"] - 1.0 for s in (on, raw)]
        assert abs(bal[0]) < 5e-4 and bal[1] < -8e-4, (n, bal)


@pytest.mark.parametrize("n", [4, 6])
def test_light_held_at_the_coarse_receivers_reaches_the_result(n):
    """Reflected light stays in coarse_acc until something reads the fine elements
    (Engine::flush_coarse): a shooter's build (its own blocks only), a snapshot, the end of
    the bake (selection counts it where it is: the test after this one). With batched selection the last shots of a bake come from a queue,
    after the last selection, so their light is still held when the solve ends. The closed
    box, normalised disc shots, batches on, stopped inside a batch: the bake's energy balance
    within 5e-4 of 1 (as the normalised test above), and its pages bit for bit those of the
    same shots stepped and snapshotted. Releasing the solve's buffers before handing that
    light on lost the batch's reflected light: 0.1% of the 10 k-triangle box room's at 300
    iterations, here the balance 26% off. A wall queued in the batch shoots what the walls
    before it gave it too (its own coarse receivers are handed on first): the unshot power
    left is the per-texel gather's within 1e-4 of the emitted (measured 2e-6; without that
    hand-on 1.0% and 1.9% more stayed unshot)."""
    kw = dict(normalize_shots=True, form_factor="disc", batched_selection=True)
    baked = rb.bake(_box_scene(), _box_settings(True, n, **kw))
    s = baked.stats
    assert s["iterations"] == n and s["coarse_updates"] > 0
    assert s["selections"] < n - 1, s["selections"]  # the light, then one reduction for the walls' batch
    bal = (s["absorbed_power"] + s["unshot_power"]) / s["emitted_power"] - 1.0
    assert abs(bal) < 5e-4, bal
    fine = rb.bake(_box_scene(), _box_settings(False, n, **kw)).stats
    assert fine["iterations"] == n and fine["coarse_updates"] == 0
    left = [x["unshot_power"] / x["emitted_power"] for x in (s, fine)]
    assert abs(left[0] - left[1]) < 1e-4, left
    solver = rb.Solver(_box_scene(), _box_settings(True, 10 * n, **kw))
    solver.step(n)
    stepped = solver.snapshot()
    assert stepped.stats["iterations"] == n
    for p, q in zip(baked.pages, stepped.pages):
        assert np.array_equal(np.asarray(p), np.asarray(q))


@pytest.mark.parametrize("n", [20, 40])
def test_a_cluster_shoots_the_light_its_members_hold_at_coarse_receivers(n):
    """The same for cluster shots (Engine::shoot_cluster hands its members' coarse receivers
    on before it sums their power): the clusters tests' demo room, batched selection (the
    default), n shots, almost all of them cluster shots. The unshot power left is the
    per-texel gather's within 5e-4 of the emitted (measured 1.2e-5 and 2.9e-5; without that
    hand-on 5.0e-3 and 8.8e-3 more stayed unshot)."""
    on, off = (bake(True, receiver_hierarchy=h, max_iterations=n, target_convergence=0.9999).stats for h in (True, False))
    assert on["iterations"] == off["iterations"] == n
    assert on["selections"] < n // 2 and on["cluster_shots"] > n // 2 and on["coarse_updates"] > 0
    # The cluster passes walk runs of consecutive elements: fewer than the member triangles.
    assert on["clusters"] <= on["cluster_runs"] < on["triangles"], (on["clusters"], on["cluster_runs"])
    left = [s["unshot_power"] / s["emitted_power"] for s in (on, off)]
    assert abs(left[0] - left[1]) < 5e-4, left


@pytest.mark.parametrize("scene,n", [("box", 3), ("box", 8), ("room", 10), ("room", 20)])
def test_selection_counts_the_light_held_at_the_coarse_receivers(scene, n):
    """The selection ranks triangles and sums the unshot power with the light the coarse
    receivers still hold for their elements (select_triangles.comp held_power: a receiver's
    area times its reflectance times what it holds), without handing it on. A selection
    after every shot, normalised coarse shots: the closed box (64-texel tiles: a workgroup
    per triangle) and the clusters tests' demo room (tile 8, cluster shots: an invocation
    per triangle). The unshot share the selection reports (1 - shot_fraction) is the one
    summed from the elements once that light is handed on, within 1e-6 (measured 3e-8 at
    most; leaving the held light out: 0.15-0.28 in the box, 0.07-0.12 in the room; counting
    it without the reflectance: 0.06-0.11 in the box)."""
    if scene == "box":
        s = rb.bake(_box_scene(), _box_settings(True, n, normalize_shots=True, form_factor="disc")).stats
    else:
        s = bake(True, receiver_hierarchy=True, max_iterations=n, target_convergence=0.9999,
                 batched_selection=False).stats
        assert s["cluster_shots"] > n // 2
    assert s["iterations"] == n and s["selections"] == n + 1 and s["coarse_updates"] > 0
    left = s["unshot_power"] / s["emitted_power"]
    assert abs((1.0 - s["shot_fraction"]) - left) < 1e-6, (1.0 - s["shot_fraction"], left)
