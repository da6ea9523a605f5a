"""What a bake reads (issue 11): everything Cycles renders casts shadows and bounces light;
the object choice and the per-object switches only pick who receives a lightmap.

One scene throughout: a 4 m floor, a point lamp 2 m above its centre, and a 0.5 m cube on
the ray from the lamp to the floor point A = (0.8, 0, 0).  B = (-0.8, 0, 0) is A's mirror
image, which nothing shadows, so an unshadowed A equals B and a shadowed A is far below it.
At the fast preset only the lamp shoots (one iteration), so a shadowed A is 0; where a test
compares shadow values, a wall at y = 2 (symmetric in x) bounces light into the shadow.
"""
import os
import sys

import bmesh
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
import lightmap_probe as probe  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
from radbake import export  # noqa: E402

A, B = np.array((0.8, 0.0, 0.0)), np.array((-0.8, 0.0, 0.0))
OCCLUDER_AT = (0.56, 0.0, 0.6)    # on the lamp-A ray (lamp at z=2: 70% of the way down)
SHADOWED = 0.3                    # a shadowed A is below this share of B


def _scene(wall=False):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    harness.addon()
    scene = bpy.context.scene
    s = scene.radbake
    s.preset = "fast"
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=5, y_subdivisions=5, size=4.0)
    floor = bpy.context.active_object
    floor.name = "floor"
    floor.data.materials.append(_grey("floor grey"))
    if wall:
        bpy.ops.mesh.primitive_grid_add(x_subdivisions=3, y_subdivisions=3, size=4.0,
                                        location=(0.0, 2.0, 2.0), rotation=(1.5708, 0, 0))
        bpy.context.active_object.name = "wall"
        bpy.context.active_object.data.materials.append(_grey("wall grey"))
        # Shoot the reflected light too, so the shadow holds the wall's bounce.
        s.preset, s.tile_size, s.shoot_level, s.target_convergence = "custom", "16", 2, 0.96
    lamp = bpy.data.objects.new("lamp", bpy.data.lights.new("lamp", 'POINT'))
    lamp.data.energy = 200.0
    lamp.data.shadow_soft_size = 0.0
    lamp.location = (0.0, 0.0, 2.0)
    scene.collection.objects.link(lamp)
    return floor, lamp


def _grey(name):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (.5, .5, .5, 1)
    return mat


def _cube(name, collection, location=OCCLUDER_AT):
    me = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=0.5)
    bm.to_mesh(me)
    bm.free()
    me.materials.append(_grey(name + " grey"))
    ob = bpy.data.objects.new(name, me)
    ob.location = location
    collection.objects.link(ob)
    return ob


def _instance_of(collection, location=(0.0, 0.0, 0.0)):
    empty = bpy.data.objects.new(collection.name + " instance", None)
    empty.instance_type = 'COLLECTION'
    empty.instance_collection = collection
    empty.location = location
    bpy.context.scene.collection.objects.link(empty)
    return empty


def _near(ob, point):
    """Mean radiosity over a 5 cm cross around a floor point (nearest texels)."""
    pts = [point + d for d in ((0, 0, 0), (.05, 0, 0), (-.05, 0, 0), (0, .05, 0), (0, -.05, 0))]
    return float(np.mean([probe.luminance(probe.value_at(ob, p)) for p in pts]))


def _bake(floor):
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake did not finish")
    report = bpy.context.scene.radbake.last_report
    a, b = _near(floor, A), _near(floor, B)
    print(f"  A {a:.3f}  B {b:.3f}  A/B {a / b:.3f} W/m²  | {report.splitlines()[0]}")
    expect(b > 1.0, f"B unlit: {b}")
    return a, b


def _has_bake(ob):
    return "RadBake" in ob.data.uv_layers or any(
        i.get("radbake_object") == ob.name for i in bpy.data.images)


def _export():
    desc = export.export_scene(bpy.context, bpy.context.scene.radbake)
    export.cleanup(desc)
    return desc


def test_collection_instance_casts_shadow():
    # The viewport depsgraph yields no instances of a hidden instancer: those are expanded
    # by hand (objects._expand), so they are tested too.
    for variant in ("excluded", "unlinked", "eye-hidden instancer", "monitor-hidden instancer"):
        floor, _ = _scene()
        props = bpy.data.collections.new("props")
        props.instance_offset = (1.0, 0.0, 0.0)     # the instance must subtract it
        _cube("box", props, location=(OCCLUDER_AT[0] + 1.0,) + OCCLUDER_AT[1:])
        if variant == "excluded":
            bpy.context.scene.collection.children.link(props)
            bpy.context.view_layer.layer_collection.children["props"].exclude = True
        empty = _instance_of(props)
        if variant == "eye-hidden instancer":
            empty.hide_set(True)
        elif variant == "monitor-hidden instancer":
            empty.hide_viewport = True
        print(f"{variant} collection's instance:")
        a, b = _bake(floor)
        expect(a < SHADOWED * b, f"{variant}: the instanced box casts no shadow ({a} vs {b})")
        expect(not _has_bake(bpy.data.objects["box"]), "an instance got a lightmap")
        desc = _export()
        expect(desc.instance_count == 1, f"{variant}: {desc.instance_count} instances")
        expect([r.object_name for r in desc.receivers] == ["floor"], "instances receive none")


def test_geometry_nodes_instance_of_unrendered_source_casts_shadow():
    # Cycles renders geometry-nodes instances of an object even with hide_render on it.
    floor, _ = _scene()
    source = _cube("source", bpy.context.scene.collection, location=(0.0, 5.0, 0.0))
    source.hide_render = True
    host_mesh = bpy.data.meshes.new("host")
    host_mesh.from_pydata([(0.0, 0.0, 0.0)], [], [])
    host = bpy.data.objects.new("host", host_mesh)
    host.location = OCCLUDER_AT
    bpy.context.scene.collection.objects.link(host)
    mod = host.modifiers.new("scatter", 'NODES')
    mod.node_group = _instance_on_points(source)
    a, b = _bake(floor)
    expect(a < SHADOWED * b, f"the geometry-nodes instance casts no shadow ({a} vs {b})")
    desc = _export()
    expect(desc.instance_count == 1, f"{desc.instance_count} instances")


def _instance_on_points(source):
    tree = bpy.data.node_groups.new("scatter", 'GeometryNodeTree')
    if hasattr(tree, "interface"):       # Blender 4.0+
        tree.interface.new_socket("Geometry", in_out='INPUT', socket_type='NodeSocketGeometry')
        tree.interface.new_socket("Geometry", in_out='OUTPUT', socket_type='NodeSocketGeometry')
    else:
        tree.inputs.new('NodeSocketGeometry', "Geometry")
        tree.outputs.new('NodeSocketGeometry', "Geometry")
    n = tree.nodes
    inp, out = n.new('NodeGroupInput'), n.new('NodeGroupOutput')
    scatter, info = n.new('GeometryNodeInstanceOnPoints'), n.new('GeometryNodeObjectInfo')
    info.inputs['Object'].default_value = source
    tree.links.new(inp.outputs[0], scatter.inputs['Points'])
    tree.links.new(info.outputs['Geometry'], scatter.inputs['Instance'])
    tree.links.new(scatter.outputs[0], out.inputs[0])
    return tree


def test_viewport_hidden_occluder_casts_shadow():
    for variant in ("eye", "monitor", "hidden collection"):
        floor, _ = _scene()
        box = _cube("box", bpy.context.scene.collection)
        if variant == "eye":
            box.hide_set(True)
        elif variant == "monitor":
            box.hide_viewport = True         # outside the viewport depsgraph entirely
        else:
            coll = bpy.data.collections.new("hidden")
            bpy.context.scene.collection.children.link(coll)
            bpy.context.scene.collection.objects.unlink(box)
            coll.objects.link(box)
            coll.hide_viewport = True
        print(f"{variant}-hidden box:")
        a, b = _bake(floor)
        expect(a < SHADOWED * b, f"{variant}-hidden box casts no shadow ({a} vs {b})")
        expect(not _has_bake(box), "a hidden object got a lightmap")


def test_viewport_hidden_lamp_lights():
    floor, lamp = _scene()
    bpy.context.scene.radbake.preview = False     # the rebake is test_rebake.py's subject
    print("visible lamp:")
    _, b_visible = _bake(floor)
    lamp.hide_set(True)
    print("eye-hidden lamp:")
    _, b_hidden = _bake(floor)
    expect(abs(b_hidden / b_visible - 1.0) < 0.01, f"{b_hidden} vs {b_visible}")


def test_unrendered_occluders_cast_no_shadow():
    """hide_render, light_transport off, or hide_render inside an instanced collection."""
    for variant in ("hide_render", "light_transport", "instanced hide_render"):
        floor, _ = _scene()
        if variant == "instanced hide_render":
            props = bpy.data.collections.new("props")
            box = _cube("box", props)
            _instance_of(props)
            box.hide_render = True
        else:
            box = _cube("box", bpy.context.scene.collection)
            if variant == "hide_render":
                box.hide_render = True
            else:
                box.radbake.light_transport = False
        print(f"{variant} box:")
        a, b = _bake(floor)
        expect(abs(a / b - 1.0) < 0.05, f"{variant}: the box shadows ({a} vs {b})")
        expect(not _has_bake(box), f"{variant}: the box got a lightmap")


def test_selected_chooses_targets_not_the_transport():
    floor, _ = _scene(wall=True)
    box = _cube("box", bpy.context.scene.collection)
    bpy.context.scene.radbake.selection = 'SELECTED'
    harness.select_only(floor)
    print("floor selected:")
    a_floor, b = _bake(floor)
    expect(not _has_bake(box), "the unselected box got a lightmap")
    expect(a_floor < SHADOWED * b, f"the unselected box casts no shadow ({a_floor} vs {b})")
    box.select_set(True)
    print("floor and box selected:")
    a_both, _ = _bake(floor)
    expect(_has_bake(box), "the selected box was not baked")
    expect(a_both > 0.01 * b, f"no bounce light in the shadow ({a_both} vs {b})")
    expect(abs(a_floor / a_both - 1.0) < 0.02, f"shadow {a_floor} vs {a_both}")


def test_bake_target_off_still_shadows():
    floor, _ = _scene()
    box = _cube("box", bpy.context.scene.collection)
    box.radbake.bake_target = False
    desc = _export()
    expect([r.object_name for r in desc.receivers] == ["floor"], "receivers")
    expect(any(m.name.startswith("box/") for m in desc.meshes), "the box is not in the scene")
    expect(desc.transport_only == ["box"], f"transport only: {desc.transport_only}")
    a, b = _bake(floor)
    expect(not _has_bake(box), "bake_target off: the box got a UV layer or image")
    expect(a < SHADOWED * b, f"bake_target off: the box casts no shadow ({a} vs {b})")


def test_chosen_but_ignored_is_warned_and_nothing_to_bake_stays():
    floor, _ = _scene()
    box = _cube("box", bpy.context.scene.collection)
    box.radbake.light_transport = False
    s = bpy.context.scene.radbake
    s.selection = 'SELECTED'
    harness.select_only(floor, box)
    desc = _export()
    expect(any(w.startswith("box:") and "ignores" in w for w in desc.warnings), desc.warnings)
    expect(not any(m.name.startswith("box/") for m in desc.meshes), "ignored box exported")
    floor.radbake.bake_target = False
    try:
        _export()
        raise AssertionError("exported with no bake target")
    except export.ExportError as e:
        expect("nothing to bake" in str(e), str(e))


def test_object_panel():
    floor, lamp = _scene()
    panel = bpy.types.RADBAKE_PT_object
    ctx = type("Ctx", (), {})
    for ob, shown in ((floor, True), (lamp, False)):
        ctx.object = ob
        expect(bool(panel.poll(ctx)) == shown, f"panel poll for {ob.type}")


harness.run(globals())
