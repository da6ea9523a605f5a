"""Shared lightmap pages (issue 13): objects that share a material share one image, each
object's charts on it apart from the others' with at least 2-texel gutters, so the one image
node of the material shows every object's own light (a per-object image showed one object's
bake on all of them: a patchwork).  Every check reads the EXRs and UV layers back."""
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
import lightmap_probe as probe  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
from radbake import core_loader, importer  # noqa: E402

rb = core_loader.load()
SHARED = ("floor", "box", "ball")


def _scene(shared=True, density=0.0):
    """A 4 m floor, a box and a ball, all of one material when `shared` (else each its own),
    and a wall of its own material; a lamp above."""
    harness.floor_box_ball(ball_segments=12)
    bpy.ops.mesh.primitive_plane_add(size=2.0, location=(0.0, 2.0, 1.0), rotation=(1.5708, 0.0, 0.0))
    bpy.context.object.name = "wall"
    # A linked duplicate of the box (Alt+D): the same mesh, so the same UVs and material; it
    # gets its own image, which must follow the box's place on its page.
    twin = bpy.data.objects["box"].copy()
    twin.name = "twin"
    twin.location = (1.2, -1.2, 0.3)
    bpy.context.scene.collection.objects.link(twin)
    one = bpy.data.materials.new("Shared")
    one.use_nodes = True
    for name in SHARED + ("wall",):
        mat = one if shared and name != "wall" else bpy.data.materials.new(f"own {name}")
        mat.use_nodes = True
        bpy.data.objects[name].data.materials.append(mat)
    s = harness.hard_lamp_and_save(300.0, (0.0, 0.0, 2.0), "pages.blend")
    s.texel_density = density
    return s


def _bake():
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake finished")
    return bpy.context.scene.radbake.last_report


def _texel_values(ob):
    """Each loop triangle's value at the texel under its UV centroid, and that texel's
    coverage, read from the EXR file of the image holding ob."""
    img = probe.lightmap_image(ob)
    px, _ = rb.read_exr(bpy.path.abspath(img.filepath))
    uv = probe.loop_uvs(ob)
    h, w = px.shape[:2]
    loops = np.array([tuple(t.loops) for t in ob.data.loop_triangles])
    # Chart corners sit on whole texels, so a centroid can fall on a texel edge, where the
    # float UV of one layout rounds one way and of another the other: nudge it off the edge.
    c = uv[loops].mean(axis=1) * np.array([w, h]) + np.array([0.01, 0.013])
    x = np.minimum(c[:, 0].astype(int), w - 1)
    y = np.minimum(c[:, 1].astype(int), h - 1)
    return px[y, x, :3], px[y, x, 3]


def _chart_boxes(ob, size):
    """Texel-space bounding box of every polygon's UVs on its image: (P, 4) x0 y0 x1 y1."""
    uv = probe.loop_uvs(ob) * np.array(size, dtype=np.float64)
    return np.array([[*uv[list(p.loop_indices)].min(axis=0), *uv[list(p.loop_indices)].max(axis=0)]
                     for p in ob.data.polygons])


def _min_gap(boxes):
    """Smallest Chebyshev gap (texels) between any two boxes (negative: they overlap)."""
    x0, y0, x1, y1 = (boxes[:, k] for k in range(4))
    gx = np.maximum(x0[:, None] - x1[None, :], x0[None, :] - x1[:, None])
    gy = np.maximum(y0[:, None] - y1[None, :], y0[None, :] - y1[:, None])
    gap = np.maximum(gx, gy)
    np.fill_diagonal(gap, np.inf)
    return float(gap.min())


def _share_material():
    """The same .blend, now with one material on the three (the solve stays the same)."""
    one = bpy.data.materials.get("Shared") or bpy.data.materials.new("Shared")
    one.use_nodes = True
    for n in SHARED:
        bpy.data.objects[n].data.materials[0] = one


def _check_page(density):
    _scene(shared=False, density=density)
    _bake()
    own = {n: _texel_values(bpy.data.objects[n]) for n in SHARED}
    own_images = {probe.lightmap_image(bpy.data.objects[n]).name for n in SHARED}
    expect(len(own_images) == 3, f"own materials: one image each ({own_images})")

    _share_material()
    report = _bake()
    obs = [bpy.data.objects[n] for n in SHARED]
    page = probe.lightmap_image(obs[0])
    expect(all(probe.lightmap_image(ob) == page for ob in obs), "the three share one page")
    expect(probe.lightmap_image(bpy.data.objects["wall"]) != page, "the wall keeps its own image")
    # Only the twin (whose mesh, hence material, is the box's) is warned of: its own image
    # cannot be the one the material shows.
    shared_lines = [l for l in report.splitlines() if "shared by" in l]
    expect(all("twin" in l for l in shared_lines), f"a shared-material warning only for the twin: {report}")
    tree = bpy.data.materials["Shared"].node_tree
    expect(tree.nodes["RadBake Image"].image == page, "the shared material shows the page")
    boxes = np.concatenate([_chart_boxes(ob, page.size) for ob in obs])
    gap = _min_gap(boxes)
    worst = 0.0
    for n, ob in zip(SHARED, obs):
        value, covered = _texel_values(ob)
        expect(np.all(covered == 1.0), f"{n}: every triangle's texel covered on the page")
        ref = own[n][0]
        rel = np.max(np.abs(value - ref) / np.maximum(np.abs(ref), 1e-3), axis=1)
        if rel.max() > 1e-4:
            k = int(np.argmax(rel))
            print(f"PAGES {n}: triangle {k} of {len(rel)}: {value[k]} on the page, {ref[k]} alone")
        worst = max(worst, float(rel.max()))
    # The twin: an image of the page's layout (the UVs it shares with the box), its own light.
    twin = bpy.data.objects["twin"]
    twin_img = probe.lightmap_image(twin)
    expect(twin_img != page and tuple(twin_img.size) == tuple(page.size),
           f"the twin's own image has the page's size ({tuple(twin_img.size)} vs {tuple(page.size)})")
    value, covered = _texel_values(twin)
    expect(np.all(covered == 1.0), "the twin: every triangle's texel covered on its image")
    box_value = _texel_values(obs[SHARED.index("box")])[0]
    expect(not np.allclose(value, box_value, rtol=0.02), "the twin reads its own light, not the box's")
    print(f"PAGES density {density}: page {page.size[0]}x{page.size[1]}, {len(boxes)} charts, "
          f"min gutter {gap:.2f} texels, worst per-triangle difference from own images {worst:.2e}")
    expect(gap >= 2.0 - 1e-3, f"gutters of at least 2 texels between charts ({gap:.3f})")
    expect(worst < 1e-4, f"each object reads its own light on the page ({worst:.2e})")
    return page


def test_shared_material_shares_one_page_fixed_charts():
    _check_page(0.0)


def test_shared_material_shares_one_page_at_a_texel_density():
    _check_page(24.0)


def test_rebake_replaces_the_own_images_and_clear_takes_the_page():
    _scene(shared=False)
    _bake()
    files = {n: bpy.path.abspath(probe.lightmap_image(bpy.data.objects[n]).filepath) for n in SHARED + ("wall",)}
    _share_material()
    _bake()
    page = probe.lightmap_image(bpy.data.objects["box"])
    ours = [i.name for i in bpy.data.images if i.get("radbake_object") is not None]
    expect(sorted(ours) == sorted([page.name, probe.lightmap_image(bpy.data.objects["wall"]).name,
                                   probe.lightmap_image(bpy.data.objects["twin"]).name]),
           f"the three own images replaced by the page: {ours}")
    page_file = bpy.path.abspath(page.filepath)
    gone = [n for n in SHARED if not os.path.exists(files[n]) or files[n] == page_file]
    expect(len(gone) == 3, f"the old files of the page's objects deleted or reused: {gone}")
    expect(os.path.exists(files["wall"]), "the wall's file kept")
    wall_px, _ = rb.read_exr(files["wall"])
    counts = importer.clear_results(["box"])
    expect(all("RadBake" not in bpy.data.objects[n].data.uv_layers for n in SHARED),
           "clearing one object clears its page")
    expect(not os.path.exists(page_file), "the page's file deleted")
    expect("RadBake" in bpy.data.objects["wall"].data.uv_layers, "the wall keeps its bake")
    again, _ = rb.read_exr(files["wall"])
    expect(np.array_equal(again, wall_px), "the wall's file untouched")
    print(f"PAGES clear: {counts}")


if __name__ == "__main__":
    harness.run(globals())
