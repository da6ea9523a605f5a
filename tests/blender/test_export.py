"""Export of the sample scenes to SceneDesc (no solve): geometry, orientation, materials, units."""
import math
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
from radbake import export  # noqa: E402
from radbake.export import materials  # noqa: E402


def _export(name):
    harness.open_sample(name)
    desc = export.export_scene(bpy.context, bpy.context.scene.radbake)
    export.cleanup(desc)
    return desc


def _tri_normals(m):
    p = m.positions[m.triangles]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    return p.mean(axis=1), n / np.linalg.norm(n, axis=1, keepdims=True)


def _faces_point(m, point, towards=True):
    c, n = _tri_normals(m)
    d = np.sum(n * (np.asarray(point) - c), axis=1)
    return bool(np.all(d > 0) if towards else np.all(d < 0))


def test_cornell_box():
    desc = _export("cornell_box.blend")
    by = {m.name.split("/")[0]: m for m in desc.meshes}
    centre = (0.278, -0.2796, 0.2744)
    for wall in ("floor", "ceiling", "back wall", "left wall", "right wall"):
        expect(_faces_point(by[wall], centre), f"{wall} does not face into the box")
    for block in ("short block", "tall block"):
        c = by[block].positions.mean(axis=0)
        expect(_faces_point(by[block], c, towards=False), f"{block} not facing outwards")
    expect(np.allclose(by["left wall"].reflectance, (0.63, 0.065, 0.05)), "red wall")
    e = np.array(by["light"].emission)
    expect(np.allclose(e, math.pi * np.array([17.0, 12.0, 4.0]), rtol=1e-5), f"light {e}")
    expect(_faces_point(by["light"], (0.278, -0.28, 0.0)), "light faces down")
    expect(len(desc.receivers) == 8 and desc.lights == [], "receivers / lamps")
    expect(all(m.normals.shape == (len(m.triangles), 3, 3) for m in desc.meshes), "normals")


def test_simple_box_has_paper_triangle_count():
    desc = _export("simple_box.blend")
    receivers = [m for m in desc.meshes if "area lamp" not in m.name]
    expect(sum(len(m.triangles) for m in receivers) == 42, "42 triangles as in Table 1")
    lamp = next(m for m in desc.meshes if "area lamp" in m.name)
    expect(np.allclose(lamp.emission, math.pi * 400.0 / (4 * 0.64)), f"{lamp.emission}")
    expect(lamp.reflectance == (0.0, 0.0, 0.0), "area lamp reflects nothing")
    expect(_faces_point(lamp, (0, 0, 0)), "area lamp emits downwards")


def test_museum_luminaire():
    desc = _export("museum.blend")
    (lum,) = desc.lights
    expect(lum.kind == "luminaire" and os.path.isfile(lum.photometry_path), lum.photometry_path)
    expect(np.allclose(lum.orientation[:, 0], (0, 0, -1), atol=1e-6), "nadir down")
    expect(np.allclose(lum.orientation[:, 1], (-1, 0, 0), atol=1e-6), "C0 towards the -X wall")
    statue = next(m for m in desc.meshes if m.name.startswith("statue"))
    c, n = _tri_normals(statue)
    smooth = statue.normals.reshape(-1, 3)
    expect(not np.allclose(smooth, np.repeat(n, 3, axis=0)), "statue exports smooth normals")


def test_street_lamps():
    desc = _export("street.blend")
    # The bus's four spots have a 0.25 m radius, above half the median texel: each is its
    # sphere lamp in its cone (soft shadows, as Cycles), not a point spot.
    spheres = [m for m in desc.meshes if m.spot is not None]
    expect(len(spheres) == 4 and not [l for l in desc.lights if l.kind == "spot"], "four bus spot spheres")
    for m in spheres:
        p = m.positions[m.triangles]
        area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
        intensity = m.emission[0] * area / (4 * math.pi)
        expect(abs(intensity - 300.0 / (4 * math.pi)) < 1e-6, f"{m.name}: {intensity} W/sr")
        expect(abs(np.linalg.norm(m.positions - m.positions.mean(axis=0), axis=1).max() - 0.25) < 1e-6,
               f"{m.name}: radius")
    expect("spot radius 0.25 m baked as a sphere in its cone" in "; ".join(desc.lamp_notes), str(desc.lamp_notes))
    disk = next(m for m in desc.meshes if "street lamp" in m.name)
    p = disk.positions[disk.triangles]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
    expect(abs(area - math.pi * 0.25 ** 2) < 1e-9, f"disk lamp area {area}")
    # The log's lamp count is the user's lamps, the area lamp (exported as a mesh) included.
    lamps = [o for o in bpy.context.view_layer.objects if o.type == 'LIGHT']
    expect(desc.lamp_count == len(lamps) == 5, f"{desc.lamp_count} lamps counted of {len(lamps)}")


def test_normal_map_export():
    desc = _export("normalmap_box.blend")
    wall = next(m for m in desc.meshes if m.name.startswith("back wall"))
    expect(wall.normal_map is not None and wall.normal_map.shape == (128, 128, 3), "normal map")
    expect(wall.tangents.shape == (len(wall.triangles), 3, 4), "tangents per corner")
    expect(np.allclose(wall.tangents[:, :, :3], (1, 0, 0), atol=1e-5), "tangent = +X (u)")
    expect(wall.texcoords.shape == (len(wall.triangles), 3, 2), "texcoords")


def test_unreadable_material_defaults_and_clamp():
    harness.open_sample("simple_box.blend")
    mat = bpy.data.materials["box red"]
    nodes = mat.node_tree.nodes
    glossy = nodes.new("ShaderNodeBsdfGlossy")
    mat.node_tree.links.new(glossy.outputs[0], nodes["Material Output"].inputs["Surface"])
    white = bpy.data.materials["box white"]
    white.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (1.5, 1, .5, 1)
    desc = export.export_scene(bpy.context, bpy.context.scene.radbake)
    export.cleanup(desc)
    red = next(m for m in desc.meshes if m.name.endswith("/box red"))
    expect(red.reflectance == materials.DEFAULT_REFLECTANCE, "default used")
    expect("box red" in desc.defaulted_materials, "listed in the report")
    w = next(m for m in desc.meshes if m.name.endswith("/box white"))
    expect(w.reflectance == (materials.MAX_REFLECTANCE, materials.MAX_REFLECTANCE, 0.5), str(w))
    expect(any("clamped" in x for x in desc.warnings), "clamp warned")


def test_metal_and_glass_bounce_only_their_diffuse_share():
    # Principled v2: a half-metallic red and a 75%-transmissive white reflect (1-m)(1-t) of
    # their base colour diffusely, and the report says it is an approximation.
    harness.open_sample("simple_box.blend")
    red = bpy.data.materials["box red"].node_tree.nodes["Principled BSDF"]
    white = bpy.data.materials["box white"].node_tree.nodes["Principled BSDF"]
    base_red = tuple(red.inputs["Base Color"].default_value[:3])
    base_white = tuple(white.inputs["Base Color"].default_value[:3])
    red.inputs["Metallic"].default_value = 0.5
    glass = "Transmission Weight" if "Transmission Weight" in white.inputs else "Transmission"
    white.inputs[glass].default_value = 0.75
    desc = export.export_scene(bpy.context, bpy.context.scene.radbake)
    export.cleanup(desc)
    r = next(m for m in desc.meshes if m.name.endswith("/box red"))
    w = next(m for m in desc.meshes if m.name.endswith("/box white"))
    expect(np.allclose(r.reflectance, [0.5 * c for c in base_red], atol=1e-6),
           f"metallic 0.5: {r.reflectance} from {base_red}")
    expect(np.allclose(w.reflectance, [0.25 * c for c in base_white], atol=1e-6),
           f"transmission 0.75: {w.reflectance} from {base_white}")
    notes = [x for x in desc.warnings if "approximation" in x]
    expect(any("box red" in x and "0.5" in x for x in notes) and
           any("box white" in x and "0.25" in x for x in notes), str(desc.warnings))


def test_world_environment_image_is_its_mean_over_the_sphere():
    # An equirectangular float image whose rows hold 0, 0, 1, 4 (bottom to top) at strength
    # 2: the sky is the rows' mean weighted by the solid angle of their latitude band (0.75
    # of the plain mean here), and
    # the report says the image was reduced; a Sky Texture is not read and says so.
    harness.open_sample("simple_box.blend")
    world = bpy.context.scene.world
    world.use_nodes = True
    nodes = world.node_tree.nodes
    bg = next(n for n in nodes if n.type == 'BACKGROUND')
    bg.inputs["Strength"].default_value = 2.0
    img = bpy.data.images.new("env", 8, 4, float_buffer=True)
    rows = np.array([0.0, 0.0, 1.0, 4.0])
    img.pixels.foreach_set(np.repeat(rows, 8 * 4).astype(np.float32))
    env = nodes.new("ShaderNodeTexEnvironment")
    env.image = img
    world.node_tree.links.new(env.outputs["Color"], bg.inputs["Color"])
    desc = export.export_scene(bpy.context, bpy.context.scene.radbake)
    export.cleanup(desc)
    lat = (np.arange(4) + 0.5) / 4 * math.pi - math.pi / 2
    want = 2.0 * float((rows * np.cos(lat)).sum() / np.cos(lat).sum())
    expect(desc.sky is not None and np.allclose(desc.sky, want, rtol=1e-6), f"{desc.sky} vs {want}")
    expect(any("env" in n and "reduced to its mean" in n for n in desc.lamp_notes), desc.lamp_notes)
    sky = nodes.new("ShaderNodeTexSky")
    world.node_tree.links.new(sky.outputs["Color"], bg.inputs["Color"])
    desc = export.export_scene(bpy.context, bpy.context.scene.radbake)
    export.cleanup(desc)
    expect(desc.sky is None and any("ShaderNodeTexSky" in w for w in desc.warnings),
           f"{desc.sky} {desc.warnings}")


def test_internal_ies_texts_never_share_a_file():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    harness.addon()
    bpy.ops.mesh.primitive_plane_add(size=2.0)
    texts = {}
    for i, name in enumerate(("a/b", "a?b", "a_b")):
        lamp = bpy.data.objects.new(name, bpy.data.lights.new(name, 'POINT'))
        lamp.location = (i, 0.0, 1.0)
        lamp.data.use_nodes = True
        node = lamp.data.node_tree.nodes.new("ShaderNodeTexIES")
        node.mode = 'INTERNAL'
        node.ies = bpy.data.texts.new(f"ies{i}")
        node.ies.write(f"IESNA:LM-63-2002\n[TEST] lamp {i}\n")
        texts[name] = node.ies.as_string()
        bpy.context.scene.collection.objects.link(lamp)
    desc = export.export_scene(bpy.context, bpy.context.scene.radbake)
    try:
        paths = {l.name: l.photometry_path for l in desc.lights}
        expect(len(set(paths.values())) == 3, f"shared files: {paths}")
        for name, path in paths.items():
            with open(path, encoding="utf-8") as f:
                expect(f.read() == texts[name], f"{name} reads another lamp's IES text")
    finally:
        export.cleanup(desc)
    expect(not any(os.path.exists(p) for p in paths.values()), "temporary IES files removed")


def test_nothing_to_bake_and_missing_file():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    harness.addon()
    try:
        export.export_scene(bpy.context, bpy.context.scene.radbake)
        raise AssertionError("empty scene exported")
    except export.ExportError as e:
        expect("nothing to bake" in str(e), str(e))
    harness.open_sample("museum.blend")
    bpy.data.objects["wall washer"].data.radbake.photometry_file = "//missing.ldt"
    try:
        export.export_scene(bpy.context, bpy.context.scene.radbake)
        raise AssertionError("missing file accepted")
    except export.ExportError as e:
        expect("wall washer" in str(e) and "missing.ldt" in str(e), str(e))


harness.run(globals())
