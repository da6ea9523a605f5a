"""Builds RadBake's sample scenes.  Run:  blender -b --factory-startup --python blend_samples/build_samples.py

Writes next to this script: cornell_box.blend, simple_box.blend, museum.blend (+ the
museum_wallwasher.ldt it uses), street.blend, normalmap_box.blend.  Receivers are one-sided
in RadBake, so every room wall is oriented to face into its room and every object outwards
(orient() checks this instead of trusting hand-written vertex orders).
"""
import math
import os
import sys

import bmesh
import bpy
import numpy as np
from mathutils import Vector

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.dirname(HERE))
import eulumdat_writer  # noqa: E402
import sample_geometry as geo  # noqa: E402


def reset():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.context.preferences.filepaths.save_version = 0     # no .blend1 backups
    _register_addon_properties()
    scene = bpy.context.scene
    scene.render.engine = 'CYCLES'
    world = bpy.data.worlds.new("World")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    scene.world = world
    scene.render.resolution_x = scene.render.resolution_y = 256
    return scene


def _register_addon_properties():
    """The lamp's photometric-file setting is an add-on property: register the source add-on."""
    if hasattr(bpy.types.Light, "radbake"):
        return
    import addon
    addon.register()


def material(name, rgb, emission=None, strength=0.0):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*rgb, 1.0)
    bsdf.inputs["Roughness"].default_value = 1.0
    bsdf.inputs["Specular"].default_value = 0.0
    if emission is not None:
        bsdf.inputs["Emission"].default_value = (*emission, 1.0)
        bsdf.inputs["Emission Strength"].default_value = strength
    mat.diffuse_color = (*rgb, 1.0)
    return mat


def mesh_object(name, verts, faces, mats, face_mats=None, inside=None, outside=None,
                smooth=False, uvs=None):
    """Object from polygons; faces turned to face `inside` (a point) or away from `outside`."""
    faces = geo.orient(verts, faces, inside=inside, outside=outside)
    me = bpy.data.meshes.new(name)
    me.from_pydata([tuple(v) for v in verts], [], [tuple(f) for f in faces])
    for m in mats:
        me.materials.append(m)
    if face_mats is not None:
        me.polygons.foreach_set("material_index", list(face_mats))
    if smooth:
        me.polygons.foreach_set("use_smooth", [True] * len(me.polygons))
    if uvs is not None:
        layer = me.uv_layers.new(name="UVMap")
        for poly in me.polygons:
            for li in poly.loop_indices:
                layer.data[li].uv = uvs[me.loops[li].vertex_index]
    me.update()
    ob = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(ob)
    return ob


def bm_object(name, bm, mat, outside, smooth=False):
    verts = [tuple(v.co) for v in bm.verts]
    faces = [[v.index for v in f.verts] for f in bm.faces]
    bm.free()
    return mesh_object(name, verts, faces, [mat], outside=outside, smooth=smooth)


def light(name, kind, location, rotation=(0, 0, 0), **props):
    data = bpy.data.lights.new(name, kind)
    for k, v in props.items():
        setattr(data, k, v)
    ob = bpy.data.objects.new(name, data)
    ob.location, ob.rotation_euler = location, rotation
    bpy.context.scene.collection.objects.link(ob)
    return ob


def camera(location, look_at, lens=35.0, sensor=36.0):
    cam = bpy.data.cameras.new("Camera")
    cam.lens, cam.sensor_width = lens, sensor
    ob = bpy.data.objects.new("Camera", cam)
    ob.location = location
    ob.rotation_euler = (Vector(look_at) - Vector(location)).to_track_quat('-Z', 'Y').to_euler()
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.scene.camera = ob


def save(name):
    path = os.path.join(HERE, name)
    bpy.ops.wm.save_as_mainfile(filepath=path, compress=True)
    print(f"build_samples: wrote {path}")


def cornell_box():
    """The Cornell box: published geometry (mm, y up -> Blender z up) and reflectances."""
    reset()
    white = material("white", geo.CORNELL_WHITE)
    red = material("red", geo.CORNELL_RED)
    green = material("green", geo.CORNELL_GREEN)
    lamp = material("light", (0.78, 0.78, 0.78), emission=geo.CORNELL_LIGHT_COLOUR,
                    strength=geo.CORNELL_LIGHT_STRENGTH)
    centre = geo.cornell((278.0, 274.4, 279.6))
    # One material per object (copies of "white"): a preview node shows one object's image,
    # so objects sharing a material could not all preview their bake.
    for name, quad, mat in geo.cornell_walls():
        m = dict(white=white.copy(), red=red, green=green)[mat]
        if mat == "white":
            m.name = f"white {name}"
        mesh_object(name, [geo.cornell(p) for p in quad], [[0, 1, 2, 3]], [m], inside=centre)
    light_quad = [geo.cornell(p) for p in geo.CORNELL_LIGHT]
    mesh_object("light", light_quad, [[0, 1, 2, 3]], [lamp],
                inside=geo.cornell((278.0, 0.0, 279.6)))
    for name, quads in geo.cornell_blocks():
        pts = [geo.cornell(p) for q in quads for p in q]
        faces = [[4 * i + k for k in range(4)] for i in range(len(quads))]
        block = white.copy()
        block.name = f"white {name}"
        mesh_object(name, pts, faces, [block], outside=np.mean(pts, axis=0))
    camera(geo.cornell((278.0, 273.0, -800.0)), geo.cornell((278.0, 273.0, 0.0)),
           lens=35.0, sensor=25.0)
    bpy.data.materials.remove(white)
    save("cornell_box.blend")


def simple_box():
    """The paper's simple box (Table 1: 42 triangles): a room, three boxes, one area lamp."""
    reset()
    wall = material("wall", (0.7, 0.7, 0.7))
    boxes = [material("box red", (0.7, 0.25, 0.2)), material("box blue", (0.2, 0.3, 0.7)),
             material("box white", (0.75, 0.75, 0.75))]
    verts, faces = geo.box_faces((0, 0, 1.5), (4, 4, 3), bottom=True)
    mesh_object("room", verts, faces, [wall], inside=(0, 0, 1.5))
    for (c, s), mat, name in zip(geo.SIMPLE_BOXES, boxes, ("box1", "box2", "box3")):
        verts, faces = geo.box_faces(c, s, bottom=False)
        mesh_object(name, verts, faces, [mat], outside=c)
    light("ceiling light", 'AREA', (0, 0, 2.95), energy=400.0, shape='SQUARE', size=0.8)
    camera((0, -1.9, 1.6), (0, 1.0, 0.8), lens=20.0)
    save("simple_box.blend")


def museum():
    """A gallery room with a statue, lit by a wall washer whose EULUMDAT file we write."""
    reset()
    ldt = os.path.join(HERE, "museum_wallwasher.ldt")
    eulumdat_writer.write(ldt)
    wall = material("plaster", (0.8, 0.78, 0.74))
    floor = material("floor", (0.35, 0.3, 0.25))
    stone = material("marble", (0.85, 0.85, 0.82))
    verts, faces = geo.box_faces((0, 0, 2.0), (8, 6, 4), bottom=True)
    face_mats = [1 if all(verts[i][2] < 0.01 for i in f) else 0 for f in faces]
    mesh_object("gallery", verts, faces, [wall, floor], face_mats=face_mats, inside=(0, 0, 2))
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=1.0, matrix=geo.matrix((-2.2, 0, 0.45), (0.6, 0.6, 0.9)))
    bm_object("plinth", bm, stone, outside=(-2.2, 0, 0.45))
    bm = bmesh.new()
    bmesh.ops.create_icosphere(bm, subdivisions=2, radius=0.35,
                               matrix=geo.matrix((-2.2, 0, 1.35), (1, 1, 1.4)))
    bm_object("statue", bm, material("statue marble", (0.85, 0.85, 0.82)),
              outside=(-2.2, 0, 1.35), smooth=True)
    # The wall's task area, where a lighting designer checks the wash (issue 15): a calculation
    # surface 5 cm in front of the -X wall, 4 x 2.5 m; it measures the light and changes none,
    # and the camera does not see it.
    ny, nz = 8, 5
    verts = [(-3.95, -2.0 + 4.0 * i / ny, 0.5 + 2.5 * j / nz) for j in range(nz + 1) for i in range(ny + 1)]
    faces = [[j * (ny + 1) + i, j * (ny + 1) + i + 1, (j + 1) * (ny + 1) + i + 1, (j + 1) * (ny + 1) + i]
             for j in range(nz) for i in range(ny)]
    task = mesh_object("wall task area", verts, faces, [material("task area", (0.5, 0.5, 0.5))],
                       inside=(0, 0, 2))
    task.radbake.calculation_surface = True
    task.visible_camera = False
    # Nadir down, C0 (the beam side) towards the -X wall: turn the lamp 180° about Z.
    ww = light("wall washer", 'POINT', (-3.2, 0, 3.7), rotation=(0, 0, math.pi), energy=0.0)
    ww.data.radbake.photometry_file = "//museum_wallwasher.ldt"
    camera((3.5, -2.4, 1.7), (-2.6, 0.3, 1.2), lens=24.0)
    save("museum.blend")


def street():
    """The paper's bus scene in spirit: street, facades, a lamp post, a bus with four spots."""
    reset()
    asphalt = material("asphalt", (0.12, 0.12, 0.12))
    facade = material("facade", (0.6, 0.55, 0.5))
    metal = material("post", (0.3, 0.3, 0.32))
    paint = material("bus", (0.7, 0.6, 0.1))
    verts, faces = geo.grid((0, 0, 0), (30, 12), (6, 3))
    mesh_object("street", verts, faces, [asphalt], inside=(0, 0, 5))
    for y, name in ((6.0, "facade north"), (-6.0, "facade south")):
        verts, faces = geo.grid_vertical((0, y, 5), 30, 10, (6, 2))
        mesh_object(name, verts, faces, [facade], inside=(0, 0, 5))
    bm = bmesh.new()
    bmesh.ops.create_cone(bm, segments=8, radius1=0.12, radius2=0.08, depth=6.0,
                          cap_ends=True, matrix=geo.matrix((4, 4.5, 3.0), (1, 1, 1)))
    bm_object("lamp post", bm, metal, outside=(4, 4.5, 3.0))
    light("street lamp", 'AREA', (4, 3.8, 6.0), energy=1500.0, shape='DISK', size=0.5,
          color=(1.0, 0.85, 0.6))
    verts, faces = geo.box_faces((-3, 0, 1.6), (10, 2.5, 2.8), bottom=True)
    mesh_object("bus", verts, faces, [paint], outside=(-3, 0, 1.6))
    for x, y, rot, colour, name in geo.BUS_SPOTS:
        light(name, 'SPOT', (x, y, 0.8), rotation=rot, energy=300.0, color=colour,
              spot_size=math.radians(50), spot_blend=0.3)
    camera((12, -5, 4.0), (-2, 1.5, 0.5), lens=24.0)
    save("street.blend")


def normalmap_box():
    """A room whose back wall carries a normal map of vertical sloped facets (generated)."""
    reset()
    wall = material("wall", (0.7, 0.7, 0.7))
    bumpy = material("facets", (0.7, 0.7, 0.7))
    img = bpy.data.images.new("facets_normal", 128, 128, alpha=False)
    # Colour space first: changing it afterwards regenerates the (blank) generated buffer and
    # drops the pixels, and pack() then has nothing to pack (the .blend got a black map).
    img.colorspace_settings.name = 'Non-Color'
    img.pixels.foreach_set(geo.facet_normal_map(128, 128, facets=8, slope_deg=30.0).ravel())
    img.file_format = 'PNG'
    img.pack()
    assert img.packed_file is not None and img.source == 'FILE', "normal map not packed"
    nodes, links = bumpy.node_tree.nodes, bumpy.node_tree.links
    tex = nodes.new("ShaderNodeTexImage")
    tex.image = img
    nmap = nodes.new("ShaderNodeNormalMap")
    links.new(tex.outputs["Color"], nmap.inputs["Color"])
    links.new(nmap.outputs["Normal"], nodes["Principled BSDF"].inputs["Normal"])
    verts, faces = geo.box_faces((0, 0, 1.25), (3, 3, 2.5), bottom=True)
    back = [i for i, f in enumerate(faces) if all(verts[v][1] > 1.49 for v in f)]
    others = [f for i, f in enumerate(faces) if i not in back]
    mesh_object("room", verts, others, [wall], inside=(0, 0, 1.25))
    # A 6×5 grid: one chart per face gives the facets enough lightmap texels.
    wall_v, wall_f = geo.grid_vertical((0, 1.5, 1.25), 3.0, 2.5, (6, 5))
    uv = {i: ((x + 1.5) / 3.0, z / 2.5) for i, (x, _, z) in enumerate(wall_v)}
    ob = mesh_object("back wall", wall_v, wall_f, [bumpy], inside=(0, 0, 1.25), uvs=uv)
    ob.data.uv_layers["UVMap"].active_render = True
    light("lamp", 'POINT', (-1.2, 0.2, 2.0), energy=300.0)
    camera((0, -1.4, 1.25), (0, 1.5, 1.25), lens=18.0)
    save("normalmap_box.blend")


if __name__ == "__main__":
    for build in (cornell_box, simple_box, museum, street, normalmap_box):
        build()
