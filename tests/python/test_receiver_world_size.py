"""Receiver blocks that keep their world size (issue 10, atlas/receiver_levels.h). The
scaling bench's room at 4 k triangles: the room split into 0.6 m quads (walls 0.6 x 0.3 m),
its 16 boxes into 0.15 m-wide quads, all at tile 8, so the boxes' texels are 2.4-4x finer
than the room's area-weighted median (a wall's) and their coarse receivers would be as much
smaller in the world. Holding the blocks' world size, the boxes gather reflected light one
level coarser (the most it may). Checked by physics against the per-texel gather (no hierarchy): the boxes'
and the room's radiosity, and energy balance."""
import numpy as np
import pytest

import radbake_core as rb
import scenes

LUM = np.array([0.3, 0.59, 0.11])
ROOM_SPLIT, BOX_SPLIT = 10, 4


@pytest.fixture(scope="module")
def bakes():
    scene = scenes.add_meshes(rb, scenes.box_grid_room(ROOM_SPLIT, BOX_SPLIT))
    cfg = dict(tile_size=8, shoot_level=3, target_convergence=0.9, max_iterations=100000)
    out = {}
    for name, kw in (("world", {}), ("fixed", dict(receiver_world_size=False)),
                     ("texel", dict(receiver_hierarchy=False))):
        out[name] = rb.bake(scene, rb.Settings(**cfg, **kw))
    return out


def box_points(count=300, seed=7):
    """(mesh, tri, bary) of points on the boxes' top and side faces (face 0 stands on the floor)."""
    rng = np.random.default_rng(seed)
    box = rng.integers(0, 16, count)
    st = np.column_stack([rng.integers(1, 6, count), rng.uniform(0.02, 0.98, count), rng.uniform(0.02, 0.98, count)])
    tri, bary = scenes.box_face_points((0, 0, 0), (1, 1, 1), BOX_SPLIT, st, inward=False)
    return box + 2, tri, bary  # meshes: room, lamp, box0 ...


def box_luminance(result, pts):
    mesh, tri, bary = pts
    out = np.empty(len(mesh))
    for m in np.unique(mesh):
        sel = mesh == m
        out[sel] = result.sample(int(m), tri[sel], bary[sel]) @ LUM
    return out


def rms(a, b):
    lit = b > 0.05 * b.max()
    return float(np.sqrt(np.mean((a[lit] / b[lit] - 1.0) ** 2)))


def test_small_triangles_gather_once_per_tile(bakes):
    """The boxes' 3 072 triangles gather at level 2 (4 blocks per 8-texel tile), the room's
    keep level 1: the coarse receivers fall to under 0.6 of the fixed level's
    (measured 0.55)."""
    w, f = bakes["world"].stats, bakes["fixed"].stats
    levels = w["receiver_levels"]
    assert sum(levels) == w["triangles"] and f["receiver_levels"][1] == f["triangles"]
    assert sum(levels[2:]) >= 0.9 * 192 * BOX_SPLIT ** 2, levels
    assert levels[3] == levels[4] == 0, levels  # at most one level above receiver_level
    assert levels[1] >= 12 * ROOM_SPLIT ** 2 * 0.9, levels  # the room's, less those refined
    assert w["coarse_receivers"] < 0.6 * f["coarse_receivers"], (w["coarse_receivers"], f["coarse_receivers"])
    assert bakes["texel"].stats["coarse_receivers"] == 0


def test_boxes_and_room_agree_with_the_per_texel_gather(bakes):
    """At the same convergence, the boxes' radiosity within 2% RMS of the per-texel gather
    and no further from it than the fixed-level blocks' + 0.5%; the room's points likewise;
    the same energy balance within 0.5%."""
    pts = box_points()
    texel = box_luminance(bakes["texel"], pts)
    world, fixed = rms(box_luminance(bakes["world"], pts), texel), rms(box_luminance(bakes["fixed"], pts), texel)
    print("boxes: world-size blocks %.4f, fixed level %.4f RMS from the per-texel gather" % (world, fixed))
    assert world < 0.02 and world < fixed + 0.005, (world, fixed)
    rng = np.random.default_rng(3)
    st = np.column_stack([rng.integers(0, 6, 300), rng.uniform(0.05, 0.95, 300), rng.uniform(0.05, 0.95, 300)])
    tri, bary = scenes.box_face_points((-3, -3, 0), (3, 3, 3), ROOM_SPLIT, st)
    room = {k: r.sample(0, tri, bary) @ LUM for k, r in bakes.items()}
    rw, rf = rms(room["world"], room["texel"]), rms(room["fixed"], room["texel"])
    print("room: %.4f, %.4f" % (rw, rf))
    assert rw < 0.02 and rw < rf + 0.005, (rw, rf)
    bal = [(r.stats["absorbed_power"] + r.stats["unshot_power"]) / r.stats["emitted_power"] for r in bakes.values()]
    print("balance", bal, "iterations", [r.stats["iterations"] for r in bakes.values()],
          "solve s", [round(r.stats["seconds"]["solve"], 2) for r in bakes.values()])
    assert max(bal) - min(bal) < 0.005, bal


def test_the_switch_and_the_estimate():
    """receiver_world_size is a Settings field (default on); rb.estimate_memory counts the
    blocks it makes, within 10% of the engine's."""
    assert rb.Settings().receiver_world_size is True
    assert rb.Settings(receiver_world_size=False).receiver_world_size is False
    scene = scenes.add_meshes(rb, scenes.box_grid_room(ROOM_SPLIT, BOX_SPLIT))
    for ws in (True, False):
        s = rb.Settings(tile_size=8, shoot_level=3, subdivision_levels=0, receiver_world_size=ws, max_iterations=1)
        est = rb.estimate_memory(scene, s)["coarse_receivers"]
        got = rb.bake(scene, s).stats["coarse_receivers"]
        assert abs(est / got - 1.0) < 0.1, (ws, est, got)


def test_a_box_foot_on_a_large_floor_cluster_stays_near(bakes):
    """Side faces within 10% of their height of the floor, where the floor clusters' light
    changes fastest: a coarse receiver there is near the shooter's surface though ~0.5 m from
    its origin, and its texels gather one by one (receiver_cull.comp too_near). Measured at
    90% shot (the fixture's; 34 s instead of 48 at 95%): 3.0% RMS from the per-texel gather
    there (fixed level 2.8%), the boxes 1.3% (1.1%), the room 0.9% (0.9%). At 95%: 2.9% (2.6%)
    with Debian 12's Mesa, 3.6% (3.2%) and 3.8% (3.5%) with trixie's and sid's; near the
    origin alone, 5.8% (4.9%). At 13.5 k triangles: 1.7% (1.3%), near the origin alone 3.9%."""
    rng = np.random.default_rng(13)
    count = 300
    face = rng.integers(2, 6, count)
    along, up = rng.uniform(0.02, 0.98, count), rng.uniform(0.005, 0.1, count)
    # box(): faces 2 and 5 run their first coordinate up the box, faces 3 and 4 their second
    first_up = np.isin(face, [2, 5])
    st = np.column_stack([face, np.where(first_up, up, along), np.where(first_up, along, up)])
    tri, bary = scenes.box_face_points((0, 0, 0), (1, 1, 1), BOX_SPLIT, st, inward=False)
    pts = (rng.integers(0, 16, count) + 2, tri, bary)
    texel = box_luminance(bakes["texel"], pts)
    world, fixed = rms(box_luminance(bakes["world"], pts), texel), rms(box_luminance(bakes["fixed"], pts), texel)
    print("box feet: world-size blocks %.4f, fixed level %.4f" % (world, fixed))
    assert world < 0.045 and fixed < 0.045 and world < fixed + 0.01, (world, fixed)


def test_normal_mapped_meshes_keep_the_fixed_level():
    """A normal map's texels are what it is there for: the same boxes, normal-mapped (a flat
    map), keep receiver_level; without the map they gather one level coarser."""
    levels = {}
    for mapped in (False, True):
        scene = rb.Scene()
        for m in scenes.box_grid_room(ROOM_SPLIT, BOX_SPLIT):
            kw = dict(reflectance=m["rho"], emission=m["emission"], name=m["name"])
            if mapped and m["name"].startswith("box"):
                n = len(m["T"])
                kw.update(texcoords=np.zeros((n, 3, 2)), tangents=np.tile([1.0, 0.0, 0.0, 1.0], (n, 3, 1)),
                          normal_map=np.tile([0.5, 0.5, 1.0], (4, 4, 1)))
            scene.add_mesh(m["P"], m["T"], **kw)
        s = rb.bake(scene, rb.Settings(tile_size=8, shoot_level=3, subdivision_levels=0, max_iterations=1)).stats
        assert s["effects"]["receiver_hierarchy"]["on"]
        levels[mapped] = s["receiver_levels"]
    boxes = 192 * BOX_SPLIT ** 2
    assert levels[False][2] >= boxes and levels[True][2] == 0 and levels[True][1] == sum(levels[True]), levels
