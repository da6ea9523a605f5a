"""The README's picture of an exported glTF opening with its lightmap: a glTF file imported
into an empty scene by Blender's own glTF importer (nothing of RadBake involved), seen through
the camera and colour management of the .blend it came from, rendered by Cycles with no lamps,
a black world and every material's base colour and specular off: what an unlit glTF viewer
shows, the emissive lightmap alone.

  blender -b --factory-startup --python blend_samples/render_gltf.py -- scene.glb scene.blend out.png
"""
import sys

import bpy
import numpy

# Debian 12's Blender 3.4 glTF importer still says numpy.bool, which Debian's numpy 1.24
# removed (Blender 4.x's importer does not): give the alias back for this script only.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

glb, blend, out = sys.argv[sys.argv.index("--") + 1:][:3]
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
if "io_scene_gltf2" not in bpy.context.preferences.addons:
    bpy.ops.preferences.addon_enable(module="io_scene_gltf2")
bpy.ops.import_scene.gltf(filepath=glb)
for mat in bpy.data.materials:                 # the emission alone: nothing reflects
    for node in (mat.node_tree.nodes if mat.node_tree else []):
        if node.type == 'BSDF_PRINCIPLED':
            for name in ("Base Color", "Specular", "Specular IOR Level"):
                sock = node.inputs.get(name)
                if sock is not None and not sock.is_linked:
                    sock.default_value = (0.0, 0.0, 0.0, 1.0) if name == "Base Color" else 0.0
                elif sock is not None:
                    for link in list(sock.links):
                        mat.node_tree.links.remove(link)
                    sock.default_value = (0.0, 0.0, 0.0, 1.0) if name == "Base Color" else 0.0
with bpy.data.libraries.load(blend) as (src, dst):
    dst.objects = list(src.objects)          # appended but not linked: only the camera is used
    dst.scenes = list(src.scenes)[:1]
cam = next(o for o in dst.objects if o is not None and o.type == 'CAMERA')
source_view = dst.scenes[0].view_settings
scene.collection.objects.link(cam)
scene.camera = cam
scene.world = bpy.data.worlds.new("black")
scene.world.color = (0.0, 0.0, 0.0)
scene.render.engine = 'CYCLES'
scene.cycles.samples = 8
scene.cycles.max_bounces = 0
scene.cycles.use_denoising = False
scene.render.resolution_x, scene.render.resolution_y = 640, 400
scene.render.resolution_percentage = 100
scene.view_settings.view_transform = source_view.view_transform
scene.view_settings.look = source_view.look
scene.view_settings.exposure = source_view.exposure
scene.render.filepath = out
bpy.ops.render.render(write_still=True)
print(f"render_gltf: {out}")
