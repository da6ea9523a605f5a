"""The README's picture of Atlas Size (issue 13): a room with 40 objects of mixed sizes, each
of its own material (as an imported scene has them), baked through the batch CLI at one
texel density twice: one image per object (Atlas Size: Per Material Group) and packed into
1024 x 1024 atlas pages.  Every image of each bake is drawn at the same texel scale.

    PYTHONPATH=build/python /usr/bin/python3 blend_samples/atlas_pages.py OUT.png [DENSITY]

Needs Blender with the add-on built (build/radbake-addon.zip) and matplotlib.  Blender runs
this same file with --build to make the scene's .blend.
"""
import os
import subprocess
import sys
import tempfile
import textwrap

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import lightmap_layouts  # noqa: E402

EDGE = 1024


def build(path):
    """Inside Blender: the room (floor, ceiling, four walls), 40 boxes and balls 0.1-1.2 m,
    each object its own material, a ceiling lamp; saved to path."""
    import bpy
    rng = np.random.default_rng(13)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.world = bpy.data.worlds.new("black")
    scene.world.color = (0.0, 0.0, 0.0)

    def own_material(ob, rgb):
        mat = bpy.data.materials.new(f"{ob.name} paint")
        mat.use_nodes = True
        mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (*rgb, 1.0)
        ob.data.materials.append(mat)
    for name, loc, rot, size in (("floor", (0, 0, 0), (0, 0, 0), (8, 6)), ("ceiling", (0, 0, 3), (np.pi, 0, 0), (8, 6)),
                                 ("wall n", (0, 3, 1.5), (np.pi / 2, 0, 0), (8, 3)),
                                 ("wall s", (0, -3, 1.5), (-np.pi / 2, 0, 0), (8, 3)),
                                 ("wall e", (4, 0, 1.5), (0, -np.pi / 2, 0), (3, 6)),
                                 ("wall w", (-4, 0, 1.5), (0, np.pi / 2, 0), (3, 6))):
        bpy.ops.mesh.primitive_plane_add(size=1.0, location=loc, rotation=rot)
        ob = bpy.context.object
        ob.name = name
        ob.scale = (size[0], size[1], 1.0)
        bpy.ops.object.transform_apply(scale=True)
        own_material(ob, (0.7, 0.7, 0.7))
    for k in range(40):
        s = float(rng.uniform(0.1, 1.2))
        x, y = rng.uniform(-3.4, 3.4), rng.uniform(-2.4, 2.4)
        if k % 3:
            bpy.ops.mesh.primitive_cube_add(size=s, location=(x, y, s / 2), rotation=(0, 0, rng.uniform(0, 1.5)))
        else:
            bpy.ops.mesh.primitive_uv_sphere_add(radius=s / 2, segments=16, ring_count=8, location=(x, y, s / 2))
        ob = bpy.context.object
        ob.name = f"object {k:02d}"
        own_material(ob, tuple(rng.uniform(0.2, 0.8, size=3)))
    lamp = bpy.data.objects.new("lamp", bpy.data.lights.new("lamp", 'POINT'))
    lamp.data.energy = 800.0
    lamp.location = (0.0, 0.0, 2.7)
    scene.collection.objects.link(lamp)
    bpy.ops.wm.save_as_mainfile(filepath=path)


def main():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import radbake_core as rb
    target = sys.argv[1]
    density = float(sys.argv[2]) if len(sys.argv) > 2 else 24.0
    with tempfile.TemporaryDirectory() as tmp:
        blend = os.path.join(tmp, "forty_objects.blend")
        subprocess.run(["blender", "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                        os.path.abspath(__file__), "--", "--build", blend], check=True, capture_output=True)
        baked = {edge: lightmap_layouts.bake(os.path.join(tmp, edge), density, "charts", blend,
                                             ("--atlas-size", edge)) for edge in ("auto", str(EDGE))}
        width = max([EDGE] + [rb.read_exr(p)[0].shape[1] for paths, _, _ in baked.values() for p in paths])
        lit = np.concatenate([rb.read_exr(p)[0][..., :3].ravel() for p in baked["auto"][0]])
        white = float(np.percentile(lit[lit > 0.0], 90))     # one exposure for both
        made = {edge: (*lightmap_layouts.canvas(paths, rb, width, white), texels, images)
                for edge, (paths, texels, images) in baked.items()}
    fig, axes = plt.subplots(1, 2, figsize=(14, 8))
    titles = {"auto": "Atlas Size: Per Material Group (an image per object here)",
              str(EDGE): f"Atlas Size: {EDGE} x {EDGE}"}
    for ax, (edge, (img, _, texels, images)) in zip(axes, made.items()):
        ax.imshow(img, interpolation="nearest")
        ax.set_title(titles[edge] + "\n" + "\n".join(textwrap.wrap(images, 90) + textwrap.wrap(texels, 90)),
                     fontsize=9)
        ax.axis("off")
    fig.suptitle(f"46 objects, each its own material, at {density:g} texels/m: every lightmap image at the "
                 f"same texel scale (empty texels black)", y=0.99)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.96))
    fig.savefig(target, dpi=100)
    print(target)


if __name__ == "__main__":
    if "--build" in sys.argv:
        build(sys.argv[sys.argv.index("--build") + 1])
    else:
        main()
