"""What the lightmap stores (issue 13, engine-ready output): radiosity B, radiance B/π, or the
light E/π that an engine multiplies by the base colour.  The three EXRs of one scene must hold
exactly those relations (B = ρE), say what they hold in their header, and the preview must
show each right: E/π times the user's own base colour (its texture where it has one), the
user's BSDF untouched, and Clear Bake must give the materials back as they were."""
import math
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
from radbake import core_loader  # noqa: E402

rb = core_loader.load()
BASE = (0.6, 0.4, 0.2)


def _principled(name, colour=None, texture=None):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    if texture is not None:
        tex = mat.node_tree.nodes.new("ShaderNodeTexImage")
        tex.name = "user texture"
        tex.image = texture
        mat.node_tree.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    else:
        bsdf.inputs["Base Color"].default_value = (*colour, 1.0)
    return mat


def _scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    harness.addon()
    bpy.context.scene.world = harness.black_world()
    bpy.ops.mesh.primitive_plane_add(size=3.0)
    floor = bpy.context.object
    floor.name = "floor"
    floor.data.materials.append(_principled("floor paint", BASE))
    bpy.ops.mesh.primitive_cube_add(size=0.5, location=(0.4, 0.0, 0.25))
    box = bpy.context.object
    box.name = "box"
    img = bpy.data.images.new("checker", 8, 8)
    img.generated_type = 'COLOR_GRID'
    box.data.materials.append(_principled("box paint", texture=img))
    return harness.hard_lamp_and_save(500.0, (0.0, 0.0, 1.5), "quantity.blend"), floor, box


def _exr(name):
    img = next(i for i in bpy.data.images if i.get("radbake_object") == name)
    return rb.read_exr(bpy.path.abspath(img.filepath))


def _bake(s, what):
    s.lightmap_quantity = what
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, f"bake {what}")
    return _exr("floor")


def test_the_three_quantities_and_their_relations():
    s, floor, box = _scene()
    (b, md_b), (l, md_l), (e, md_e) = (_bake(s, q) for q in ("RADIOSITY", "RADIANCE", "LIGHT"))
    lit = (b[..., 3] > 0) & (b[..., :3].max(axis=2) > 1e-3 * b[..., :3].max())
    rel_l = np.abs(l[lit, :3] * math.pi / b[lit, :3] - 1.0).max()
    rho = np.array(BASE)
    rel_e = np.abs(e[lit, :3] * rho * math.pi / b[lit, :3] - 1.0).max()
    print(f"radiance x pi vs radiosity: max rel {rel_l:.2e}; light x base colour x pi vs radiosity: "
          f"max rel {rel_e:.2e} over {lit.sum()} texels")
    expect(lit.sum() > 100, "lit texels")
    expect(rel_l < 1e-5, f"radiance is not B/pi: {rel_l:.2e}")
    expect(rel_e < 1e-4, f"light x base colour is not B/pi: {rel_e:.2e}")
    print(md_b["radbake:quantity"], "|", md_l["radbake:quantity"], "|", md_e["radbake:quantity"])
    expect(md_b["radbake:units"] == "W/m2" and md_l["radbake:units"] == "W/m2/sr" == md_e["radbake:units"],
           f"units {md_b['radbake:units']} {md_l['radbake:units']} {md_e['radbake:units']}")
    expect("radiance" in md_l["radbake:quantity"] and "irradiance" in md_e["radbake:quantity"], str(md_e))


def _nodes(ob):
    tree = ob.material_slots[0].material.node_tree
    return tree, {n.name: n for n in tree.nodes}


def test_the_preview_shows_light_times_the_users_base_colour():
    s, floor, box = _scene()
    before = harness.snapshot()
    _bake(s, "LIGHT")
    tree, nodes = _nodes(floor)
    mul, emit = nodes["RadBake Albedo"], nodes["RadBake Emission"]
    expect(emit.inputs["Strength"].default_value == 1.0, f"strength {emit.inputs['Strength'].default_value}")
    expect(emit.inputs["Color"].links[0].from_node == mul, "the emission shows the product")
    expect(mul.inputs[0].links[0].from_node == nodes["RadBake Image"], "lightmap into the product")
    got = tuple(round(v, 5) for v in mul.inputs[1].default_value)
    expect(got == tuple(round(v, 5) for v in BASE), f"base colour {got}")
    # The textured box: its own texture feeds the product, and still feeds its BSDF.
    tree, nodes = _nodes(box)
    mul = nodes["RadBake Albedo"]
    expect(mul.inputs[1].links and mul.inputs[1].links[0].from_node == nodes["user texture"],
           "the box's base colour texture feeds the preview")
    expect(nodes["Principled BSDF"].inputs["Base Color"].links[0].from_node == nodes["user texture"],
           "the user's BSDF lost its texture")
    # Lux and back: the Lit view is the product again, at strength 1.
    s.preview_view = 'LUX'
    s.preview_view = 'LIT'
    tree, nodes = _nodes(floor)
    emit = nodes["RadBake Emission"]
    expect(emit.inputs["Color"].links[0].from_node == nodes["RadBake Albedo"], "Lit after Lux")
    expect(emit.inputs["Strength"].default_value == 1.0, "strength after Lux")
    # Radiosity again: no product, strength 1/pi.
    _bake(s, "RADIOSITY")
    tree, nodes = _nodes(floor)
    expect("RadBake Albedo" not in nodes, "the product stayed")
    expect(abs(nodes["RadBake Emission"].inputs["Strength"].default_value - 1.0 / math.pi) < 1e-6, "1/pi")
    expect(bpy.ops.radbake.clear() == {'FINISHED'}, "clear")
    after = harness.snapshot()
    expect(after["nodes"] == before["nodes"] and after["material_props"] == before["material_props"],
           "Clear Bake left the materials changed")


harness.run(globals())
