"""The user's own lightmap UV map (issue 13): Lightmap UVs = Own UV Map lays each object's
lightmap out on the UV map it names (here made with Blender's Smart UV Project, islands of
many polygons), never writes a UV layer of its own there, fills 2-texel gutters around every
island, and shows no seam where an island ends: both sides of a UV seam read the same light.
Every check reads the EXR back."""
import os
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
UV = "Lightmap"


def _smart_uv(ob):
    """A second UV map made by Smart UV Project (the user's own lightmap UVs)."""
    layer = ob.data.uv_layers.new(name=UV)
    ob.data.uv_layers.active = layer
    bpy.context.view_layer.objects.active = ob
    for other in bpy.context.view_layer.objects:
        other.select_set(other == ob)
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_all(action='SELECT')
    bpy.ops.uv.smart_project(angle_limit=1.15, island_margin=0.1)
    bpy.ops.object.mode_set(mode='OBJECT')
    ob.data.uv_layers.active = ob.data.uv_layers[0]


def _scene(density=32.0):
    harness.empty_dark_scene()
    floor = harness.subdivided_floor()
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.4, segments=24, ring_count=12, location=(0.6, 0.0, 0.6))
    ball = bpy.context.object
    ball.name = "ball"
    bpy.ops.object.shade_smooth()
    bpy.ops.mesh.primitive_cube_add(size=0.5, location=(-1.0, 0.8, 0.25))
    bpy.context.object.name = "box"               # no lightmap UV map: RadBake's charts
    for ob in (floor, ball):
        _smart_uv(ob)
    s = harness.hard_lamp_and_save(300.0, (0.0, 0.0, 2.0), "own_uv.blend")
    s.texel_density = density
    return s


def _exr(ob):
    px, header = rb.read_exr(bpy.path.abspath(probe.lightmap_image(ob).filepath))
    return px, header


def test_own_uv_map_is_read_not_written_and_has_no_seams():
    s = _scene()
    floor, ball, box = (bpy.data.objects[n] for n in ("floor", "ball", "box"))
    before = {ob.name: (list(ob.data.uv_layers.keys()), uv_checks.uvs(ob, UV), uv_checks.uvs(ob, "UVMap"))
              for ob in (floor, ball)}
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "charts bake")
    charts = {ob.name: _exr(ob)[0] for ob in (floor, ball)}
    chart_uv = {ob.name: uv_checks.uvs(ob, "RadBake") for ob in (floor, ball)}

    s.lightmap_layout = 'UV_MAP'
    s.lightmap_uv_map = UV
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "own UV map bake")
    report = s.last_report
    expect("no UV map 'Lightmap' on box" in report, f"the box (without the map) is said: {report}")
    expect("RadBake" in box.data.uv_layers, "the box gets RadBake charts")
    for ob in (floor, ball):
        names, lm, base = before[ob.name]
        expect(list(ob.data.uv_layers.keys()) == [n for n in names], f"{ob.name}: UV maps {list(ob.data.uv_layers.keys())}")
        expect(np.array_equal(uv_checks.uvs(ob, UV), lm) and np.array_equal(uv_checks.uvs(ob, "UVMap"), base),
               f"{ob.name}: the user's UV maps untouched")
        mat_uv = [n.uv_map for m in ob.data.materials if m and m.node_tree for n in m.node_tree.nodes
                  if n.name == "RadBake UV"]
        expect(all(u == UV for u in mat_uv), f"{ob.name}: the preview reads {mat_uv}")
    for ob in (floor, ball):
        px, header = _exr(ob)
        expect(header.get("radbake:uv_map") == UV, f"{ob.name}: the header names the UV map")
        # The same surface points (each polygon's vertex mean) through both layouts.
        poly_uv = np.array([uv_checks.uvs(ob, UV)[list(p.loop_indices)].mean(axis=0) for p in ob.data.polygons])
        poly_chart = np.array([chart_uv[ob.name][list(p.loop_indices)].mean(axis=0) for p in ob.data.polygons])
        own = uv_checks.bilinear(px, poly_uv)[:, 0]
        ref = uv_checks.bilinear(charts[ob.name], poly_chart)[:, 0]
        lit = ref > 0.05 * ref.max()
        diff = np.abs(own[lit] - ref[lit]) / ref[lit]
        seam, inner = uv_checks.seam_steps(ob, px, UV)
        empty, needed, texel_step = uv_checks.gutter_filled(ob, px, UV)
        seam_p95 = np.percentile(seam, 95) if len(seam) else 0.0
        print(f"OWNUV {ob.name}: image {px.shape[1]}x{px.shape[0]}, against charts median "
              f"{np.median(diff):.2%} max {diff.max():.2%} over {lit.sum()} polygons; seam steps "
              f"p95 {seam_p95:.2%} max {seam.max() if len(seam) else 0:.2%} over {len(seam)} edges "
              f"(inner edges p95 {np.percentile(inner, 95):.2%}; one texel's change p95 {texel_step:.2%}); gutter texels empty {empty}/{needed}")
        expect(np.median(diff) < 0.01 and diff.max() < 0.05, f"{ob.name}: the light of the charts bake")
        expect(len(seam) > 0 or ob.name == "floor", f"{ob.name}: the UV map has seams to test")
        # Bilinear reads beside an island's border mix in gutter texels holding the border's
        # value: a step below the light's own change over one texel cannot be seen as a seam.
        expect(seam_p95 < texel_step, f"{ob.name}: no seam where UV islands end")
        expect(empty == 0, f"{ob.name}: 2-texel gutters filled ({empty} empty)")


def test_own_uv_map_without_a_name_is_refused_before_the_bake():
    s = _scene()
    s.lightmap_layout = 'UV_MAP'
    before = harness.snapshot()
    for name, words in (("", "no UV map is named"), ("RadBake", "name your own"),
                        ("Nope", "no object to bake has a UV map named 'Nope'")):
        s.lightmap_uv_map = name
        msg = harness.operator_error(bpy.ops.radbake.bake)
        expect(words in msg, f"{name!r}: {msg}")
    s.lightmap_uv_map = ""
    expect(harness.snapshot() == before, "the scene is as it was")
    expect(not any(i.get("radbake_object") for i in bpy.data.images), "nothing written")


if __name__ == "__main__":
    harness.run(globals())
