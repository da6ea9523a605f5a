"""glTF export of the baked scene (issue 13, addon/gltf_export.py): Blender's own exporter, the
lightmap as each baked object's emissive texture on its lightmap UV map.  The .glb is parsed
here (JSON and binary chunks, accessors, the embedded PNG with png_reader.py): every baked
mesh's TEXCOORD_n equals its RadBake UV layer, its material reads the lightmap through that
texCoord, the emissive texture times its factor and strength is the EXR's radiance B/π to
within half an 8-bit sRGB step, base colours are the user's, and the scene is exactly as it
was after the export — and after an export that fails."""
import json
import math
import os
import shutil
import struct
import subprocess
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
import lightmap_probe as probe  # noqa: E402
import png_reader  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
from radbake import core_loader, gltf_export, gltf_lightmap  # noqa: E402

TMP = os.environ.get("RADBAKE_TEST_TMP") or "/tmp/radbake_test"
rb = core_loader.load()
ORANGE = (0.8, 0.3, 0.1)
BLUE = (0.1, 0.2, 0.7)


def _scene(bake=True):
    """An orange Principled floor and a box with a blue Diffuse BSDF linked to the object (not
    the mesh), under a point lamp; saved; baked with the preview on."""
    harness.empty_dark_scene()
    bpy.ops.mesh.primitive_plane_add(size=3.0)
    floor = bpy.context.object
    floor.name = "floor"
    paint = bpy.data.materials.new("floor paint")
    paint.use_nodes = True
    paint.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (*ORANGE, 1.0)
    floor.data.materials.append(paint)
    bpy.ops.mesh.primitive_cube_add(size=0.6, location=(0.5, 0.2, 0.3))
    box = bpy.context.object
    box.name = "box"
    box.data.materials.append(bpy.data.materials.new("unused mesh material"))
    blue = bpy.data.materials.new("blue diffuse")
    blue.use_nodes = True
    tree = blue.node_tree
    tree.nodes.remove(tree.nodes["Principled BSDF"])
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (*BLUE, 1.0)
    tree.links.new(diffuse.outputs[0], tree.nodes["Material Output"].inputs["Surface"])
    box.material_slots[0].link = 'OBJECT'
    box.material_slots[0].material = blue
    folder = os.path.join(TMP, "gltf")
    shutil.rmtree(folder, ignore_errors=True)
    os.makedirs(folder)
    harness.hard_lamp_and_save(800.0, (0.0, -0.5, 1.5), "gltf_x.blend")
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(folder, "scene.blend"))
    if bake:
        expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake")
    return folder


def _state():
    """Everything an export could disturb: datablocks and their names, each material's node
    graph (nodes, values, links, active output), each object's mesh and slots."""
    snap = harness.snapshot()
    for attr in ("meshes", "materials", "images", "node_groups"):
        snap["n_" + attr] = len(getattr(bpy.data, attr))
    graphs = {}
    for mat in bpy.data.materials:
        if mat.node_tree is None:
            continue
        nodes = []
        for n in mat.node_tree.nodes:
            values = tuple((i.identifier, tuple(i.default_value) if hasattr(i.default_value, "__len__")
                            else i.default_value) for i in n.inputs if hasattr(i, "default_value"))
            nodes.append((n.name, n.bl_idname, tuple(n.location), values,
                          getattr(getattr(n, "image", None), "name", None),
                          getattr(n, "uv_map", None), getattr(n, "is_active_output", None)))
        links = sorted((l.from_node.name, l.from_socket.identifier, l.to_node.name, l.to_socket.identifier)
                       for l in mat.node_tree.links)
        graphs[mat.name] = (sorted(nodes), links, mat.use_nodes, tuple(mat.diffuse_color))
    snap["graphs"] = graphs
    snap["objects_data"] = {ob.name: (ob.data.name if ob.data else None,
                                      [(s.link, s.material.name if s.material else None) for s in ob.material_slots])
                            for ob in bpy.data.objects}
    snap["mesh_materials"] = {m.name: [x.name if x else None for x in m.materials] for m in bpy.data.meshes}
    return snap


def _glb(path):
    with open(path, "rb") as f:
        data = f.read()
    magic, version, length = struct.unpack("<4sII", data[:12])
    expect(magic == b"glTF" and version == 2 and length == len(data), f"GLB header {magic} {version}")
    n, kind = struct.unpack("<I4s", data[12:20])
    expect(kind == b"JSON", str(kind))
    doc = json.loads(data[20:20 + n])
    pos = 20 + n
    m, kind = struct.unpack("<I4s", data[pos:pos + 8])
    expect(kind == b"BIN\0", str(kind))
    return doc, data[pos + 8:pos + 8 + m]


def _view(doc, binary, index):
    view = doc["bufferViews"][index]
    start = view.get("byteOffset", 0)
    return binary[start:start + view["byteLength"]]


def _accessor(doc, binary, index):
    acc = doc["accessors"][index]
    expect(acc["componentType"] == 5126 and "byteStride" not in doc["bufferViews"][acc["bufferView"]],
           f"float, tightly packed: {acc}")
    width = {"VEC2": 2, "VEC3": 3}[acc["type"]]
    raw = _view(doc, binary, acc["bufferView"])[acc.get("byteOffset", 0):]
    return np.frombuffer(raw, np.float32, acc["count"] * width).reshape(-1, width)


def _exr_path(name):
    """The EXR of the image holding name's lightmap (its own, or a page it shares)."""
    return bpy.path.abspath(probe.lightmap_image(bpy.data.objects[name]).filepath)


def _check_object(doc, binary, ob, base_colour):
    """TEXCOORD_n = the RadBake UV layer, the emissive texture = the EXR's radiance."""
    node = next(n for n in doc["nodes"] if n["name"] == ob.name)
    mesh = doc["meshes"][node["mesh"]]
    expect(mesh["name"] == ob.data.name, f"mesh named {mesh['name']}, the user's is {ob.data.name}")
    prim = mesh["primitives"][0]
    mat = doc["materials"][prim["material"]]
    emissive = mat["emissiveTexture"]
    k = emissive.get("texCoord", 0)
    expect(k == ob.data.uv_layers.find("RadBake") == 1, f"texCoord {k}, the RadBake layer's index "
                                                        f"{ob.data.uv_layers.find('RadBake')}")
    # The (position, UV) pairs of the glTF's vertices are those of the mesh's loops on RadBake
    # (glTF: +Y up, v flipped).
    pos = _accessor(doc, binary, prim["attributes"]["POSITION"])
    uv = _accessor(doc, binary, prim["attributes"][f"TEXCOORD_{k}"])
    co = np.array([ob.data.vertices[l.vertex_index].co for l in ob.data.loops])
    layer = np.array([d.uv for d in ob.data.uv_layers["RadBake"].data])
    want = np.column_stack([co[:, 0], co[:, 2], -co[:, 1], layer[:, 0], 1.0 - layer[:, 1]])
    got = np.column_stack([pos, uv]).astype(np.float64)
    gap = np.abs(got[:, None, :] - want[None, :, :]).max(axis=2)     # every pair against every loop
    worst = max(gap.min(axis=1).max(), gap.min(axis=0).max())
    expect(worst < 1e-6, f"{ob.name}: a (position, TEXCOORD_{k}) pair is {worst:.2e} from RadBake's")
    # The emissive texture: sRGB bytes times factor × strength = radiance B/pi within half a step.
    strength = mat.get("extensions", {}).get("KHR_materials_emissive_strength", {}).get("emissiveStrength", 1.0)
    factor = np.array(mat.get("emissiveFactor", [0, 0, 0])) * strength
    image = doc["images"][doc["textures"][emissive["index"]]["source"]]
    expect(image["mimeType"] == "image/png", str(image))
    px, _ = png_reader.decode(_view(doc, binary, image["bufferView"]))
    exr, md = rb.read_exr(_exr_path(ob.name))
    expect(md["radbake:quantity"] == "radiosity (exitance)", md["radbake:quantity"])
    radiance = exr[..., :3].astype(np.float64) / math.pi
    got = factor * gltf_lightmap.srgb_decode(px[..., :3] / 255.0)
    bound = gltf_lightmap.radiance_bound(px[..., :3], factor.max()) + 1e-6 * factor.max()
    err = np.abs(got - radiance)
    print(f"GLTF {ob.name}: TEXCOORD_{k}, {px.shape[1]}x{px.shape[0]} texels, emissive factor x strength "
          f"{factor.max():.5g} (peak radiance {radiance.max():.5g} W/m2/sr), max |err| {err.max():.4g}, "
          f"max err/bound {(err / bound).max():.3f}")
    expect(px.shape[:2] == exr.shape[:2], f"{px.shape} vs {exr.shape}")
    expect(np.allclose(factor, factor[0]) and abs(factor[0] - radiance.max()) <= 1e-5 * radiance.max(),
           f"factor {factor} vs peak {radiance.max()}")
    expect((err <= bound).all(), f"{ob.name}: emissive off by {(err / bound).max():.3f} of its bound")
    colour = mat["pbrMetallicRoughness"].get("baseColorFactor", [1, 1, 1, 1])[:3]
    expect(np.allclose(colour, base_colour, atol=1e-6), f"{ob.name}: base colour {colour}")
    return mat


def test_glb_carries_each_lightmap_on_its_uv_map_and_leaves_the_scene_as_it_was():
    folder = _scene()
    before = _state()
    path = os.path.join(folder, "scene.glb")
    expect(bpy.ops.radbake.export_gltf(filepath=path) == {'FINISHED'}, "export")
    expect(_state() == before, "the export changed the scene")
    expect(sorted(os.listdir(folder)) == ["radbake", "scene.blend", "scene.glb"], str(os.listdir(folder)))
    doc, binary = _glb(path)
    floor = _check_object(doc, binary, bpy.data.objects["floor"], ORANGE)
    box = _check_object(doc, binary, bpy.data.objects["box"], BLUE)
    expect(floor["name"] == "floor paint" and box["name"] == "blue diffuse", f"{floor['name']}, {box['name']}")
    expect(box["pbrMetallicRoughness"].get("roughnessFactor", 1.0) == 1.0, "Diffuse BSDF: roughness 1")
    expect("KHR_materials_emissive_strength" in doc.get("extensionsUsed", []), str(doc.get("extensionsUsed")))


def test_an_atlas_page_of_two_materials_is_one_image_in_the_glb():
    # Atlas Size: floor and box (each its own material) on one 512 page; both materials'
    # emissive textures are that page, carried once, each object on its own UVs of it.
    folder = _scene(bake=False)
    bpy.context.scene.radbake.atlas_size = '512'
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake")
    page = probe.lightmap_image(bpy.data.objects["floor"])
    expect(page == probe.lightmap_image(bpy.data.objects["box"]) and tuple(page.size) == (512, 512),
           f"one 512 page for both: {tuple(page.size)}")
    path = os.path.join(folder, "atlas.glb")
    expect(bpy.ops.radbake.export_gltf(filepath=path) == {'FINISHED'}, "export")
    doc, binary = _glb(path)
    floor = _check_object(doc, binary, bpy.data.objects["floor"], ORANGE)
    box = _check_object(doc, binary, bpy.data.objects["box"], BLUE)
    sources = {doc["textures"][m["emissiveTexture"]["index"]]["source"] for m in (floor, box)}
    print(f"GLTF atlas: {len(doc['images'])} image(s) for two materials on one page")
    expect(len(sources) == 1 and len(doc["images"]) == 1, f"the page carried once: {doc['images']}")


def test_a_calculation_surface_stays_out_and_the_selection_is_kept():
    folder = _scene(bake=False)
    bpy.ops.mesh.primitive_plane_add(size=1.0, location=(-0.6, 0.0, 0.8))
    plane = bpy.context.object
    plane.name = "work plane"
    plane.radbake.calculation_surface = True
    for ob in bpy.data.objects:
        ob.select_set(ob.name == "box")
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake")
    selected = sorted(ob.name for ob in bpy.data.objects if ob.select_get())
    path = os.path.join(folder, "calc.glb")
    expect(bpy.ops.radbake.export_gltf(filepath=path) == {'FINISHED'}, "export")
    doc, binary = _glb(path)
    nodes = sorted(n.get("name", "") for n in doc.get("nodes", []))
    expect("work plane" not in nodes and {"floor", "box"} <= set(nodes), f"nodes: {nodes}")
    _check_object(doc, binary, bpy.data.objects["floor"], ORANGE)
    after = sorted(ob.name for ob in bpy.data.objects if ob.select_get())
    expect(after == selected, f"selection {selected} -> {after}")


def test_gltf_with_bin_beside_it_and_a_failed_export_changes_nothing():
    folder = _scene()
    before = _state()
    path = os.path.join(folder, "out", "scene.gltf")
    expect(bpy.ops.radbake.export_gltf(filepath=path) == {'FINISHED'}, "export .gltf")
    out = sorted(os.listdir(os.path.dirname(path)))
    print("GLTF separate files:", out)
    with open(path) as f:
        doc = json.load(f)
    uris = [b["uri"] for b in doc["buffers"]] + [i["uri"] for i in doc["images"]]
    expect(sorted(uris) == sorted(f for f in out if f != "scene.gltf"), f"{uris} vs {out}")
    expect(_state() == before, "the .gltf export changed the scene")
    # The exporter fails after the scene was rewired for it: everything is put back.
    seen = {}
    real = gltf_export.run_exporter

    def failing(filepath, fmt, only_selected=False):
        seen["floor mesh"] = bpy.data.objects["floor"].data.name
        seen["wired"] = any(n.type == 'TEX_IMAGE' and n.image and n.image.name.endswith("emissive")
                            for m in bpy.data.materials if m.node_tree for n in m.node_tree.nodes)
        raise RuntimeError("disk full (simulated)")
    gltf_export.run_exporter = failing
    try:
        try:
            bpy.ops.radbake.export_gltf(filepath=os.path.join(folder, "failed.glb"))
            raise AssertionError("the failed export reported success")
        except RuntimeError as e:
            expect("disk full" in str(e), str(e))
    finally:
        gltf_export.run_exporter = real
    expect(seen.get("wired") and seen.get("floor mesh") == before["objects_data"]["floor"][0],
           f"the export's own scene was not in place: {seen}")
    expect(_state() == before, "a failed export left the scene changed")
    expect(sorted(os.listdir(folder)) == ["out", "radbake", "scene.blend"], str(os.listdir(folder)))


def test_batch_cli_writes_pngs_and_the_gltf():
    from radbake import cli_args
    for bad in (["--gltf", "x.obj"], ["--png-encoding", "rgbe"]):
        try:
            cli_args.parse(["--", *bad])
            raise AssertionError(f"{bad} accepted")
        except cli_args.CliError as e:
            print("refused:", e)
    folder = _scene(bake=False)
    glb = os.path.join(folder, "out.glb")
    cmd = [bpy.app.binary_path, "-b", os.path.join(folder, "scene.blend"), "--python-exit-code", "1",
           "--python-expr", "import radbake.cli; radbake.cli.main()", "--",
           "--png-encoding", "rgbm", "--gltf", glb]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    lines = [l for l in r.stdout.splitlines() if l.startswith("radbake:")]
    print("\n".join(lines))
    expect(r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:])
    expect(any("RGBM PNGs beside the EXRs in //radbake/scene_baked/" in l for l in lines), "PNG line")
    expect(any(f"glTF {glb} (out.glb): 2 object(s)" in l for l in lines), "glTF line")
    pngs = sorted(f for f in os.listdir(os.path.join(folder, "radbake", "scene_baked")) if f.endswith(".png"))
    expect(len(pngs) == 2 and all(f.endswith(".rgbm.png") for f in pngs), str(pngs))
    doc, _ = _glb(glb)
    emissive = [m for m in doc["materials"] if "emissiveTexture" in m]
    expect(len(emissive) == 2 and all(m["emissiveTexture"].get("texCoord") == 1 for m in emissive), str(emissive))


harness.run(globals())
