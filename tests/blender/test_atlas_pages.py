"""Atlas pages of a chosen size (issue 13): with Atlas Size set, objects of mixed sizes and
materials are packed into square pages of that edge, objects sharing a material on one page,
at the same texel density (so each object reads the same light as on its own image), with
at least 2 texels between charts; a group larger than a page is made coarser and the report
says so.  Every check reads the EXRs and UV layers back."""
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
import lightmap_probe as probe  # noqa: E402
from harness import expect  # noqa: E402
from test_shared_pages import _chart_boxes, _min_gap, _texel_values  # noqa: E402

harness.addon()
from radbake import core_loader  # noqa: E402

rb = core_loader.load()
DENSITY = 16.0


def _scene():
    """floor_box_ball, a wall, six small boxes of assorted sizes each with its own material, two
    of which ("pair a", "pair b") share one; a linked duplicate of the box; a lamp above."""
    harness.floor_box_ball(ball_segments=12)
    bpy.ops.mesh.primitive_plane_add(size=2.0, location=(0.0, 2.0, 1.0), rotation=(1.5708, 0.0, 0.0))
    bpy.context.object.name = "wall"
    names = ["floor", "box", "ball", "wall"]
    for k, size in enumerate((0.1, 0.2, 0.3, 0.15, 0.25, 0.4)):
        bpy.ops.mesh.primitive_cube_add(size=size, location=(-1.6 + 0.6 * k, -1.4, size / 2))
        bpy.context.object.name = f"cube {k}"
        names.append(bpy.context.object.name)
    bpy.data.objects["cube 1"].name, bpy.data.objects["cube 4"].name = "pair a", "pair b"
    names[names.index("cube 1")], names[names.index("cube 4")] = "pair a", "pair b"
    pair = bpy.data.materials.new("pair")
    for n in names:
        mat = pair if n.startswith("pair") else bpy.data.materials.new(f"own {n}")
        mat.use_nodes = True
        bpy.data.objects[n].data.materials.append(mat)
    twin = bpy.data.objects["box"].copy()
    twin.name = "twin"
    twin.location = (1.2, 1.2, 0.3)
    bpy.context.scene.collection.objects.link(twin)
    s = harness.hard_lamp_and_save(300.0, (0.0, 0.0, 2.0), "atlas.blend")
    s.texel_density = DENSITY
    return s, names


def _bake():
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake finished")
    return bpy.context.scene.radbake.last_report


def _our_images():
    return [i for i in bpy.data.images if i.get("radbake_object") is not None]


def _check_atlas(names, before, edge, report):
    obs = [bpy.data.objects[n] for n in names]
    pages = {probe.lightmap_image(ob).name: probe.lightmap_image(ob) for ob in obs}
    expect(all(tuple(p.size) == (edge, edge) for p in pages.values()),
           f"every page {edge}x{edge}: {[tuple(p.size) for p in pages.values()]}")
    expect(len(pages) < len(names) / 2, f"{len(names)} objects on {len(pages)} pages")
    expect(probe.lightmap_image(bpy.data.objects["pair a"]) == probe.lightmap_image(bpy.data.objects["pair b"]),
           "the two objects sharing a material share a page")
    for p in pages.values():            # the file on disk is the atlas page too
        px, _ = rb.read_exr(bpy.path.abspath(p.filepath))
        expect(px.shape[:2] == (edge, edge), f"{p.name}: its EXR is {px.shape[:2]}")
    twin = probe.lightmap_image(bpy.data.objects["twin"])
    expect(twin not in pages.values() and tuple(twin.size) == tuple(probe.lightmap_image(bpy.data.objects["box"]).size),
           "the linked duplicate keeps an image of its own, of its page's size")
    worst, gaps = 0.0, []
    for p in pages.values():
        on = [ob for ob in obs if probe.lightmap_image(ob) == p]
        gaps.append(_min_gap(np.concatenate([_chart_boxes(ob, p.size) for ob in on])))
    for n, ob in zip(names, obs):
        value, covered = _texel_values(ob)
        expect(np.all(covered == 1.0), f"{n}: every triangle's texel covered")
        ref = before[n]
        rel = np.max(np.abs(value - ref) / np.maximum(np.abs(ref), 1e-3), axis=1)
        worst = max(worst, float(rel.max()))
    line = next(l for l in report.splitlines() if l.startswith("lightmap images:"))
    print(f"PAGES atlas {edge}: {len(names)} objects on {len(pages)} pages, min gutter {min(gaps):.2f} "
          f"texels, worst per-triangle difference from their own images {worst:.2e}; {line}")
    expect(f"atlas {edge}x{edge}" in line, f"the report names the atlas: {line}")
    expect(min(gaps) >= 2.0 - 1e-3, f"gutters of at least 2 texels between charts ({min(gaps):.3f})")
    expect(worst < 1e-4, f"each object reads the same light on the atlas ({worst:.2e})")


def test_atlas_pages_hold_many_objects_at_the_same_density():
    s, names = _scene()
    _bake()
    before = {n: _texel_values(bpy.data.objects[n])[0] for n in names}
    own = {probe.lightmap_image(bpy.data.objects[n]).name for n in names}
    expect(len(own) == len(names) - 1, f"per material group: {len(own)} images for {len(names)} objects")
    old_files = {bpy.path.abspath(i.filepath) for i in _our_images()}
    s.atlas_size = '512'
    report = _bake()
    _check_atlas(names, before, 512, report)
    now = {bpy.path.abspath(i.filepath) for i in _our_images()}
    folder = os.path.dirname(next(iter(now)))
    on_disk = {os.path.join(folder, f) for f in os.listdir(folder) if f.endswith(".exr")}
    expect(on_disk == now, f"the earlier images' files went with them: {sorted(on_disk - now)}")
    expect(old_files - now, "the rebake replaced the per-group files")


def test_a_group_larger_than_the_page_is_made_coarser_and_reported():
    s, names = _scene()
    ground = bpy.data.materials.new("ground")     # floor and wall now one group: one page
    for n in ("floor", "wall"):
        bpy.data.objects[n].data.materials[0] = ground
    s.atlas_size = '512'
    s.texel_density = 100.0    # the 4 m floor's chart is 512 (a page), the wall's 256 beside it
    report = _bake()
    floor, wall = bpy.data.objects["floor"], bpy.data.objects["wall"]
    page = probe.lightmap_image(floor)
    expect(page == probe.lightmap_image(wall) and tuple(page.size) == (512, 512),
           f"floor and wall on one 512 page: {tuple(page.size)}")
    warned = [l for l in report.splitlines() if "more than one 512 atlas page holds" in l]
    print(f"PAGES coarser: {warned}")
    # Halved to 50/m: the floor needs 202 texels, a 256 chart (254 inside its margin), so its
    # texel is 4/254 m, 1.6x the 1/100 m asked; the wall 2/126 m.
    expect(len(warned) == 1 and warned[0].startswith("warning: floor, wall") and "1.6x what it asks" in warned[0],
           f"the pair's coarser charts reported: {report}")
    for ob, texels in ((floor, 254.0), (wall, 126.0)):
        boxes = _chart_boxes(ob, page.size)
        got = float((boxes[:, 2] - boxes[:, 0]).max())
        expect(abs(got - texels) < 1e-3, f"{ob.name}: its chart {got:.2f} texels across, not {texels}")
    expect(all(tuple(probe.lightmap_image(bpy.data.objects[n]).size) == (512, 512) for n in names),
           "every object on a 512 page")
    # Smart UV Project at the same density: the estimate puts the floor's group alone; a page
    # whose islands need more than 512 gives groups back to a later page.
    s.lightmap_layout = 'SMART_UV'
    report = _bake()
    pages = {probe.lightmap_image(bpy.data.objects[n]).name: probe.lightmap_image(bpy.data.objects[n])
             for n in names}
    warned = [l for l in report.splitlines() if "would take" in l]
    print(f"SMARTUV coarser: {len(names)} objects on {len(pages)} 512 pages; {warned}")
    expect(all(tuple(p.size) == (512, 512) for p in pages.values()), "Smart UV pages are 512")
    expect(len(pages) >= 2, "more than one page")
    for n in names:
        expect(np.all(_texel_values(bpy.data.objects[n])[1] == 1.0), f"{n}: every triangle's texel covered")
    expect(warned and all(l.startswith("warning: floor") for l in warned), f"only the floor's page is coarser: {report}")


def _texels_per_metre(ob, size):
    """sqrt(UV area in texels / world area) of ob on its image: its texel density."""
    uv = probe.loop_uvs(ob).astype(np.float64) * np.array(size, dtype=np.float64)
    m = np.array(ob.matrix_world)
    uv_area = world = 0.0
    for t in ob.data.loop_triangles:
        a, b, c = (uv[k] for k in t.loops)
        uv_area += 0.5 * abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        p = [m[:3, :3] @ np.array(ob.data.vertices[v].co) for v in t.vertices]
        world += 0.5 * np.linalg.norm(np.cross(p[1] - p[0], p[2] - p[0]))
    return float(np.sqrt(uv_area / world))


def test_smart_uv_islands_on_atlas_pages():
    s, names = _scene()
    s.lightmap_layout = 'SMART_UV'
    _bake()
    before = {n: probe.polygon_values(bpy.data.objects[n]) for n in names}
    s.atlas_size = '1024'
    report = _bake()
    obs = [bpy.data.objects[n] for n in names]
    pages = {probe.lightmap_image(ob).name: probe.lightmap_image(ob) for ob in obs}
    expect(all(tuple(p.size) == (1024, 1024) for p in pages.values()), "Smart UV pages are 1024")
    expect(len(pages) < len(names) / 2, f"{len(names)} objects on {len(pages)} Smart UV pages")
    diffs, density = [], {}
    for n, ob in zip(names, obs):
        value, covered = _texel_values(ob)
        expect(np.all(covered == 1.0), f"{n}: every triangle's texel covered")
        ref = before[n]
        diffs.append(np.abs(probe.polygon_values(ob) - ref).max(axis=1) / np.maximum(ref.max(axis=1), 1e-3))
        density[n] = _texels_per_metre(ob, probe.lightmap_image(ob).size)
    diffs = np.concatenate(diffs)
    line = next(l for l in report.splitlines() if l.startswith("lightmap images:"))
    lo, hi = min(density.values()), max(density.values())
    print(f"SMARTUV atlas: {len(names)} objects on {len(pages)} pages, {lo:.1f}-{hi:.1f} texels/m "
          f"(asked {DENSITY:g}), polygon-centre values against their own pages: median "
          f"{np.median(diffs):.2%}; {line}")
    # Pack Islands' islands at the density, the page's edge rounded up to 16: never coarser.
    expect(lo >= DENSITY * 0.97 and hi <= DENSITY * 1.3, f"texel density kept on the atlas: {density}")
    expect(np.median(diffs) < 0.03, f"each polygon reads about the same light ({np.median(diffs):.2%})")
    expect(not any("would take" in l for l in report.splitlines()), f"nothing coarser: {report}")


if __name__ == "__main__":
    harness.run(globals())
