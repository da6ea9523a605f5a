"""Lightmap UVs made with Blender's own tools (issue 13): Lightmap UVs = Smart UV Project lays
out the "RadBake" UV map with Smart UV Project, Average Islands Scale and Pack Islands, the
objects that share a material packed together on one page at one texel density whatever
their object scale, islands at least 6 texels apart with their 2-texel gutters filled, no
seam where an island ends, the light of the charts bake, and nothing of the user's changed
or left behind.  Every check reads the EXRs and UV layers back."""
import os
import re
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
import lightmap_probe as probe  # noqa: E402
import uv_checks  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
from radbake import core_loader  # noqa: E402

rb = core_loader.load()
PAGE = ("floor", "ball", "beam")
DENSITY = 32.0


def _scene():
    """A subdivided 4 m floor, a smooth ball and a beam (a cube scaled 3 x 0.5 x 0.5 by its
    object: Blender's own island scale reads mesh units) of one material; a wall of its own;
    a second beam sharing the first one's mesh (its UVs) at another place. The beam's mesh has
    shape keys."""
    harness.empty_dark_scene()
    harness.subdivided_floor()
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.4, segments=24, ring_count=12, location=(0.6, -0.6, 0.6))
    bpy.context.object.name = "ball"
    bpy.ops.object.shade_smooth()
    bpy.ops.mesh.primitive_cube_add(size=0.4, location=(-0.8, 0.7, 0.1))
    beam = bpy.context.object
    beam.name = "beam"
    beam.scale = (3.0, 0.5, 0.5)
    beam.shape_key_add(name="Basis")    # with shape keys, edit mode reads the key's positions
    beam.shape_key_add(name="Bend")
    twin = beam.copy()                  # a linked duplicate: the same mesh
    twin.name = "twin"
    twin.location = (-0.8, -1.2, 0.1)
    bpy.context.scene.collection.objects.link(twin)
    bpy.ops.mesh.primitive_plane_add(size=2.0, location=(0.0, 2.0, 1.0), rotation=(1.5708, 0.0, 0.0))
    bpy.context.object.name = "wall"
    one = bpy.data.materials.new("Shared")
    one.use_nodes = True
    for name in PAGE:
        bpy.data.objects[name].data.materials.append(one)
    wall_mat = bpy.data.materials.new("own wall")
    wall_mat.use_nodes = True
    bpy.data.objects["wall"].data.materials.append(wall_mat)
    s = harness.hard_lamp_and_save(300.0, (0.0, 0.0, 2.0), "smart_uv.blend")
    s.texel_density = DENSITY
    return s


def _world_texel(ob, size):
    """The object's mean texel edge in metres from its UV layer and its world-space polygons."""
    me = ob.data
    m = np.array(ob.matrix_world)
    co = np.array([tuple(v.co) for v in me.vertices]) @ m[:3, :3].T
    uv = uv_checks.uvs(ob, "RadBake") * np.array(size, dtype=np.float64)
    world = uv_area = 0.0
    for p in me.polygons:
        idx = list(p.vertices)
        c = co[idx]
        world += 0.5 * np.linalg.norm(sum(np.cross(c[k], c[(k + 1) % len(c)]) for k in range(len(c))))
        q = uv[list(p.loop_indices)]
        uv_area += 0.5 * abs(np.dot(q[:, 0], np.roll(q[:, 1], -1)) - np.dot(q[:, 1], np.roll(q[:, 0], -1)))
    return float(np.sqrt(world / uv_area))


def _state():
    """What the bake must leave alone: datablock names, modes, selection, the active object,
    the user's UV maps and their data."""
    v = bpy.context.view_layer
    return {"scenes": sorted(bpy.data.scenes.keys()), "objects": sorted(bpy.data.objects.keys()),
            "shape_keys": sorted(bpy.data.shape_keys.keys()),
            "meshes": sorted(bpy.data.meshes.keys()), "active": v.objects.active.name if v.objects.active else None,
            "selected": sorted(o.name for o in v.objects if o.select_get()),
            "modes": sorted((o.name, o.mode) for o in bpy.data.objects),
            "uv": {m.name: [(l.name, uv_checks.uvs(o, l.name).tobytes()) for l in m.uv_layers if l.name != "RadBake"]
                   for o in bpy.data.objects if o.type == 'MESH' for m in [o.data]}}


def test_smart_uv_pages_one_density_no_seams_filled_gutters():
    s = _scene()
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "charts bake")
    obs = [bpy.data.objects[n] for n in PAGE]
    chart_uv = {ob.name: uv_checks.uvs(ob, "RadBake") for ob in obs}
    charts = {ob.name: rb.read_exr(bpy.path.abspath(probe.lightmap_image(ob).filepath))[0] for ob in obs}
    before = _state()

    s.lightmap_layout = 'SMART_UV'
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "Smart UV Project bake")
    report = s.last_report
    after = _state()
    expect(after == before, "the user's datablocks, modes, selection and UV maps are as they were "
                            f"(no temporary scene or mesh left): {[k for k in before if before[k] != after[k]]}")
    page = probe.lightmap_image(obs[0])
    expect(all(probe.lightmap_image(ob) == page for ob in obs), "floor, ball and beam share one page")
    wall_img = probe.lightmap_image(bpy.data.objects["wall"])
    twin_img = probe.lightmap_image(bpy.data.objects["twin"])
    expect(len({page.name, wall_img.name, twin_img.name}) == 3, "the wall and the twin have their own images")
    px, header = rb.read_exr(bpy.path.abspath(page.filepath))
    expect(header.get("radbake:uv_layout", "").startswith("Smart UV Project"), f"the header says the layout: {header}")
    size = (px.shape[1], px.shape[0])

    # One density: every object's texel at most 1/DENSITY (the power-of-two image rounds up)
    # and within 25% of the others (Smart UV's projection flattens the ball's islands).
    texels = {ob.name: _world_texel(ob, size) for ob in obs}
    spread = max(texels.values()) / min(texels.values())
    gap, islands = uv_checks.island_gap(obs, "RadBake", size)
    print(f"SMARTUV page {size[0]}x{size[1]}, {islands} islands, min gap {gap:.2f} texels; texel "
          + ", ".join(f"{n} {t * 100:.2f} cm" for n, t in texels.items()) + f" (x{spread:.2f}); {report}")
    expect(all(t <= 1.0 / DENSITY * 1.001 for t in texels.values()), f"at least {DENSITY}/m everywhere: {texels}")
    expect(spread < 1.25, f"one texel density whatever the object scale: {texels}")
    expect(gap >= 6 - 0.01, f"islands at least 6 texels apart ({gap:.2f})")
    expect(islands > len(obs), "islands of many polygons, several per object")
    expect("lightmap texels" in report, f"the report gives the texel range: {report}")

    for ob in obs:
        seam, inner = uv_checks.seam_steps(ob, px, "RadBake", smooth_within_deg=30.0)
        empty, needed, texel_step = uv_checks.gutter_filled(ob, px, "RadBake")
        poly_uv = np.array([uv_checks.uvs(ob, "RadBake")[list(p.loop_indices)].mean(axis=0) for p in ob.data.polygons])
        poly_chart = np.array([chart_uv[ob.name][list(p.loop_indices)].mean(axis=0) for p in ob.data.polygons])
        own = uv_checks.bilinear(px, poly_uv)[:, 0]
        ref = uv_checks.bilinear(charts[ob.name], poly_chart)[:, 0]
        lit = ref > 0.05 * ref.max()
        diff = np.abs(own[lit] - ref[lit]) / ref[lit]
        seam_p95 = float(np.percentile(seam, 95)) if len(seam) else 0.0
        print(f"SMARTUV {ob.name}: against charts median {np.median(diff):.2%} max {diff.max():.2%} over "
              f"{lit.sum()} polygons; seam steps p95 {seam_p95:.2%} over {len(seam)} edges (one texel's "
              f"change p95 {texel_step:.2%}); gutter texels empty {empty}/{needed}")
        expect(np.median(diff) < 0.01 and diff.max() < 0.05, f"{ob.name}: the light of the charts bake")
        expect(len(seam) > 0 or ob.name != "ball", f"{ob.name}: the ball has smooth seams to test")
        expect(seam_p95 < texel_step, f"{ob.name}: no seam where UV islands end")
        expect(empty == 0, f"{ob.name}: 2-texel gutters filled ({empty} empty)")

    # The twin shares the beam's mesh, so its UVs: its own image at the page's size, its own light.
    twin, beam = bpy.data.objects["twin"], bpy.data.objects["beam"]
    tpx, _ = rb.read_exr(bpy.path.abspath(twin_img.filepath))
    expect(tpx.shape == px.shape, f"the twin's image has the page's size ({tpx.shape} vs {px.shape})")
    empty, _, _ = uv_checks.gutter_filled(twin, tpx, "RadBake")
    expect(empty == 0, f"the twin's texels filled on its own image ({empty} empty)")
    centres = np.array([uv_checks.uvs(twin, "RadBake")[list(p.loop_indices)].mean(axis=0) for p in twin.data.polygons])
    expect(not np.allclose(uv_checks.bilinear(tpx, centres), uv_checks.bilinear(px, centres), rtol=0.02),
           "the twin reads its own light, not the beam's")

    # Deterministic: a rebake lays out the same UVs.
    first = {ob.name: uv_checks.uvs(ob, "RadBake") for ob in obs}
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "rebake")
    moved = max(float(np.abs(first[ob.name] - uv_checks.uvs(ob, "RadBake")).max()) for ob in obs)
    expect(moved == 0.0, f"a rebake lays out the same UVs (moved by up to {moved:.3g})")
    del beam


def test_a_page_above_the_largest_image_is_capped_and_said():
    from radbake.importer import smart_uv
    s = _scene()
    s.lightmap_layout = 'SMART_UV'
    cap, smart_uv.MAX_EDGE = smart_uv.MAX_EDGE, 64     # stands in for 8192 at a huge density
    try:
        expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake")
    finally:
        smart_uv.MAX_EDGE = cap
    page = probe.lightmap_image(bpy.data.objects["floor"])
    report = s.last_report
    print(f"SMARTUV capped: {tuple(page.size)}; " + next((l for l in report.splitlines() if "would take" in l), ""))
    expect(tuple(page.size) == (64, 64), f"the page is made at the cap: {tuple(page.size)}")
    m = re.search(r"floor: its lightmap page would take (\d+) texels across at the texel density; "
                  r"made 64 \(texels ([\d.]+)x coarser\)", report)
    expect(m is not None and int(m.group(1)) > 64 and abs(float(m.group(2)) - int(m.group(1)) / 64) < 0.06,
           f"said, with what it costs: {report}")


if __name__ == "__main__":
    harness.run(globals())
